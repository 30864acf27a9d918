"""RerunRecorder: round trip through RrdReader, rrd verify/compare, interruption, tee.

The records are a real plan of the tiny hand-made scenario (:mod:`tests.plans`)."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from fuzzygk.recorder import TeeRecorder
from fuzzygk.records import StepRecord
from fuzzygk.scenario import load_scenario
from recorders.mcap_reader import read_topic
from recorders.mcap_recorder import McapRecorder
from recorders.rerun_recorder import RerunRecorder, footprint_corners, read_rrd
from tests.plans import records_of, retimed, unchanged_by


def rrd(*args):
    return subprocess.run(
        [sys.executable, "-m", "rerun", "rrd", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def write(path, records, **kw):
    with RerunRecorder(path, **kw) as rec:
        for r in records:
            rec.record(r)
    return path


def steps_of(records):
    return [r for r in records if isinstance(r, StepRecord)]


@pytest.fixture(scope="module")
def plan(tiny_plan):
    return tiny_plan


@pytest.fixture(scope="module")
def rrd_pair(plan, tiny_yaml, tmp_path_factory):
    d = tmp_path_factory.mktemp("rrd")
    # flush_every=10 sends the steps in three batches; the second file is a second
    # recording of the same plan (planned again, its timings changed), same settings
    a = write(d / "a.rrd", plan, flush_every=10)
    return a, write(d / "b.rrd", retimed(records_of(tiny_yaml), 2.0), flush_every=10)


def test_rrd_round_trip(plan, rrd_pair):
    data = read_rrd(rrd_pair[0])
    steps = steps_of(plan)
    pos = data["/map/robot/position"]
    assert pos["step"] == [s.step for s in steps]
    assert [d.total_seconds() for d in pos["sim_time"]] == pytest.approx(
        [0.1 * s.step for s in steps]
    )
    np.testing.assert_allclose(
        np.array(pos["Points2D:positions"]).reshape(-1, 2),
        [[s.x, s.y] for s in steps],
        rtol=1e-6,
    )
    for name in ("speed", "angle", "turn", "price", "clearance", "crisp"):
        got = [v[0] for v in data[f"/plots/motion/{name}"]["Scalars:scalars"]]
        assert got == [getattr(s, name) for s in steps], name
    rules = data["/plots/rules"]
    assert rules["SeriesLines:names"] == [[r["name"] for r in plan[0].rule_base["rules"]]]
    assert rules["Scalars:scalars"] == [s.strengths.tolist() for s in steps]
    he = data["/plots/memberships/HE"]  # the sixth input, after five of three terms
    assert he["SeriesLines:names"] == [["neg_big", "neg_small", "zero", "pos_small", "pos_big"]]
    assert he["Scalars:scalars"] == [s.memberships[15:20].tolist() for s in steps]
    fp = np.array(data["/map/robot/footprint"]["LineStrips2D:strips"]).reshape(len(steps), 5, 2)
    want = footprint_corners([[s.x, s.y] for s in steps], [s.angle for s in steps], 4.0, 3.0)
    np.testing.assert_allclose(fp, want, rtol=1e-5, atol=1e-5)
    vec = np.array(data["/map/robot/heading"]["Arrows2D:vectors"]).reshape(-1, 2)
    np.testing.assert_allclose(
        vec[1:], [[2 * math.sin(s.angle), 2 * math.cos(s.angle)] for s in steps[1:]], atol=1e-5
    )
    agg = data["/fuzzy/aggregated"]["LineStrips2D:strips"]
    k = len(steps) // 2
    np.testing.assert_allclose(-np.array(agg[k][0])[:, 1], steps[k].aggregated, atol=1e-6)
    (grid_rec,) = [r for r in plan if r.kind == "map"]
    grid = np.array(data["/map/grid"]["SegmentationImage:buffer"][0], dtype=np.uint8)
    np.testing.assert_array_equal(grid.reshape(60, 60), grid_rec.grid)
    (boundary,) = [r for r in plan if r.kind == "boundary_points"]
    bpts = np.array(data["/map/boundary_points"]["Points2D:positions"][0])
    np.testing.assert_array_equal(bpts, boundary.points)
    events = data["/events"]
    assert [t[0] for t in events["TextLog:text"]][:-1] == [
        e.message for e in plan if e.kind == "event"
    ]
    assert "plan succeeded" in events["TextLog:text"][-1][0]
    # no wall clock timeline sneaks in
    for ent in data.values():
        assert not {"log_time", "log_tick"} & set(ent)


def test_rrd_verify_and_compare(rrd_pair, tiny_yaml, tmp_path):
    a, b = rrd_pair
    res = rrd("verify", a, b)
    assert res.returncode == 0, res.stderr
    res = rrd("compare", a, b)
    assert res.returncode == 0, res.stderr
    # and compare does tell different plans apart: a good file (it verifies) that differs,
    # reported as a difference, not an error opening or reading it
    other = dataclasses.replace(load_scenario(tiny_yaml), start_heading=0.0)
    c = write(tmp_path / "c.rrd", records_of(other), flush_every=10)
    assert rrd("verify", c).returncode == 0
    res = rrd("compare", a, c)
    assert res.returncode == 1
    assert "Condition failed" in res.stderr and "couldn't open" not in res.stderr


def test_interrupted_recording_keeps_what_it_had(plan, tmp_path):
    records = plan
    path = tmp_path / "cut.rrd"
    with pytest.raises(KeyboardInterrupt):
        with RerunRecorder(path, flush_every=8) as rec:
            n = 0
            for r in records:
                rec.record(r)
                n += isinstance(r, StepRecord)
                if n == 20:
                    raise KeyboardInterrupt
    assert rrd("verify", path).returncode == 0
    data = read_rrd(path)
    assert data["/map/robot/position"]["step"] == list(range(1, 21))
    assert "KeyboardInterrupt" in data["/events"]["TextLog:text"][-1][0]
    assert data["/events"]["TextLog:level"][-1] == ["ERROR"]


def test_both_recorders_together_never_change_records(plan, tmp_path):
    def write_both(records):
        with (
            McapRecorder(tmp_path / "p.mcap", timings=False) as m,
            RerunRecorder(tmp_path / "p.rrd") as r,
        ):
            tee = TeeRecorder(m, r)
            for rec in records:
                tee.record(rec)

    unchanged_by(plan, write_both)
    xs = read_topic(tmp_path / "p.mcap", "/planner/steps")["x"].to_list()
    pos = read_rrd(tmp_path / "p.rrd")["/map/robot/position"]["Points2D:positions"]
    np.testing.assert_allclose(np.array(pos).reshape(-1, 2)[:, 0], xs, rtol=1e-6)


def test_footprint_corners_by_hand():
    """Heading 0 points along +y, the robot's left is +x: a 4 x 2 robot at (10, 20) has its
    front-left corner at (10 + 1, 20 + 2), then front-right, rear-right, rear-left, closed."""
    got = footprint_corners([[10.0, 20.0]], [0.0], 4.0, 2.0)
    want = [[11, 22], [9, 22], [9, 18], [11, 18], [11, 22]]
    np.testing.assert_allclose(got, [want], atol=1e-12)
    # facing +x (pi/2) the left is -y: front-left (10 + 2, 20 - 1)
    np.testing.assert_allclose(
        footprint_corners([[10.0, 20.0]], [math.pi / 2], 4.0, 2.0)[0, 0], [12, 19], atol=1e-12
    )
