"""The step of the robot: the speed law, the stop check, turning on the spot, the governor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.motion import StepOptions, StopCheck, choose_step, speed_law, spot_turn
from fuzzygk.robot import Robot
from tests import naive_motion

ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5, max_rotation=math.radians(60))
#: 12 governor turns, 0.5 rad a step on the spot, no corner cap, not settling.
OPTIONS = StepOptions(governor_turns=12, spot_rate=0.5, speed_cap=1e9, settling=False)
CAR = Robot(
    length=4,
    width=4,
    max_speed=4,
    max_acceleration=1.5,
    max_rotation=math.radians(60),
    turn_in_place=False,
)


def walled(h=60, w=60):
    g = np.zeros((h, w), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    return g


def stop_check(grid, robot=ROBOT):
    fp = FootprintOnGrid(grid, robot.length, robot.width, clearance=clearance_map(grid))
    return StopCheck(fp, robot)


# -- the speed law -------------------------------------------------------------------------
def test_speed_law_brakes_to_a_stop_only_for_a_robot_that_turns_in_place():
    # free distance 1.5 ahead: brake ceiling sqrt(2 * 1.5 * 0.5) = 1.22 < floor 1.5;
    # from speed 1.5 the deceleration allows 0
    law = speed_law(ROBOT, 1.5, 0.0, 1.5, 100.0)
    assert law.speed == pytest.approx(math.sqrt(1.5))
    assert law.bound == "braking"
    assert speed_law(ROBOT, 1.5, 0.0, 1.0, 100.0) == (0.0, 0.0, "stop")
    # the car-like robot keeps the cruise floor
    car = speed_law(CAR, 1.5, 0.0, 1.0, 100.0)
    assert (car.speed, car.target, car.bound) == (1.5, 0.0, "cruise_floor")


def test_speed_law_terms_and_the_acceleration_limit_name_the_bound():
    free = 1e9
    assert speed_law(ROBOT, 4.0, 0.0, free, 1e9) == (4.0, 4.0, "max_speed")
    assert speed_law(ROBOT, 0.0, 0.0, free, 1e9).bound == "acceleration"  # 0 -> 1.5
    # turn of half max_rotation: v_turn = 4 (1 - 0.5) / 0.5 = 4; of 0.75: 2
    assert speed_law(ROBOT, 4.0, 0.75 * ROBOT.max_rotation, free, 1e9) == (2.5, 2.0, "deceleration")
    # goal: sqrt(1.5^2 + 2 * 1.5 * 1) = 2.29 from speed 2.5
    law = speed_law(ROBOT, 2.5, 0.0, free, 1.0)
    assert (law.speed, law.bound) == (pytest.approx(math.sqrt(2.25 + 3.0)), "goal")
    assert speed_law(ROBOT, 4.0, 0.0, free, 1e9, cap=3.0) == (3.0, 3.0, "corner")
    # a corner cap below the floor lets the robot slow to a stop (from 1.5: to 0.5)
    assert speed_law(ROBOT, 1.5, 0.0, free, 1e9, cap=0.5) == (0.5, 0.5, "corner")


# -- turning on the spot -------------------------------------------------------------------
def test_spot_turn_only_when_the_deviation_exceeds_what_driving_off_can_correct():
    lim = ROBOT.turn_limit(ROBOT.cruise_floor)  # 60 deg * (1 - 0.5 * 1.5 / 4) = 48.75 deg
    assert math.degrees(lim) == pytest.approx(48.75)
    assert spot_turn(ROBOT, 0.99 * lim, 0.5) is None
    assert spot_turn(ROBOT, 2.0, 0.5) == 0.5
    assert spot_turn(ROBOT, -2.0, 0.5) == -0.5
    assert spot_turn(ROBOT, 0.9, 1.0) == 0.9  # no farther than the deviation
    assert spot_turn(CAR, 2.0, 0.5) is None


def test_a_robot_at_rest_facing_away_turns_on_the_spot_toward_its_target():
    stop = stop_check(walled())
    c = choose_step(stop, ROBOT, (30.0, 30.0, 0.0, 0.0), 0.3, 2.5, 50.0, 100.0, OPTIONS)
    assert (c.speed, c.turn, c.governor, c.speed_bound) == (0.0, 0.5, "turn on the spot", "spot")
    assert (c.x, c.y, c.heading) == (30.0, 30.0, 0.5)


def test_a_robot_at_rest_whose_turn_on_the_spot_collides_drives_off_instead():
    # 5 cells wide corridor: the 4 x 4 robot's disc (radius 2.83) does not fit, it cannot
    # turn on the spot; heading along the corridor, the target behind it
    g = np.ones((40, 60), np.uint8)
    g[18:23, 1:59] = 0
    stop = stop_check(g)
    c = choose_step(stop, ROBOT, (30.0, 20.0, math.pi / 2, 0.0), 0.0, 3.0, 50.0, 100.0, OPTIONS)
    assert c.speed > 0 and c.governor.startswith("governor: turn on the spot collided")


# -- the stop check ------------------------------------------------------------------------
def test_stop_check_levels_by_hand():
    g = walled()
    stop = stop_check(g)
    # open space: it can stop and turn on the spot
    assert stop.level(30.0, 30.0, 0.0, 4.0, 0.0) == 2
    # heading +y toward the wall at row 59 (its cells start at 58.5); the front edge is at
    # y + 2: braking from 4 covers 2.5 + 1.0 = 3.5 cells
    assert stop.level(30.0, 52.9, 0.0, 4.0, 0.0) == 2  # front 54.9 + 3.5 = 58.4 < 58.5
    assert stop.level(30.0, 53.1, 0.0, 4.0, 0.0) == 2  # a turn at the limit still misses it
    assert stop.level(30.0, 55.5, 0.0, 4.0, 0.0) == 0  # 2.5 short of the wall: no way
    # standing nose to a wall in a narrow pocket: it can stop but not get going again
    p = np.ones((20, 20), np.uint8)
    p[1:5, 1:19] = 0  # a room at the top
    p[5:15, 8:13] = 0  # and a pocket off it, 5 wide, closed at row 15
    sp = stop_check(p)
    assert sp.level(10.0, 12.4, 0.0, 0.0, 0.0) == 1
    assert sp.level(10.0, 8.0, math.pi, 0.0, 0.0) == 2  # facing out: it drives off


def test_stop_check_of_a_car_is_the_one_step_look_ahead():
    g = walled()
    stop = stop_check(g, CAR)
    assert stop.level(30.0, 30.0, 0.0, 4.0, 0.0) == 2
    assert stop.level(30.0, 55.0, 0.0, 4.0, 0.0) == 0


@st.composite
def pose_on_random_map(draw):
    seed = draw(st.integers(0, 10_000))
    rng = np.random.default_rng(seed)
    g = (rng.random((30, 30)) < draw(st.floats(0.02, 0.12))).astype(np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    x = draw(st.floats(3.0, 26.0))
    y = draw(st.floats(3.0, 26.0))
    a = draw(st.floats(-math.pi, math.pi))
    v = draw(st.sampled_from([0.0, 0.4, 1.5, 2.2, 3.0, 4.0]))
    turn = draw(st.floats(-1.0, 1.0))
    return g, x, y, a, v, turn


@settings(max_examples=60, deadline=None)
@given(pose_on_random_map())
def test_stop_check_kernel_matches_the_plain_reference(case):
    g, x, y, a, v, turn = case
    c = clearance_map(g)
    stop = stop_check(g)
    assert stop.level(x, y, a, v, turn) == naive_motion.brake_level(g, c, ROBOT, x, y, a, v, turn)


# -- keeping the guide in sight ------------------------------------------------------------
def test_a_safe_fuzzy_step_that_loses_the_guide_is_replaced_by_one_that_keeps_it():
    # open space, heading +x at speed 2; the fuzzy controller turns by +0.3 rad (toward -y).
    # Say the guide is seen only from y > 30: the governor's nearest safe step that keeps
    # it turns the other way, and says why
    stop = stop_check(walled())
    pose = (30.0, 30.0, math.pi / 2, 2.0)
    args = (stop, ROBOT, pose, 0.3, 0.0, 50.0, 100.0, OPTIONS)
    fuzzy = choose_step(*args)
    assert fuzzy.governor == "" and fuzzy.turn == 0.3 and fuzzy.y < 30.0
    kept = choose_step(*args, lambda x, y: y > 30.0)
    assert kept.governor == "governor: fuzzy step lost sight of the guide"
    assert kept.y > 30.0 and kept.turn < 0.0
    assert abs(kept.turn) <= ROBOT.turn_limit(kept.speed) + 1e-12
    assert abs(kept.speed - 2.0) <= ROBOT.max_acceleration + 1e-12
    assert stop.level(kept.x, kept.y, kept.heading, kept.speed, kept.turn) == 2
    # when no safe step keeps the guide in sight, the fuzzy step stands
    assert choose_step(*args, lambda x, y: False) == fuzzy
    # and a fuzzy step that keeps it is taken as it is
    assert choose_step(*args, lambda x, y: True) == fuzzy
