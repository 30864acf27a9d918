"""The Foxglove side of the MCAP log: the world frame, the per-step scene, and the shipped
layout (docs/foxglove-layout.json), whose every topic and field must exist in a recording."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from fuzzygk.recorders import foxglove as fg
from fuzzygk.recorders.mcap_reader import read_recording
from fuzzygk.records import StepRecord
from tests.conftest import REPO
from tests.plans import write_mcap

LAYOUT = REPO / "docs" / "foxglove-layout.json"
#: Schemas Foxglove's 3-D panel draws.
SCENE_SCHEMAS = {"foxglove.SceneUpdate", "foxglove.Grid", "foxglove.FrameTransform"}
SCENE_SCHEMAS |= {"foxglove.PoseInFrame"}


@pytest.fixture(scope="module")
def tiny(tiny_plan, tmp_path_factory):
    return read_recording(write_mcap(tmp_path_factory.mktemp("fox") / "tiny.mcap", tiny_plan))


def scenes(rec, topic):
    return [json.loads(j) for j in rec.topic(topic)["json"]]


def rotate(q: dict, v) -> np.ndarray:
    """Vector ``v`` rotated by the unit quaternion ``q``."""
    w, u = q["w"], np.array([q["x"], q["y"], q["z"]])
    v = np.asarray(v, dtype=np.float64)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_map_frame_hangs_y_down_in_a_y_up_world(tiny):
    (tf,) = tiny.topic("/tf").iter_rows(named=True)
    assert (tf["parent_frame_id"], tf["child_frame_id"]) == (fg.WORLD, fg.FRAME)
    # map row r (y = r, down the PNG) is at world y = -r: row 0 on top in a y-up view
    p = rotate(tf["rotation"], [12.0, 34.0, 0.0]) + [tf["translation"][k] for k in "xyz"]
    np.testing.assert_allclose(p, [12.0, -34.0, 0.0], atol=1e-12)
    grid = tiny.topic("/map").row(0, named=True)
    assert grid["frame_id"] == fg.FRAME


def test_path_target_and_start_goal_scenes(tiny_plan, tiny):
    steps = [r for r in tiny_plan if isinstance(r, StepRecord)]
    (guide,) = [r for r in tiny_plan if r.kind == "guide"]
    paths = scenes(tiny, "/viz/path")
    assert len(paths) == len(steps)
    for k in (0, len(steps) // 2, len(steps) - 1):  # the path so far at each step
        (line,) = paths[k]["entities"][0]["lines"]
        pts = [[p["x"], p["y"]] for p in line["points"]]
        np.testing.assert_allclose(pts, [[s.x, s.y] for s in steps[: k + 1]], atol=0.005)
    targets = scenes(tiny, "/viz/target")
    s = steps[len(steps) // 2]
    ents = {e["id"]: e for e in targets[len(steps) // 2]["entities"]}
    pos = ents["target"]["spheres"][0]["pose"]["position"]
    assert (pos["x"], pos["y"]) == s.target
    assert ents["target"]["texts"][0]["text"] == f"target ({s.mode})"
    g = ents["next_guide_point"]["spheres"][0]["pose"]["position"]
    assert (g["x"], g["y"]) == tuple(guide.points[s.guide_index])
    assert targets[0]["deletions"][0]["id"] == "next_guide_point"  # the start: none yet
    (sg,) = scenes(tiny, "/viz/start_goal")
    ents = {e["id"]: e for e in sg["entities"]}
    cfg = tiny_plan[0]
    assert ents["start"]["texts"][0]["text"] == "start"
    ring = np.array([[p["x"], p["y"]] for p in ents["goal_region"]["lines"][0]["points"]])
    r = cfg.robot["goal_region_radius"]
    np.testing.assert_allclose(np.hypot(*(ring - cfg.goal).T), r)


def test_long_paths_are_thinned_per_step():
    from fuzzygk.recorders.trail import TRAIL_POINTS, trail

    pts = np.column_stack([np.arange(1000.0), np.zeros(1000)])
    thin = trail(pts)
    assert len(thin) == TRAIL_POINTS
    assert (thin[0] == pts[0]).all() and (thin[-1] == pts[-1]).all()
    assert np.all(np.diff(thin[:, 0]) > 0)  # in order, evenly: gaps of 5 or 6 points
    assert set(np.diff(thin[:, 0]).tolist()) <= {5.0, 6.0}
    np.testing.assert_array_equal(trail(pts[:50]), pts[:50])


def test_fallback_steps_are_warnings_and_not_planner_events(tiny_plan, tmp_path):
    from fuzzygk.recorders.codec import decode_records

    k = len([r for r in tiny_plan if isinstance(r, StepRecord)]) // 2
    why = "governor: fuzzy step collided"
    records = [
        dataclasses.replace(r, fallback=why) if isinstance(r, StepRecord) and r.step == k else r
        for r in tiny_plan
    ]
    rec = read_recording(write_mcap(tmp_path / "warn.mcap", records))
    ev = rec.topic("/events").filter(level=3)  # foxglove.Log WARNING
    assert ev["message"].to_list() == [f"step {k}: {why}"]
    # read back, the warning is no planner Event: the records are the ones written
    events = [r for r in decode_records(rec) if r.kind == "event"]
    assert [e.message for e in events] == [r.message for r in records if r.kind == "event"]


def _topics_of(panel: str, config: dict) -> list[tuple[str, str | None]]:
    """(topic, field or None) of every topic a panel reads."""
    out = []
    if panel.startswith("3D!"):
        out += [(t, None) for t, v in config.get("topics", {}).items() if v.get("visible")]
    for p in config.get("paths", []):
        topic, _, path = p["value"].partition(".")
        out.append((topic, re.sub(r"\.@\w+$", "", path).split(".")[0]))
    if "topicToRender" in config:
        out.append((config["topicToRender"], None))
    return out


def _panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def test_every_topic_of_the_foxglove_layout_is_in_a_recording(env1_mcap):
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    cfg = layout["configById"]
    assert sorted(_panels(layout["layout"])) == sorted(cfg)  # every panel placed, once
    kinds = {p.split("!")[0] for p in cfg}
    assert {"3D", "Plot", "StateTransitions", "RosOut"} <= kinds
    rec = read_recording(env1_mcap)
    schemas = channel_schemas(env1_mcap)
    checked = 0
    for panel, config in cfg.items():
        for topic, fld in _topics_of(panel, config):
            assert topic in rec.topics, (panel, topic)
            assert rec.topic(topic) is not None, (panel, topic)  # and it has messages
            if fld is not None:
                assert fld in rec.topic(topic).columns, (panel, topic, fld)
            if panel.startswith("3D!"):
                assert schemas[topic] in SCENE_SCHEMAS, (topic, schemas[topic])
            checked += 1
    assert checked >= 12
    three_d = cfg["3D!map"]
    assert three_d["followTf"] == fg.WORLD
    tf = rec.topic("/tf").row(0, named=True)
    assert tf["parent_frame_id"] == three_d["followTf"]
    for t in ("/viz/path", "/viz/target", "/viz/start_goal", "/map"):
        assert three_d["topics"][t]["visible"], t


def channel_schemas(path) -> dict[str, str]:
    """Topic -> schema name, as the file's channel and schema records say."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
