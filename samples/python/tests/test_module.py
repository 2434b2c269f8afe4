"""The module's API on the samples: mechanisms, variants, plans, conditioning, the batched
evaluation, sweeps and the analysis as NumPy columns that pandas takes as they are."""

import pickle

import numpy as np
import pandas
import pytest

import dyad


def test_mechanism_properties(fourbar, fourbar_path):
    m = fourbar
    assert m.name == "Four-bar driven at the crank (paper Fig. 2)"
    assert m.source_file == str(fourbar_path)
    assert m.dof == 1
    assert m.analysis == "kinetostatic"
    assert m.gravity == (0.0, -9.81)
    assert m.points["P"] == (0.2, 0.3)
    assert m.links == ["ground", "crank", "coupler", "rocker"]
    assert m.joints == ["O", "P", "Q", "R"]
    assert m.actuators == ["motor", "cylinder"]
    assert m.length_scale == pytest.approx(1.0)
    motion = m.motion
    assert motion["steps"] == 49
    assert motion["drivers"][0]["by"] == "motor"
    assert motion["drivers"][0]["start"] == pytest.approx(np.radians(20))
    assert motion["drivers"][0]["speed"] == 10.0
    assert repr(m) == "<dyad.Mechanism 'Four-bar driven at the crank (paper Fig. 2)': 3 moving links, 4 joints, 2 actuators, DOF 1>"


def test_load_and_loads_agree(fourbar, fourbar_path):
    text = fourbar_path.read_text()
    other = dyad.loads(text, "fourbar.yaml")
    assert other.source_file == "fourbar.yaml"
    a, b = fourbar.analyze(), other.analyze()
    for name in a.names:
        if a[name].dtype.kind == "f":
            assert np.array_equal(a[name], b[name], equal_nan=True), name


def test_decompose_and_conditioning(fourbar):
    motor = fourbar.decompose("motor")
    assert [g.kind for g in motor.groups] == ["crank", "RRR"]
    assert [g.label for g in motor.groups] == ["crank{crank}", "RRR{coupler, rocker}"]
    assert [g.solver for g in motor.groups] == ["closed-form", "closed-form"]
    rrr = motor.groups[1]
    assert rrr.assur_class == 2 and rrr.links == ["coupler", "rocker"]
    assert rrr.internal_joints == ["Q"] and rrr.external_joints == ["P", "R"] and rrr.joints == ["Q", "P", "R"]
    assert rrr.depends_on == [0] and motor.groups[0].drivers == ["motor"]
    assert motor.actuators == ["motor"] and motor.method == "plan"
    assert repr(motor) == "<dyad.Plan crank{crank} → RRR{coupler, rocker}>"
    cylinder = dyad.decompose(fourbar, ["cylinder"], method="numeric")
    assert [g.kind for g in cylinder.groups] == ["revoluteDistance", "RRR"]
    assert {g.solver for g in cylinder.groups} == {"numeric"}
    c = motor.conditioning()
    assert (c.actuators, c.acted_links, c.conditioning, c.non_conditioning) == (["motor"], ["crank"], ["O"], ["P", "Q", "R"])
    assert dyad.conditioning(motor).conditioning == ["O"]
    assert fourbar.conditioning("cylinder").conditioning == ["O"]
    assert fourbar.pair_conditioning("motor", "cylinder") == ["O"]
    assert dyad.pair_conditioning(motor, fourbar.decompose("cylinder")) == ["O"]
    assert motor.mechanism.name == fourbar.name


def test_analysis_columns_are_zero_copy_views_pandas_takes(fourbar):
    a = fourbar.analyze()
    assert len(a) == 49
    assert a.sets == ["motor", "cylinder"]
    columns = a.columns()
    assert list(columns)[:5] == ["step", "status", "problem", "motor", "crank.x"]
    effort = a["motor.effort"]
    assert effort.dtype == np.float64 and effort.shape == (49,)
    assert np.shares_memory(effort, a["motor.effort"])  # a view of the C++ table, not a copy
    with pytest.raises(ValueError):
        effort[0] = 1.0  # read-only
    del a
    assert np.isfinite(effort).all()  # the view keeps the table alive
    df = pandas.DataFrame(columns)
    assert df.shape == (49, len(columns))
    assert (df["status"] == "ok").all()
    assert df["motor.effort"].min() == pytest.approx(-32.16, abs=0.005)
    assert df["cylinder.effort"].min() == pytest.approx(-471.1, abs=0.05)
    # The non-conditioning joints carry the same reaction under either actuator; O differs.
    assert np.allclose(df["motor.P.fx"], df["cylinder.P.fx"], rtol=0, atol=1e-9)
    assert not np.allclose(df["motor.O.fx"], df["cylinder.O.fx"])


