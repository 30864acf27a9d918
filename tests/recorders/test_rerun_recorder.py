"""RerunRecorder: round trip through RrdReader, rrd verify/compare, interruption, tee.

The records are a real plan of the tiny hand-made scenario (:mod:`tests.plans`)."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from fuzzygk.angles import unwrap
from fuzzygk.recorder import TeeRecorder
from fuzzygk.recorders import rerun_scene
from fuzzygk.recorders.mcap_reader import read_topic
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import DEGREES, RerunRecorder, footprint_corners, read_rrd
from fuzzygk.records import StepRecord
from fuzzygk.scenario import load_scenario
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


def test_rrd_round_trip(plan, rrd_pair, tiny_yaml):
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
    for name in ("speed", "speed_target", "price", "clearance"):
        got = [v[0] for v in data[f"/plots/motion/{name}"]["Scalars:scalars"]]
        assert got == [getattr(s, name) for s in steps], name
    # people read degrees: the heading unwrapped, the turns, the turn limit at the speed
    deg = {k: np.array(data[f"/plots/motion/{k}"]["Scalars:scalars"]) for k in DEGREES}
    angles = [s.angle for s in steps]
    np.testing.assert_allclose(deg["heading_deg"][:, 0], np.degrees(unwrap(angles)))
    np.testing.assert_allclose(deg["turn_deg"][:, 0], [math.degrees(s.turn) for s in steps])
    rot = plan[0].robot["max_rotation"]
    np.testing.assert_allclose(
        deg["fuzzy_turn_deg"][:, 0], [math.degrees(s.crisp * rot) for s in steps]
    )
    robot = load_scenario(tiny_yaml).robot
    lim = np.array(data["/plots/motion/turn_limit_deg"]["Scalars:scalars"])
    want = [math.degrees(robot.turn_limit(s.speed)) for s in steps]
    np.testing.assert_allclose(lim[:, 0], want)
    np.testing.assert_allclose(lim[:, 1], -np.array(want))
    rules = data["/plots/rules"]
    names = [r["name"] for r in plan[0].rule_base["rules"]]
    assert rules["SeriesLines:names"] == [names, names]  # at the start, again at the end
    assert rules["Scalars:scalars"] == [s.strengths.tolist() for s in steps]
    fired = np.array([s.strengths for s in steps]).max(axis=0) > 0
    assert rules["SeriesLines:visible_series"] == [fired.tolist()]
    assert 0 < fired.sum() < len(names)  # some rules never fire in this plan: hidden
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
    target = tmp_path / "cut.rrd"
    with pytest.raises(KeyboardInterrupt):
        with RerunRecorder(target, flush_every=8) as rec:
            n = 0
            for r in records:
                rec.record(r)
                n += isinstance(r, StepRecord)
                if n == 20:
                    raise KeyboardInterrupt
    assert not target.exists()  # only a whole recording gets the name asked for
    path = tmp_path / "cut.rrd.partial"
    assert rec.kept == path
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


def test_the_map_shows_each_step_in_context(plan, rrd_pair):
    """Per step: the path so far (the whole path underneath, faint), the temporary target
    labelled with its mode, the guide point being followed; start, goal and goal region."""
    data = read_rrd(rrd_pair[0])
    steps = steps_of(plan)
    path = np.array([[s.x, s.y] for s in steps])
    so_far = data["/map/path_so_far"]
    assert so_far["step"] == [s.step for s in steps]
    for k, strips in enumerate(so_far["LineStrips2D:strips"]):
        np.testing.assert_allclose(np.array(strips[0]), path[: k + 1], rtol=1e-6)
    whole = np.array(data["/map/path"]["LineStrips2D:strips"][0][0])
    np.testing.assert_allclose(whole, path, rtol=1e-6)
    target = data["/map/target"]
    np.testing.assert_allclose(
        np.array(target["Points2D:positions"]).reshape(-1, 2), [s.target for s in steps]
    )
    assert target["Points2D:labels"] == [[f"target ({s.mode})"] for s in steps]
    (guide,) = [r for r in plan if r.kind == "guide"]
    nxt = data["/map/next_guide_point"]
    moving = [s for s in steps if s.mode != "start"]
    assert nxt["step"] == [s.step for s in moving]
    np.testing.assert_allclose(
        np.array(nxt["Points2D:positions"]).reshape(-1, 2),
        [guide.points[s.guide_index] for s in moving],
    )
    assert data["/map/start_goal"]["Points2D:labels"] == [["start", "goal"]]
    ring = np.array(data["/map/goal_region"]["LineStrips2D:strips"][0][0])
    r = plan[0].robot["goal_region_radius"]
    np.testing.assert_allclose(np.hypot(*(ring - plan[0].goal).T), r, rtol=1e-5)


def test_classes_legend_and_screen_sized_points(rrd_pair):
    data = read_rrd(rrd_pair[0])
    (context,) = data["/"]["AnnotationContext:context"][0]
    labels = {c["class_id"]: c["class_description"]["info"]["label"] for c in context}
    assert labels == {cid: label for cid, label, _ in rerun_scene.CLASSES}
    legend = set(data["/legend"]["Points2D:class_ids"][0])
    for kind in ("boundary point", "marker", "robot", "temporary target", "path so far"):
        assert rerun_scene.CLASS[kind] in legend, kind
        # sized in screen units (negative radii), so visible on any map size
        assert rerun_scene.RADIUS[kind] < 0
    for entity in ("/map/boundary_points", "/map/markers/kept"):
        assert data[entity]["Points2D:radii"][0][0] < 0
    colors = {rgba for _, _, rgba in rerun_scene.CLASSES}
    assert len(colors) == len(rerun_scene.CLASSES)  # every class its own colour


def test_rule_heatmap_output_set_and_why(plan, rrd_pair):
    data = read_rrd(rrd_pair[0])
    steps = steps_of(plan)
    w = np.array([s.strengths for s in steps])
    (fmt,) = data["/rules/heatmap"]["Image:format"][0]
    assert (fmt["width"], fmt["height"]) == (len(steps), w.shape[1])  # steps x rules
    img = np.array(data["/rules/heatmap"]["Image:buffer"][0], dtype=np.uint8).reshape(
        w.shape[1], len(steps), 3
    )
    np.testing.assert_array_equal(img, rerun_scene.colormap(w.T))
    names = [r["name"] for r in plan[0].rule_base["rules"]]
    assert data["/rules/names"]["Points2D:labels"] == [names]
    assert data["/rules/cursor"]["step"] == [s.step for s in steps]
    crisp = data["/fuzzy/crisp"]["LineStrips2D:strips"]
    assert [c[0][0][0] for c in crisp] == pytest.approx([s.crisp for s in steps])
    ticks = data["/fuzzy/axis/ticks"]["Points2D:labels"][0]
    assert ticks[0].startswith("-1.0 = -60 deg") and ticks[-1].startswith("+1.0 = +60 deg")
    texts = {r["name"]: r["text"] for r in plan[0].rule_base["rules"]}
    why = data["/why"]
    k = len(steps) // 2
    top = int(np.argmax(w[k]))
    doc = why["TextDocument:text"][k][0]
    assert f"step {steps[k].step}" in doc and texts[f"R{top + 1:02d}"] in doc
    assert "speed set by" in doc


def test_fallback_steps_are_warnings(plan, tmp_path):
    steps = steps_of(plan)
    k = steps[len(steps) // 2].step
    why = "no rule fired: steer at target; governor: fuzzy step collided"
    records = [
        dataclasses.replace(r, fallback=why) if isinstance(r, StepRecord) and r.step == k else r
        for r in plan
    ]
    data = read_rrd(write(tmp_path / "warn.rrd", records))
    events = data["/events"]
    lines = list(zip(events["step"], events["TextLog:level"], events["TextLog:text"]))
    assert (k, ["WARN"], [f"step {k}: {why}"]) in lines
    assert sum(level == ["WARN"] for _, level, _ in lines) == 1
    # the config is a readable document with the rule texts
    (cfg,) = data["/config"]["TextDocument:text"]
    assert "## Robot" in cfg[0] and plan[0].rule_base["rules"][0]["text"] in cfg[0]
