#!/usr/bin/env python3
"""Paper-style charts from `dyad analyze --csv`.

Usage:
    dyad analyze MODEL --csv steps.csv
    python3 samples/plot.py steps.csv [--joint Q --component fn] [--actuator NAME ...]
                            [--title TEXT] [--out chart.png]

Draws one panel per actuator with its effort (torque or force) against the motion
coordinate (degrees for angles), and a last panel with one joint's reaction component
(fx, fy, fn or m) under every actuator, one line style each (the paper's Fig. 6). Without
--joint that panel shows the reaction that differs most between the actuators (a
conditioning joint: the point of the paper); with a single actuator set, the largest one.
Dead points (an actuator's effort is unbounded), at a step or between two steps, are
read from the CSV's dead-point columns (dyad finds and locates them) and marked in every
panel with a red dashed line labelled with the actuator's name; steps that did not
assemble are shaded grey. Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]
STYLES = ["-", "--", ":", "-."]


def number(text):
    return float(text) if text not in ("", None) else None


def reaction_columns(header):
    """{(joint, component): {set: column}} for every reaction column of the CSV."""
    found = {}
    for k, h in enumerate(header):
        if " [" not in h or ".effort" in h:
            continue
        name = h.split(" [")[0]
        parts = name.split(".")
        if len(parts) < 3 or parts[-1] not in ("fx", "fy", "fn", "m"):
            continue
        found.setdefault((".".join(parts[1:-1]), parts[-1]), {})[parts[0]] = k
    return found


def most_telling(columns, rows):
    """The (joint, component) whose value differs most between actuator sets, relative to
    the largest reaction; with one set, the largest reaction."""
    best, best_score = None, -1.0
    scale = 0.0
    for by_set in columns.values():
        for k in by_set.values():
            for row in rows:
                v = number(row[k])
                if v is not None:
                    scale = max(scale, abs(v))
    for key, by_set in columns.items():
        if key[1] == "m":
            continue
        score = 0.0
        for row in rows:
            values = [number(row[k]) for k in by_set.values()]
            values = [v for v in values if v is not None]
            if not values:
                continue
            score = max(score, (max(values) - min(values)) if len(by_set) > 1 else max(abs(v) for v in values))
        if score > best_score * (1 + 1e-9) + 1e-12 * scale:
            best, best_score = key, score
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", help="output of dyad analyze --csv")
    parser.add_argument("--joint", help="the joint whose reaction is drawn under every actuator (default: the "
                        "one that differs most between them)")
    parser.add_argument("--component", default=None, help="fx, fy, fn (slot/prismatic) or m (prismatic)")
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
        efforts = [(k, h) for k, h in efforts if h.split(".effort")[0].split(".")[-1] in args.actuator
                   or h.split(".effort")[0] in args.actuator]
    if not efforts:
        sys.exit(f"plot.py: no effort columns in {args.csv} (was the analysis kinematic?)")

    columns = reaction_columns(header)
    if args.actuator:  # the reaction panel compares the chosen actuators only
        columns = {key: {n: k for n, k in by_set.items() if n in args.actuator} for key, by_set in columns.items()}
        columns = {key: by_set for key, by_set in columns.items() if by_set}
    if args.joint:
        component = args.component or "fy"
        key = (args.joint, component)
        if key not in columns:
            sys.exit(f"plot.py: no column '*.{args.joint}.{component} [...]' in {args.csv}")
    else:
        key = most_telling(columns, rows) if columns else None
        if key and args.component:
            key = (key[0], args.component) if (key[0], args.component) in columns else key
    reaction = sorted(columns[key].items(), key=lambda item: item[1]) if key else []

    # Dead points, as dyad found them (not re-derived here): per actuator set, `SET.dead_point`
    # is 1 at a step where the set is at a dead point, and `SET.dead_point_before_next [unit]`
    # holds the motion coordinate of a dead point between this step and the next (located by
    # dyad by interpolation; n DOF: `SET.dead_point_before_next[DRIVER] [unit]`, the first
    # driver's is the chart's x). The effort passes through infinity there: its curves are
    # broken at such a point instead of joined across the pole.
    sets = {h[:-len(".dead_point")]: k for k, h in enumerate(header) if h.endswith(".dead_point")}
    before_next = {}
    for k, h in enumerate(header):
        if ".dead_point_before_next" in h:
            before_next.setdefault(h.split(".dead_point_before_next")[0], k)

    def set_of(name):
        """The actuator set of an effort column's name ("motor", or "m1+cyl.cyl" for n DOF)."""
        if name in sets:
            return name
        candidates = [s for s in sets if name.startswith(s + ".")]
        return max(candidates, key=len) if candidates else None

    def coordinate(text):
        x = number(text)
        return math.degrees(x) if angular and x is not None else x

    dead = {}
    breaks = {}
    for k, h in efforts:
        name = h.split(".effort ")[0]
        owner = set_of(name)
        if owner is None:
            continue
        dead[name] = [x for x, row in zip(xs, rows) if row[sets[owner]] == "1" and x is not None]
        if owner in before_next:
            for i, row in enumerate(rows):
                x = coordinate(row[before_next[owner]])
                if x is not None:
                    dead[name].append(x)
                    breaks.setdefault(name, []).append(i)
    # The reaction panel's curves are named by set.
    for owner in sets:
        if owner in before_next and owner not in breaks:
            breaks[owner] = [i for i, row in enumerate(rows) if number(row[before_next[owner]]) is not None]
    status = [row[1] for row in rows]
    failed = [x for x, s in zip(xs, status) if s == "cannot-assemble" and x is not None]

    def curve(name, ys):
        """xs and ys with a NaN gap at each of the actuator's dead points between steps."""
        px, py = [], []
        for i, (x, y) in enumerate(zip(xs, ys)):
            px.append(x)
            py.append(y if y is not None else math.nan)
            if i in breaks.get(name, []):
                px.append(math.nan)
                py.append(math.nan)
        return px, py
    step = (max(xs) - min(xs)) / max(len(xs) - 1, 1) if len(xs) > 1 else 1.0

    panels = len(efforts) + (1 if reaction else 0)
    fig, axes = plt.subplots(panels, 1, figsize=(7.5, 2.5 * panels + 0.9), sharex=True, squeeze=False)
    axes = [a[0] for a in axes]

    def mark(ax):
        for n, (name, where) in enumerate(dead.items()):
            for i, x in enumerate(where):
                ax.axvline(x, color="#d62728", ls="--", lw=1.5,
                           label=f"dead point of {name}" if i == 0 else None)
        for x in failed:
            ax.axvspan(x - step / 2, x + step / 2, color="#bbb", alpha=0.5, lw=0)

    for i, (ax, (k, h)) in enumerate(zip(axes, efforts)):
        name, unit = h.split(".effort ")
        ax.plot(*curve(name, [number(row[k]) for row in rows]), "-", color=COLOURS[i % len(COLOURS)], lw=2,
                marker="." if len(xs) <= 40 else None, label=f"effort of {name}")
        mark(ax)
        ax.axhline(0, color="#999", lw=0.8)
        ax.set_ylabel(f"{name} {unit}")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    if reaction:
        ax = axes[-1]
        joint, component = key
        for i, (set_name, k) in enumerate(reaction):
            ax.plot(*curve(set_name, [number(row[k]) for row in rows]), STYLES[i % 4], lw=2,
                    color=COLOURS[i % len(COLOURS)], label=f"{joint}.{component} with {set_name}")
        mark(ax)
        unit = header[reaction[0][1]].split(" ")[-1]
        ax.set_ylabel(f"reaction {joint}.{component} {unit}")
        ax.axhline(0, color="#999", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(args.title or args.csv)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"plot.py: wrote {args.out}" + (f" (reaction panel: {key[0]}.{key[1]})" if key else ""))
    for name, where in dead.items():
        if where:
            unit = "deg" if angular else motion.split(" [")[-1].rstrip("]")
            print(f"plot.py: dead points of {name} at " + ", ".join(f"{x:.2f}" for x in sorted(where)) + f" {unit}")


if __name__ == "__main__":
    main()
