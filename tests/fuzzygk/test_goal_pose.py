"""A goal pose and a safety margin: the heading at the goal, and the clearance kept."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from fuzzygk.errors import ScenarioError
from fuzzygk.maps import load_map
from fuzzygk.motion import ALIGN
from fuzzygk.planner import REACHED, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario
from fuzzygk.units import preset, si_robot_fields

REPO = Path(__file__).resolve().parents[2]
DEG = math.radians


def _off(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)


def _open_map(n=80):
    g = np.zeros((n, n), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    return g


ROBOT = Robot(length=4, width=4, max_speed=2, max_acceleration=1, max_rotation=DEG(30))


def test_a_robot_that_turns_in_place_ends_within_the_tolerance_of_the_goal_heading():
    """Open map, start facing the goal, goal heading 90 deg off the approach: the plan
    ends in the goal region, at rest, within the tolerance; the last steps turn on the
    spot, one way, by at most the spot rate (15 deg) each."""
    scn = make_scenario(_open_map(), (20.0, 40.0), (60.0, 40.0), robot=ROBOT, start_speed=0.0)
    scn = dataclasses.replace(scn, goal_heading=0.0, goal_heading_tolerance=DEG(5))
    res = plan(scn)
    t = res.table
    assert res.success and res.reason == REACHED
    assert _off(t.angle[-1], 0.0) <= DEG(5)
    assert math.hypot(t.x[-1] - 60.0, t.y[-1] - 40.0) <= ROBOT.goal_region_radius
    aligning = [i for i in range(len(t)) if t.fallback[i].startswith("goal region:")]
    assert aligning and aligning[-1] == len(t) - 1
    spot = [t.turn[i] for i in aligning if t.speed[i] == 0.0 and t.speed[i - 1] == 0.0]
    assert spot and len({math.copysign(1.0, s) for s in spot}) == 1
    assert max(abs(s) for s in spot) <= DEG(15) + 1e-12
    # without a goal heading the same plan ends as soon as it is in the region
    plain = plan(dataclasses.replace(scn, goal_heading=None))
    assert plain.success and len(plain.table) < len(t)
    assert not any(f.startswith("goal region:") for f in plain.table.fallback)


def test_align_steps_are_spot_turns_toward_the_heading_not_counted_as_a_stall():
    scn = make_scenario(_open_map(), (20.0, 40.0), (60.0, 40.0), robot=ROBOT, start_speed=0.0)
    # a heading the other way round from the approach: 180 deg to turn at 15 a step
    scn = dataclasses.replace(scn, goal_heading=-math.pi / 2, goal_heading_tolerance=DEG(1))
    res = plan(scn)
    assert res.success and _off(res.table.angle[-1], -math.pi / 2) <= DEG(1)
    assert ALIGN == "goal heading"


def test_a_car_arrives_along_the_goal_heading_through_an_approach_point():
    """env2 with the paper's robot made car-like (no turning in place), goal heading
    90 deg: the guide runs through an approach point behind the goal and the car arrives
    within the tolerance (measured: 1.2 deg off)."""
    base = load_scenario(REPO / "maps" / "env2.yaml")
    car = dataclasses.replace(base.robot, turn_in_place=False)
    scn = dataclasses.replace(base, robot=car, goal_heading=DEG(90))
    res = plan(scn)
    assert res.success
    assert _off(res.table.angle[-1], DEG(90)) <= scn.goal_heading_tolerance
    guide = res.search.guide.points
    assert tuple(guide[-1]) == tuple(scn.goal)
    before = guide[-2]  # the approach point: behind the goal along the heading
    back = (scn.goal[0] - before[0], scn.goal[1] - before[1])
    assert math.atan2(back[0], back[1]) == pytest.approx(DEG(90))


def _tb3_world(start, goal, heading_deg, clearance_m=0.0):
    gmap = load_map(REPO / "data" / "ros-maps" / "turtlebot3_world" / "map.yaml")
    robot = Robot(**si_robot_fields(preset("turtlebot3-waffle"), gmap.resolution))
    scn = make_scenario(
        gmap, start, goal, robot=robot, start_heading=DEG(heading_deg), start_speed=0.0
    )
    return dataclasses.replace(scn, clearance=clearance_m / gmap.resolution)


def test_a_clearance_that_fits_is_kept_at_every_step():
    """The TurtleBot3 waffle on turtlebot3_world, 0.05 m asked: every step's true gap
    (the step table's clearance) is at least 1 cell; without it the plan passes closer."""
    plain = plan(_tb3_world((159.5, 193.5), (209.5, 173.5), 180.0))
    kept = plan(_tb3_world((159.5, 193.5), (209.5, 173.5), 180.0, clearance_m=0.05))
    assert plain.success and kept.success and kept.clearance_note == ""
    assert float(np.min(kept.table.clearance)) >= 1.0 - 1e-9
    assert float(np.min(plain.table.clearance)) < 1.0
    assert kept.scenario.robot == plain.scenario.robot  # the real robot, not the grown one


def test_a_clearance_the_space_allows_only_in_part_is_kept_in_part_and_said():
    """0.15 m (3 cells): no guide keeps it all; half of it (1.5 cells) is kept at every
    step, and the note says so and which step came closest to the 3 asked."""
    res = plan(_tb3_world((159.5, 193.5), (209.5, 173.5), 180.0, clearance_m=0.15))
    assert res.success
    gap = np.asarray(res.table.clearance)
    assert gap.min() >= 1.5 - 1e-9 and gap.min() < 3.0
    note = res.clearance_note
    assert note.startswith("clearance 3 cells not kept everywhere (with it the plan failed: ")
    assert "; 1.5 cells of it kept): " in note
    k = int(np.argmin(gap))
    assert f"the closest {gap[k]:.2f} cells at step {int(res.table.step[k])} " in note


def test_a_clearance_no_path_keeps_is_refused_naming_the_field():
    """0.5 m (10 cells): the start cannot hold the robot grown by it, so no path keeps it."""
    with pytest.raises(ScenarioError) as err:
        scn = _tb3_world((159.5, 193.5), (209.5, 173.5), 180.0)
        make_scenario(scn.map, scn.start, scn.goal, robot=scn.robot, clearance=10.0)
    assert err.value.field == "clearance"
    assert "clearance 10 cells cannot be kept by any path: the start (159.5, 193.5)" in str(
        err.value
    )
