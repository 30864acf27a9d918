"""fuzzygk.viewer.analysis: numbers checked by hand on a tiny hand-made recording, lazily over many
Parquet exports, on a truncated real recording, and the schema-version error."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest

from fuzzygk.cli import main
from fuzzygk.recorders.codec import base as codec_base
from fuzzygk.recorders.mcap_reader import McapDamageWarning
from fuzzygk.records import SCHEMA_VERSION, MapRecord, PlanSummary, RunConfig, StepRecord
from fuzzygk.robot import Robot
from fuzzygk.viewer import analysis
from tests.plans import write_mcap

ROBOT = {"length": 2.0, "width": 1.0, "max_speed": 10.0, "max_acceleration": 3.0}
ROBOT |= {"max_rotation": 1.0, "turn_at_max_speed": 0.5}
RULE_BASE = {
    "inputs": [
        {"name": "D", "terms": [{"name": "near"}, {"name": "far"}]},
        {"name": "HE", "terms": [{"name": "neg_big"}, {"name": "zero"}]},
    ],
    "rules": [
        {"name": "R1", "text": "IF D is near THEN TURN is left"},
        {"name": "R2", "text": "IF HE is zero THEN TURN is straight"},
        {"name": "R3", "text": "IF D is far AND HE is NOT zero THEN TURN is a_rather_long_name"},
    ],
    "output": {"name": "TURN", "universe": [-1.0, 1.0]},
}
# step, mode, guide_index, speed, turn, strengths, memberships, fired, fallback
STEPS = [
    (1, "start", 1, 4.0, 0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], False, ""),
    (2, "blend", 1, 7.0, 0.2, [0.8, 0.2, 0.0], [0.8, 0.2, 0.0, 1.0], True, ""),
    (3, "blend", 1, 10.0, -0.6, [0.04, 0.5, 0.5], [0.5, 0.5, 0.5, 0.5], True, ""),
    (4, "fixed", 2, 6.0, 0.1, [0.0, 0.0, 0.03], [0.0, 1.0, 0.03, 0.0], True, ""),
    (5, "goal", 2, 6.5, 0.0, [0.3, 0.9, 0.1], [0.3, 0.7, 0.0, 0.9], True, "turn clipped"),
]


def tiny_records():
    grid = np.zeros((20, 20), dtype=np.uint8)
    cfg = RunConfig(
        scenario_name="tiny",
        scenario_path=None,
        map_path=None,
        map_sha256="0",
        map_shape=(20, 20),
        start=(1.0, 1.0),
        goal=(15.0, 15.0),
        start_heading=0.0,
        start_speed=4.0,
        robot=ROBOT,
        planner={},
        rule_base=RULE_BASE,
        software_version="test",
    )
    out = [cfg, MapRecord(grid=grid)]
    price = 0.0
    for step, mode, gi, speed, turn, w, mu, fired, fb in STEPS:
        price += speed
        out.append(
            StepRecord(
                step=step,
                x=float(step),
                y=float(step),
                angle=0.0,
                speed=speed,
                price=price,
                turn=turn,
                target=(15.0, 15.0),
                mode=mode,
                guide_index=gi,
                clearance=10.0 - step,
                inputs=np.array([1.0, 0.0]),
                memberships=np.array(mu),
                strengths=np.array(w),
                aggregated=np.zeros(5),
                crisp=0.0,
                fired=fired,
                fallback=fb,
            )
        )
    out.append(PlanSummary(success=True, reason="reached goal region", steps=5, path_length=price))
    return out


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    return write_mcap(tmp_path_factory.mktemp("tiny") / "tiny.mcap", tiny_records())


@pytest.fixture(scope="module")
def tables(tiny):
    return analysis.analyze(analysis.steps_frame(tiny).lazy(), threshold=0.05)


def test_rule_statistics_by_hand(tables):
    r = {row["rule"]: row for row in tables["rules"].iter_rows(named=True)}
    assert list(r) == ["R1", "R2", "R3"]  # rule-base order
    # 4 inference steps (step 1 is the start pose)
    assert {v["steps"] for v in r.values()} == {4}
    assert [r[k]["fires"] for k in r] == [2, 3, 2]  # > 0.05: R1 0.8,0.3; R2 .2,.5,.9; R3 .5,.1
    assert r["R1"]["fire_rate"] == 0.5 and r["R2"]["fire_rate"] == 0.75
    assert r["R1"]["mean_strength"] == pytest.approx((0.8 + 0.04 + 0.0 + 0.3) / 4, abs=1e-15)
    assert r["R2"]["mean_strength"] == pytest.approx((0.2 + 0.5 + 0.0 + 0.9) / 4, abs=1e-15)
    assert r["R3"]["mean_strength"] == pytest.approx((0.0 + 0.5 + 0.03 + 0.1) / 4, abs=1e-15)
    assert r["R1"]["mean_when_fired"] == pytest.approx(0.55, abs=1e-15)
    assert [r[k]["max_strength"] for k in r] == [0.8, 0.9, 0.5]
    # top at step 2: R1; step 3: R2 and R3 tied; step 4: nobody fires; step 5: R2
    assert [r[k]["dominant"] for k in r] == [1, 2, 1]
    assert [r[k]["dominant_alone"] for k in r] == [1, 1, 0]
    assert r["R2"]["dominant_share"] == 0.5


def test_firing_by_mode_and_segment(tables):
    by_mode = tables["rules_by_mode"]
    blend = {row["rule"]: row for row in by_mode.filter(mode="blend").iter_rows(named=True)}
    assert blend["R1"]["steps"] == 2 and blend["R1"]["fires"] == 1  # 0.8 yes, 0.04 no
    assert blend["R3"]["fires"] == 1 and blend["R3"]["dominant"] == 1
    assert set(by_mode["mode"]) == {"blend", "fixed", "goal"}
    seg = tables["rules_by_segment"]
    s2 = {row["rule"]: row for row in seg.filter(guide_index=2).iter_rows(named=True)}
    assert s2["R2"]["steps"] == 2 and s2["R2"]["fires"] == 1 and s2["R2"]["dominant"] == 1
    assert s2["R3"]["fires"] == 1  # 0.1 at step 5 (0.03 at step 4 is below the threshold)
    assert s2["R3"]["mean_strength"] == pytest.approx((0.03 + 0.1) / 2, abs=1e-15)


def test_threshold_changes_firing(tiny):
    t = analysis.rule_stats(analysis.steps_frame(tiny).lazy(), threshold=0.0)
    assert t["fires"].to_list() == [3, 3, 3]  # R1 0.04 and R3 0.03 now count


def test_membership_distribution(tables):
    m = tables["memberships"]
    assert m.select("input", "term").rows() == [
        ("D", "near"),
        ("D", "far"),
        ("HE", "neg_big"),
        ("HE", "zero"),
    ]
    row = m.filter(input="HE", term="neg_big").row(0, named=True)
    vals = np.array([0.0, 0.5, 0.03, 0.0])  # steps 2-5
    assert row["steps"] == 4
    assert row["mean"] == pytest.approx(vals.mean(), abs=1e-15)
    assert row["share_positive"] == 0.5
    assert row["q25"] == pytest.approx(np.quantile(vals, 0.25), abs=1e-15)
    assert row["q95"] == pytest.approx(np.quantile(vals, 0.95), abs=1e-15)
    assert row["max"] == 0.5


def test_quiet_steps(tables):
    q = tables["quiet_steps"]
    assert q.select("step", "why").rows() == [(4, "no rule fired"), (5, "fallback")]
    assert q.filter(step=5)["fallback"].to_list() == ["turn clipped"]


def test_a_step_whose_strongest_rule_is_at_the_threshold_is_quiet(tiny):
    """A rule fires when its strength is > threshold, so a step whose strongest rule is
    exactly at the threshold has none firing: quiet. Step 4's strongest is R3 at 0.03."""
    lf = analysis.steps_frame(tiny).lazy()
    at = analysis.quiet_steps(lf, threshold=0.03)
    assert at.select("step", "why").rows() == [(4, "no rule fired"), (5, "fallback")]
    assert at.filter(step=4)["max_strength"].to_list() == [0.03]
    below = analysis.quiet_steps(lf, threshold=0.029)
    assert below.select("step", "why").rows() == [(5, "fallback")]
    assert analysis.rule_stats(lf, threshold=0.03).filter(rule="R3")["fires"].item() == 2
    # the per-run count agrees: one quiet inference step at 0.03, none at 0.029
    assert analysis.run_summary(lf, threshold=0.03)["no_rule_fired"].to_list() == [1]
    assert analysis.run_summary(lf, threshold=0.029)["no_rule_fired"].to_list() == [0]


