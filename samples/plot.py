#!/usr/bin/env python3
"""Paper-style charts from `dyad analyze --csv`.

Usage:
    dyad analyze MODEL --csv steps.csv
    python3 samples/plot.py steps.csv [--joint Q --component fn] [--actuator NAME ...]
                            [--title TEXT] [--out chart.png]

Draws one panel per actuator with its effort (torque or force) against the motion
coordinate (degrees for angles), and with --joint a last panel with that joint's reaction
component (fx, fy, fn or m) under every actuator, one line style each (the paper's Fig. 6).
Dead points (an actuator's effort is unbounded: the CSV leaves it empty) are marked with a
red dashed line. Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    return float(text) if text not in ("", None) else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", help="output of dyad analyze --csv")
    parser.add_argument("--joint", help="also plot this joint's reaction under every actuator")
    parser.add_argument("--component", default="fy", help="fx, fy, fn (slot/prismatic) or m (prismatic)")
    parser.add_argument("--actuator", action="append", help="only these actuators' efforts (repeatable)")
    parser.add_argument("--title", help="chart title (default: the CSV's name)")
    parser.add_argument("--out", default="chart.png", help="PNG file to write")
    args = parser.parse_args()

    with open(args.csv, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    motion = header[2]  # step, status, then the first motion coordinate
    angular = motion.endswith("[rad]")
    xs = []
    for row in rows:
        x = number(row[2])
        xs.append(math.degrees(x) if angular and x is not None else x)
    xlabel = motion.replace("[rad]", "[deg]")

    efforts = [(k, h) for k, h in enumerate(header) if ".effort [" in h]
    if args.actuator:
        efforts = [(k, h) for k, h in efforts if h.split(".effort")[0] in args.actuator]
    if not efforts:
        sys.exit(f"plot.py: no effort columns in {args.csv} (was the analysis kinematic?)")
    reaction = []
    if args.joint:
        suffix = f".{args.joint}.{args.component} ["
        reaction = [(k, h) for k, h in enumerate(header) if suffix in h and ".effort" not in h]
        if not reaction:
            sys.exit(f"plot.py: no column '*{suffix}...' in {args.csv}")

    panels = len(efforts) + (1 if reaction else 0)
    fig, axes = plt.subplots(panels, 1, figsize=(7.5, 2.6 * panels + 0.6), sharex=True, squeeze=False)
    axes = [a[0] for a in axes]
    status = [row[1] for row in rows]
    for ax, (k, h) in zip(axes, efforts):
        name, unit = h.split(".effort ")
        ys = [number(row[k]) for row in rows]
        ax.plot(xs, [y if y is not None else math.nan for y in ys], "-", color="#1f77b4", lw=2)
        dead = [x for x, y, s in zip(xs, ys, status) if y is None and s != "cannot-assemble" and x is not None]
        for i, x in enumerate(dead):
            ax.axvline(x, color="#d62728", ls="--", lw=1.5, label="dead point" if i == 0 else None)
        ax.axhline(0, color="#999", lw=0.8)
        ax.set_ylabel(f"{name} {unit}")
        ax.grid(alpha=0.3)
        if dead:
            ax.legend(loc="best")
    if reaction:
        ax = axes[-1]
        styles = ["-", "--", ":", "-."]
        for i, (k, h) in enumerate(reaction):
            ys = [number(row[k]) for row in rows]
            ax.plot(xs, [y if y is not None else math.nan for y in ys], styles[i % 4], lw=2,
                    label=f"with {h.split('.' + args.joint + '.')[0]}")
        unit = reaction[0][1].split(" ")[-1]
        ax.set_ylabel(f"{args.joint}.{args.component} {unit}")
        ax.axhline(0, color="#999", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(loc="best")
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(args.title or args.csv)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"plot.py: wrote {args.out}")


if __name__ == "__main__":
    main()
