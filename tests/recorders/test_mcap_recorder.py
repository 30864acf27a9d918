"""McapRecorder and the MCAP reader: round trip, schemas, determinism, interruption, damage.

The records are real plans (:mod:`tests.plans`): the tiny hand-made scenario, and env2 where
a test needs many chunks."""

from __future__ import annotations

import dataclasses
import json
import math

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

from fuzzygk.recorders.codec import STEP_NS
from fuzzygk.recorders.codec import base as codec_base
from fuzzygk.recorders.mcap_reader import (
    JsonDecoderFactory,
    McapDamageWarning,
    SchemaVersionError,
    inspect_file,
    read_attachments,
    read_config,
    read_recording,
    read_topic,
    read_topics,
)
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.records import SCHEMA_VERSION, StepRecord
from tests.conftest import FOXGLOVE_SCHEMAS
from tests.plans import of_kind as of
from tests.plans import retimed, unchanged_by


def write(path, records, **kw):
    with McapRecorder(path, **kw) as rec:
        for r in records:
            rec.record(r)
    return path


def same(a, b):
    """Equal floats, NaN equal to None/NaN (JSON writes non-finite floats as null)."""
    if a is None or (isinstance(a, float) and math.isnan(a)):
        return b is None or (isinstance(b, float) and math.isnan(b))
    return a == b


@pytest.fixture(scope="module")
def plan(tiny_plan):
    return tiny_plan


@pytest.fixture(scope="module")
def mcap_file(plan, tmp_path_factory):
    return write(tmp_path_factory.mktemp("mcap") / "plan.mcap", plan, timings=True)


def test_steps_round_trip_through_polars(plan, mcap_file):
    steps = of(plan, "step")
    rb = plan[0].rule_base
    df = read_topic(mcap_file, "/planner/steps")
    assert df.height == len(steps)
    in_keys = [f"in_{i['name']}" for i in rb["inputs"]]
    mu_keys = [f"mu_{i['name']}_{t['name']}" for i in rb["inputs"] for t in i["terms"]]
    rule_keys = [f"rule_{r['name']}" for r in rb["rules"]]
    assert {"in_F", "mu_F_near", "rule_R01"} <= set(df.columns)
    rows = df.to_dicts()
    for s, row in zip(steps, rows, strict=True):
        for name in ("step", "x", "y", "angle", "speed", "price", "turn", "mode"):
            assert row[name] == getattr(s, name), name
        for name in ("guide_index", "clearance", "crisp", "fired", "fallback", "speed_target"):
            assert row[name] == getattr(s, name), name
        assert (row["target_x"], row["target_y"]) == s.target
        assert [row[k] for k in in_keys] == s.inputs.tolist()
        assert [row[k] for k in mu_keys] == s.memberships.tolist()
        assert [row[k] for k in rule_keys] == s.strengths.tolist()
        assert row["log_time"] == s.step * STEP_NS
    fuzzy = read_topic(mcap_file, "/planner/fuzzy_output")
    for s, row in zip(steps, fuzzy.to_dicts(), strict=True):
        assert row["step"] == s.step
        assert row["aggregated"] == s.aggregated.tolist()
        assert (row["universe_lo"], row["universe_hi"]) == tuple(rb["output"]["universe"])