def test_kinematic_margins(tables):
    m = tables["margins"]
    assert m["step"].to_list() == [1, 2, 3, 4, 5]
    assert m["speed_margin"].to_list() == [6.0, 3.0, 0.0, 4.0, 3.5]
    assert m["accel_margin"].to_list() == [None, 0.0, 0.0, -1.0, 2.5]
    robot = Robot(**ROBOT)
    limits = [robot.turn_limit(s[3]) for s in STEPS]
    assert m["turn_limit"].to_list() == pytest.approx(limits, abs=1e-15)
    assert m["turn_margin"].to_list() == pytest.approx(
        [lim - abs(s[4]) for lim, s in zip(limits, STEPS)], abs=1e-15
    )
    assert m["clearance_margin"].to_list() == [9.0, 8.0, 7.0, 6.0, 5.0]
    s = {row["margin"]: row for row in tables["margin_summary"].iter_rows(named=True)}
    assert s["accel"]["violations"] == 1 and s["accel"]["min_step"] == 4
    assert s["turn"]["violations"] == 1 and s["turn"]["min"] == pytest.approx(-0.1)
    assert s["speed"]["violations"] == 0 and s["speed"]["steps"] == 5


def test_turn_margins_use_the_robots_own_turn_at_max_speed(tiny):
    """The turn limit falls linearly from max_rotation at speed 0 to turn_at_max_speed x
    max_rotation at max_speed: with 0.25 (not the 0.5 where k and 1 - k agree) at speed 6.0
    of 10, the limit is 1.0 (1 - 0.75 * 0.6) = 0.55 rad."""
    frame = analysis.steps_frame(tiny).with_columns(robot_turn_at_max_speed=pl.lit(0.25))
    m = analysis.margins(frame.lazy())
    assert m.filter(step=4)["turn_limit"].item() == pytest.approx(0.55, abs=1e-15)
    robot = Robot(**{**ROBOT, "turn_at_max_speed": 0.25})
    limits = [robot.turn_limit(s[3]) for s in STEPS]
    assert m["turn_limit"].to_list() == pytest.approx(limits, abs=1e-15)


