"""One plan -> record (MCAP and Rerun at once) -> read back -> equal to the in-memory result.

Real plans on a shipped map, real files written and read with the plain mcap reader, our
Polars reader and Rerun's RrdReader, and checked with the `rerun` CLI."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader

from fuzzygk.cli import main as cli_main
from fuzzygk.planner import plan
from fuzzygk.recorder import MemoryRecorder, TeeRecorder
from fuzzygk.recorders.codec import CODECS, decode_records
from fuzzygk.recorders.mcap_reader import read_config, read_recording, read_topic, read_topics
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import RerunRecorder, read_rrd
from tests.conftest import MAPS
from tests.same import assert_same_records

STATIC = ("config", "map", "boundary_points", "markers", "graph", "guide")


def rerun_cli():
    exe = shutil.which("rerun")
    return [exe] if exe else [sys.executable, "-m", "rerun"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    d = tmp_path_factory.mktemp("rt")
    mem = MemoryRecorder()
    with McapRecorder(d / "run.mcap") as m, RerunRecorder(d / "run.rrd") as r:
        res = plan(MAPS / "env2.yaml", recorder=TeeRecorder(m, r, mem))
    return res, mem, d


def test_recording_leaves_the_plan_unchanged(recorded):
    res, _, _ = recorded
    bare = plan(MAPS / "env2.yaml")
    for col, v in bare.table.columns().items():
        assert np.array_equal(v, getattr(res.table, col)), col


def test_every_record_read_back_equals_the_one_recorded(recorded):
    """The codecs rebuild every record of a real plan from the file, field for field."""
    _, mem, d = recorded
    got = decode_records(read_recording(d / "run.mcap"))
    for kind in CODECS:
        want = mem.of_kind(kind)
        assert want, kind
        assert_same_records([r for r in got if r.kind == kind], want)
    # the order is the planner's, but for what log times cannot tell: an event of a step
    # is emitted before its StepRecord, and stage timings among the stages they time
    assert len(got) == len(mem.records)
    assert [r.kind for r in got][:6] == [r.kind for r in mem.records if r.kind in STATIC]


def test_mcap_steps_equal_the_in_memory_table(recorded):
    res, _, d = recorded
    steps = read_topic(d / "run.mcap", "/planner/steps").sort("step")
    t = res.table
    assert steps.height == len(t)
    columns = t.columns()
    assert {"step", "x", "target_y", "guide_index", "clearance", "mode"} <= set(columns)
    for col, want in columns.items():  # every column of the in-memory step table
        assert steps[col].to_list() == want.tolist(), col
    fis_terms = [k for k in steps.columns if k.startswith("mu_")]
    rules = [k for k in steps.columns if k.startswith("rule_")]
    assert len(fis_terms) == res.fuzzy.memberships.shape[1]
    assert len(rules) == res.fuzzy.strengths.shape[1]
    got = steps.select(rules).to_numpy()
    assert np.array_equal(got, res.fuzzy.strengths)
    assert np.array_equal(steps.select(fis_terms).to_numpy(), res.fuzzy.memberships)
    assert np.array_equal(steps["crisp"].to_numpy(), res.fuzzy.crisp)


def test_mcap_stages_config_and_summary(recorded):
    res, mem, d = recorded
    topics = read_topics(d / "run.mcap")
    g = topics["/planner/graph"].row(0, named=True)
    assert np.array_equal(np.asarray(g["node_x"]), res.search.graph.nodes[:, 0])
    assert np.array_equal(np.asarray(g["edge_i"]), res.search.graph.edges[:, 0])
    assert np.allclose(np.asarray(g["weight"]), res.search.graph.weights, rtol=0, atol=0)
    guide = topics["/planner/guide"].row(0, named=True)
    assert np.array_equal(np.column_stack([guide["x"], guide["y"]]), res.search.guide.points)
    assert guide["cost"] == res.search.guide.cost
    b = topics["/planner/boundary_points"].row(0, named=True)
    assert len(b["x"]) == len(res.search.boundary.points)
    summ = topics["/planner/summary"].row(0, named=True)
    assert summ["success"] is True and summ["steps"] == res.steps
    cfg = read_config(d / "run.mcap")
    assert cfg["map_sha256"] == res.scenario.map.sha256
    assert cfg["robot"]["max_speed"] == res.scenario.robot.max_speed
    assert [r["name"] for r in cfg["rule_base"]["rules"]][:3] == ["R01", "R02", "R03"]
    # the plain mcap reader sees the attachments and the metadata too
    with open(d / "run.mcap", "rb") as f:
        reader = make_reader(f)
        names = {a.name for a in reader.iter_attachments()}
        meta = {m.name for m in reader.iter_metadata()}
        n_msgs = sum(1 for _ in reader.iter_messages())
    assert "fuzzygk.config" in meta
    assert any(n.endswith(".toml") for n in names) and any(n.endswith(".yaml") for n in names)
    assert n_msgs >= 4 * res.steps


def test_rrd_carries_the_plan(recorded):
    res, _, d = recorded
    rrd = read_rrd(d / "run.rrd")
    pos = rrd["/map/robot/position"]
    assert pos["step"] == res.table.step.tolist()
    xy = np.array([p[0] for p in pos["Points2D:positions"]])
    assert np.allclose(xy, res.path, rtol=1e-6, atol=1e-3)  # Rerun stores float32
    speed = np.array([s[0] for s in rrd["/plots/motion/speed"]["Scalars:scalars"]])
    assert np.allclose(speed, res.table.speed, atol=1e-6)
    rules = np.array(rrd["/plots/rules"]["Scalars:scalars"])
    assert np.allclose(rules, res.fuzzy.strengths, atol=1e-6)
    path = np.array(rrd["/map/path"]["LineStrips2D:strips"][0][0])
    assert np.allclose(path, res.path, atol=1e-3)  # the whole path, drawn under the robot
    kept = np.array(rrd["/map/markers/kept"]["Points2D:positions"][0])
    assert np.allclose(kept, res.search.markers.points, atol=1e-3)
    out = subprocess.run(
        rerun_cli() + ["rrd", "verify", str(d / "run.rrd")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr


def test_cli_records_and_no_timings_is_byte_identical(tmp_path, capsys):
    a, b, c = tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "c.mcap"
    r1, r2 = tmp_path / "a.rrd", tmp_path / "b.rrd"
    argv = ["plan", str(MAPS / "env1.yaml"), "--rows", "0", "--no-timings"]
    assert cli_main(argv + ["--mcap", str(a), "--rrd", str(r1)]) == 0
    assert cli_main(argv + ["--mcap", str(b), "--rrd", str(r2)]) == 0
    assert cli_main(["plan", str(MAPS / "env1.yaml"), "--rows", "0", "--mcap", str(c)]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()  # wall-clock timings are on their own topic
    assert "/planner/timings" in read_topics(c) and "/planner/timings" not in read_topics(a)
    out = subprocess.run(
        rerun_cli() + ["rrd", "compare", str(r1), str(r2)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stdout + out.stderr


class _InterruptAfter:
    """A recorder that raises KeyboardInterrupt (Ctrl-C) once it has seen ``n`` steps."""

    def __init__(self, n):
        self.n, self.seen = n, 0

    def record(self, rec):
        if rec.kind == "step":
            self.seen += 1
            if self.seen > self.n:
                raise KeyboardInterrupt


def test_ctrl_c_mid_plan_leaves_a_finished_readable_mcap(tmp_path):
    target = tmp_path / "cut.mcap"
    with pytest.raises(KeyboardInterrupt):
        with McapRecorder(target) as m:
            plan(MAPS / "env1.yaml", recorder=TeeRecorder(m, _InterruptAfter(20)))
    # the recording is kept under the name the recorder gives (target is never half-written)
    path = tmp_path / "cut.mcap.partial"
    assert m.kept == path and not target.exists()
    topics = read_topics(path, on_damage="raise")  # a finished file: no damage at all
    assert topics["/planner/steps"].height == 21  # the 21st step was written, then Ctrl-C
    assert "/planner/summary" not in topics or topics["/planner/summary"].height == 0
    events = topics["/events"]["message"].to_list()
    assert any("KeyboardInterrupt" in e for e in events)
    assert "/planner/guide" in topics


def test_failed_plan_is_recorded_with_its_reason(tmp_path):
    from fuzzygk.planner import PlannerParams

    path = tmp_path / "fail.mcap"
    with McapRecorder(path) as m:
        res = plan(MAPS / "env1.yaml", params=PlannerParams(max_steps=12), recorder=m)
    assert not res.success
    summ = read_topic(path, "/planner/summary").row(0, named=True)
    assert summ["success"] is False and "budget" in summ["reason"]
    assert read_topic(path, "/planner/steps").height == 12
    assert json.loads(json.dumps(summ["reason"])) == res.reason


def test_every_message_of_a_real_plan_validates_against_its_embedded_schema(recorded):
    import jsonschema

    _, _, d = recorded
    validators, counts = {}, {}
    with open(d / "run.mcap", "rb") as f:
        for schema, _channel, message in make_reader(f).iter_messages():
            if schema.id not in validators:
                assert schema.encoding == "jsonschema"
                validators[schema.id] = jsonschema.Draft202012Validator(json.loads(schema.data))
            validators[schema.id].validate(json.loads(message.data))
            counts[schema.name] = counts.get(schema.name, 0) + 1
    for name in (
        "foxglove.Grid",
        "foxglove.SceneUpdate",
        "foxglove.PoseInFrame",
        "foxglove.Log",
        "planner.Step",
    ):
        assert counts.get(name, 0) > 0, name


def test_foxglove_graph_scene_draws_every_recorded_edge(recorded):
    res, _, d = recorded
    scene = json.loads(read_topic(d / "run.mcap", "/viz/graph")["json"][0])
    (line,) = [e for e in scene["entities"] if e["id"] == "graph_edges"][0]["lines"]
    assert line["type"] == 2  # LINE_LIST
    idx = np.asarray(line["indices"]).reshape(-1, 2)
    pts = np.array([[p["x"], p["y"]] for p in line["points"]])
    assert np.array_equal(idx, res.search.graph.edges)
    assert np.array_equal(pts, res.search.graph.nodes)
