"""The module's analysis equals the dyad tool's `analyze --json` for every sample, value by
value to 1e-12 (relative to max(1, |value|)), and every column of the module's table is
one of the tool's values."""

import json
import math
import os
import subprocess

import pytest

import dyad
from conftest import SAMPLES, TOOL

SAMPLE_FILES = sorted(p.name for p in SAMPLES.glob("*.yaml"))


def tool_json(path):
    if not TOOL:
        pytest.skip("DYAD_TOOL is not set (CTest sets it)")
    run = subprocess.run([TOOL, "analyze", str(path), "--json", "-"], capture_output=True, text=True)
    assert run.returncode in (0, 1), run.stderr
    return json.loads(run.stdout)


def close(a, b):
    if b is None:
        return a is None or math.isnan(a)
    return a is not None and not math.isnan(a) and abs(a - b) <= 1e-12 * max(1.0, abs(b))


@pytest.mark.parametrize("name", SAMPLE_FILES)
def test_analysis_equals_the_tool(name):
    path = SAMPLES / name
    expected = tool_json(path)
    m = dyad.load(path)
    a = m.analyze()
    assert len(a) == len(expected["steps"])
    assert a.sets == expected["actuators"]
    columns = {n: a[n] for n in a.names}
    compared = {"step", "problem"}
    drivers = [d["by"] for d in m.motion["drivers"]]

    def check(column, k, value):
        compared.add(column)
        got = float(columns[column][k])
        assert close(got, value), f"{name} step {k} {column}: {got!r} != {value!r}"

    for k, step in enumerate(expected["steps"]):
        assert columns["status"][k] == step["status"]
        compared.add("status")
        if "problem" in step:
            assert columns["problem"][k] == step["problem"]
        for d, value in zip(drivers, step["coordinates"]):
            check(d, k, value)
        for link, values in step["links"].items():
            for q, value in values.items():
                check(f"{link}.{q}", k, value)
        for point, values in step["points"].items():
            for q in "pva":
                vec = values[q] or [None, None]
                check(f"{q}_{point}.x", k, vec[0])
                check(f"{q}_{point}.y", k, vec[1])
        for s, f in step.get("actuators", {}).items():
            assert columns[f"{s}.status"][k] == f["status"]
            compared.add(f"{s}.status")
            members = s.split("+") if isinstance(f["effort"], list) else [None]
            prefix = [s if a_ is None else f"{s}.{a_}" for a_ in members]
            efforts = f["effort"] if isinstance(f["effort"], list) else [f["effort"]]
            for p, value in zip(prefix, efforts):
                check(f"{p}.effort", k, value)
            if "rate_ratio" in f:
                check(f"{s}.rate_ratio", k, f["rate_ratio"])
            if "rates" in f:
                rows = f["rates"] or [[None] * len(drivers)] * len(members)
                for p, row in zip(prefix, rows):
                    for d, value in zip(drivers, row):
                        check(f"{p}.rate[{d}]", k, value)
                check(f"{s}.rate_conditioning", k, f["rate_conditioning"])
            if "converted_effort" in f:
                converted = f["converted_effort"] if isinstance(f["converted_effort"], list) else [f["converted_effort"]]
                for p, value in zip(prefix, converted):
                    check(f"{p}.converted_effort", k, value)
                check(f"{s}.virtual_power_residual", k, f["virtual_power_residual"])
            for joint, r in f["reactions"].items():
                for q, value in r.items():
                    check(f"{s}.{joint}.{q}", k, value)
    assert compared == set(a.names)


def test_every_sample_is_compared():
    assert len(SAMPLE_FILES) >= 12 and "fourbar.yaml" in SAMPLE_FILES
