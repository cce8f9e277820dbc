"""Speed of the Python bindings (docs/performance.md, "Python"): one filter call including the call overhead, the
vectorized filter over 10^6 instances, the Robotarium-compatible certificate for 2 robots. Run it on the Release
build:

    PYTHONPATH=build/release/python /usr/bin/python3 python/bench/bench_python.py

Prints the median over repetitions of the time per call (wall time; run it on an idle machine).
"""
import argparse
import statistics
import time

import numpy as np

import relsafe
from relsafe.robotarium import create_si_barrier_certificate


def per_call(fn, calls, repetitions):
    times = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        fn(calls)
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--family", default="prop2")
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    c = relsafe.ConditionParams()
    flt = relsafe.SafetyFilter(args.family, c, activation_range=10.0)

    v_ref = np.array([0.4, -0.1])
    p_hat = np.array([1.2, 0.3])
    cov = 0.01 * np.eye(2)

    def scalar(n):
        f = flt.velocity
        for _ in range(n):
            f(v_ref, p_hat, cov)

    def scalar_full(n):
        f = flt.filter
        for _ in range(n):
            f(v_ref, p_hat, cov)

    n = 1_000_000
    V = rng.uniform(-0.6, 0.6, size=(n, 2))
    ang = rng.uniform(0, 2 * np.pi, n)
    P = np.stack([1.5 * np.cos(ang), 1.5 * np.sin(ang)], axis=1)
    C = np.broadcast_to(0.01 * np.eye(2), (n, 2, 2)).copy()

    def many(_):
        flt.filter_many(V, P, C)

    cert = create_si_barrier_certificate()
    x = np.array([[0.0, 0.3], [0.0, 0.05]])
    dxi = np.array([[0.2, -0.2], [0.0, 0.0]])

    def robotarium(k):
        for _ in range(k):
            cert(dxi, x)

    rows = [
        ("SafetyFilter.velocity (one call, arrays in, array out)", per_call(scalar, 200_000, args.repetitions), 2e-6),
        ("SafetyFilter.filter (one call, dict out)", per_call(scalar_full, 200_000, args.repetitions), None),
        ("SafetyFilter.filter_many, 10^6 instances (per batch)", per_call(many, 1, args.repetitions), 0.1),
        ("robotarium certificate, 2 robots (one call)", per_call(robotarium, 100_000, args.repetitions), 5e-6),
    ]
    print(f"relsafe {relsafe.__version__}, family {args.family}, median of {args.repetitions} repetitions")
    for name, t, target in rows:
        shown = f"{t * 1e3:.1f} ms" if t > 1e-3 else f"{t * 1e6:.2f} us"
        goal = "" if target is None else (f"  target {target * 1e3:g} ms" if target > 1e-3 else f"  target {target * 1e6:g} us")
        verdict = "" if target is None else ("  met" if t <= target else "  NOT met")
        print(f"{name:58s} {shown:>10s}{goal}{verdict}")


if __name__ == "__main__":
    main()
