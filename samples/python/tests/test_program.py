"""Compiled programs (Plan.compile → dyad.Program): the same table as Plan.evaluate on every
sample, reduced outputs bitwise what the full program computes, misuse raises, threads."""

import math
import threading

import numpy as np
import pytest

import dyad
from conftest import SAMPLES

SAMPLE_FILES = sorted(SAMPLES.glob("*.yaml"))
# shelf-alias's generic group solves its accelerations badly conditioned: the engine's own
# values are off by up to 2e-7 (OQ.alpha is -2.00000018 for a driver acceleration of -2 at
# the last step, 1e-9 off elsewhere) and the program's numeric kernel and Plan.evaluate
# differ by up to 5e-9 there. Its acceleration columns are compared to 1e-8, everything
# else to 1e-12. The triad's program kernel (Newton on its scalar closure, rates by a 2×2)
# and the plan's Newton solve on the 12×12 block agree to ~2e-11 in the accelerations and
# reactions at the rates used here (13 rad/s): those columns to 1e-10.
def tolerance(sample, column):
    accelerations = column.endswith((".ax", ".ay", ".alpha")) or column.startswith("a_")
    if sample == "shelf-alias" and accelerations:
        return 1e-8
    if sample == "triad" and (accelerations or column.endswith((".fx", ".fy"))):
        return 1e-10
    return 1e-12


def configurations(m):
    """The motion's coordinates along the sweep, then the same shifted (some do not assemble)."""
    s = m.sweep()
    drivers = m.decompose().actuators
    x = np.column_stack([s[d] for d in drivers])
    x = np.concatenate([x, x + 2.5])
    xd = np.tile(np.linspace(1.0, -1.0, len(drivers)) * 10.0 + 3.0, (len(x), 1))
    xdd = np.tile(np.linspace(-2.0, 2.0, len(drivers)), (len(x), 1))
    return x, xd, xdd


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=lambda p: p.stem)
def test_program_equals_plan_evaluate(path):
    m = dyad.load(path)
    plan = m.decompose()
    x, xd, xdd = configurations(m)
    expected = plan.evaluate(x, xd, xdd)
    got = plan.compile().evaluate(x, xd, xdd)
    assert got.names == expected.names
    assert list(got["status"]) == list(expected["status"])
    assert list(got["problem"]) == list(expected["problem"])
    assert (expected["status"] == "ok").any()
    for name in got.names:
        if got[name].dtype.kind == "f":
            tol = tolerance(path.stem, name)
            assert np.allclose(got[name], expected[name], rtol=tol, atol=tol, equal_nan=True), name
            assert np.array_equal(np.isnan(got[name]), np.isnan(expected[name])), name
    assert np.array_equal(dyad.compile(m, plan).evaluate(x, xd, xdd)["status"], got["status"])


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=lambda p: p.stem)
def test_reduced_outputs_are_bitwise_the_full_program(path):
    m = dyad.load(path)
    plan = m.decompose()
    x, xd, xdd = configurations(m)
    full = plan.compile().evaluate(x, xd, xdd)
    reduced = [plan.compile(outputs="kinematics"), plan.compile(outputs="efforts")]
    reduced += [plan.compile(reactions=[j]) for j in m.joints]
    reduced += [plan.compile(points=[p]) for p in m.points]
    reduced.append(plan.compile(reactions=m.joints[-1:], points=list(m.points)[:2]))
    # Where the full program fails, a reduced one may solve what it needs (the groups before
    # the failing one): the rows compared are those the full program solved.
    solved = full["status"] == "ok"
    for program in reduced:
        table = program.evaluate(x, xd, xdd)
        assert set(table.names) < set(full.names), program
        assert (table["status"][solved] == "ok").all(), program
        for name in table.names:
            if table[name].dtype.kind == "f":
                assert np.array_equal(table[name][solved], full[name][solved], equal_nan=True), (program, name)


def test_what_each_output_computes(fourbar):
    plan = fourbar.decompose()
    x = np.linspace(0.0, 2.0 * math.pi, 9)
    base = ["index", "status", "problem", "motor"]
    everything = plan.compile()
    assert everything.outputs == "everything" and everything.computes_forces
    assert everything.kernels == ["crank", "RRR"] and everything.plan.actuators == ["motor"]
    assert everything.name.startswith("program #") and everything.name.endswith("(Four-bar driven at the crank (paper Fig. 2): motor)")
    assert repr(everything) == f"<dyad.Program {everything.name}: everything>"
    assert everything.evaluate(x).names == plan.evaluate(x).names
    kinematics = plan.compile(outputs="kinematics")
    assert not kinematics.computes_forces
    assert kinematics.evaluate(x).names == [n for n in plan.evaluate(x).names if "effort" not in n and not n.startswith(tuple(j + "." for j in fourbar.joints))]
    assert plan.compile(outputs="efforts").evaluate(x).names == base + ["motor.effort"]
    selected = plan.compile(reactions="Q", points=["A", "P"])
    assert (selected.outputs, selected.reactions, selected.points) == ("selected", ["Q"], ["A", "P"])
    assert selected.evaluate(x).names == base + [f"{q}{p}.{c}" for p in ["P", "A"] for q in ["p_", "v_", "a_"] for c in "xy"] + ["Q.fx", "Q.fy"]
    table = plan.compile(points="R").evaluate(x)
    assert np.array_equal(table["p_R.x"], np.full(9, fourbar.points["R"][0])) and not np.any(table["v_R.y"])
    assert (table["status"] == "ok").all()


