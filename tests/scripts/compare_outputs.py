#!/usr/bin/env python3
"""Compares the JSON outputs of two dyad binaries on every sample.

Usage: compare_outputs.py BEFORE_DYAD AFTER_DYAD SAMPLES_DIR [WORK_DIR]

For every samples/*.yaml and method (plan, numeric, global) it runs `report --json` and
`analyze --json` with both binaries and compares the two documents leaf by leaf: texts,
booleans and nulls must be equal, the structure identical, and numbers within a relative
difference |a − b| / scale, the scale being the largest magnitude of that field (its path
with the array indices left out) over the document. Fields that are round-off by nature —
the virtual-power residuals (relative residuals of order ε) and fields whose largest
magnitude is below 1e-10 of the document's (e.g. the couple of a guide whose force passes
through its pin) — are compared by their absolute difference instead. Prints one line per
run with both figures and where they are; exits 1 when a run differs in structure or text,
or by more than --tolerance (default 1e-14) in either figure.
"""
import json
import math
import os
import subprocess
import sys
import tempfile


def leaves(node, path, out):
    if isinstance(node, dict):
        for key, value in node.items():
            leaves(value, path + (key,), out)
    elif isinstance(node, list):
        for index, value in enumerate(node):
            leaves(value, path + (index,), out)
    else:
        out[path] = node


def field(path):
    return ".".join(str(p) for p in path if not isinstance(p, int))


def compare(before, after):
    a, b = {}, {}
    leaves(before, (), a)
    leaves(after, (), b)
    if a.keys() != b.keys():
        missing = sorted(set(a) ^ set(b), key=str)[:3]
        return math.inf, f"structure differs at {missing}", 0.0, ""
    scale = {}
    for path, value in a.items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            key = field(path)
            scale[key] = max(scale.get(key, 0.0), abs(value), abs(b[path]) if isinstance(b[path], (int, float)) else 0.0)
    document = max(scale.values(), default=0.0)
    roundOff = {key for key, s in scale.items() if s < 1e-10 * document or key.endswith("virtual_power_residual")}
    worst, where = 0.0, ""
    worstAbsolute, whereAbsolute = 0.0, ""
    for path, value in a.items():
        other = b[path]
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not numeric or not isinstance(other, (int, float)) or isinstance(other, bool):
            if value != other:
                return math.inf, f"{path}: {value!r} != {other!r}", 0.0, ""
            continue
        if value == other:
            continue
        if field(path) in roundOff:
            if abs(value - other) > worstAbsolute:
                worstAbsolute, whereAbsolute = abs(value - other), f"{field(path)} at {path} ({value!r} vs {other!r})"
            continue
        s = scale[field(path)]
        difference = abs(value - other) / s if s > 0 else math.inf
        if difference > worst:
            worst, where = difference, f"{field(path)} at {path} ({value!r} vs {other!r})"
    return worst, where, worstAbsolute, whereAbsolute


def run(binary, command, model, method, out):
    subprocess.run([binary, command, "--json", out, "--method", method, model], stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=False)
    with open(out) as f:
        return json.load(f)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--tolerance=")]
    tolerance = 1e-14
    for a in sys.argv[1:]:
        if a.startswith("--tolerance="):
            tolerance = float(a.split("=", 1)[1])
    if len(args) < 3:
        print(__doc__)
        return 2
    before, after, samples = args[:3]
    work = args[3] if len(args) > 3 else tempfile.mkdtemp()
    failed = False
    overall = overallAbsolute = 0.0
    for name in sorted(os.listdir(samples)):
        if not name.endswith(".yaml"):
            continue
        model = os.path.join(samples, name)
        for method in ("plan", "numeric", "global"):
            for command in ("report", "analyze"):
                old = run(before, command, model, method, os.path.join(work, "before.json"))
                new = run(after, command, model, method, os.path.join(work, "after.json"))
                worst, where, absolute, whereAbsolute = compare(old, new)
                overall = max(overall, worst)
                overallAbsolute = max(overallAbsolute, absolute)
                if worst == 0.0 and absolute == 0.0:
                    verdict = "identical"
                else:
                    verdict = f"relative {worst:.2g} ({where}); round-off fields, absolute {absolute:.2g} ({whereAbsolute})"
                print(f"{name:24} {method:8} {command:8} {verdict}")
                failed = failed or not (worst <= tolerance and absolute <= tolerance)
    print(f"largest relative difference over every run: {overall:.3g}; largest absolute difference of the "
          f"round-off fields: {overallAbsolute:.3g} (tolerance {tolerance:g})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
