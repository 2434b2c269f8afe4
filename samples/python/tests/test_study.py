"""Design studies: a table of designs → one row per design, the same on a Dask
LocalCluster of two workers as in the serial map; a design that cannot be built or cannot
assemble gets a status, not an exception."""

import math

import numpy as np
import pandas
import pytest

import dyad


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c


def designs():
    # P on a small grid, one design whose crank cannot turn through the whole motion
    # (P.x = 0.5: cannot assemble at the end), and one that puts P onto Q (no mechanism).
    table = dyad.grid(**{"P.x": [0.15, 0.2, 0.25], "P.y": [0.28, 0.32]})
    extra = pandas.DataFrame({"P.x": [0.6, 0.9], "P.y": [0.3, 0.65]})
    return pandas.concat([table, extra], ignore_index=True)


def swing(mechanism, analysis):
    theta = analysis["rocker.theta"]
    return {"swing": float(np.nanmax(theta) - np.nanmin(theta))}


def test_serial_study(fourbar):
    result = dyad.study(fourbar, designs(), quantities=swing, scheduler="serial")
    assert len(result) == 8 and list(result.index) == list(range(8))
    assert list(result.columns[:4]) == ["P.x", "P.y", "steps", "failed_steps"]
    ok = result.iloc[:6]
    assert (ok["status"] == "ok").all() and ok["assembles"].all()
    assert (ok["problem"] == "").all()
    first = fourbar.with_points({"P": (0.15, 0.28)}).analyze()
    assert ok["peak_effort.motor"][0] == pytest.approx(np.abs(first["motor.effort"]).max(), rel=1e-15)
    assert ok["dead_points.cylinder"][0] == 0
    assert ok["peak_reaction.Q"][0] == first.summary()["peak_reaction.Q"]
    assert ok["swing"][0] == pytest.approx(np.ptp(first["rocker.theta"]))
    bad = result.iloc[6]
    assert bad["status"] == "cannot-assemble" and not bad["assembles"] and bad["failed_steps"] > 0
    assert bad["problem"].startswith("cannot-assemble in RRR{coupler, rocker} (position)")
    invalid = result.iloc[7]
    assert invalid["status"] == "invalid-design" and not invalid["assembles"]
    assert invalid["problem"].endswith("links.coupler.points[1]: points 'P' and 'Q' coincide: a link's points must be distinct")
    assert math.isnan(invalid["peak_effort.motor"])


def test_dask_study_equals_the_serial_map(fourbar, cluster):
    distributed = pytest.importorskip("distributed")
    table = designs()
    serial = dyad.study(fourbar, table, quantities=swing, scheduler="serial")
    with distributed.Client(cluster) as client:
        parallel = dyad.study(fourbar, table, quantities=swing, client=client, batch_size=3)
        assert len(client.scheduler_info()["workers"]) == 2
    assert parallel.equals(serial)
    by_address = dyad.study(fourbar, table.to_dict("records"), quantities=swing, scheduler=cluster.scheduler_address)
    assert by_address.equals(serial.reset_index(drop=True))


def test_design_errors_are_rows(fourbar):
    rows = dyad.study(fourbar, [{"Z.x": 1.0}, {"P.q": 1.0}], scheduler="serial")
    assert list(rows["status"]) == ["invalid-design", "invalid-design"]
    assert rows["problem"][0] == "design column 'Z.x' is not a point coordinate 'P.x' or 'P.y' of 'Four-bar driven at the crank (paper Fig. 2)'"

    def broken(mechanism, analysis):
        raise RuntimeError("no swing here")

    row = dyad.evaluate_design(fourbar, {"P.x": 0.2}, quantities=broken)
    assert (row["status"], row["problem"]) == ("error", "RuntimeError: no swing here")
    custom = dyad.evaluate_design(fourbar, {"r": 0.2}, variant=lambda m, d: m.with_points({"P": (d["r"], 0.3)}))
    assert custom["status"] == "ok" and custom["r"] == 0.2
