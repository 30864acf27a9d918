"""fuzzygk.comparison.checker: a real plan keeps every limit; each limit broken on purpose in a copy
of its step table is found, at the step where it was broken."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fuzzygk.comparison.checker import LIMITS, step_violations, violation_counts
from fuzzygk.planner import plan
from tests.conftest import MAPS


@pytest.fixture(scope="module")
def env1():
    return plan(MAPS / "env1.yaml")


def with_columns(res, **cols):
    """The plan with some step-table columns replaced."""
    return replace(res, table=replace(res.table, **cols))


def limits_at(violations) -> list[tuple[int, str]]:
    return [(v.step, v.limit) for v in violations]


def test_a_real_plan_keeps_every_limit(env1, small):
    assert step_violations(env1) == []
    assert step_violations(plan(small)) == []
    assert violation_counts([]) == dict.fromkeys(LIMITS, 0)


def test_speed_over_the_maximum_is_found(env1):
    speed = env1.table.speed.copy()
    full = speed == env1.scenario.robot.max_speed
    k = int(np.argmax(full[1:] & full[:-1])) + 1  # a step at full speed after one at full speed
    speed[k] += 0.5  # the pose no longer follows the speed either
    found = limits_at(step_violations(with_columns(env1, speed=speed)))
    assert found == [(k + 1, "speed"), (k + 1, "model")]


def test_a_change_of_speed_over_the_acceleration_limit_is_found(env1):
    speed = env1.table.speed.copy()
    assert speed[:2].tolist() == [4.0, 7.0]  # Table 1: 4, 7, 10 at max acceleration 3
    speed[1] += 0.5
    found = limits_at(step_violations(with_columns(env1, speed=speed)))
    assert found == [(2, "acceleration"), (2, "model")]


def test_a_turn_over_the_limit_at_the_new_speed_is_found(env1):
    t, robot = env1.table, env1.scenario.robot
    k = 10
    turn = t.turn.copy()
    turn[k] = robot.turn_limit(t.speed[k]) + math.radians(1)
    angle = t.angle.copy()
    angle[k] = t.angle[k - 1] + turn[k]  # the heading follows the turn: only the turn is wrong
    x, y = t.x.copy(), t.y.copy()
    x[k] = x[k - 1] + t.speed[k] * math.sin(angle[k])
    y[k] = y[k - 1] + t.speed[k] * math.cos(angle[k])
    bad = with_columns(env1, turn=turn, angle=angle, x=x, y=y)
    assert (k + 1, "turn") in limits_at(step_violations(bad))


def test_a_jump_off_the_kinematic_model_is_found(env1):
    x = env1.table.x.copy()
    x[20] += 0.01
    found = limits_at(step_violations(with_columns(env1, x=x)))
    assert (21, "model") in found and (22, "model") in found


def test_a_step_through_an_obstacle_is_found(env1):
    t, grid = env1.table, env1.scenario.map.grid
    ys, xs = np.nonzero(grid)
    # move the robot onto an obstacle cell, heading and speed consistent with the jump
    k = 3
    x, y, angle, speed = t.x.copy(), t.y.copy(), t.angle.copy(), t.speed.copy()
    x[k], y[k] = float(xs[len(xs) // 2]), float(ys[len(ys) // 2])
    found = step_violations(with_columns(env1, x=x, y=y, angle=angle, speed=speed))
    assert (k + 1, "footprint") in limits_at(found)
    assert violation_counts(found)["footprint"] >= 1
    assert str(found[0]).startswith(f"step {found[0].step}: ")


def test_a_stop_is_a_speed_violation_only_for_a_robot_that_cannot_turn_in_place(env1):
    t = env1.table
    k = 5
    speed, x, y = t.speed.copy(), t.x.copy(), t.y.copy()
    speed[k], x[k], y[k] = 0.0, x[k - 1], y[k - 1]  # a stop where it stood
    stopped = with_columns(env1, speed=speed, x=x, y=y)
    assert (k + 1, "speed") not in limits_at(step_violations(stopped))
    car = replace(env1.scenario.robot, turn_in_place=False)
    as_car = replace(stopped, scenario=replace(env1.scenario, robot=car))
    assert (k + 1, "speed") in limits_at(step_violations(as_car))
