"""The one-call step check (StopCheck.step_level, the kernel _motion_kernels.step_level):
-1 for a step whose sweep collides, else the stop check's level after it, as the plain
references give them (tests/naive_motion.py)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.motion import StopCheck
from fuzzygk.robot import Robot
from tests import naive_motion

ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5, max_rotation=math.radians(60))
CAR = Robot(
    length=4,
    width=4,
    max_speed=4,
    max_acceleration=1.5,
    max_rotation=math.radians(60),
    turn_in_place=False,
)


@st.composite
def step_on_random_map(draw):
    rng = np.random.default_rng(draw(st.integers(0, 10_000)))
    g = (rng.random((30, 30)) < draw(st.floats(0.02, 0.15))).astype(np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    x, y = draw(st.floats(3.0, 26.0)), draw(st.floats(3.0, 26.0))
    a = draw(st.floats(-math.pi, math.pi))
    v = draw(st.sampled_from([0.0, 0.4, 1.5, 2.2, 3.0, 4.0]))
    turn = draw(st.floats(-1.0, 1.0))
    return g, x, y, a, v, turn


def expected(g, c, robot, x, y, a, v, turn):
    if not naive_motion.clear(g, robot, x, y, a, turn, v):
        return -1
    a1 = a + turn
    x1, y1 = x + v * math.sin(a1), y + v * math.cos(a1)
    return naive_motion.brake_level(g, c, robot, x1, y1, a1, v, turn)


@settings(max_examples=80, deadline=None)
@given(step_on_random_map())
def test_step_level_is_the_sweep_then_the_stop_check(case):
    g, x, y, a, v, turn = case
    c = clearance_map(g)
    stop = StopCheck(FootprintOnGrid(g, ROBOT.length, ROBOT.width, clearance=c), ROBOT)
    a1 = a + turn
    x1, y1 = x + v * math.sin(a1), y + v * math.cos(a1)
    got = stop.step_level(x, y, a, x1, y1, a1, v, turn)
    assert got == expected(g, c, ROBOT, x, y, a, v, turn)
    assert got == (-1 if stop.footprint.step_collides(x, y, a, x1, y1, a1) else stop.level(
        x1, y1, a1, v, turn
    ))  # fmt: skip


def test_step_level_by_hand_and_for_a_car():
    g = np.zeros((30, 30), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[20:, :] = 1  # a wall ahead (heading 0 points along +y)
    c = clearance_map(g)
    for robot in (ROBOT, CAR):
        stop = StopCheck(FootprintOnGrid(g, 4, 4, clearance=c), robot)
        # into the wall: the sweep collides
        assert stop.step_level(15.0, 15.0, 0.0, 15.0, 19.0, 0.0, 4.0, 0.0) == -1
        # away from it, in the open: it can stop and go on
        assert stop.step_level(15.0, 10.0, math.pi, 15.0, 6.0, math.pi, 4.0, 0.0) == 2
        assert stop.step_level(15.0, 10.0, math.pi, 15.0, 6.0, math.pi, 4.0, 0.0) == (
            stop.level(15.0, 6.0, math.pi, 4.0, 0.0)
        )