def test_no_acceleration_margin_across_a_lost_step(tiny):
    frame = analysis.steps_frame(tiny).filter(pl.col("step") != 3)
    m = analysis.margins(frame.lazy())
    assert m["accel_margin"].to_list() == [None, 0.0, None, 2.5]


def test_lazy_analysis_over_many_parquet_exports(tiny, tmp_path):
    copies = []
    for i in range(3):
        d = tmp_path / f"d{i}"
        d.mkdir()
        copies.append(d / "tiny.mcap")
        copies[-1].write_bytes(tiny.read_bytes())
    written = analysis.export_parquet(copies, tmp_path / "exports")
    assert [w.name for w in written] == ["tiny.parquet", "tiny_2.parquet", "tiny_3.parquet"]
    lf = pl.scan_parquet(tmp_path / "exports" / "*.parquet")
    assert isinstance(lf, pl.LazyFrame)
    rules = analysis.rule_stats(lf)
    assert rules["steps"].to_list() == [12, 12, 12]
    assert rules["fires"].to_list() == [6, 9, 6]
    assert rules["fire_rate"].to_list() == [0.5, 0.75, 0.5]
    runs = analysis.analyze(lf)["runs"]
    assert runs["run"].to_list() == ["tiny", "tiny_2", "tiny_3"]
    # the acceleration margin restarts on every run: each run's first step has none
    m = analysis.margins(lf)
    assert m.filter(step=1)["accel_margin"].null_count() == 3


def test_cli_writes_one_file_per_table(tiny, tmp_path, capsys):
    out = tmp_path / "stats.csv"
    assert main(["analyze", str(tiny), "--out", str(out)]) == 0
    for t in analysis.TABLES:
        assert (tmp_path / f"stats_{t}.csv").is_file()
    rules = pl.read_csv(tmp_path / "stats_rules.csv")
    assert rules["fires"].to_list() == [2, 3, 2]
    assert "rule firing by planner mode" in capsys.readouterr().out
    assert main(["analyze", str(tiny), "--out", str(tmp_path / "dir")]) == 0
    assert pl.read_parquet(tmp_path / "dir" / "margins.parquet").height == 5


