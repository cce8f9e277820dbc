"""A swarm of your own from Python: N robots swapping places across a circle, Proposition 2 against
Theorem 6, with their figures and the data behind them.

The scenario is written here (relsafe.parse_scenario): the noise, estimator and gains of the bundled
8-robot swap (examples/scenarios/swarm8_circle_swap.yaml), with the robots' starts and goals computed in
numpy, so changing N, the radius or a layout is a line of Python. The runs are in C++ (relsafe.simulate,
the same as `relsafe simulate`); this script only plots run 0 of each family: every robot's trajectory,
and the smallest pairwise distance over time against the collision distance 2R. The plotted numbers go to
a CSV next to the PNG.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/swarm_study.py --robots 12 --out swarm.png
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import relsafe  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
TEMPLATE = HERE.parent / "scenarios" / "swarm8_circle_swap.yaml"
GENERATOR = "swarm: {layout: circle_swap, count: 8, radius: 4.0}"  # the template's robots, replaced below


def circle_swap(n, radius):
    """Starts evenly on a circle, each goal diametrically opposite, every robot facing the centre."""
    angles = 2.0 * np.pi * np.arange(n) / n
    starts = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    headings = angles + np.pi
    return [f"  - {{start: [{x:.6f}, {y:.6f}, {h:.6f}], goal: [{-x:.6f}, {-y:.6f}, {h:.6f}]}}"
            for (x, y), h in zip(starts, headings)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=12)
    ap.add_argument("--radius", type=float, default=5.0, help="m")
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--seed", type=int, default=8)
    ap.add_argument("--duration", type=float, default=240.0, help="seconds per run")
    ap.add_argument("--out", default="swarm_study.png")
    args = ap.parse_args()

    text = TEMPLATE.read_text()
    assert GENERATOR in text, "the template's generator line changed"
    text = text.replace(GENERATOR, "robots:\n" + "\n".join(circle_swap(args.robots, args.radius)))
    text = text.replace("name: swarm8-circle-swap", f"name: swarm{args.robots}-circle-swap-python")
    # `source` locates the template's `params: ../params/thesis-4.4.yaml` and names the text in messages
    scenarios = relsafe.parse_scenario(text, str(TEMPLATE.parent / "swarm_study.yaml"),
                                       [f"simulation.duration={args.duration}"])
    scenarios = [s for s in scenarios if s.variant in ("prop2", "thm6")]
    res = relsafe.simulate(scenarios, runs=args.runs, seed=args.seed)
    summary = res["summary"]
    two_r = summary["collision_distance"]

    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    columns = {}
    for ax, variant in zip(axes[:2], summary["variants"]):
        name = variant["name"]
        run = res["swarm_series"][name][0]
        pose = run["pose"]  # (steps, N, 3)
        for i in range(pose.shape[1]):
            line, = ax.plot(pose[:, i, 0], pose[:, i, 1], lw=1)
            ax.plot(pose[0, i, 0], pose[0, i, 1], "o", color=line.get_color(), ms=4)
            ax.plot(pose[-1, i, 0], pose[-1, i, 1], "s", color=line.get_color(), ms=4)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: run 0 (dots: starts, squares: ends)")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        axes[2].plot(run["t"], run["min_distance"], lw=1, label=name)
        columns["t"] = run["t"]
        columns[f"{name}_min_distance"] = run["min_distance"]
        t = variant["totals"]
        print(f"{name:6s} closest approach {run['min_distance'].min():.3f} m in run 0; over {t['runs']} runs: "
              f"{t['runs_with_collision']} with a collision, {t['robots_at_goal']}/{t['robots'] * t['runs']} "
              f"robots at their goal, {t['deadlocked_robots']} deadlocked")
    axes[2].axhline(two_r, color="red", ls="--", label="2R (collision below)")
    axes[2].set_xlabel("t [s]")
    axes[2].set_ylabel("smallest pairwise distance [m]")
    axes[2].legend()
    fig.suptitle(f"{args.robots} robots swapping across a {args.radius:g} m circle, seed {summary['seed']}")
    fig.tight_layout()
    out = pathlib.Path(args.out)
    fig.savefig(out, dpi=110)
    csv = out.with_suffix(".csv")
    np.savetxt(csv, np.column_stack(list(columns.values())), delimiter=",", header=",".join(columns),
               comments="", fmt="%.9g")
    print(f"wrote {out} and {csv}")


if __name__ == "__main__":
    main()
