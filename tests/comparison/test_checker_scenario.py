"""fuzzygk.comparison.checker.scenario_findings: the scenario's safety margin and goal pose,
checked step by step on hand-made step tables (gaps computed by hand) and on real plans."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from fuzzygk.comparison.checker import (
    CHECKS,
    Finding,
    finding_counts,
    scenario_findings,
    step_violations,
)
from fuzzygk.planner import plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.steplog import StepTable

#: A 40 x 40 map with a wall in column 20: the cells' squares start at x = 19.5.
WALL_X = 19.5
ROBOT = Robot(length=4, width=2, max_speed=4, max_acceleration=2, goal_radius=3)


def wall_scenario(**kw):
    g = np.zeros((40, 40), np.uint8)
    g[:, 20] = 1
    return make_scenario(g, (10.0, 5.0), (10.0, 35.0), ROBOT, start_heading=0.0, **kw)


def table(xs, ys, angles):
    """A step table of these poses (the other columns filled, not read by the checks)."""
    n = len(xs)
    z = np.zeros(n)
    return StepTable(
        step=np.arange(1, n + 1),
        x=np.asarray(xs, dtype=np.float64),
        y=np.asarray(ys, dtype=np.float64),
        angle=np.asarray(angles, dtype=np.float64),
        speed=z,
        price=z,
        turn=z,
        target_x=z,
        target_y=z,
        mode=np.array(["start"] + ["blend"] * (n - 1)),
        guide_index=np.zeros(n, dtype=np.int64),
        clearance=z,
        fallback=np.array([""] * n),
    )


def result(scn, t, success=True):
    return SimpleNamespace(scenario=scn, table=t, success=success)


def along_the_wall(gaps):
    """Heading 0 (along +y), the width (2) across x: the right side is ``gap`` from the wall."""
    xs = [WALL_X - 1.0 - g for g in gaps]
    ys = [5.0 + 3.0 * k for k in range(len(gaps))]
    return table(xs, ys, [0.0] * len(gaps))


def test_steps_closer_than_the_margin_are_found_with_their_gap():
    scn = wall_scenario(clearance=0.5)
    t = along_the_wall([2.0, 1.0, 0.4, 0.5, 0.2, 1.5])
    found = scenario_findings(result(scn, t, success=False))
    assert [(f.step, f.check) for f in found] == [(3, "clearance"), (5, "clearance")]
    assert [f.value for f in found] == pytest.approx([0.4, 0.2], abs=1e-12)
    assert all(f.bound == 0.5 for f in found)
    assert str(found[0]) == "step 3: clearance 0.4 < 0.5"
    assert finding_counts(found) == {"clearance": 2, "goal_region": 0, "goal_heading": 0}


def test_the_gap_is_measured_from_the_pose_not_read_from_the_table():
    scn = wall_scenario(clearance=0.5)
    t = along_the_wall([2.0, 0.3])
    t = replace(t, clearance=np.array([9.0, 9.0]))  # a table that claims room
    assert [(f.step, f.check) for f in scenario_findings(result(scn, t, False))] == [
        (2, "clearance")
    ]


def test_a_rotated_footprint_is_measured_at_its_corner():
    scn = wall_scenario(clearance=0.5)
    a = math.radians(30)
    # the rotated 4 x 2 rectangle's half extent along x: 2 sin a + 1 cos a
    ex = 2.0 * math.sin(a) + 1.0 * math.cos(a)
    t = table([5.0, WALL_X - ex - 0.45, WALL_X - ex - 0.55], [5.0, 10.0, 15.0], [0.0, a, a])
    found = scenario_findings(result(scn, t, False))
    assert [(f.step, f.check) for f in found] == [(2, "clearance")]
    assert found[0].value == pytest.approx(0.45, abs=1e-12)


def test_no_margin_asks_nothing_a_collision_is_the_footprint_limit():
    scn = wall_scenario()  # clearance 0
    t = along_the_wall([2.0, 0.0, -0.5])  # touching, then over the wall
    assert scenario_findings(result(scn, t, False)) == []


def test_the_start_pose_is_not_judged():
    # a scenario whose start the margin does not fit (a loaded scenario refuses it)
    scn = replace(wall_scenario(), clearance=3.0)
    t = along_the_wall([0.2, 3.5])  # the start as the scenario gives it
    assert scenario_findings(result(scn, t, False)) == []


def ending_at(x, y, heading):
    return table([10.0, x], [5.0, y], [0.0, heading])


def test_a_successful_plan_ends_at_the_goal_heading_within_the_tolerance():
    h = math.pi / 2
    scn = wall_scenario(goal_heading=h, goal_heading_tolerance=0.25)
    assert scenario_findings(result(scn, ending_at(10.5, 34.0, h + 0.2))) == []
    found = scenario_findings(result(scn, ending_at(10.5, 34.0, h - 0.3)))
    assert [(f.step, f.check) for f in found] == [(2, "goal_heading")]
    assert found[0].value == pytest.approx(0.3) and found[0].bound == 0.25
    # a failed plan is not asked to be at the goal
    assert scenario_findings(result(scn, ending_at(10.5, 34.0, h - 0.3), success=False)) == []


def test_the_heading_difference_is_wrapped():
    scn = wall_scenario(goal_heading=math.pi - 0.05, goal_heading_tolerance=0.25)
    assert scenario_findings(result(scn, ending_at(10.0, 35.0, -math.pi + 0.05))) == []
    assert scenario_findings(result(scn, ending_at(10.0, 35.0, math.pi - 0.05 + 2 * math.pi))) == []
    found = scenario_findings(result(scn, ending_at(10.0, 35.0, -math.pi + 0.3)))
    assert [f.check for f in found] == ["goal_heading"]
    assert found[0].value == pytest.approx(0.35)


def test_a_successful_plan_ends_in_the_goal_region():
    scn = wall_scenario(goal_heading=0.0)
    found = scenario_findings(result(scn, ending_at(10.0, 31.0, 0.0)))  # 4 from the goal
    assert [(f.check, f.value, f.bound) for f in found] == [("goal_region", 4.0, 3.0)]
    # without a goal heading the region is still checked; the heading is not
    scn = wall_scenario()
    assert [f.check for f in scenario_findings(result(scn, ending_at(10.0, 31.0, 2.0)))] == [
        "goal_region"
    ]
    assert scenario_findings(result(scn, ending_at(10.0, 33.0, 2.0))) == []


def test_findings_are_in_step_then_check_order():
    scn = wall_scenario(clearance=0.5, goal_heading=0.0)
    xs = [10.0, WALL_X - 1.0 - 0.1, 10.0, WALL_X - 1.0 - 0.2]
    t = table(xs, [5.0, 10.0, 20.0, 31.0], [0.0, 0.0, 0.0, 1.0])
    found = scenario_findings(result(scn, t))
    assert [(f.step, f.check) for f in found] == [
        (2, "clearance"),
        (4, "clearance"),
        (4, "goal_region"),
        (4, "goal_heading"),
    ]
    assert isinstance(found[0], Finding) and set(finding_counts(found)) == set(CHECKS)


def test_a_real_plan_keeps_its_goal_pose_and_margin():
    """A real plan of a scenario that asks for a margin and a goal heading: what it reports
    as its min clearance is what the checker measures."""
    scn = wall_scenario(clearance=0.5, goal_heading=math.pi / 2, goal_heading_tolerance=0.25)
    res = plan(scn)
    assert res.success, res.reason
    assert step_violations(res) == []
    assert scenario_findings(res) == []
    assert res.summary.min_clearance >= 0.5 - 1e-9
