"""A stopped robot never alternates between two decisions: the mechanisms that commit.

Each mechanism has a hand-made case, and the real ROS maps the cases that stalled before
them: a TurtleBot3-class robot (a step under one cell) and a long, slow one.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import _motion_kernels as mk
from fuzzygk.clearance import clearance_map
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.maps import load_map
from fuzzygk.motion import Escape, StepOptions, StopCheck, choose_step
from fuzzygk.params import PlannerParams
from fuzzygk.planner import _Progress, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.units import preset, si_robot_fields
from tests import naive_motion

ROS_MAPS = Path(__file__).resolve().parents[2] / "data" / "ros-maps"
DEG = math.radians


def si_robot(length, width, speed, acceleration, rate, resolution=0.05, period=0.1):
    """A robot in metres, m/s, m/s^2 and rad/s on a map of ``resolution`` m a cell."""
    return Robot(
        length=length / resolution,
        width=width / resolution,
        max_speed=speed * period / resolution,
        max_acceleration=acceleration * period * period / resolution,
        max_rotation=rate * period,
        goal_radius=0.25 / resolution,
    )


#: 0.3 m square, 0.26 m/s, 1 m/s^2, 1.82 rad/s on a 5 cm map: 0.52 cells, 10.4 deg a step.
TB3 = si_robot(0.3, 0.3, 0.26, 1.0, 1.82)
#: The TurtleBot3 waffle preset (0.281 x 0.306 m, 0.26 m/s, 1.82 rad/s) on a 5 cm map.
WAFFLE = Robot(**si_robot_fields(preset("turtlebot3-waffle"), 0.05))
#: 0.6 x 0.3 m, 0.1 m/s, 0.5 m/s^2, 0.87 rad/s: 0.2 cells and 5 deg a step.
LONG = si_robot(0.6, 0.3, 0.1, 0.5, 0.87)


def stop_check(grid, robot):
    fp = FootprintOnGrid(grid, robot.length, robot.width, clearance=clearance_map(grid))
    return StopCheck(fp, robot)


def _options(robot, escape=None):
    rate = PlannerParams().spot_turn_share * robot.max_rotation
    return StepOptions(12, rate, math.inf, False, escape)


def _spot_flips(table) -> int:
    """Times a robot turning on the spot (a step from rest to rest) turned one way right
    after a spot turn the other way."""
    v = np.asarray(table.speed)
    spot = np.zeros(len(v), bool)
    spot[1:] = (v[1:] == 0.0) & (v[:-1] == 0.0)
    turns = np.where(spot, np.sign(np.round(table.turn, 9)), 0.0)
    return int(np.sum((turns[1:] * turns[:-1] < 0) & spot[1:] & spot[:-1]))


def test_at_rest_the_fuzzy_turn_is_no_step_of_its_own():
    """At rest with the speed law braking (an obstacle 0.5 cells ahead), a small fuzzy turn
    (0.02 rad, under the spot-turn threshold) is not taken on the spot: the step moves the
    robot, or turns it as a committed escape, never a fuzzy turn at speed 0."""
    g = np.zeros((60, 60), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[38:42, 29:32] = 1  # a post straight ahead (down the rows), 0.5 cells from the front
    robot = TB3
    stop = stop_check(g, robot)
    pose = (30.0, 34.0, 0.0, 0.0)
    escape = Escape(stop, robot, 0.5 * robot.max_rotation)
    step = choose_step(stop, robot, pose, 0.02, 0.0, 0.5, 100.0, _options(robot, escape))
    assert step is not None
    assert step.speed > 0.0 or step.speed_bound in ("spot", "escape")
    assert not (step.speed == 0.0 and step.governor == "")


def test_the_escape_holds_one_heading_and_then_drives_a_body_length():
    """A robot at rest with a wall across its path, the target straight ahead beyond it:
    the escape turns one way only, step after step, to the heading nearest the target from
    which a body length ahead is clear, then drives straight ahead that far."""
    g = np.zeros((60, 60), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[36:40, 10:50] = 1  # the wall, a cell in front of a 4-cell robot facing +y
    robot = Robot(length=4, width=4, max_speed=0.5, max_acceleration=0.2, max_rotation=DEG(10))
    stop = stop_check(g, robot)
    esc = Escape(stop, robot, DEG(5))
    pose = (30.0, 32.5, 0.0, 0.0)
    assert esc.start(pose, 0.0)
    # nearest the target (deviation 0) with 4 cells clear ahead, on the escape's 2.5 deg
    # grid: 82.5 deg to one side (4 cells at 82.5 deg run 0.52 cells toward the wall, 1 away)
    h = esc.heading
    assert abs(h) == pytest.approx(DEG(82.5))
    fp = stop.footprint
    assert not fp.step_collides(*pose[:2], h, 30 + 4 * math.sin(h), 32.5 + 4 * math.cos(h), h)
    nearer = h - math.copysign(DEG(2.5), h)
    x4, y4 = 30 + 4 * math.sin(nearer), 32.5 + 4 * math.cos(nearer)
    assert fp.step_collides(*pose[:2], nearer, x4, y4, nearer)
    assert esc.left == pytest.approx(robot.length)
    law = type("Law", (), {"target": 0.0})()
    turns, speeds = [], []
    x, y, a, v = pose
    for _ in range(60):
        step = esc.step((x, y, a, v), law)
        if step is None:
            break
        turns.append(step.turn)
        speeds.append(step.speed)
        x, y, a, v = step.x, step.y, step.heading, step.speed
    spot = [t for t, s in zip(turns, speeds) if s == 0.0]
    # 82.5 deg at 5 a step: 17 turns, all one way
    assert len(spot) == 17 and len({math.copysign(1, t) for t in spot}) == 1
    assert sum(spot) == pytest.approx(h)
    drive = speeds[len(spot) :]
    assert sum(drive) == pytest.approx(robot.length) and all(t == 0.0 for t in turns[17:])
    assert all(abs(b - c) <= robot.max_acceleration + 1e-12 for b, c in zip([0.0, *drive], drive))
    assert not esc.active


def test_the_escape_lets_go_when_its_turn_would_collide():
    g = np.zeros((40, 40), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    robot = Robot(length=4, width=4, max_speed=0.5, max_acceleration=0.2, max_rotation=DEG(10))
    stop = stop_check(g, robot)
    esc = Escape(stop, robot, DEG(5))
    esc.heading, esc.left = DEG(90), 4.0
    g2 = g.copy()
    g2[18:23, 22:24] = 1  # a block beside the robot: turning left sweeps into it
    esc.stop = stop_check(g2, robot)
    law = type("Law", (), {"target": 0.0})()
    assert esc.step((20.0, 20.0, 0.0, 0.0), law) is None and not esc.active


def test_getting_going_again_needs_room_not_one_crawl_step():
    """A 4-cell robot that crawls 0.1 cells a step, stopped 0.6 cells from a wall ahead and
    boxed in at the sides: one crawl step is clear, but that is no room to move off (the
    test asks for half the robot's length, at least a cell): the kernel and the plain
    reference both say it cannot get going; 2.5 cells from the wall it can."""
    g = np.zeros((40, 40), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[24:, 17] = g[24:, 23] = 1  # a slot 5 cells wide, the robot in it facing +y
    g[33, 17:24] = 1  # its end
    robot = Robot(length=4, width=4, max_speed=0.1, max_acceleration=0.1, max_rotation=DEG(5))
    stop = stop_check(g, robot)
    limits, sweep = stop.limits, stop.sweep
    c = stop.clearance
    for y, can in ((29.9, False), (28.0, True)):  # front edge 0.6 / 2.5 cells short
        k = mk.can_drive_off(g, c, 20.0, y, 0.0, limits, sweep)
        ref = naive_motion.can_drive_off(g, c, robot, 20.0, y, 0.0)
        assert (k, ref) == (can, can)
    assert naive_motion.clear(g, robot, 20.0, 29.9, 0.0, 0.0, 0.1)  # the crawl step is clear


def test_turning_on_the_spot_does_not_count_toward_the_stall_window():
    p = PlannerParams(stall_steps=6, stall_progress=1.0).resolved(TB3, 50, 100)
    w = _Progress(100.0, p, None, None)
    # 10 steps turning on the spot, then 5 without progress: not stalled (5 < 6) ...
    assert not any(w.stalled(k, 100.0, turning=True) for k in range(2, 12))
    assert not any(w.stalled(k, 100.0) for k in range(12, 17))
    # ... the 6th is
    assert w.stalled(17, 100.0)


@pytest.mark.parametrize(
    ("folder", "robot", "start", "goal", "heading"),
    [
        # stalled in the goal's sight, a corner on its front-left: braking, then spot
        # turns of +-1 deg for 80 steps
        ("turtlebot3_world", TB3, (189.0, 216.0), (216.0, 176.0), 118.0),
        # the fuzzy turn at rest and the spot turn toward the target undid each other
        ("nav2_tb3_sandbox", LONG, (170.0, 170.0), (220.0, 218.0), -178.1),
        # crept 0.1 cells a step into a wedge it could neither turn nor drive out of
        ("nav2_depot", LONG, (324.0, 286.0), (289.0, 132.0), 150.2),
        # a start 0.8 cells from a wall, facing away from the route: the disc test of a
        # spot turn took half a cell's diagonal off a start that holds the disc, so the robot
        # drove off instead of turning, into a wedge
        ("turtlebot3_world", WAFFLE, (166.0, 152.0), (191.0, 183.0), -148.9),
    ],
)
def test_cases_that_stalled_on_real_ros_maps_arrive_without_spot_turns_to_and_fro(
    folder, robot, start, goal, heading
):
    gmap = load_map(next((ROS_MAPS / folder).glob("*.yaml")))
    scn = make_scenario(gmap, start, goal, robot=robot, start_heading=DEG(heading), start_speed=0.0)
    res = plan(scn)
    assert res.success, res.reason
    assert _spot_flips(res.table) == 0
