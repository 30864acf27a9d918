"""The one yardstick of Table 2 (fuzzygk.comparison.baselines.drive): the exact checks of a step
table
and the driving of a polyline at the robot's speeds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fuzzygk.comparison.baselines.drive import Steps, check_steps, drive_path
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.planner import plan
from fuzzygk.robot import Robot
from tests.conftest import MAPS

ROBOT = Robot(length=2, width=2, max_speed=3, max_acceleration=1)


def _open(h=40, w=60):
    return FootprintOnGrid(np.zeros((h, w), np.uint8), ROBOT.length, ROBOT.width)


def _straight_steps(speeds, x0=5.0, y0=5.0, heading=0.0):
    """Steps along a constant heading (row 0 at speed speeds[0])."""
    rows, x, y = [(x0, y0, heading, speeds[0])], x0, y0
    for v in speeds[1:]:
        x, y = x + v * math.sin(heading), y + v * math.cos(heading)
        rows.append((x, y, heading, v))
    return Steps.from_array(rows)


def test_steps_columns_turn_price_and_rows():
    s = Steps.from_array([[0, 0, 0, 1], [0, 1, 0, 1], [1, 1, math.pi / 2, 1], [1, 3, 0.0, 2]])
    assert len(s) == 4 and s.length == 4.0
    assert s.price.tolist() == [0, 1, 2, 4]
    assert s.turn == pytest.approx([0, 0, math.pi / 2, -math.pi / 2])
    assert np.array_equal(s.as_array()[:, :2], s.points)
    assert not s.x.flags.writeable
    with pytest.raises(InputError, match="has 2 rows, not 3"):
        Steps([0, 1, 2], [0, 1, 2], [0, 0, 0], [1, 1])


def test_check_steps_passes_steps_within_every_limit():
    c = check_steps(_straight_steps([1, 2, 3, 3, 2]), ROBOT, _open())
    assert c.ok and c.first == "" and c.n_steps == 4
    assert (c.speed, c.acceleration, c.turn, c.model, c.footprint) == (0, 0, 0, 0, 0)


def test_check_steps_counts_each_broken_limit_and_names_the_first():
    fp = _open()
    c = check_steps(_straight_steps([3, 3.5, 3.5]), ROBOT, fp)  # over max_speed twice
    assert (c.speed, c.acceleration) == (2, 0) and not c.ok
    assert c.first.startswith("step 1 at (5.0, 8.5): speed 3.500 outside [0, 3]")
    c = check_steps(_straight_steps([1, 2.5]), ROBOT, fp)
    assert c.acceleration == 1 and "speed change 1.500 > 1" in c.first
    # a robot that turns in place may stop; one that cannot (a car) may not
    assert check_steps(_straight_steps([1, 0]), ROBOT, fp).ok
    car = dataclasses.replace(ROBOT, turn_in_place=False)
    c = check_steps(_straight_steps([1, 0]), car, fp)
    assert c.speed == 1 and "speed 0.000 outside (0, 3]" in c.first
    # a 50 degree turn at speed 3: the limit there is 30 degrees (60 at speed 0)
    a = math.radians(50)
    rows = [(5, 5, 0, 3), (5, 8, 0, 3), (5 + 3 * math.sin(a), 8 + 3 * math.cos(a), a, 3)]
    c = check_steps(Steps.from_array(rows), ROBOT, fp)
    assert c.turn == 1 and c.first.endswith("turn 50.0 deg over the limit 30.0 deg at speed 3.00")
    # a position that is not the previous one plus the speed along the heading
    c = check_steps(Steps.from_array([(5, 5, 0, 1), (5, 7, 0, 1)]), ROBOT, fp)
    assert c.model == 1 and "off the step model by 1" in c.first


def test_check_steps_finds_a_swept_footprint_collision():
    g = np.zeros((40, 60), np.uint8)
    g[12, 4:7] = 1  # across the straight line x = 5, between y = 10.5 and y = 14
    fp = FootprintOnGrid(g, ROBOT.length, ROBOT.width)
    c = check_steps(_straight_steps([1, 2, 3, 3, 3]), ROBOT, fp)
    assert c.footprint >= 1 and "swept footprint touches an obstacle" in c.first


def test_fuzzygk_steps_pass_the_checks():
    res = plan(MAPS / "env1.yaml")
    t, scn = res.table, res.scenario
    fp = FootprintOnGrid(scn.map.grid, scn.robot.length, scn.robot.width)
    c = check_steps(Steps(t.x, t.y, t.angle, t.speed), scn.robot, fp)
    assert c.ok and c.n_steps == len(t) - 1


def test_drive_a_straight_line_accelerates_to_top_speed_and_brakes_to_the_floor():
    s = drive_path([[5, 5], [5, 35]], ROBOT, start_heading=0.0, start_speed=1.0)
    c = check_steps(s, ROBOT, _open())
    assert c.ok
    assert np.allclose(s.x, 5.0) and np.all(np.diff(s.y) > 0)
    assert s.speed[:4].tolist() == pytest.approx([1, 2, 3, 3])
    assert s.speed[-1] < 1.5 and np.all(np.diff(s.speed[-4:]) < 0)  # brakes for the end
    assert 35 - s.y[-1] < ROBOT.cruise_floor  # stops less than a slowest step short


def test_drive_slows_for_a_right_angle_and_keeps_the_turn_limit():
    path = [[5, 5], [5, 25], [35, 25]]  # +y, then a 90 degree turn to +x
    s = drive_path(path, ROBOT, start_heading=0.0, start_speed=1.0)
    c = check_steps(s, ROBOT, _open())
    assert c.ok, c.first  # two chords split the fold: each within the limit at speed 1
    near = np.hypot(s.x - 5, s.y - 25) < 3
    assert s.speed[near].max() < ROBOT.max_speed
    assert np.abs(s.turn).max() > math.radians(30)  # a real turn, taken slowly
    # every step ends on the polyline
    on_first = np.isclose(s.x, 5) & (s.y <= 25 + 1e-9)
    on_second = np.isclose(s.y, 25) & (s.x >= 5 - 1e-9)
    assert np.all(on_first | on_second)


def test_a_fold_too_sharp_for_the_limit_is_driven_and_reported():
    path = [[5, 5], [5, 25], [6, 5]]  # almost a U-turn in place
    s = drive_path(path, ROBOT, start_heading=0.0, start_speed=1.0)
    c = check_steps(s, ROBOT, _open())
    assert c.turn >= 1 and not c.ok and "over the limit" in c.first
    assert (c.speed, c.acceleration, c.model) == (0, 0, 0)  # those it always keeps


def test_the_start_heading_counts():
    s = drive_path([[5, 5], [5, 35]], ROBOT, start_heading=math.pi, start_speed=1.0)
    c = check_steps(s, ROBOT, _open())
    assert c.turn == 1 and c.first.startswith("step 1 ")  # it faces the other way


def test_drive_rejects_a_bad_path():
    with pytest.raises(InputError, match="finite"):
        drive_path([[0, 0], [np.nan, 1]], ROBOT, 0.0, 1.0)
    one = drive_path([[3, 4]], ROBOT, 0.5, 1.0)
    assert len(one) == 1 and one.angle[0] == 0.5