def test_stages_round_trip_through_polars(plan, mcap_file):
    topics = read_topics(mcap_file)
    _map, bp, mk, gr, gd = (
        of(plan, k)[0] for k in ("map", "boundary_points", "markers", "graph", "guide")
    )
    b = topics["/planner/boundary_points"].row(0, named=True)
    np.testing.assert_array_equal(np.column_stack([b["x"], b["y"]]), bp.points)
    m = topics["/planner/markers"].row(0, named=True)
    np.testing.assert_array_equal(np.column_stack([m["raw_x"], m["raw_y"]]), mk.raw)
    np.testing.assert_array_equal(np.column_stack([m["x"], m["y"]]), mk.points)
    assert m["source"] == mk.source.tolist()
    for name in ("merge_radius", "dropped_no_fit", "merged"):
        assert m[name] == getattr(mk, name), name
    g = topics["/planner/graph"].row(0, named=True)
    np.testing.assert_array_equal(np.column_stack([g["node_x"], g["node_y"]]), gr.nodes)
    np.testing.assert_array_equal(np.column_stack([g["edge_i"], g["edge_j"]]), gr.edges)
    assert g["weight"] == gr.weights.tolist()
    for name in ("start_index", "goal_index", "turning_radius", "pruned_edges", "complete"):
        assert g[name] == getattr(gr, name), name
    q = topics["/planner/guide"].row(0, named=True)
    np.testing.assert_array_equal(np.column_stack([q["x"], q["y"]]), gd.points)
    assert q["node_index"] == gd.node_indices.tolist()
    assert (q["cost"], q["length"], q["turning_cost"], q["found"]) == (
        gd.cost,
        gd.length,
        gd.turning_cost,
        True,
    )
    summary = of(plan, "summary")[0]
    s = topics["/planner/summary"].row(0, named=True)
    for name in ("success", "reason", "steps", "path_length", "min_clearance", "guide_cost"):
        assert same(summary.__getattribute__(name), s[name]), name
    assert s["stage_seconds"] == summary.stage_seconds
    timings = topics["/planner/timings"]
    assert timings["stage"].to_list() == [t.stage for t in of(plan, "timing")]
    assert timings["seconds"].to_list() == [t.seconds for t in of(plan, "timing")]
    events = topics["/events"].filter(topics["/events"]["name"] == "fuzzygk.planner")
    assert events["message"].to_list() == [e.message for e in of(plan, "event")]
    assert (events["log_time"] // STEP_NS).to_list() == [e.step for e in of(plan, "event")]
    assert events["level"].to_list() == [
        {"info": 2, "warning": 3, "error": 4}[e.level] for e in of(plan, "event")
    ]
    # the map as a Foxglove grid: uint8 cells, row-major, frame "map"
    grid = topics["/map"].row(0, named=True)
    import base64

    cells = np.frombuffer(base64.b64decode(grid["data"]), dtype=np.uint8)
    np.testing.assert_array_equal(cells.reshape(_map.grid.shape), _map.grid)
    assert grid["frame_id"] == "map" and grid["column_count"] == _map.grid.shape[1]
    # everything before the first step is at log time 0
    for topic in ("/map", "/planner/boundary_points", "/planner/graph", "/planner/guide"):
        assert topics[topic]["log_time"].to_list() == [0]


def test_config_metadata_and_attachments(plan, mcap_file):
    cfg = plan[0]
    meta = read_config(mcap_file)
    assert meta["rule_base"] == cfg.rule_base
    assert meta["robot"] == cfg.robot and meta["planner"] == cfg.planner
    assert tuple(meta["start"]) == cfg.start and tuple(meta["map_shape"]) == cfg.map_shape
    assert meta["schema_version"] == SCHEMA_VERSION
    att = read_attachments(mcap_file)
    assert att == {
        "tiny.yaml": cfg.scenario_text.encode(),
        "rule_base.toml": cfg.rule_base_text.encode(),
    }
    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        (m,) = [m for m in reader.iter_metadata() if m.name == "fuzzygk.config"]
        assert all(isinstance(v, str) for v in m.metadata.values())


def test_plain_mcap_reader_agrees_and_every_message_validates(plan, mcap_file):
    polars_topics = read_topics(mcap_file)
    counts: dict[str, int] = {}
    validators = {}
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[JsonDecoderFactory()])
        summary = reader.get_summary()
        for ch in summary.channels.values():
            sch = summary.schemas[ch.schema_id]
            assert ch.message_encoding == "json" and sch.encoding == "jsonschema"
            assert ch.metadata["fuzzygk.schema_version"] == str(SCHEMA_VERSION)
            if sch.name.startswith("foxglove."):
                short = sch.name.removeprefix("foxglove.")
                published = FOXGLOVE_SCHEMAS / f"{short}.json"
                assert sch.data == published.read_bytes()
            else:
                assert sch.name.startswith("planner.")
        for sch, ch, msg, obj in reader.iter_decoded_messages():
            if sch.id not in validators:
                validators[sch.id] = jsonschema.Draft202012Validator(json.loads(sch.data))
            validators[sch.id].validate(obj)
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
            if ch.topic == "/planner/steps":
                s = of(plan, "step")[obj["step"] - 1]
                # HE is the sixth input, after five of three terms: zero is term 3*5 + 2
                assert (obj["x"], obj["y"], obj["mu_HE_zero"]) == (s.x, s.y, s.memberships[17])
                assert msg.log_time == msg.publish_time == s.step * STEP_NS
    assert counts == {t: df.height for t, df in polars_topics.items()}
    assert counts["/viz/robot"] == counts["/viz/pose"] == len(of(plan, "step"))
    assert summary.statistics.message_count == sum(counts.values())


