"""fuzzygk.comparison.robustness: the seeded choice of footprint-feasible MovingAI cases, the start
headings, the splits, one row per plan, and failures explained."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import polars as pl
import pytest

from fuzzygk.comparison.explain import explain_failure, failure_kind, failure_step
from fuzzygk.comparison.robustness import (
    ROW_COLUMNS,
    benchmark_robot,
    check_heading,
    entry_split,
    movingai_cases,
    run_cases,
    shipped_cases,
    start_heading,
    write_parquet_atomically,
)
from fuzzygk.errors import InputError
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.planner import PlannerParams, plan
from fuzzygk.scenario import make_scenario

ROBOT = benchmark_robot()


@pytest.fixture(scope="module")
def den(movingai):
    return movingai_cases(movingai / "den312d.map", robot=ROBOT, count=4, seed=3)


def test_cases_are_feasible_seeded_and_a_prefix_of_a_larger_count(movingai, den):
    assert den.scale == 4 and len(den.cases) == 4
    assert den.tried == 4 + den.unfit + den.unreachable
    for c in den.cases:
        assert c.optimum.found and c.scenario.start_speed == 0.0
        assert c.scenario.name == f"den312d-x4-{c.entry}" and c.group == "den312d"
        assert -math.pi <= c.scenario.start_heading < math.pi
    two = movingai_cases(movingai / "den312d.map", robot=ROBOT, count=2, seed=3)
    assert [c.entry for c in two.cases] == [c.entry for c in den.cases[:2]]
    assert [c.scenario.start_heading for c in two.cases] == [
        c.scenario.start_heading for c in den.cases[:2]
    ]
    other = movingai_cases(movingai / "den312d.map", robot=ROBOT, count=4, seed=4)
    assert [c.entry for c in other.cases] != [c.entry for c in den.cases]


def test_headings_route_goal_and_degrees(den):
    case = den.cases[0]
    scn, opt = case.scenario, case.optimum
    (x0, y0), (x1, y1) = opt.path[:2]
    assert start_heading("route", scn, opt, 0, "den312d", 1) == math.atan2(x1 - x0, y1 - y0)
    (sx, sy), (gx, gy) = scn.start, scn.goal
    assert start_heading("goal", scn, opt, 0, "den312d", 1) == math.atan2(gx - sx, gy - sy)
    assert start_heading("90", scn, opt, 0, "den312d", 1) == pytest.approx(math.pi / 2)
    a = start_heading("random", scn, opt, 0, "den312d", 1)
    assert a == start_heading("random", scn, opt, 0, "den312d", 1)
    assert a != start_heading("random", scn, opt, 0, "den312d", 2)
    assert check_heading(" Random ") == "random"
    with pytest.raises(InputError, match="start heading 'sideways'"):
        check_heading("sideways")


def test_splits_are_disjoint_and_fixed(movingai):
    shares = np.mean([entry_split("arena2", i) == "validation" for i in range(2000)])
    assert 0.17 < shares < 0.23
    val = movingai_cases(
        movingai / "room-32-32-4.map", robot=ROBOT, count=3, split="validation", seed=1
    )
    assert all(entry_split("room-32-32-4", c.entry) == "validation" for c in val.cases)
    with pytest.raises(InputError, match="split"):
        movingai_cases(movingai / "room-32-32-4.map", robot=ROBOT, count=1, split="test")


def test_run_cases_one_row_per_plan(small, den, tmp_path):
    cases = shipped_cases([small]) + den.cases[:2]
    rows = run_cases(cases, warm_up=False)
    assert rows.columns == list(ROW_COLUMNS) and rows.height == 3
    assert rows["suite"].to_list() == ["shipped", "movingai", "movingai"]
    assert rows["group"].to_list() == ["small", "den312d", "den312d"]
    first = rows.row(0, named=True)
    res = plan(small)
    assert first["success"] == res.success and first["steps"] == res.steps
    assert first["violations"] == 0 and first["optimum_length"] == cases[0].optimum.length
    path = write_parquet_atomically(rows, tmp_path / "r" / "rows.parquet")
    assert pl.read_parquet(path).equals(rows)
    assert [p.name for p in path.parent.iterdir()] == ["rows.parquet"]


def boxed_small():
    """The small scenario of conftest with a goal walled in: not reachable."""
    g = np.zeros((30, 40), np.uint8)
    g[0:16, 24:40] = 1
    g[2:14, 26:38] = 0  # a closed 12 x 12 room: the robot fits there, but cannot get in
    return make_scenario(g, (5, 25), (31, 8), benchmark_robot(), name="walled")


def test_a_failure_is_explained_with_its_step_rules_and_limit(small, tmp_path):
    fis = FuzzySystem.from_toml()
    res = plan(small, params=PlannerParams(max_steps=6), fuzzy=fis)
    assert not res.success
    why = explain_failure(res, fis)
    assert why["kind"] == failure_kind(res.reason) == "step budget"
    assert why["fail_step"] == failure_step(res) == 6
    strengths = res.fuzzy.strengths[1:].mean(axis=0)
    top = fis.rule_names[int(np.argmax(strengths))]
    assert why["rules"].startswith(top + " ")
    assert why["limit"] and why["text"].startswith("step budget at step 6; ")
    walled = run_cases(shipped_cases([boxed_small()]), warm_up=False, plot_dir=tmp_path)
    row = walled.row(0, named=True)
    assert not row["success"] and row["kind"] == "goal not reachable"
    assert row["limit"].startswith("footprint") and row["optimum_length"] is None
    assert (tmp_path / "walled.png").stat().st_size > 1000 and row["plot"].endswith("walled.png")


def test_boxed_in_reasons_name_their_step():
    res = replace(plan(boxed_small()), reason="boxed in at step 17: no collision-free step")
    assert failure_kind(res.reason) == "boxed in" and failure_step(res) == 17
    assert failure_kind("stalled: no progress") == "stalled"
    assert failure_kind("something new: details") == "something new"
