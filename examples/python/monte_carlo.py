"""§4.4.2 from Python: a Monte Carlo campaign of Corollary 1 against Proposition 2 under estimation error, and
its figures with matplotlib.

Corollary 1 trusts the estimate; Proposition 2 shrinks the safe set by the error bound gamma. The campaign
runs in C++ (relsafe.simulate, the same as `relsafe simulate`); this script only plots:
the true distance of the first runs of each variant, and the distribution of each run's closest approach
against the collision distance 2R.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/monte_carlo.py --runs 50 --out mc.png
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import relsafe  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
SCENARIO = HERE.parent / "scenarios" / "s442_cor1_vs_prop2.yaml"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--seed", type=int, default=442)
    ap.add_argument("--duration", type=float, default=None, help="seconds per run (default: the scenario's)")
    ap.add_argument("--out", default="monte_carlo.png")
    args = ap.parse_args()

    overrides = [] if args.duration is None else [f"simulation.duration={args.duration}"]
    # every run keeps its series here: the runs of this study are short (use a smaller series for big campaigns)
    res = relsafe.simulate(str(SCENARIO), overrides, runs=args.runs, seed=args.seed, series=args.runs)
    summary = res["summary"]
    two_r = summary["collision_distance"]

    fig, (ax_d, ax_h) = plt.subplots(1, 2, figsize=(11, 4))
    for variant in summary["variants"]:
        name = variant["name"]
        runs = res["series"][name]
        for k, run in enumerate(runs[:5]):
            ax_d.plot(run["t"], run["distance"], lw=1, color="C0" if name == "cor1" else "C1",
                      label=name if k == 0 else None)
        closest = np.array([r["min_distance"] for r in variant["runs"]])
        ax_h.hist(closest, bins=20, alpha=0.6, label=f"{name}: {variant['totals']['runs_with_collision']}"
                  f"/{variant['totals']['runs']} runs collide")
        print(f"{name:6s} min distance {closest.min():.3f} m, mean {closest.mean():.3f} m, "
              f"collisions {variant['totals']['runs_with_collision']}/{variant['totals']['runs']}")
    for ax in (ax_d,):
        ax.axhline(two_r, color="red", ls="--", label="2R (collision below)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("true distance [m]")
        ax.legend()
    ax_h.axvline(two_r, color="red", ls="--")
    ax_h.set_xlabel("closest approach of a run [m]")
    ax_h.set_ylabel("runs")
    ax_h.legend()
    fig.suptitle(f"{summary['scenario']['description']} — {args.runs} runs, seed {summary['seed']}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