def test_kinematic_model_program_has_no_forces(fourbar_path):
    m = dyad.loads(fourbar_path.read_text().replace("analysis: kinetostatic", "analysis: kinematic"))
    program = m.decompose().compile(outputs="efforts")
    assert not program.computes_forces
    assert program.evaluate([0.5, 0.6]).names == ["index", "status", "problem", "motor"]
    assert "Q.fx" not in m.decompose().compile().evaluate([0.5])


def test_two_dof_program(samples):
    m = dyad.load(samples / "five-bar.yaml")
    plan = m.decompose()
    x, xd, xdd = configurations(m)
    a, b = plan.evaluate(x, xd, xdd), plan.compile(outputs="efforts").evaluate(x, xd, xdd)
    assert b.names == ["index", "status", "problem", "m1", "m4", "m1.effort", "m4.effort"]
    assert np.allclose(a["m4.effort"], b["m4.effort"], rtol=1e-12, atol=1e-12, equal_nan=True)


def test_compile_misuse(fourbar, samples):
    plan = fourbar.decompose()
    with pytest.raises(KeyError) as caught:
        plan.compile(reactions=["QQ"])
    assert caught.value.args[0] == "no joint named 'QQ' in 'Four-bar driven at the crank (paper Fig. 2)' (did you mean 'Q'?)"
    with pytest.raises(KeyError) as caught:
        plan.compile(points=["P", "Pp"])
    assert caught.value.args[0] == "no point named 'Pp' in 'Four-bar driven at the crank (paper Fig. 2)' (did you mean 'P'?)"
    with pytest.raises(ValueError) as caught:
        plan.compile(outputs="kinematic")
    assert str(caught.value) == (
        "compile: unknown outputs 'kinematic' (did you mean 'kinematics'?) (expected everything, kinematics or "
        "efforts; or reactions=, points=)"
    )
    with pytest.raises(ValueError) as caught:
        plan.compile(outputs="efforts", reactions=["Q"])
    assert str(caught.value) == "compile: give outputs= or the selection reactions=, points=, not both"
    with pytest.raises(ValueError) as caught:
        plan.compile(points=[])
    assert str(caught.value) == "compile: points names nothing"
    with pytest.raises(TypeError) as caught:
        plan.compile(reactions=3)
    assert str(caught.value) == "compile: reactions expects a name or a list of names, got int"
    with pytest.raises(TypeError) as caught:
        plan.compile(points=["P", 3])
    assert str(caught.value) == "compile: points expects names, got int"
    with pytest.raises(TypeError) as caught:
        plan.compile(outputs=1)
    assert str(caught.value) == "compile: outputs is a str, got int"
    other = fourbar.with_points({"P": (0.15, 0.35)})
    with pytest.raises(ValueError) as caught:
        dyad.compile(other, fourbar.decompose("cylinder"))
    assert str(caught.value) == (
        "compile: the objects belong to different mechanisms ('Four-bar driven at the crank (paper Fig. 2)' "
        "and 'Four-bar driven at the crank (paper Fig. 2)'); decompose each mechanism's plans from it"
    )
    with pytest.raises(TypeError):
        dyad.Program()


def test_program_evaluate_misuse(fourbar, samples):
    program = fourbar.decompose().compile()
    with pytest.raises(ValueError) as caught:
        program.evaluate(np.zeros((3, 2)))
    assert str(caught.value) == "evaluate: x has shape (3, 2), expected (n, 1) or (n,) for the coordinates of motor"
    with pytest.raises(ValueError) as caught:
        program.evaluate([0.1, 0.2], [1.0])
    assert str(caught.value) == "evaluate: xd has shape (1,), expected x's shape (2,)"
    with pytest.raises(ValueError) as caught:
        program.evaluate([0.1, math.nan])
    assert str(caught.value) == "evaluate: x[1, 0] is nan: coordinates and their rates must be finite"
    with pytest.raises(ValueError) as caught:
        program.evaluate([0.1, 0.2], None, [0.0, math.inf])
    assert str(caught.value) == "evaluate: xdd[1, 0] is inf: coordinates and their rates must be finite"
    with pytest.raises(TypeError) as caught:
        program.evaluate(["a"])
    assert str(caught.value) == "evaluate: x must be an array of numbers"
    assert len(program.evaluate(np.zeros(0))) == 0
    five = dyad.load(samples / "five-bar.yaml").decompose().compile()
    with pytest.raises(ValueError) as caught:
        five.evaluate([0.1, 0.2])
    assert str(caught.value) == "evaluate: x has shape (2,), expected (n, 2) for the coordinates of m1, m4"
    hand = dyad.load(samples / "shelf.yaml").decompose("hand").compile()
    with pytest.raises(ValueError) as caught:
        hand.evaluate([0.1])
    assert str(caught.value) == (
        "evaluate: actuator 'hand' is a force actuator and has no coordinate to prescribe; evaluate a plan of "
        "actuators with coordinates"
    )


def test_threads_share_a_program(samples):
    m = dyad.load(samples / "triad.yaml")
    program = m.decompose().compile()
    x, xd, xdd = configurations(m)
    x, xd, xdd = (np.tile(a, (200, 1)) for a in (x, xd, xdd))
    serial = program.evaluate(x, xd, xdd)
    results = [None, None]

    def run(i):
        results[i] = program.evaluate(x, xd, xdd)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert r.names == serial.names
        for name in r.names:
            assert np.array_equal(r[name], serial[name], equal_nan=r[name].dtype.kind == "f"), name