def test_analysis_structure(fourbar):
    a = fourbar.analyze()
    assert [g.kind for g in a.plans["cylinder"].groups] == ["revoluteDistance", "RRR"]
    assert [g.kind for g in a.motion_plan.groups] == ["crank", "RRR"]
    assert a.conditioning["cylinder"].non_conditioning == ["P", "Q", "R"]
    (pair,) = a.pairs
    assert (pair.first, pair.second, pair.predicted_conditioning) == ("motor", "cylinder", ["O"])
    assert pair.max_difference["P"] == 0.0 and pair.max_difference["O"] == pytest.approx(471.1, abs=0.05)
    assert pair.scale > 0
    s = a.summary()
    assert (s["steps"], s["failed_steps"], s["assembles"], s["status"], s["problem"]) == (49, 0, True, "ok", "")
    assert s["peak_effort.motor"] == pytest.approx(np.abs(a["motor.effort"]).max())
    assert s["dead_points.cylinder"] == 0
    force = np.hypot(np.concatenate([a["motor.O.fx"], a["cylinder.O.fx"]]), np.concatenate([a["motor.O.fy"], a["cylinder.O.fy"]]))
    assert s["peak_reaction.O"] == pytest.approx(force.max(), rel=1e-15)
    # The motion's set is always analysed; `actuators` restricts the others.
    only = fourbar.analyze("cylinder", method="global")
    assert only.sets == ["motor", "cylinder"]
    assert [g.kind for g in only.motion_plan.groups] == ["generic"]


def test_evaluate_matches_the_analysis(fourbar):
    a = fourbar.analyze()
    plan = fourbar.decompose()
    x = a["motor"]
    e = plan.evaluate(x, np.full_like(x, 10.0))
    assert len(e) == 49 and (e["status"] == "ok").all()
    for name in ["crank.theta", "rocker.omega", "coupler.alpha", "p_Q.x", "a_P.y", "motor.effort"]:
        assert np.allclose(e[name], a[name], rtol=1e-12, atol=1e-12), name
    assert np.allclose(e["O.fx"], a["motor.O.fx"], rtol=1e-12, atol=1e-12)
    assert np.array_equal(e["index"], np.arange(49))
    column = plan.evaluate(x.reshape(-1, 1), np.full((49, 1), 10.0))
    assert np.array_equal(column["rocker.theta"], e["rocker.theta"])
    assert "cylinder.effort" not in e and "O.fy" in e


def test_evaluate_reports_what_cannot_assemble(fourbar):
    # Crank 0.583 m, coupler 0.531 m, rocker 0.658 m, frame 1 m: with the crank at 180°
    # P is 1.583 m from R, beyond the coupler and rocker's reach (1.19 m).
    m = fourbar.with_points({"P": (0.5, 0.3)})
    e = m.decompose().evaluate([np.arctan2(0.3, 0.5), np.pi, np.arctan2(0.3, 0.5)])
    assert list(e["status"]) == ["ok", "cannot-assemble", "ok"]
    assert e["problem"][0] == "" and e["problem"][1].startswith("cannot-assemble in RRR{coupler, rocker} (position)")
    assert np.isnan(e["rocker.theta"][1]) and np.isnan(e["motor.effort"][1]) and np.isnan(e["Q.fx"][1])
    assert e["rocker.theta"][2] == e["rocker.theta"][0]


