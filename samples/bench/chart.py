#!/usr/bin/python3
"""Charts from the benchmarks' own JSON (samples/bench/results/*.json).

    /usr/bin/python3 samples/bench/chart.py [results-dir] [output-dir]

speed-accuracy.png  error (positions, reactions) against time per configuration, one
                    curve per method and mechanism (Newton tolerances 1e-4 ... 1e-14)
scaling.png         time per configuration against the number of groups of a chain of
                    four-bars, per method, with the fitted growth exponents; and the
                    time to decompose against the number of links
batch.png           time per step of a batch against the number of steps (10^2 ... 10^6:
                    the hand-written batched four-bar, the program's batch, evaluate() step
                    by step) with the fitted exponents; the speed-up against threads
                    (bench_batch, batch.json; drawn when that file exists)
Times are CPU time per configuration (the counter s_per_config).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
results = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results")
output = sys.argv[2] if len(sys.argv) > 2 else here


def load(name):
    """The runs of a benchmark JSON: the medians when it was run with
    --benchmark_repetitions (named like the runs), else every iteration run."""
    with open(os.path.join(results, name)) as f:
        benchmarks = json.load(f)["benchmarks"]
    medians = [dict(b, name=b["run_name"]) for b in benchmarks
               if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"]
    return medians if medians else [b for b in benchmarks if b.get("run_type") == "iteration"]


def fit(xs, ys):
    """Least-squares slope of log y against log x: the growth exponent."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


floor = 1e-17  # errors of exactly 0 (the reference itself) are drawn at this floor


def speed_accuracy():
    runs = load("kinematics.json")
    mechanisms = []
    for b in runs:
        m = b["name"].split("/")[1]
        if m not in mechanisms:
            mechanisms.append(m)
    fig, axes = plt.subplots(2, len(mechanisms), figsize=(4 * len(mechanisms), 7), squeeze=False)
    for column, mech in enumerate(mechanisms):
        for row, (key, label) in enumerate([("pos_err", "position error"), ("reaction_err", "reaction error")]):
            ax = axes[row][column]
            for method, style in [("numeric", "o-"), ("global", "s-")]:
                points = sorted(
                    (b["tolerance"], b["s_per_config"], max(b[key], floor))
                    for b in runs
                    if b["name"].startswith(f"kinematics/{mech}/{method}/tol:")
                )
                if points:
                    ax.plot([p[1] * 1e6 for p in points], [p[2] for p in points], style, label=f"{method} (tol 1e-4…1e-14)")
            for b in runs:
                n = b["name"].split("/")
                if len(n) == 3 and n[0] == "kinematics" and n[1] == mech:
                    marker = {"plan": "*", "numeric": "o", "global": "s", "hand": "P", "hand-full": "X",
                              "lean": "D", "program": "^", "program-lean": "v", "program-numeric": "<"}[n[2]]
                    size = 14 if n[2] in ("plan", "hand", "hand-full", "program") else 8
                    name = {"hand": "hand-written closed form",
                            "hand-full": "hand-written, the plan's outputs",
                            "lean": "lean hand-written closed form",
                            "program": "compiled program (everything)",
                            "program-lean": "compiled program (the lean form's outputs)",
                            "program-numeric": "compiled program, numeric method"}.get(n[2], f"{n[2]} (library default)")
                    ax.plot(b["s_per_config"] * 1e6, max(b[key], floor), marker, markersize=size,
                            markerfacecolor="none" if n[2] in ("numeric", "global") else None, label=name)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title(f"{mech}: {label}")
            ax.set_xlabel("time per configuration [µs]")
            if column == 0:
                ax.set_ylabel(f"{label} vs tightest")
            if row == 0 and column == 0:
                ax.legend(fontsize=7)
    fig.suptitle("Full kinematics + kinetostatics: speed against accuracy (errors of 0 drawn at 1e-17)")
    fig.tight_layout()
    path = os.path.join(output, "speed-accuracy.png")
    fig.savefig(path, dpi=110)
    print("wrote", path)