def test_step_schema_declares_every_key(plan, mcap_file):
    with open(mcap_file, "rb") as f:
        summary = make_reader(f).get_summary()
    (ch,) = [c for c in summary.channels.values() if c.topic == "/planner/steps"]
    schema = json.loads(summary.schemas[ch.schema_id].data)
    assert schema["title"] == "planner.Step" and schema["additionalProperties"] is False
    df = read_topic(mcap_file, "/planner/steps")
    assert set(schema["properties"]) == set(df.columns) - {"log_time"}


def test_a_step_is_100_ms_and_the_clock_never_goes_back(plan, tmp_path):
    """docs/recordings.md: log time = step x 100 ms. An event is logged at its own step's
    time, even one of step 2 after step 5; a record without a step of its own (the summary) at
    the latest step's so far: step 5's, not step 2's."""
    assert STEP_NS == 100_000_000
    steps, events = of(plan, "step"), of(plan, "event")
    late = dataclasses.replace(events[0], step=2)
    records = [*plan[:2], steps[2], steps[4], late, of(plan, "summary")[0]]
    path = write(tmp_path / "late.mcap", records, timings=False)
    assert read_topic(path, "/planner/steps")["log_time"].to_list() == [3 * 10**8, 5 * 10**8]
    assert read_topic(path, "/events")["log_time"].to_list()[0] == 2 * 10**8
    assert read_topic(path, "/planner/summary")["log_time"].to_list() == [5 * 10**8]


def test_robot_pose_follows_the_heading(plan, mcap_file):
    poses = read_topic(mcap_file, "/viz/pose").to_dicts()
    for s, p in zip(of(plan, "step"), poses, strict=True):
        q = p["pose"]["orientation"]
        yaw = 2 * math.atan2(q["z"], q["w"])
        # Foxglove yaw is measured from +x; the paper heading points along (sin a, cos a)
        assert math.cos(yaw) == pytest.approx(math.sin(s.angle), abs=1e-12)
        assert math.sin(yaw) == pytest.approx(math.cos(s.angle), abs=1e-12)
        assert (p["pose"]["position"]["x"], p["pose"]["position"]["y"]) == (s.x, s.y)


def test_same_plan_gives_identical_bytes_without_timings(plan, tmp_path):
    a = write(tmp_path / "a.mcap", plan, timings=False)
    b = write(tmp_path / "b.mcap", retimed(plan, 3.7), timings=False)
    assert a.read_bytes() == b.read_bytes()
    assert "/planner/timings" not in read_topics(a)
    assert "stage_seconds" not in read_topic(a, "/planner/summary").columns
    # with timings the wall clock shows, so the files differ
    c = write(tmp_path / "c.mcap", plan, timings=True)
    d = write(tmp_path / "d.mcap", retimed(plan, 3.7), timings=True)
    assert c.read_bytes() != d.read_bytes()


def test_records_are_not_modified(plan, tmp_path):
    unchanged_by(plan, lambda records: write(tmp_path / "p.mcap", records))