def test_two_dof_evaluate(samples):
    m = dyad.load(samples / "five-bar.yaml")
    a = m.analyze()
    x = np.column_stack([a["m1"], a["m4"]])
    xd = np.tile([1.0, -1.0], (len(x), 1))
    e = m.decompose().evaluate(x, xd)
    assert np.allclose(e["link3.theta"], a["link3.theta"], rtol=1e-12, atol=1e-12)
    assert np.allclose(e["m4.effort"], a["m1+m4.m4.effort"], rtol=1e-12, atol=1e-12)
    assert "m1+cyl.virtual_power_residual" in a and "m1+cyl.cyl.rate[m4]" in a


def test_sweep_matches_the_analysis_kinematics(fourbar):
    s = fourbar.sweep()
    a = fourbar.analyze()
    assert s.names == [n for n in a.names if "." not in n or n.split(".")[0] in fourbar.links[1:] or n.startswith(("p_", "v_", "a_"))]
    for name in s.names:
        if s[name].dtype.kind == "f":
            assert np.array_equal(s[name], a[name]), name
    assert repr(s) == f"<dyad.Table: 49 rows × {len(s.names)} columns>"
    fine = fourbar.sweep(max_angle_step=0.01)
    assert np.allclose(fine["rocker.theta"], s["rocker.theta"], rtol=0, atol=1e-12)


def test_with_points_and_pickle(fourbar, fourbar_path):
    variant = fourbar.with_points({"P": (0.15, 0.35)})
    assert variant.points["P"] == (0.15, 0.35) and fourbar.points["P"] == (0.2, 0.3)
    edited = dyad.loads(fourbar_path.read_text().replace("P: [0.2, 0.3]", "P: [0.15, 0.35]"), str(fourbar_path))
    a, b = variant.analyze(), edited.analyze()
    assert np.array_equal(a["motor.effort"], b["motor.effort"])
    assert np.array_equal(a["cylinder.O.fy"], b["cylinder.O.fy"])
    twice = variant.with_points({"Q": [0.9, 0.7]})
    again = pickle.loads(pickle.dumps(twice))
    assert again.points == twice.points and again.name == twice.name
    assert np.array_equal(again.analyze()["rocker.alpha"], twice.analyze()["rocker.alpha"])
    assert pickle.loads(pickle.dumps(fourbar)).points == fourbar.points


def test_kinematic_model_has_no_forces(fourbar_path):
    text = fourbar_path.read_text().replace("analysis: kinetostatic", "analysis: kinematic")
    m = dyad.loads(text)
    a = m.analyze()
    assert m.analysis == "kinematic"
    assert not any(name.startswith("motor.") for name in a.names)
    e = m.decompose().evaluate([0.5, 0.6])
    assert "motor.effort" not in e and (e["status"] == "ok").all()
    assert "peak_effort.motor" not in a.summary()


def test_the_type_stub_matches_the_module():
    import ast
    import pathlib

    stub = ast.parse((pathlib.Path(dyad.__file__).parent / "_dyad.pyi").read_text())
    stubbed = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
            stubbed[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            stubbed[node.name] = None
    runtime = {name for name in dir(dyad._dyad) if not name.startswith("_")}
    assert set(stubbed) == runtime
    for name, members in stubbed.items():
        if members is None or name == "ModelError":
            continue
        cls = getattr(dyad, name)
        public = {m for m in vars(cls) if not m.startswith("_")} | ({"__len__", "__contains__", "__getitem__"} & set(vars(cls)))
        inherited = set().union(*(stubbed.get(b.__name__, set()) or set() for b in cls.__mro__[1:-1] if b.__name__ in stubbed))
        assert public <= members | inherited, (name, public - members)
        assert members <= {m for m in dir(cls)}, (name, members - set(dir(cls)))


def test_docstrings():
    for name in ["load", "loads", "decompose", "compile", "conditioning", "pair_conditioning"]:
        assert getattr(dyad, name).__doc__
    for method in [dyad.Mechanism.with_points, dyad.Mechanism.analyze, dyad.Plan.evaluate, dyad.Table.columns, dyad.Plan.compile, dyad.Program.evaluate]:
        assert method.__doc__ and len(method.__doc__) > 40
    assert dyad.Program.__doc__ and "outputs" in dyad.Plan.compile.__doc__
    assert "where" in dyad.ModelError.__doc__ and dyad.study.__doc__
