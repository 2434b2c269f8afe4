"""Every error path of the module: bad models raise dyad.ModelError with its parts; misuse
raises a Python exception with an exact message — never a crash."""

import math

import numpy as np
import pytest

import dyad

FOURBAR = """points: {O: [0, 0], P: [0.2, 0.3], Q: [0.9, 0.65], R: [1.0, 0]}
links:
  ground: {points: [O, R]}
  crank: {points: [O, P], mas: 1.0}
"""


def test_model_error_has_its_parts():
    with pytest.raises(dyad.ModelError) as caught:
        dyad.loads(FOURBAR, "m.yaml")
    e = caught.value
    assert isinstance(e, ValueError)
    assert str(e) == "m.yaml:4:27: links.crank: unknown key 'mas' (did you mean 'mass'?)"
    assert (e.where.file, e.where.line, e.where.column) == ("m.yaml", 4, 27)
    assert str(e.where) == "m.yaml:4:27"
    assert repr(e.where) == "Location(file='m.yaml', line=4, column=27)"
    assert (e.element, e.problem) == ("links.crank", "unknown key 'mas' (did you mean 'mass'?)")


def test_missing_file(tmp_path):
    missing = tmp_path / "model.yaml"
    with pytest.raises(dyad.ModelError) as caught:
        dyad.load(missing)
    assert str(caught.value) == f"{missing}: cannot open file (no such file)"
    assert (caught.value.where.line, caught.value.element) == (0, "")
    with pytest.raises(TypeError):
        dyad.load(42)


def test_with_points_misuse(fourbar):
    with pytest.raises(KeyError) as caught:
        fourbar.with_points({"PP": (0, 0)})
    assert caught.value.args[0] == "no point named 'PP' in 'Four-bar driven at the crank (paper Fig. 2)' (did you mean 'P'?)"
    with pytest.raises(ValueError) as caught:
        fourbar.with_points({"P": (0, 0, 0)})
    assert str(caught.value) == "with_points: point 'P' needs a position (x, y) of two numbers, got (0, 0, 0)"
    with pytest.raises(ValueError) as caught:
        fourbar.with_points({"P": "ab"})
    assert str(caught.value) == "with_points: point 'P' needs a position (x, y) of two numbers, got 'ab'"
    with pytest.raises(ValueError) as caught:
        fourbar.with_points({"P": (0, "x")})
    assert str(caught.value) == "with_points: point 'P' needs a position (x, y) of two numbers, got (0, 'x')"
    with pytest.raises(ValueError) as caught:
        fourbar.with_points({"P": (math.nan, 0)})
    assert str(caught.value) == "point 'P' moved to (nan, 0): a position must be finite"
    with pytest.raises(TypeError) as caught:
        fourbar.with_points({1: (0, 0)})
    assert str(caught.value) == "with_points: point names are str, got int"
    with pytest.raises(dyad.ModelError) as caught:
        fourbar.with_points({"P": (0.9, 0.65)})
    assert caught.value.element == "links.coupler.points[1]"
    assert caught.value.problem == "points 'P' and 'Q' coincide: a link's points must be distinct"


def test_decompose_misuse(fourbar):
    with pytest.raises(KeyError) as caught:
        fourbar.decompose("motr")
    assert caught.value.args[0] == "no actuator named 'motr' in 'Four-bar driven at the crank (paper Fig. 2)' (did you mean 'motor'?)"
    with pytest.raises(ValueError) as caught:
        fourbar.decompose("motor", method="fast")
    assert str(caught.value) == "unknown method 'fast' (expected plan, numeric or global)"
    with pytest.raises(TypeError) as caught:
        fourbar.decompose(3)
    assert str(caught.value) == "decompose: expected an actuator name or a list of names, got int"
    with pytest.raises(TypeError) as caught:
        fourbar.decompose(["motor", 3])
    assert str(caught.value) == "decompose: expected actuator names, got int"
    with pytest.raises(ValueError) as caught:
        fourbar.decompose([])
    assert str(caught.value) == "decompose: no actuators given"
    with pytest.raises(dyad.ModelError) as caught:
        fourbar.decompose(["motor", "cylinder"])
    assert caught.value.problem.startswith("redundant constraint")
    with pytest.raises(KeyError):
        fourbar.analyze("nothing")
    with pytest.raises(KeyError):
        fourbar.conditioning("nothing")


