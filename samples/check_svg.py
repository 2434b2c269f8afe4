#!/usr/bin/env python3
"""Checks a picture written by `dyad draw` (used by the draw-* tests in samples/CMakeLists.txt).

Usage: python3 samples/check_svg.py FILE.svg [FILE.svg ...]

For each file: it must parse as XML with an <svg> root; every SMIL <animate> must have
values for every frame (the same count in the whole file, keyTimes matching when given)
and move continuously (no jump of more than a fifth of the picture between two frames,
the loop included); and the labels of a still picture (the <text> elements of the
drawing, left of the legend and below the title) must not overlap one another. Label
boxes are estimated like draw.cpp does (0.62 em per character), shrunk by 1.5 px.
Exits 1 with one line per problem.
"""
import sys
import xml.dom.minidom

LEGEND_LEFT = 1000.0 - 330.0  # kWidth - kLegendWidth in draw.cpp
TITLE_BOTTOM = 75.0


def boxes(document):
    found = []
    for t in document.getElementsByTagName("text"):
        if t.getAttribute("text-anchor") != "middle":
            continue  # title and legend texts are start-anchored
        x, y = float(t.getAttribute("x")), float(t.getAttribute("y"))
        size = float(t.getAttribute("font-size") or 14)
        text = "".join(n.data for n in t.childNodes if n.nodeType == n.TEXT_NODE)
        if x > LEGEND_LEFT or y < TITLE_BOTTOM or not text:
            continue
        half_width = 0.62 * size * len(text) / 2
        cy = y - 0.36 * size
        shrink = 1.5
        found.append((text, x - half_width + shrink, cy - 0.62 * size + shrink, x + half_width - shrink,
                      cy + 0.62 * size - shrink))
    return found


def check(path):
    problems = []
    try:
        document = xml.dom.minidom.parse(path)
    except Exception as error:  # noqa: BLE001 - any parse failure is the finding
        return [f"{path}: not well-formed XML: {error}"]
    root = document.documentElement
    if root.tagName != "svg":
        return [f"{path}: root element is <{root.tagName}>, not <svg>"]
    width = float(root.getAttribute("width") or 1000)
    counts = set()
    animations = document.getElementsByTagName("animate")
    for a in animations:
        values = a.getAttribute("values").split(";")
        counts.add(len(values))
        key_times = a.getAttribute("keyTimes")
        if key_times and len(key_times.split(";")) != len(values):
            problems.append(f"{path}: keyTimes and values differ in count on {a.getAttribute('attributeName')}")
        if a.getAttribute("attributeName") in ("x", "y", "cx", "cy", "x1", "y1", "x2", "y2"):
            numbers = [float(v) for v in values]
            steps = [abs(numbers[i + 1] - numbers[i]) for i in range(len(numbers) - 1)]
            steps.append(abs(numbers[0] - numbers[-1]))
            if max(steps) > width / 5:
                problems.append(f"{path}: {a.getAttribute('attributeName')} jumps by {max(steps):.0f} px")
    if len(counts) > 1:
        problems.append(f"{path}: <animate> elements have different frame counts {sorted(counts)}")
    if not animations:
        labels = boxes(document)
        for i in range(len(labels)):
            for j in range(i + 1, len(labels)):
                a, b = labels[i], labels[j]
                if min(a[3], b[3]) > max(a[1], b[1]) and min(a[4], b[4]) > max(a[2], b[2]):
                    problems.append(f"{path}: labels '{a[0]}' and '{b[0]}' overlap")
    return problems


def main():
    problems = [p for path in sys.argv[1:] for p in check(path)]
    for p in problems:
        print(p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
