"""``fuzzygk explain``: why a step of a real recording (env2) did what it did, from the file."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from PIL import Image

from fuzzygk.cli import main
from fuzzygk.recorders.why import speed_reason
from fuzzygk.records import RunConfig, StepRecord
from fuzzygk.viewer.explain import explain, text_plot
from tests.plans import write_mcap


@pytest.fixture(scope="module")
def env2(env2_plan, tmp_path_factory):
    return write_mcap(tmp_path_factory.mktemp("explain") / "env2.mcap", env2_plan)


def step_of(records, k) -> StepRecord:
    return next(r for r in records if isinstance(r, StepRecord) and r.step == k)


def test_explain_env2_step_25_writes_out_the_rules_that_fired(env2, env2_plan, capsys):
    assert main(["explain", str(env2), "--step", "25"]) == 0
    out = capsys.readouterr().out
    s = step_of(env2_plan, 25)
    rules = env2_plan[0].rule_base["rules"]
    fired = [(w, r) for w, r in zip(s.strengths, rules) if w > 0]
    assert fired
    for w, r in fired:  # every rule that fired, in words, with its strength
        assert f"{w:.3f}  {r['name']}  {r['text']}" in out
    assert "IF " in out and " THEN TURN is " in out
    assert f"rules that fired: {len(fired)} of {len(rules)}" in out
    assert "steps at full speed" in out and "cells" in out and " deg" in out  # units
    assert f"mode      {s.mode}" in out and "governor  no" in out
    assert f"set by {speed_reason(s.speed_bound)}" in out
    assert max(len(line) for line in out.splitlines()) <= 100


def test_json_is_the_record_read_against_its_rule_base(env2, env2_plan, capsys):
    assert main(["explain", str(env2), "--step", "25", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    s = step_of(env2_plan, 25)
    assert got["step"] == 25 and got["mode"] == s.mode and got["speed_bound"] == s.speed_bound
    assert [i["value"] for i in got["inputs"]] == s.inputs.tolist()
    mus = [m for i in got["inputs"] for _, m in i["terms"]]
    assert mus == s.memberships.tolist()
    assert got["aggregated"] == s.aggregated.tolist() and got["crisp"] == s.crisp
    assert got["turn_deg"] == pytest.approx(np.degrees(s.turn))
    strengths = [r["strength"] for r in got["rules"]]
    assert strengths == sorted(strengths, reverse=True)
    assert sorted(strengths) == sorted(w for w in s.strengths.tolist() if w > 0)


def test_rule_texts_come_from_the_recording_not_the_package(env2_plan, tmp_path, capsys):
    cfg = env2_plan[0]
    rb = json.loads(json.dumps(cfg.rule_base))
    for r in rb["rules"]:
        r["text"] = f"recorded text of {r['name']}"
    records = [dataclasses.replace(cfg, rule_base=rb), *env2_plan[1:]]
    assert isinstance(records[0], RunConfig)
    path = write_mcap(tmp_path / "renamed.mcap", records)
    assert main(["explain", str(path), "--step", "25"]) == 0
    out = capsys.readouterr().out
    assert "recorded text of R01" in out and "IF HE is zero" not in out


def test_governor_and_speed_bound_are_said(env2_plan, tmp_path):
    k = 40
    why = "governor: fuzzy step collided"
    records = [
        dataclasses.replace(r, fallback=why, speed_bound="governor")
        if isinstance(r, StepRecord) and r.step == k
        else r
        for r in env2_plan
    ]
    _, w = explain(write_mcap(tmp_path / "gov.mcap", records), k)
    assert w.governor and w.governor_reason == "fuzzy step collided"
    assert "governor" in w.speed_reason


def test_text_plot_marks_the_centroid(env2):
    _, w = explain(env2, 25)
    rows = text_plot(w, width=41, height=6)
    axis = next(r for r in rows if r.startswith("  0.0 "))
    c = axis.index("^") - len("  0.0 ")
    lo, hi = w.universe
    assert c == round((w.crisp - lo) / (hi - lo) * 40)
    assert "#" in "".join(rows)


def test_plot_writes_a_rule_viewer_figure(env2, tmp_path, capsys):
    out = tmp_path / "rules.png"
    assert main(["explain", str(env2), "--step", "25", "--plot", str(out)]) == 0
    with Image.open(out) as im:
        assert im.format == "PNG" and im.width > 800


def test_a_step_not_recorded_is_a_clear_error(env2, capsys):
    assert main(["explain", str(env2), "--step", "9999"]) == 2
    err = capsys.readouterr().err
    assert "no step 9999" in err and "steps 1 to 134" in err


def test_speed_bound_says_what_set_each_speed(env2_plan):
    """The planner records which ceiling of the speed law, or which clip, set the speed."""
    cfg = env2_plan[0]
    robot = cfg.robot
    steps = [r for r in env2_plan if isinstance(r, StepRecord)]
    assert steps[0].speed_bound == ""  # the start pose
    seen = set()
    for prev, s in zip(steps, steps[1:]):
        seen.add(s.speed_bound)
        if s.speed_bound == "max_speed":
            assert s.speed == robot["max_speed"]
        elif s.speed_bound in ("turn", "braking", "goal", "corner"):
            assert s.speed == s.speed_target < robot["max_speed"]
        elif s.speed_bound == "acceleration":
            assert s.speed == pytest.approx(prev.speed + robot["max_acceleration"])
            assert s.speed < s.speed_target
        elif s.speed_bound == "deceleration":
            assert s.speed == pytest.approx(prev.speed - robot["max_acceleration"])
            assert s.speed > s.speed_target
        elif s.speed_bound == "cruise_floor":
            assert s.speed == robot["cruise_floor"]
        elif s.speed_bound == "stop":
            assert s.speed == 0.0
        elif s.speed_bound == "spot":
            assert s.speed == 0.0 and s.fallback.count("turn on the spot")
        else:
            assert s.speed_bound == "governor" and s.fallback.count("governor")
    assert {"max_speed", "braking"} <= seen