def test_truncated_recording_is_analysed_with_a_warning(env1_mcap, tmp_path, capsys):
    from mcap.reader import make_reader

    with open(env1_mcap, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    c = chunks[len(chunks) // 2]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(env1_mcap.read_bytes()[: c.chunk_start_offset + c.chunk_length // 2])
    full = analysis.steps_frame(env1_mcap)
    with pytest.warns(McapDamageWarning, match="cut short"):
        part = analysis.steps_frame(cut)
    k = part.height
    assert 5 < k < full.height
    assert part["step"].to_list() == list(range(1, k + 1))
    t_part = analysis.rule_stats(part.lazy())
    t_ref = analysis.rule_stats(full.filter(pl.col("step") <= k).lazy())
    assert t_part.equals(t_ref)
    assert main(["analyze", str(cut)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "damaged MCAP file" in err and "cut short" in err


@pytest.mark.parametrize("command", ["analyze", "replay", "report"])
def test_newer_schema_version_is_a_clear_error(command, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(codec_base, "SCHEMA_VERSION", SCHEMA_VERSION + 1)
    path = write_mcap(tmp_path / "future.mcap", tiny_records())
    monkeypatch.undo()
    extra = {"analyze": [], "replay": ["--rrd", str(tmp_path / "x.rrd")]}
    extra["report"] = ["--out", str(tmp_path / "rep")]
    assert main([command, str(path), *extra[command]]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and f"version {SCHEMA_VERSION + 1}" in err
    assert f"up to {SCHEMA_VERSION}" in err
    assert "field '/" in err or "field 'fuzzygk.config'" in err  # the topic is named


def test_turn_limit_expression_is_the_robots():
    speeds = np.linspace(-1.0, 12.0, 27)
    df = pl.DataFrame({"speed": speeds}).with_columns(
        robot_max_speed=pl.lit(10.0),
        robot_max_rotation=pl.lit(math.radians(60)),
        robot_turn_at_max_speed=pl.lit(0.5),
    )
    got = df.select(analysis.turn_limit_expr(pl.col("speed")))["robot_max_rotation"].to_list()
    robot = Robot(max_rotation=math.radians(60))
    assert got == pytest.approx([robot.turn_limit(s) for s in speeds], abs=1e-15)


def test_rule_texts_and_grouping_by_run(tiny, tmp_path):
    other = tmp_path / "other.mcap"
    other.write_bytes(tiny.read_bytes())
    t = analysis.tables_from_mcaps([tiny, other])
    texts = dict(zip(t["rules"]["rule"], t["rules"]["text"]))
    assert texts["R2"] == "IF HE is zero THEN TURN is straight"  # from the recording
    by_run = t["rules_by_run"]
    assert set(by_run["run"]) == {"tiny", "other"}
    assert by_run.filter(run="other", rule="R2")["fires"].item() == 3
    # a segment is a run's own: guide point 2 of each run is its own row
    seg = t["rules_by_segment"].filter(guide_index=2, rule="R2")
    assert seg.select("run", "steps", "fires").rows() == [("other", 2, 1), ("tiny", 2, 1)]


def test_cli_output_fits_100_columns_and_counts_what_it_leaves_out(tiny, tmp_path, capsys):
    other = tmp_path / "other.mcap"
    other.write_bytes(tiny.read_bytes())
    assert main(["analyze", str(tiny), str(other), "--threshold", "0.35"]) == 0
    out = capsys.readouterr().out
    assert max(len(line) for line in out.splitlines()) <= 100
    # fires > 0.35: R1 (0.8), R2 (0.5, 0.9), R3 (0.5): none never fired
    assert "every one of the 3 rules fired" in out
    # the text beside the id, wrapped in its cell when it is long, never cut
    assert "| R2   |" in out and "IF HE is zero THEN TURN is" in out
    assert "THEN TURN is a_rather_long_name" in out
    assert "rule firing by run" in out and "| other" in out
    assert "where the rule never fired not shown" in out
    assert "also in --out: " in out
    assert main(["analyze", str(tiny), "--threshold", "0.85"]) == 0
    out = capsys.readouterr().out
    assert "2 of 3 rules never fired: R1, R3" in out


def test_help_explains_the_columns(capsys):
    with pytest.raises(SystemExit):
        main(["analyze", "--help"])
    text = capsys.readouterr().out
    for col in ("dominant_share", "dominant_alone", "mean_when_fired", "fire_rate", "run"):
        assert col in text, col
    assert max(len(line) for line in text.splitlines()) <= 100
