"""The Table 2 harness (fuzzygk.comparison.harness, fuzzygk.comparison.tables): one row per run,
the path
measures, and the tables."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np
import polars as pl
import pytest

from fuzzygk.comparison import harness as H
from fuzzygk.comparison import registry as R
from fuzzygk.comparison import tables as T
from fuzzygk.comparison.baselines import astar, path_clearance, path_quality, prm, resample, rrt
from fuzzygk.comparison.baselines.drive import Steps
from fuzzygk.comparison.optimum import footprint_optimum
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario


def _without_time(row):
    return {k: v for k, v in row.items() if k != "seconds"}


@pytest.mark.parametrize("planner", ["prm", "rrt"])
def test_seeded_baselines_repeat_and_seeds_differ(env2, env2_optimum, planner):
    a = H.run_planner(env2, planner, 3, optimum=env2_optimum)
    b = H.run_planner(env2, planner, 3, optimum=env2_optimum)
    c = H.run_planner(env2, planner, 4, optimum=env2_optimum)
    assert a["success"] and c["success"]
    # the row is the planner's run with that seed, for the robot's disc
    direct = {"prm": prm, "rrt": rrt}[planner](
        env2.map.grid, env2.start, env2.goal, env2.robot.half_diagonal, seed=3
    )
    assert a["seed"] == 3 and a["planned_length"] == direct.length
    assert _without_time(a) == _without_time(b)
    assert a["path_length"] != c["path_length"]


def test_fuzzygk_reaches_env2_goal_where_the_reactive_planner_fails(env2, env2_optimum):
    # The paper (sec. 5): "Traditional fuzzy logic algorithms cannot plan in such loops."
    gk = H.run_planner(env2, "fuzzygk", optimum=env2_optimum)
    re = H.run_planner(env2, "reactive", optimum=env2_optimum)
    assert gk["success"] and gk["reason"] == "reached goal region"
    assert gk["share_over_turn_limit"] == 0.0  # it keeps the robot's turn limit
    assert gk["min_clearance"] > 0
    assert 1.0 <= gk["ratio"] < 1.25
    # the fuzzy plan stops in the goal region: the gap to the goal counts in the ratio
    assert 0 < gk["end_gap"] <= env2.robot.goal_region_radius
    assert gk["ratio"] == pytest.approx((gk["path_length"] + gk["end_gap"]) / env2_optimum.length)
    assert not re["success"]
    # the reactive robot stops short of the ring it faces and can go no nearer the goal
    assert re["reason"].startswith("stalled: no progress")
    assert re["ratio"] is None and re["path_length"] is None
    assert gk["seed"] is None and re["seed"] is None


def test_a_baseline_row_measures_its_polyline_with_the_true_ends(env2, env2_optimum):
    row = H.run_planner(env2, "astar", optimum=env2_optimum)
    assert row["success"] and row["kind"] == "geometric"
    assert row["planned_length"] == pytest.approx(env2_optimum.astar_length, rel=1e-12)
    # driven: the chords cut A*'s corners, and driving stops less than a step short
    assert row["path_length"] < row["planned_length"]
    assert 0 < row["end_gap"] < env2.robot.cruise_floor
    assert row["ratio"] == pytest.approx(
        (row["path_length"] + row["end_gap"]) / env2_optimum.length
    )
    # env2's start faces away from A*'s first cell: the first turn is over the limit
    assert not row["drivable"] and row["turns_over_limit"] == 1
    assert (
        row["drive_problem"].startswith("step 1 at ") and "over the limit" in row["drive_problem"]
    )
    assert list(row) == list(H.ROW_COLUMNS)


def test_a_failed_run_has_no_measures():
    g = np.zeros((20, 30), np.uint8)
    g[:, 14:16] = 1
    g[9:11, 14:16] = 0  # a 2-cell gap: too narrow for a 3 x 3 robot's disc
    scn = make_scenario(g, (4, 10), (25, 10), Robot(length=3, width=3, max_speed=3))
    row = H.run_planner(scn, "astar")
    assert not row["success"] and "unreachable" in row["reason"]
    assert row["optimum_length"] is None and row["astar_length"] is None
    measures = ("path_length", "end_gap", "ratio", "n_steps", "min_clearance")
    assert all(row[k] is None for k in measures)


def test_kinematic_quality_matches_path_quality_on_a_baseline(env2):
    a = astar(env2.map.grid, env2.start, env2.goal, env2.robot.half_diagonal)
    steps = resample(a.path, env2.robot.max_speed)
    q = H.kinematic_quality(steps, env2.map.grid, env2.robot)
    ref = path_quality(steps, env2.map.grid, env2.robot)
    assert q["max_abs_dtheta_deg"] == pytest.approx(math.degrees(ref["max_abs_dtheta"]))
    assert q["mean_abs_dtheta_deg"] == pytest.approx(math.degrees(ref["mean_abs_dtheta"]))
    assert q["share_over_turn_limit"] == pytest.approx(ref["share_over_turn_limit"])
    assert q["share_over_turn_limit"] > 0  # A*'s 45-degree folds exceed the limit
    assert q["path_length"] == pytest.approx(ref["length"])
    # clearance on the finer polyline is never above the one at the step points
    assert q["min_clearance"] <= ref["min_clearance"] + 1e-12


def test_kinematic_quality_hand_case():
    robot = Robot(length=2, width=2, max_speed=2, max_acceleration=1)
    g = np.zeros((20, 20), np.uint8)
    # steps of length 2 going +y, then a 90-degree left turn (to +x), then straight
    pts = np.array([[5, 5], [5, 7], [5, 9], [7, 9], [9, 9]], float)
    q = H.kinematic_quality(pts, g, robot)
    assert q["max_abs_dtheta_deg"] == pytest.approx(90.0)
    assert q["mean_abs_dtheta_deg"] == pytest.approx(30.0)
    assert q["share_over_turn_limit"] == pytest.approx(1 / 3)  # limit at speed 2: 30 deg
    assert q["n_steps"] == 4 and q["path_length"] == pytest.approx(8.0)


def test_clearance_is_measured_between_the_steps():
    robot = Robot(length=2, width=2, max_speed=20, max_acceleration=20)
    g = np.zeros((20, 20), np.uint8)
    g[12, 10] = 1  # 1.5 from the middle of the one long step, far from its ends
    pts = np.array([[3.0, 10.0], [16.0, 10.0]])
    q = H.kinematic_quality(pts, g, robot)
    fine = resample(pts, H.CLEARANCE_SPACING)
    assert q["min_clearance"] == path_clearance(fine, g).min()
    slack = 2 * math.sqrt(0.5) + (math.sqrt(0.5) - 0.5)  # path_clearance's, at most
    assert 1.5 - slack <= q["min_clearance"] < 1.5
    assert path_quality(pts, g, robot)["min_clearance"] > 3  # at the two points only


def test_turn_tolerance_lets_a_turn_exactly_on_the_limit_pass():
    robot = Robot(length=2, width=2, max_speed=2, max_acceleration=1)
    limit = robot.turn_limit(2.0)
    # a turn of the limit plus half the tolerance: within the tolerance, over the bare limit
    a = limit + H.TURN_TOLERANCE / 2
    pts = np.array([[5, 5], [5, 7], [5 + 2 * math.sin(a), 7 + 2 * math.cos(a)]])
    g = np.zeros((20, 20), np.uint8)
    assert H.kinematic_quality(pts, g, robot)["share_over_turn_limit"] == 0.0
    assert path_quality(pts, g, robot)["share_over_turn_limit"] == 1.0


def test_compare_rows_and_tables(small):
    rows = H.compare([small], ["fuzzygk", "astar", "rrt"], seeds=3)
    assert rows.columns == list(H.ROW_COLUMNS)
    assert rows.height == 1 + 1 + 3
    assert rows["seed"].to_list() == [None, None, 0, 1, 2]
    agg = T.aggregate(rows)
    assert agg.columns == list(T.AGG_COLUMNS)
    assert agg["planner"].to_list() == ["fuzzygk", "astar", "rrt"]
    assert agg["runs"].to_list() == [1, 1, 3]
    # the success rate of each planner is its share of successful rows
    want = [rows.filter(planner=p)["success"].mean() for p in ["fuzzygk", "astar", "rrt"]]
    assert agg["success_rate"].to_list() == want
    assert want[:2] == [1.0, 1.0]
    rrt = rows.filter(pl.col("planner") == "rrt")
    assert agg.filter(pl.col("planner") == "rrt")["length_median"].item() == pytest.approx(
        float(np.median(rrt.filter(pl.col("success"))["path_length"].to_numpy()))
    )
    by = T.summary_by_planner(rows)
    assert by["planner"].to_list() == ["fuzzygk", "astar", "rrt"]


def test_tables_follow_the_registry_order(small):
    # asked in another order, the tables still list the planners as the registry does
    rows = H.compare([small], ["rrt", "astar"], seeds=1, warm_up=False)
    assert rows["planner"].to_list() == ["rrt", "astar"]
    assert T.aggregate(rows)["planner"].to_list() == ["astar", "rrt"]
    assert T.summary_by_planner(rows)["planner"].to_list() == ["astar", "rrt"]


def test_compare_checks_its_arguments(small):
    with pytest.raises(InputError, match="unknown planner 'dstar'"):
        H.compare([small], ["astar", "dstar"])
    with pytest.raises(InputError, match="seeds"):
        H.compare([small], ["astar"], seeds=0)
    with pytest.raises(InputError, match="rows lack columns"):
        T.aggregate(pl.DataFrame({"scenario": ["x"]}))
    assert H.compare([], ["astar"], warm_up=False).columns == list(H.ROW_COLUMNS)


def test_optimum_is_computed_when_not_given(small):
    row = H.run_planner(small, "astar")
    assert row["optimum_length"] == pytest.approx(footprint_optimum(small).length)


def _sloppy(scn, seed, options):
    """Claims every limit but turns 90 degrees at once in its first step."""
    x, y = scn.start
    a = scn.start_heading + math.pi / 2
    v = scn.robot.cruise_floor
    rows = [
        (x, y, scn.start_heading, scn.start_speed),
        (x + v * math.sin(a), y + v * math.cos(a), a, v),
    ]
    steps = Steps.from_array(rows)
    return R.Outcome(True, "found", 0.0, steps.points, steps)


def test_a_kinodynamic_planner_whose_steps_break_a_check_fails_the_run(monkeypatch, small):
    entry = R.Planner("sloppy", _sloppy, "breaks its turn limit", honours=R.KINEMATIC)
    monkeypatch.setattr(R, "PLANNERS", MappingProxyType({**R.PLANNERS, "sloppy": entry}))
    row = H.compare([small], ["sloppy"], seeds=1, warm_up=False).row(0, named=True)
    assert not row["success"] and row["kind"] == "kinodynamic"
    assert row["reason"].startswith("its steps break the exact checks: step 1 at ")
    assert "turn 90.0 deg over the limit" in row["reason"]
    assert row["drivable"] is False and row["turns_over_limit"] == 1
    assert row["ratio"] is None and row["path_length"] is None
    # a geometric planner with the same steps succeeds, its breaks measured
    entry = R.Planner("sloppy", _sloppy, "the same, claiming nothing", honours=R.Honours.NONE)
    monkeypatch.setattr(R, "PLANNERS", MappingProxyType({**R.PLANNERS, "sloppy": entry}))
    row = H.compare([small], ["sloppy"], seeds=1, warm_up=False).row(0, named=True)
    assert row["success"] and not row["drivable"] and row["share_over_turn_limit"] == 1.0


def test_step_measures_of_hand_made_steps():
    robot = Robot(length=2, width=2, max_speed=2, max_acceleration=1)
    g = np.zeros((20, 20), np.uint8)
    # +y at speeds 1, 2, 2, then 30 degrees left at speed 2 (the limit there is 30)
    a = math.radians(30)
    rows = [(5, 5, 0, 1), (5, 6, 0, 1), (5, 8, 0, 2), (5, 10, 0, 2)]
    rows.append((5 + 2 * math.sin(a), 10 + 2 * math.cos(a), a, 2))
    fp = FootprintOnGrid(g, robot.length, robot.width)
    m = H.step_measures(Steps.from_array(rows), g, robot, fp)
    assert m["n_steps"] == 4 and m["path_length"] == pytest.approx(7.0)
    assert m["max_abs_dtheta_deg"] == pytest.approx(30.0)
    assert m["mean_abs_dtheta_deg"] == pytest.approx(7.5)
    assert m["share_over_turn_limit"] == 0.0 and m["drivable"] and m["drive_problem"] is None
    assert 0 < m["min_clearance"] <= 5.0


def test_time_repeats_time_a_deterministic_planner_again_and_change_nothing_else(small):
    once = H.compare([small], ["astar", "prm"], seeds=1, warm_up=False)
    thrice = H.compare([small], ["astar", "prm"], seeds=1, warm_up=False, time_repeats=3)
    for a, b in zip(once.iter_rows(named=True), thrice.iter_rows(named=True)):
        assert _without_time(a) == _without_time(b)
    with pytest.raises(InputError, match="time_repeats"):
        H.compare([small], ["astar"], warm_up=False, time_repeats=0)