def test_objects_of_one_mechanism_given_to_another(fourbar):
    other = fourbar.with_points({"P": (0.15, 0.35)})
    with pytest.raises(ValueError) as caught:
        dyad.pair_conditioning(fourbar.decompose("motor"), other.decompose("cylinder"))
    assert str(caught.value) == (
        "pair_conditioning: the objects belong to different mechanisms ('Four-bar driven at the crank (paper Fig. 2)' "
        "and 'Four-bar driven at the crank (paper Fig. 2)'); decompose each mechanism's plans from it"
    )


def test_evaluate_misuse(fourbar):
    plan = fourbar.decompose()
    with pytest.raises(ValueError) as caught:
        plan.evaluate(np.zeros((3, 2)))
    assert str(caught.value) == "evaluate: x has shape (3, 2), expected (n, 1) or (n,) for the coordinates of motor"
    with pytest.raises(ValueError) as caught:
        plan.evaluate(np.zeros((2, 1, 1)))
    assert str(caught.value) == "evaluate: x has shape (2, 1, 1), expected (n, 1) or (n,) for the coordinates of motor"
    with pytest.raises(ValueError) as caught:
        plan.evaluate(0.5)
    assert str(caught.value) == "evaluate: x has shape (), expected (n, 1) or (n,) for the coordinates of motor"
    with pytest.raises(ValueError) as caught:
        plan.evaluate([0.1, 0.2], [1.0])
    assert str(caught.value) == "evaluate: xd has shape (1,), expected x's shape (2,)"
    with pytest.raises(ValueError) as caught:
        plan.evaluate([0.1, 0.2], None, [[1.0], [2.0]])
    assert str(caught.value) == "evaluate: xdd has shape (2, 1), expected x's shape (2,)"
    with pytest.raises(ValueError) as caught:
        plan.evaluate([0.1, math.nan])
    assert str(caught.value) == "evaluate: x[1, 0] is nan: coordinates and their rates must be finite"
    with pytest.raises(ValueError) as caught:
        plan.evaluate([0.1, 0.2], [0.0, -math.inf])
    assert str(caught.value) == "evaluate: xd[1, 0] is -inf: coordinates and their rates must be finite"
    with pytest.raises(TypeError) as caught:
        plan.evaluate(["a", "b"])
    assert str(caught.value) == "evaluate: x must be an array of numbers"
    with pytest.raises(TypeError) as caught:
        plan.evaluate([0.1], ["a"])
    assert str(caught.value) == "evaluate: xd must be an array of numbers"
    assert len(plan.evaluate(np.zeros(0))) == 0
    five = dyad.load(pytest.importorskip("conftest").SAMPLES / "five-bar.yaml").decompose()
    with pytest.raises(ValueError) as caught:
        five.evaluate([0.1, 0.2])
    assert str(caught.value) == "evaluate: x has shape (2,), expected (n, 2) for the coordinates of m1, m4"


def test_evaluate_a_force_actuator_plan(samples):
    shelf = dyad.load(samples / "shelf.yaml")
    force = next(a for a in shelf.actuators if a == "hand")
    plan = shelf.decompose(force)
    with pytest.raises(ValueError) as caught:
        plan.evaluate([0.1])
    assert str(caught.value) == (
        "evaluate: actuator 'hand' is a force actuator and has no coordinate to prescribe; evaluate a plan of "
        "actuators with coordinates"
    )


def test_table_and_sweep_misuse(fourbar):
    a = fourbar.analyze()
    with pytest.raises(KeyError) as caught:
        a["motor.efort"]
    assert caught.value.args[0] == "no column named 'motor.efort' (did you mean 'motor.effort'?)"
    assert "motor.efort" not in a
    for option in ["max_angle_step", "max_length_step", "max_predicted_turn"]:
        with pytest.raises(ValueError) as caught:
            fourbar.sweep(**{option: -1.0})
        assert str(caught.value) == f"sweep: {option} must be positive and finite, got -1"
    with pytest.raises(ValueError) as caught:
        fourbar.sweep(max_angle_step=math.nan)
    assert str(caught.value) == "sweep: max_angle_step must be positive and finite, got nan"
    with pytest.raises(ValueError) as caught:
        fourbar.sweep(max_halvings=31)
    assert str(caught.value) == "sweep: max_halvings must be 0 to 30, got 31"


def test_objects_cannot_be_made_by_hand():
    with pytest.raises(TypeError):
        dyad.Mechanism()
    with pytest.raises(TypeError):
        dyad.Plan()
    blank = dyad.Mechanism.__new__(dyad.Mechanism)
    with pytest.raises(ValueError) as caught:
        blank.__setstate__(("text",))
    assert str(caught.value) == "Mechanism: invalid pickled state"