@pytest.mark.parametrize("exc_type", [RuntimeError, KeyboardInterrupt])
def test_interrupted_plan_leaves_a_finished_file(plan, tmp_path, exc_type):
    records = plan
    assert len(of(records, "step")) > 20
    target = tmp_path / "cut.mcap"
    target.write_bytes(b"an older recording")
    with pytest.raises(exc_type):
        with McapRecorder(target) as rec:
            n = 0
            for r in records:
                rec.record(r)
                n += isinstance(r, StepRecord)
                if n == 20:
                    raise exc_type("planner blew up")
    # the existing file is left as it was; what was recorded is kept beside it
    assert target.read_bytes() == b"an older recording"
    path = tmp_path / "cut.mcap.partial"
    assert rec.kept == path
    report = inspect_file(path)
    assert report.ok and report.complete
    assert report.interrupted and report.status["summary"] == "false"
    assert exc_type.__name__ in report.status["error"]
    topics = read_topics(path)
    assert topics["/planner/steps"]["step"].to_list() == list(range(1, 21))
    assert "/planner/summary" not in topics
    last = topics["/events"].row(-1, named=True)
    assert last["level"] == 4 and f"{exc_type.__name__}: planner blew up" in last["message"]
    with open(path, "rb") as f:  # the mcap package reads it too
        assert make_reader(f).get_summary().statistics.message_count == report.messages


def test_plan_without_summary_is_valid(plan, tmp_path):
    assert plan[-1].kind == "summary"
    path = write(tmp_path / "nosum.mcap", plan[:-1])
    report = inspect_file(path)
    assert report.ok and report.status["complete"] == "false"
    assert read_topic(path, "/planner/steps").height == len(of(plan, "step"))


def test_truncated_file_is_recovered_partially(env2_plan, tmp_path):
    records = env2_plan
    n = len(of(records, "step"))
    path = write(tmp_path / "full.mcap", records, chunk_size=8 * 1024)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    with pytest.warns(McapDamageWarning, match="cut short"):
        topics = read_topics(cut)
    rec = read_recording(cut)
    assert not rec.report.complete and rec.report.damage
    steps = topics["/planner/steps"]
    k = steps.height
    assert 20 < k < n
    assert steps["step"].to_list() == list(range(1, k + 1))
    truth = of(records, "step")
    assert steps["x"].to_list() == [s.x for s in truth[:k]]
    assert rec.config["rule_base"] == records[0].rule_base
    # a sound file reads without any warning
    read_topics(path, on_damage="raise")


def test_corrupted_chunk_is_reported_and_the_rest_kept(env2_plan, tmp_path):
    n = len(of(env2_plan, "step"))
    path = write(tmp_path / "full.mcap", env2_plan, chunk_size=8 * 1024)
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert len(chunks) > 20
    data = bytearray(path.read_bytes())
    # zero 64 bytes inside the 10th chunk's compressed data
    mid = chunks[10].chunk_start_offset + chunks[10].chunk_length // 2
    data[mid : mid + 64] = bytes(64)
    # and wreck the record header just after the 15th chunk (its message index)
    after = chunks[15].chunk_start_offset + chunks[15].chunk_length
    data[after : after + 9] = b"\xff" * 9
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    rep = read_recording(bad).report
    assert rep.complete and rep.chunks_lost >= 1
    assert any(f"Chunk record at byte {chunks[10].chunk_start_offset}" in d for d in rep.damage)
    assert any("resumed at the chunk" in d for d in rep.damage)
    steps = read_topic(bad, "/planner/steps", on_damage="ignore")["step"].to_list()
    assert n - 10 < len(steps) < n and steps[0] == 1 and steps[-1] == n
    assert steps == sorted(steps)


def test_newer_schema_version_is_a_clear_error(plan, tmp_path, monkeypatch):
    monkeypatch.setattr(codec_base, "SCHEMA_VERSION", SCHEMA_VERSION + 1)
    fifth_step = [i for i, r in enumerate(plan) if r.kind == "step"][4]
    path = write(tmp_path / "future.mcap", plan[: fifth_step + 1])
    with pytest.raises(SchemaVersionError) as err:
        read_topic(path, "/planner/steps")
    msg = str(err.value)
    assert str(path) in msg and "/planner/steps" in msg
    assert f"version {SCHEMA_VERSION + 1}" in msg and f"up to {SCHEMA_VERSION}" in msg