def scaling():
    runs = load("scaling.json")
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
    for method, style in [("program", "^-"), ("plan", "*-"), ("numeric", "o-"), ("global", "s-")]:
        points = sorted((b["groups"], b["s_per_config"]) for b in runs if b["name"].startswith(f"chain/{method}/"))
        if not points:
            continue
        exponent = fit([p[0] for p in points], [p[1] for p in points])
        left.plot([p[0] for p in points], [p[1] * 1e6 for p in points], style, label=f"{method}: exponent {exponent:.2f}")
        print(f"chain/{method}: growth exponent {exponent:.3f} over N = {points[0][0]:.0f} … {points[-1][0]:.0f}")
        if method in ("plan", "program"):
            print(f"chain/{method}: per-group cost N={points[-1][0]:.0f} / N={points[0][0]:.0f} = "
                  f"{points[-1][1] / points[-1][0] / (points[0][1] / points[0][0]):.3f}")
    left.set_xscale("log")
    left.set_yscale("log")
    left.set_xlabel("groups N (RRR dyads in the chain)")
    left.set_ylabel("time per configuration [µs]")
    left.set_title("Chain of N four-bars: kinematics + kinetostatics")
    left.grid(True, which="both", alpha=0.3)
    left.legend()
    points = sorted((b["links"], b["cpu_time"] * 1e-6) for b in runs if b["name"].startswith("decompose/"))
    if points:
        exponent = fit([p[0] for p in points], [p[1] for p in points])
        right.plot([p[0] for p in points], [p[1] for p in points], "d-", label=f"decompose(): exponent {exponent:.2f}")
        print(f"decompose: growth exponent {exponent:.3f}")
    right.set_xscale("log")
    right.set_yscale("log")
    right.set_xlabel("links")
    right.set_ylabel("time to decompose [ms]")
    right.set_title("decompose() of the chain (plan method)")
    right.grid(True, which="both", alpha=0.3)
    right.legend()
    fig.tight_layout()
    path = os.path.join(output, "scaling.png")
    fig.savefig(path, dpi=110)
    print("wrote", path)


def batch():
    runs = load("batch.json")
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 6.2))
    labels = {"hand": "hand-written batched four-bar (SoA)", "program-hand": "program batch, the hand form's outputs",
              "program-all": "program batch, everything analyze writes", "steps": "evaluate() step by step"}
    for variant, style in [("hand", "P-"), ("program-hand", "*-"), ("program-all", "o-"), ("steps", "s--")]:
        points = sorted((b["steps"], b["s_per_step"]) for b in runs if b["name"].startswith(f"batch/{variant}/"))
        if not points:
            continue
        exponent = fit([p[0] for p in points], [p[0] * p[1] for p in points])
        left.plot([p[0] for p in points], [p[1] * 1e9 for p in points], style,
                  label=f"{labels[variant]}: total ∝ N^{exponent:.2f}")
        print(f"batch/{variant}: total time grows as N^{exponent:.3f}; per step "
              + ", ".join(f"{p[1] * 1e9:.0f} ns" for p in points))
    left.set_xscale("log")
    left.set_yscale("log")
    left.set_xlabel("steps N")
    left.set_ylabel("time per step [ns] (CPU)")
    left.set_title("Four-bar, kinematics + kinetostatics over N steps")
    left.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    for variant, style in [("batch", "*-"), ("forces", "o-"), ("batch-forces", "^-"), ("analysis", "s-")]:
        points = sorted((b["threads"], b["real_time"]) for b in runs if b["name"].startswith(f"threads/{variant}/"))
        if len(points) < 2:
            continue
        speedups = [points[0][1] / p[1] for p in points]
        right.plot([p[0] for p in points], speedups, style, label=variant)
        print(f"threads/{variant}: speed-up " + ", ".join(f"{p[0]:.0f}: {v:.2f}" for p, v in zip(points, speedups)))
    right.plot([1, 2], [1, 2], ":", color="grey", label="linear")
    right.set_xlabel("threads")
    right.set_ylabel("speed-up (wall time, 10^5 steps)")
    right.set_title("Threads (oneTBB)")
    right.grid(True, alpha=0.3)
    right.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(output, "batch.png")
    fig.savefig(path, dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    if os.path.exists(os.path.join(results, "kinematics.json")):
        speed_accuracy()
    if os.path.exists(os.path.join(results, "scaling.json")):
        scaling()
    if os.path.exists(os.path.join(results, "batch.json")):
        batch()
