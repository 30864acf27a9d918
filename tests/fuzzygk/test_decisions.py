"""One test per decision the paper leaves open (docs/design.md, "Decisions the paper leaves open")
and per constant of the planner's parameters (fuzzygk.params.PlannerParams, the robot's
derived quantities): each pins its number with a case computed by hand, the arithmetic in
a comment, so that a changed number or a changed comparison fails here by name.

Unless a test says otherwise the robot is the paper's (``Robot()``: 10 x 10, max speed 10,
max acceleration 3, max rotation 60 deg, a turn of half the maximum allowed at full speed):
diagonal sqrt(200) = 14.1421, cruise floor min(3, 10) = 3.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk import footprint as fp
from fuzzygk.checks import nearest_cell
from fuzzygk.clearance import clearance_map
from fuzzygk.controller import Readings
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.guide import search_graph, turning_price
from fuzzygk.motion import (
    DIAGONAL_WEIGHT,
    StepOptions,
    StopCheck,
    choose_step,
    governor,
    speed_law,
    spot_turn,
    viable,
)
from fuzzygk.params import PlannerParams
from fuzzygk.planner import REACHED, _Progress, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.search_space import default_merge_radius, marker_fits
from fuzzygk.stages import build_search_space
from fuzzygk.target import (
    GuideFollower,
    Target,
    _corner_angle,
    _corner_reach,
    _corner_speeds,
    _corner_turns,
)

PAPER = Robot()
DEG = math.radians


# -- cells --------------------------------------------------------------------------------
def test_cells_are_unit_squares_centred_on_integers_and_the_outside_is_obstacle():
    # the nearest cell of x is floor(x + 0.5): 2.49 -> 2, 2.5 -> 3 (the cell [2.5, 3.5])
    assert nearest_cell(2.49, 7.5, (10, 10)) == (2, 8)
    g = np.zeros((10, 10), np.uint8)
    g[5, 5] = 1  # the square [4.5, 5.5] x [4.5, 5.5]
    # from x = 1 along +x (heading pi/2) to the square's face x = 4.5: 3.5 cells
    assert fp.ray_distance(g, 1.0, 5.0, math.pi / 2, 50) == pytest.approx(3.5, abs=1e-12)
    # along row 2 there is no obstacle: the map's outer edge x = 9.5 is one, 8.5 cells away
    assert fp.ray_distance(g, 1.0, 2.0, math.pi / 2, 50) == pytest.approx(8.5, abs=1e-12)
    # a 2 x 2 robot at (1.5, 2) fits (its edge x = 0.5 > -0.5); at (0.49, 2) it sticks out
    assert not fp.footprint_collides(g, 1.5, 2.0, 0.0, 2, 2)
    assert fp.footprint_collides(g, 0.49, 2.0, 0.0, 2, 2)


# -- the robot's derived quantities ---------------------------------------------------------
def test_turn_limit_is_linear_in_speed_from_max_rotation_to_half_of_it():
    # turn_limit(v) = 60 deg * (1 - (1 - 0.5) v / 10)
    assert PAPER.turn_limit(0.0) == pytest.approx(DEG(60.0), abs=1e-15)
    assert PAPER.turn_limit(4.0) == pytest.approx(DEG(48.0), abs=1e-15)  # 60 (1 - 0.2)
    assert PAPER.turn_limit(10.0) == pytest.approx(DEG(30.0), abs=1e-15)  # Table 1: 25 <= 30
    assert PAPER.turn_limit(25.0) == pytest.approx(DEG(30.0), abs=1e-15)  # clipped at v_max
    assert PAPER.turn_limit(-1.0) == pytest.approx(DEG(60.0), abs=1e-15)  # and at 0
    other = Robot(max_speed=8, max_rotation=DEG(40), turn_at_max_speed=0.25)
    assert other.turn_limit(4.0) == pytest.approx(DEG(25.0), abs=1e-15)  # 40 (1 - 0.75 / 2)


def test_cruise_floor_goal_region_and_diagonal():
    assert PAPER.diagonal == pytest.approx(14.142135623730951, abs=1e-15)
    assert PAPER.half_diagonal == pytest.approx(7.0710678118654755, abs=1e-15)
    assert PAPER.cruise_floor == 3.0  # min(max_acceleration 3, max_speed 10)
    assert Robot(max_acceleration=12.0).cruise_floor == 10.0  # min(12, 10)
    assert Robot(min_speed=2.0).cruise_floor == 2.0
    assert PAPER.goal_region_radius == PAPER.diagonal  # the goal region: one diagonal
    assert Robot(goal_radius=5.0).goal_region_radius == 5.0


def test_minimum_turning_radius_is_taken_at_the_cruise_floor():
    # v_min = 3, turn_limit(3) = 60 (1 - 0.15) = 51 deg: r = 3 / (2 sin 25.5 deg) = 3.48423
    assert PAPER.min_turning_radius == pytest.approx(3.484230746, abs=1e-9)
    # min_speed 5: turn_limit(5) = 45 deg, r = 5 / (2 sin 22.5 deg) = 6.53281
    assert Robot(min_speed=5.0).min_turning_radius == pytest.approx(6.532814824, abs=1e-9)


# -- the guide search -------------------------------------------------------------------------
def test_a_robot_at_rest_that_turns_in_place_searches_its_guide_with_a_free_heading():
    """The same empty map and a start facing +x: at rest, the guide's first move is free (the
    robot turns on the spot first); moving at 4, or a car at rest, pays pi r for it."""
    g = np.zeros((100, 100), np.uint8)
    r = PAPER.min_turning_radius
    car = Robot(turn_in_place=False)
    for robot, speed, price in [
        (PAPER, 0.0, 0.0),
        (PAPER, 4.0, math.pi * r),
        (car, 0.0, math.pi * r),
    ]:
        scn = make_scenario(
            g, (20, 20), (20, 80), robot, start_heading=math.pi / 2, start_speed=speed
        )
        guide = plan(scn, params=PlannerParams(max_steps=2)).search.guide
        assert guide.turning_cost == pytest.approx(price, abs=1e-12), (robot.turn_in_place, speed)


def test_the_first_move_pays_the_turning_price_from_the_start_heading():
    """An empty map: no boundary points, no markers, the guide is start -> goal and its cost
    is the distance plus eq. 3's turning price 2 pi r |dtheta| / pi = 2 r |dtheta|."""
    g = np.zeros((100, 100), np.uint8)
    r = PAPER.min_turning_radius
    # (20, 20) -> (20, 80) has heading 0: facing it, the cost is the distance, 60
    ahead = build_search_space(g, PAPER, (20, 20), (20, 80), 0.0).guide
    assert ahead.points.tolist() == [[20.0, 20.0], [20.0, 80.0]]
    assert ahead.cost == pytest.approx(60.0, abs=1e-12)
    # facing +x (pi/2): a quarter turn first, 60 + 2 r (pi / 2) = 60 + pi r = 70.946
    side = build_search_space(g, PAPER, (20, 20), (20, 80), math.pi / 2).guide
    assert side.cost == pytest.approx(60.0 + math.pi * r, abs=1e-12)
    assert side.turning_cost == pytest.approx(math.pi * r, abs=1e-12)
    assert turning_price(math.pi / 2, 2.0) == pytest.approx(2.0 * math.pi, abs=1e-15)
    assert turning_price(DEG(350.0), 1.0) == pytest.approx(DEG(10.0) * 2, abs=1e-12)  # wrapped


def test_an_edge_is_kept_when_the_disc_of_half_the_width_swept_along_it_is_clear():
    g = np.zeros((100, 100), np.uint8)
    g[53, 50] = 1  # the square y in [52.5, 53.5]: 2.5 from the segment y = 50
    c = clearance_map(g)
    none = np.zeros((0, 2))

    def joined(width):
        robot = Robot(length=4.0, width=width, max_speed=4.0, max_acceleration=2.0)
        return search_graph(c, robot, (20, 50), (80, 50), none, grid=g).edges.tolist()

    assert joined(4.98) == [[0, 1]]  # radius 2.49 < 2.5: clear
    assert joined(5.02) == []  # radius 2.51 > 2.5: the disc touches the square


def test_markers_need_the_half_diagonal_and_merge_within_half_the_smaller_side():
    g = np.zeros((40, 40), np.uint8)
    g[20, 10] = 1  # the square x in [9.5, 10.5]
    # a point 4 cells right of the square's face: it fits a disc of 3.99, not of 4.01
    assert marker_fits(g, [[14.5, 20.0]], 3.99).tolist() == [True]
    assert marker_fits(g, [[14.5, 20.0]], 4.01).tolist() == [False]
    assert default_merge_radius(Robot(length=10, width=6)) == 3.0  # 0.5 * min(10, 6)


# -- the speed law ---------------------------------------------------------------------------
def test_braking_law():
    # v = 10 heading straight (turn 0: the turn ceiling is 10 (1 - 0) / 0.5 = 20 -> 10); free
    # distance 5: d = 5 - 1 = 4 cells to stop in, ceiling sqrt(2 a d) = sqrt(2 * 3 * 4) =
    # sqrt(24) = 4.899; the next speed is held to 10 - 3 = 7 by the deceleration limit
    assert speed_law(PAPER, 10.0, 0.0, 5.0, 1000.0) == (7.0, math.sqrt(24.0), "deceleration")
    # from 5 the ceiling itself is reached: max(4.899, 5 - 3), set by the braking bound
    assert speed_law(PAPER, 5.0, 0.0, 5.0, 1000.0) == (math.sqrt(24.0), math.sqrt(24.0), "braking")
    # nothing ahead within a cell: ceiling 0 < cruise floor 3, so a robot that turns in place
    # brakes to a stop (3 - 3 = 0: "stop"); a car keeps the cruise floor
    assert speed_law(PAPER, 3.0, 0.0, 0.5, 1000.0) == (0.0, 0.0, "stop")
    car = Robot(turn_in_place=False)
    assert speed_law(car, 3.0, 0.0, 0.5, 1000.0) == (3.0, 0.0, "cruise_floor")
    # a ceiling of 2 from speed 3: 2 >= 3 - 3, so 2 itself, below the floor (a stop is near)
    two = 1.0 + 4.0 / 6.0  # sqrt(2 * 3 * (d - 1)) = 2 at d = 1 + 4/6
    assert speed_law(PAPER, 3.0, 0.0, two, 1000.0) == (
        pytest.approx(2.0),
        pytest.approx(2.0),
        "braking",
    )


def test_the_free_distance_ahead_counts_the_diagonals_one_step_ahead_times_sqrt2():
    """front = min(FL, FR, sqrt2 LFE, sqrt2 RFE): FL 10, FR 9, LFE 6 (8.485), RFE 7 (9.899)
    -> 8.485, set by LFE; with LFE 7 (9.899) FR's 9 sets it."""
    r = Readings(9.0, 10.0, 9.0, 50.0, 50.0, 6.0, 7.0, 0.0, 1.0, 0.0, 10.0, 3.0)
    assert DIAGONAL_WEIGHT == math.sqrt(2.0)
    assert r.front == pytest.approx(6.0 * math.sqrt(2.0), abs=1e-12)
    assert r._replace(LFE=7.0).front == 9.0
    assert r._replace(RFE=5.0).front == pytest.approx(5.0 * math.sqrt(2.0), abs=1e-12)
    assert r._replace(FL=4.0).front == 4.0  # FL and FR count in full


def test_turn_ceiling_and_acceleration():
    # a turn of 40 deg is 2/3 of max_rotation: v_turn = 10 (1 - 2/3) / (1 - 0.5) = 6.667, the
    # speed at which 40 deg is the limit (60 (1 - 0.5 * 0.6667) = 40)
    assert speed_law(PAPER, 10.0, DEG(40.0), 100.0, 1000.0) == (
        7.0,
        pytest.approx(20.0 / 3.0, abs=1e-12),
        "deceleration",
    )
    law = speed_law(PAPER, 7.0, -DEG(40.0), 100.0, 1000.0)  # from 7: 6.667 itself, either side
    assert (law.speed, law.bound) == (pytest.approx(20.0 / 3.0, abs=1e-12), "turn")
    assert PAPER.turn_limit(law.speed) == pytest.approx(DEG(40.0), abs=1e-12)
    # a full 60 deg turn asks for 0; the turn ceiling is held at the cruise floor 3
    assert speed_law(PAPER, 3.0, DEG(60.0), 100.0, 1000.0) == (3.0, 3.0, "turn")
    # open road from 4: 4 + 3 = 7, then 10 (Table 1: speeds 4, 7, 10)
    assert speed_law(PAPER, 4.0, 0.0, 100.0, 1000.0) == (7.0, 10.0, "acceleration")
    assert speed_law(PAPER, 7.0, 0.0, 100.0, 1000.0) == (10.0, 10.0, "max_speed")
    # a robot whose turn limit does not shrink with speed (k = 1): no turn ceiling
    flat = Robot(turn_at_max_speed=1.0)
    assert speed_law(flat, 10.0, DEG(60.0), 100.0, 1000.0) == (10.0, 10.0, "max_speed")


def test_goal_approach_ceiling():
    # d_goal = 2 cells to the goal region: sqrt(v_floor^2 + 2 a d) = sqrt(9 + 12) = sqrt(21)
    assert speed_law(PAPER, 5.0, 0.0, 100.0, 2.0) == (math.sqrt(21.0), math.sqrt(21.0), "goal")
    # at the region's edge (and inside it) it is the cruise floor, sqrt(9) = 3
    assert speed_law(PAPER, 3.0, 0.0, 100.0, 0.0) == (3.0, 3.0, "goal")
    assert speed_law(PAPER, 3.0, 0.0, 100.0, -5.0) == (3.0, 3.0, "goal")


def test_the_corner_cap_is_a_bound_of_the_speed_law():
    # a cap of 4 from 5: 4; a cap under the floor lets a robot that turns in place slow
    # below it (from 3 to 1), a car not
    assert speed_law(PAPER, 5.0, 0.0, 100.0, 1000.0, cap=4.0) == (4.0, 4.0, "corner")
    assert speed_law(PAPER, 3.0, 0.0, 100.0, 1000.0, cap=1.0) == (1.0, 1.0, "corner")
    car = Robot(turn_in_place=False)
    assert speed_law(car, 3.0, 0.0, 100.0, 1000.0, cap=1.0) == (3.0, 1.0, "cruise_floor")
    # a cap of 0 from 2: 2 - 3 < 0, the robot stops
    assert speed_law(PAPER, 2.0, 0.0, 100.0, 1000.0, cap=0.0) == (0.0, 0.0, "stop")


# -- the step and the governor -----------------------------------------------------------------
class Footprint:
    """A stand-in for FootprintOnGrid whose collisions are given by a rule: ``blocked(turn,
    speed)`` for the steps from ``start``; steps from elsewhere are clear."""

    def __init__(self, start, blocked=lambda t, s: False):
        self.start, self.blocked = start, blocked

    def step_collides(self, x0, y0, a0, x1, y1, a1):
        if (x0, y0) == self.start:
            return self.blocked(a1 - a0, math.hypot(x1 - x0, y1 - y0))
        return False


class Stop:
    """A stand-in for StopCheck: ``level(x, y)`` of the pose a step ends in (2: it can stop
    and go on, 1: only stop, 0: not even that), every step's sweep from ``footprint``."""

    def __init__(self, footprint, level=lambda x, y: 2):
        self.footprint, self._level = footprint, level

    def level(self, x, y, a, v, turn):
        return self._level(x, y)


START = (50.0, 50.0)
TURNS = PlannerParams().governor_turns  # 12 turns per side
SPOT = PlannerParams().spot_turn_share * PAPER.max_rotation  # 0.5 * 60 deg = 30 deg


def options(cap=math.inf):
    return StepOptions(TURNS, SPOT, cap, settling=False)


def step_from(stop, robot, v, turn, deviation=0.0, cap=math.inf, heading=0.0):
    return choose_step(
        stop, robot, (*START, heading, v), turn, deviation, 100.0, 1000.0, options(cap)
    )


def test_the_turn_limit_is_taken_at_the_new_speed():
    """From v = 4 a fuzzy turn of 1 rad (57 deg) asks for v_turn = 10 (1 - 0.955) / 0.5 =
    0.90, held at the cruise floor 3: the turn is clipped to turn_limit(3) = 51 deg, not to
    turn_limit(4) = 48 deg."""
    step = step_from(Stop(Footprint(START)), PAPER, 4.0, 1.0)
    assert (step.speed, step.speed_bound, step.governor) == (3.0, "turn", "")
    assert step.turn == pytest.approx(DEG(51.0), abs=1e-12)
    assert (step.x, step.y) == pytest.approx(
        (50 + 3 * math.sin(DEG(51)), 50 + 3 * math.cos(DEG(51)))
    )
    # from 10 the turn ceiling 3 is held to 10 - 3 = 7 by the deceleration limit: the turn
    # is clipped to turn_limit(7) = 60 (1 - 0.35) = 39 deg, not to turn_limit(10) = 30 deg
    fast = step_from(Stop(Footprint(START)), PAPER, 10.0, -1.0)
    assert (fast.speed, fast.turn) == (7.0, pytest.approx(-DEG(39.0), abs=1e-12))


def test_the_change_of_turn_is_not_limited():
    """No angular acceleration bound: after a step turning +51 deg (the limit at the cruise
    floor 3) the next may turn -51 deg, a change of 102 deg in one step."""
    stop = Stop(Footprint(START))
    first = step_from(stop, PAPER, 4.0, 1.0)
    assert first.turn == pytest.approx(DEG(51.0), abs=1e-12)
    pose = (*START, first.heading, first.speed)
    second = choose_step(stop, PAPER, pose, -1.0, 0.0, 100.0, 1000.0, options())
    assert second.turn == pytest.approx(-DEG(51.0), abs=1e-12) and second.governor == ""


def test_the_governor_takes_the_nearest_clear_turn_at_the_highest_speed():
    # at v = 10: 2 * 12 + 1 turns over +-30 deg, 2.5 deg apart. Every turn right of -11 deg
    # collides; nearest to the fuzzy +5 deg of those left is -12.5 deg
    stop = Stop(Footprint(START, blocked=lambda t, s: t > DEG(-11.0)))
    step = step_from(stop, PAPER, 10.0, DEG(5.0))
    assert step.turn == pytest.approx(DEG(-12.5), abs=1e-12) and step.speed == 10.0
    assert (step.governor, step.speed_bound) == ("governor: fuzzy step collided", "governor")
    # every turn at 10 collides: the next speed tried is 8.5 (10 down to 10 - 3 in 2 steps),
    # where the limit is 60 (1 - 0.425) = 34.5 deg, the turns 34.5 / 12 = 2.875 deg apart:
    # nearest to 5 deg is 5.75 deg (0.75 away; 2.875 is 2.125 away)
    stop = Stop(Footprint(START, blocked=lambda t, s: s > 9.0))
    t, s = governor(stop, PAPER, (*START, 0.0, 10.0), 10.0, DEG(5.0), TURNS)
    assert s == 8.5 and t == pytest.approx(DEG(5.75), abs=1e-12)
    # then 7 (10 - 3); nothing clear at all: boxed in
    stop = Stop(Footprint(START, blocked=lambda t, s: s > 7.5))
    assert governor(stop, PAPER, (*START, 0.0, 10.0), 10.0, 0.0, TURNS)[1] == 7.0
    assert step_from(Stop(Footprint(START, blocked=lambda t, s: True)), PAPER, 10.0, 0.0) is None


def test_the_governor_slows_a_robot_that_turns_in_place_down_to_a_stop_a_car_to_the_floor():
    # from v = 2 the slowest is max(2 - 3, 0) = 0 for the paper's robot: speeds 2, 1, 0
    tried = []

    def record(t, s):
        tried.append(round(s, 12))
        return s > 0.0

    stop = Stop(Footprint(START, record))
    assert governor(stop, PAPER, (*START, 0.0, 2.0), 2.0, 0.0, TURNS) == (0.0, 0.0)
    assert sorted(set(tried), reverse=True) == [2.0, 1.0, 0.0]
    # a car from 4: max(4 - 3, floor 3) = 3, speeds 4, 3.5, 3; nothing clear
    car = Robot(turn_in_place=False)
    tried.clear()
    assert (
        governor(Stop(Footprint(START, record)), car, (*START, 0.0, 4.0), 4.0, 0.0, TURNS) is None
    )
    assert sorted(set(tried), reverse=True) == [4.0, 3.5, 3.0]


def test_the_governor_prefers_a_step_that_leaves_a_way_to_stop_and_go_on():
    """A robot whose turns are exact binary fractions: max rotation 1.5 rad, so at full speed
    the limit is 1.5 (1 - 0.5) = 0.75 and the 25 candidate turns are 0.0625 apart, exactly.
    The straight step ends at (50, 60), where the robot could only stop (level 1); of the
    other turns -0.0625 and +0.0625 are equally near 0: the tie goes to the smaller, the
    right turn."""
    robot = Robot(max_rotation=1.5)

    def level(x, y):
        return 1 if (x, y) == (50.0, 60.0) else 2

    step = step_from(Stop(Footprint(START), level), robot, 10.0, 0.0)
    assert (step.turn, step.speed) == (-0.0625, 10.0)
    assert step.governor == "governor: fuzzy step left no way to stop and go on"
    # level 1 (it can stop) beats level 0 (it cannot): only the straight step can stop
    step = step_from(Stop(Footprint(START), lambda x, y: 1 if x == 50.0 else 0), robot, 10.0, 0.2)
    assert (step.turn, step.speed) == (0.0, 10.0)
    # when no step can even stop the nearest merely clear one is taken: the fuzzy turn's
    # nearest candidate, 0.1875 (0.2 is 0.0125 from it)
    step = step_from(Stop(Footprint(START), lambda x, y: 0), robot, 10.0, 0.2)
    assert (step.turn, step.speed) == (0.1875, 10.0)


def test_a_car_is_viable_where_it_can_slow_to_its_floor_and_still_find_a_way_on():
    """The paper's robot as a car (10 x 10, max speed 10, acceleration 3, floor 3) at speed
    10 in a corridor 13 cells wide, heading down it (+y) toward a closed end. Slowing to the
    floor takes steps of 7, 4 and 3 (14 cells), then it needs a quarter turn's length at the
    floor straight on (pi R / 2 = 5.47 cells, R = 3 / (2 sin 25.5 deg) = 3.48: the corridor
    is too narrow to turn in): 5 + 14 + 5.47 = 24.5 cells of corridor ahead of its centre.
    With the end 13 cells ahead one step at 7 is clear (what a one-step look-ahead asked)
    but the pose is not viable; with it 30 cells ahead it is; in the open it is."""
    from fuzzygk.footprint import FootprintOnGrid

    car = Robot(turn_in_place=False)
    for end, want in ((13, False), (30, True), (None, True)):
        g = np.zeros((200, 200), np.uint8)
        g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
        if end is not None:
            g[:, 93] = g[:, 107] = 1  # the corridor's sides, x 93.5 .. 106.5: 13 wide
            g[int(100 + end + 0.5) :, 93:108] = 1  # its end
        fp_ = FootprintOnGrid(g, 10, 10, clearance=clearance_map(g))
        assert viable(fp_, car, 100.0, 100.0, 0.0, 10.0) == want, end
        if end == 13:  # one step at 7 is clear: the old look-ahead said viable
            assert not fp_.step_collides(100.0, 100.0, 0.0, 100.0, 107.0, 0.0)


# -- stopping and turning on the spot ----------------------------------------------------------
def test_a_robot_at_rest_turns_on_the_spot_only_beyond_what_it_corrects_driving_off():
    """At rest, the paper's robot drives off at the cruise floor 3, where it can turn
    turn_limit(3) = 51 deg: a target 50 deg off is steered at driving off (speed 3, the
    acceleration from 0), one 52 deg off is turned toward on the spot, 30 deg a step
    (spot_turn_share 0.5 of 60 deg), never past the target."""
    stop = Stop(Footprint(START))
    drive = step_from(stop, PAPER, 0.0, DEG(50.0), deviation=DEG(50.0))
    assert (drive.speed, drive.speed_bound) == (3.0, "acceleration")
    assert drive.turn == pytest.approx(DEG(50.0), abs=1e-12)
    spot = step_from(stop, PAPER, 0.0, DEG(10.0), deviation=DEG(52.0))
    assert (spot.speed, spot.speed_bound, spot.governor) == (0.0, "spot", "turn on the spot")
    assert spot.turn == pytest.approx(DEG(30.0), abs=1e-12)
    assert (spot.x, spot.y) == START
    right = step_from(stop, PAPER, 0.0, 0.0, deviation=-DEG(170.0))
    assert right.turn == pytest.approx(-DEG(30.0), abs=1e-12)
    # moving, never: from speed 1 the same deviation is steered at (the limit at 3: 51 deg)
    moving = step_from(stop, PAPER, 1.0, DEG(60.0), deviation=DEG(170.0))
    assert moving.speed > 0.0 and moving.governor == ""
    # a robot that cannot turn in place never turns on the spot
    car = Robot(turn_in_place=False)
    assert step_from(stop, car, 0.0, DEG(10.0), deviation=DEG(170.0)).speed == 3.0
    assert spot_turn(PAPER, DEG(52.0), SPOT) == pytest.approx(DEG(30.0), abs=1e-12)
    assert spot_turn(PAPER, DEG(51.0) - 1e-9, SPOT) is None
    assert spot_turn(PAPER, DEG(40.0) + DEG(51.0), DEG(45.0)) == pytest.approx(DEG(45.0))
    assert spot_turn(PAPER, DEG(55.0), SPOT + 1.0) == pytest.approx(DEG(55.0))  # not past it


def test_the_spot_turn_rate_is_spot_turn_share_of_max_rotation_in_a_plan():
    """A plan from rest facing -y with the goal straight up +y (200 cells ahead of the
    robot's back): the first steps turn on the spot by spot_turn_share * 60 deg each."""
    g = np.zeros((300, 300), np.uint8)
    for share, deg in [(0.5, 30.0), (0.25, 15.0)]:
        scn = make_scenario(g, (150, 50), (150, 250), PAPER, start_heading=3.0, start_speed=0.0)
        t = plan(scn, params=PlannerParams(spot_turn_share=share)).table
        assert t.fallback[1] == "turn on the spot" and t.speed[1] == 0.0
        assert abs(t.turn[1]) == pytest.approx(DEG(deg), abs=1e-12), share


def test_a_robot_at_rest_that_would_stand_still_is_made_to_get_going():
    """At rest facing the target, whose step the fuzzy speed law leaves at 0 (a corner cap
    of 0): standing still is no step; the governor tries speeds 3 (0 + 3), 2, 1, 0 and
    takes the first that moves."""
    stop = Stop(Footprint(START))
    step = step_from(stop, PAPER, 0.0, 0.0, cap=0.0)
    assert (step.speed, step.turn) == (3.0, 0.0)
    assert step.governor == "governor: standing: get going"
    # only speed 1 is clear: it drives off at 1
    stop = Stop(Footprint(START, blocked=lambda t, s: abs(s - 1.0) > 1e-9))
    assert step_from(stop, PAPER, 0.0, 0.0, cap=0.0).speed == pytest.approx(1.0, abs=1e-12)
    # nothing moves: a turn on the spot (at speed 0 the limit is 60 deg, the turns 5 deg
    # apart, the tie of -5 and +5 to the right) comes before standing still
    stop = Stop(Footprint(START, blocked=lambda t, s: s > 0.0))
    last = step_from(stop, PAPER, 0.0, 0.0, cap=0.0)
    assert (last.speed, last.turn) == (0.0, pytest.approx(-DEG(5.0), abs=1e-12))
    # and standing still the very last: when only the straight step at 0 is clear (every
    # turn collides), the robot stands
    stop = Stop(Footprint(START, blocked=lambda t, s: s > 0.0 or t != 0.0))
    assert step_from(stop, PAPER, 0.0, 0.0, cap=0.0)[:2] == (0.0, 0.0)


# -- safety: the swept footprint ---------------------------------------------------------------
def test_the_sweep_samples_every_half_cell_and_every_two_degrees():
    assert fp.SWEEP_MAX_MOVE == 0.5 and fp.SWEEP_MAX_ROTATION == pytest.approx(DEG(2.0), abs=0)
    # a 0.5 x 0.5 robot from x = 10 to 14 along +x past the square of cell (11, 20): the
    # samples 0.5 apart cover it (x = 11 is one); samples 2 apart (10, 12, 14) would not
    g = np.zeros((40, 40), np.uint8)
    g[20, 11] = 1
    a = math.pi / 2
    assert not any(fp.footprint_collides(g, x, 20, a, 0.5, 0.5) for x in (10, 12, 14))
    assert fp.step_collides(g, (10, 20, a), (14, 20, a), 0.5, 0.5)
    # a 20 x 0.2 robot at (20, 20) turning in place from heading 0 to 40 deg: its tip, 10
    # from the centre, is at (21.74, 29.85) at 10 deg, in the square of cell (22, 30); at
    # 0, 20 and 40 deg it is clear (samples 20 deg apart would miss it), at 2 deg steps not
    g = np.zeros((40, 40), np.uint8)
    g[30, 22] = 1
    assert fp.footprint_collides(g, 20, 20, DEG(10.0), 20, 0.2)
    assert not any(fp.footprint_collides(g, 20, 20, DEG(d), 20, 0.2) for d in (0, 20, 40))
    assert fp.step_collides(g, (20, 20, 0.0), (20, 20, DEG(40.0)), 20, 0.2)


def test_a_stopped_robot_counts_on_turning_on_the_spot_only_where_its_disc_fits():
    """A 4 x 4 robot (half diagonal 2.828) standing in a pocket 7 cells wide (x 7.5 to 14.5)
    facing its closed end y = 14.5. At (11, 11.4) its cell (11, 11) has clearance 3.293,
    less the point's offset 0.4 from the cell's centre 2.893 >= 2.828: its disc fits (the
    point is 3.1 from the end, 3.5 from the sides), so it can turn on the spot and go on
    (level 2). At (11, 11.8) the nearest cell (11, 12) has clearance 2.5, less 0.2: 2.3,
    under 2.828 (the point is 2.7 from the end: the disc does not fit), and no drive-off
    at the cruise floor is clear for the 2 cells asked (the wall is 0.7 ahead): it can
    stop (level 1), not go on."""
    robot = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5, max_rotation=DEG(60.0))
    g = np.ones((20, 22), np.uint8)
    g[2:15, 8:15] = 0
    c = clearance_map(g)
    stop = StopCheck(fp.FootprintOnGrid(g, 4, 4, clearance=c), robot)
    assert c[11, 11] == pytest.approx(3.5 - (math.sqrt(2.0) - 1.0) / 2.0, abs=1e-9)
    assert c[11, 11] - 0.4 >= robot.half_diagonal
    assert stop.level(11.0, 11.4, 0.0, 0.0, 0.0) == 2
    assert c[12, 11] - 0.2 < robot.half_diagonal
    assert stop.level(11.0, 11.8, 0.0, 0.0, 0.0) == 1


# -- guide following ------------------------------------------------------------------------
#: An 8 x 6 robot with max speed 5: diagonal 10, so the switch radius is max(5, 10) = 10,
#: the look-ahead 1.5 * 8 = 12 cells (or 4 steps) and the narrow clearance 2 * 10 = 20.
SMALL = Robot(length=8, width=6, max_speed=5, max_acceleration=2)
GUIDE = np.array([[10.0, 10.0], [10.0, 50.0], [50.0, 50.0], [50.0, 90.0]])


@pytest.fixture(scope="module")
def walled():
    """100 x 100, a block x in [19.5, 40.5], y in [54.5, 85.5] hiding the goal (50, 90) from
    the first leg of GUIDE; its clearance map."""
    g = np.zeros((100, 100), np.uint8)
    g[55:86, 20:41] = 1
    return g, clearance_map(g)


def follower(walled, robot=SMALL, **params):
    g, c = walled
    p = PlannerParams(**params).resolved(robot, 120.0, 200.0)
    return GuideFollower(GUIDE, c, g, robot, p)


def test_default_parameters():
    p = PlannerParams()
    assert (p.stall_steps, p.stall_progress, p.sensor_range) == (80, 1.0, 6.0)
    assert (p.lookahead, p.lookahead_steps, p.switch_radius) == (None, 4.0, None)
    assert (p.fixed_corner_deg, p.narrow_clearance, p.use_guide) == (75.0, None, True)
    assert (p.governor_turns, p.spot_turn_share, p.max_replans, p.blind_steps) == (12, 0.5, 8, 3)


def test_resolved_radii_of_the_small_robot():
    p = PlannerParams().resolved(SMALL, 120.0, 200.0)
    assert (p.switch_radius, p.lookahead, p.narrow_clearance) == (10.0, 12.0, 20.0)
    # the max of speed and diagonal: a fast small robot switches at its speed
    fast = Robot(length=4, width=3, max_speed=8, max_acceleration=2)  # diagonal 5
    assert PlannerParams().resolved(fast, 120.0, 200.0).switch_radius == 8.0


def test_the_target_is_a_carrot_on_the_guide_past_the_nearest_point(walled):
    """On the first leg x = 10 (arc length s = y - 10): 12 cells ahead at rest, 4 steps at
    speed 5 (20 cells); past the guide point (10, 50) it slides round onto the next leg."""
    cases = [
        ((10.0, 20.0, 0.0), (10.0, 32.0)),  # s 10 + 12
        ((10.0, 20.0, 2.0), (10.0, 32.0)),  # 4 * 2 = 8 < 12
        ((10.0, 20.0, 5.0), (10.0, 40.0)),  # 4 * 5 = 20 > 12
        ((13.0, 20.0, 0.0), (10.0, 32.0)),  # 3 off the guide: nearest point (10, 20)
        ((10.0, 45.0, 0.0), (17.0, 50.0)),  # s 35 + 12 = 47: 7 along the second leg
    ]
    for (x, y, v), want in cases:
        f = follower(walled, narrow_clearance=0.0)
        t = f.target(x, y, v)
        assert ((t.x, t.y), t.mode) == (pytest.approx(want, abs=1e-12), "blend"), (x, y, v)
    f = follower(walled, narrow_clearance=0.0, lookahead=3.0, lookahead_steps=1.0)
    assert f.target(10.0, 20.0, 5.0)[:2] == (10.0, 25.0)  # max(3, 1 * 5)
    # the nearest point never goes back, and guide points passed are reported
    f = follower(walled, narrow_clearance=0.0)
    t = f.target(10.0, 45.0)
    assert (f.i, t.events) == (1, [])
    t = f.target(12.0, 50.0)  # on the second leg: point 1 passed
    assert (f.i, t.events) == (2, ["guide point 1 reached; next is 2"])
    # back at (10, 20): s stays 42 (the point (12, 50) was 40 + 2 along): the carrot at
    # 42 + 12 = 54, 14 along the second leg
    assert f.target(10.0, 20.0)[:2] == (pytest.approx(24.0, abs=1e-12), 50.0)
    # DG: the rest of the guide from the nearest point plus the distance off it,
    # (40 - 10) + 40 + 40 = 110, plus 3
    f = follower(walled, narrow_clearance=0.0)
    f.target(13.0, 20.0)
    assert f.remaining(13.0, 20.0) == pytest.approx(113.0, abs=1e-12)


def bent(turns_deg, leg=40.0):
    """A guide from (100, 100) heading +y, turning by each of ``turns_deg`` after a leg."""
    pts, h = [(100.0, 100.0)], 0.0
    for turn in [*turns_deg, None]:
        x, y = pts[-1]
        pts.append((x + leg * math.sin(h), y + leg * math.cos(h)))
        h += DEG(turn) if turn is not None else 0.0
    return np.array(pts)


def test_corner_speeds_are_max_speed_cos2_of_half_the_turn_at_least_the_floor():
    # SMALL (max speed 5, floor 2): a right angle 5 cos^2 45 = 2.5; 120 deg 5 cos^2 60 =
    # 1.25 -> the floor 2; 30 deg 5 cos^2 15 = 4.665; a narrow, large-angle (fixed) corner 0
    # for a robot that turns in place (it stops there), the cos^2 speed for a car
    guide = bent([-90.0, 120.0, 30.0])
    assert [math.degrees(_corner_angle(guide, i)) for i in (1, 2, 3)] == pytest.approx(
        [-90.0, 120.0, 30.0], abs=1e-9
    )
    speeds = _corner_speeds(guide, [False] * 5, SMALL)
    assert speeds[0] == speeds[-1] == math.inf
    assert speeds[1:4] == pytest.approx([2.5, 2.0, 5.0 * math.cos(DEG(15.0)) ** 2], abs=1e-12)
    fixed = [False, False, False, True, False]
    assert _corner_speeds(guide, fixed, SMALL)[3] == 0.0
    car = Robot(length=8, width=6, max_speed=5, max_acceleration=2, turn_in_place=False)
    assert _corner_speeds(guide, fixed, car)[3] == pytest.approx(speeds[3], abs=1e-12)
    # the paper's robot: a right angle at 10 cos^2 45 = 5
    assert _corner_speeds(bent([90.0]), [False] * 3, PAPER)[1] == pytest.approx(5.0, abs=1e-12)


def test_the_speed_cap_slows_in_time_for_each_corner_stepping(walled):
    """SMALL (a = 2) at (10, 45): 5 cells before the right-angle corner (10, 50) whose speed
    is 2.5: v = sqrt(a^2 + 2 a d + vc^2) - a = sqrt(4 + 20 + 6.25) - 2 = 3.5 (a step at 3.5
    then braking by 2 covers 3.5 + (3.5^2 - 2.5^2) / 4 = 5). Beyond braking reach (5^2 / 4 +
    5 = 11.25 cells) no corner counts."""
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 45.0)
    assert f.speed_cap(10.0, 45.0) == pytest.approx(3.5, abs=1e-12)
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 38.7)  # 11.3 cells before it: out of reach
    assert f.speed_cap(10.0, 38.7) == math.inf
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 38.75)  # 11.25 cells: sqrt(4 + 45 + 6.25) - 2 = 5.433
    assert f.speed_cap(10.0, 38.75) == pytest.approx(math.sqrt(55.25) - 2.0, abs=1e-12)
    # once the goal is locked there is no cap
    f = follower(walled, narrow_clearance=0.0)
    f.target(48.0, 50.0)
    assert f.speed_cap(48.0, 50.0) == math.inf


def test_a_narrow_sharp_corner_is_held_until_the_robot_stands_within_the_switch_radius():
    """A U-like guide (10, 10) -> (10, 50) -> (30, 20) turning 146 deg at (10, 50), where the
    clearance (8.7 to a wall x in [17.5, 22.5], y <= 45.5, that hides the goal) is under 2
    diagonals (20): the target is held on (10, 50) ("fixed")
    while the robot moves, and let go of at rest within the switch radius 10 (not at 10.01);
    the speed cap brakes to stop at it, sqrt(4 + 4 d) - 2 for d cells to go."""
    guide = np.array([[10.0, 10.0], [10.0, 50.0], [30.0, 20.0]])
    g = np.zeros((60, 60), np.uint8)
    g[5:46, 18:23] = 1
    c = clearance_map(g)
    p = PlannerParams().resolved(SMALL, 100.0, 120.0)

    def held():
        return GuideFollower(guide, c, g, SMALL, p)

    f = held()
    assert f.fixed == [False, True, False] and f.corner_speed[1] == 0.0
    # from (10, 20) at 5 the carrot is 20 ahead, (10, 40): the corner is not yet held
    assert f.target(10.0, 20.0, 5.0)[:3] == (10.0, 40.0, "blend")
    assert f.speed_cap(10.0, 20.0) == math.inf  # 30 cells: beyond reach 11.25
    t = f.target(10.0, 30.0, 5.0)  # 20 + 20 = 40: the corner's arc length, held
    assert (t.x, t.y, t.mode) == (10.0, 50.0, "fixed")
    f.target(10.0, 45.0, 2.0, heading=0.0)
    assert f.speed_cap(10.0, 45.0) == pytest.approx(math.sqrt(24.0) - 2.0, abs=1e-12)  # d = 5
    assert f.target(10.0, 45.0, 2.0).mode == "fixed"  # within 10 but moving: still held
    assert f.target(10.0, 50.0 - 10.01, 0.0).mode == "fixed"  # at rest, 10.01 off
    t = f.target(10.0, 40.0, 0.0)  # at rest, 10 off: released, the carrot on the next leg
    assert t.mode == "blend" and f.i == 2 and f.hold is None and f.released == 1
    assert f.target(10.0, 40.0, 3.0).mode == "blend"  # and not held again
    # passing it (more than 90 deg off the heading) within the radius: stop at once
    f = held()
    f.target(12.0, 52.0, 2.0, heading=0.0)  # heading +y, the point behind-left
    assert f.speed_cap(12.0, 52.0) == 0.0
    # a car lets go within the switch radius, moving
    car = Robot(length=8, width=6, max_speed=5, max_acceleration=2, turn_in_place=False)
    fc = GuideFollower(guide, c, g, car, p)
    assert fc.corner_speed[1] > 0.0
    assert fc.target(10.0, 30.0, 5.0).mode == "fixed"
    assert fc.target(10.0, 40.0, 5.0).mode == "blend" and fc.i == 2


def test_the_target_locks_on_the_goal_once_it_is_in_sight(walled):
    f = follower(walled, narrow_clearance=0.0)
    assert f.target(10.0, 20.0).mode == "blend"
    t = f.target(48.0, 50.0)  # the segment to (50, 90) stays 7.5 cells right of the block
    assert (t.x, t.y, t.mode, f.i) == (50.0, 90.0, "goal", 3)
    assert t.events == ["goal in line of sight: target locked on the goal"]
    assert f.target(10.0, 20.0).mode == "goal"  # and stays locked
    assert f.remaining(10.0, 20.0) == pytest.approx(math.hypot(40.0, 70.0), abs=1e-12)
    reactive = follower(walled, use_guide=False).target(10.0, 20.0)
    assert (reactive.x, reactive.y, reactive.mode) == (50.0, 90.0, "reactive")


def test_lost_sight_of_the_next_guide_point_and_the_rejoin(walled):
    """The next guide point is lost when a straight line to it crosses an obstacle; a later
    one in sight is rejoined (its arc length taken as the progress)."""
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 20.0)
    assert not f.lost(10.0, 20.0)  # (10, 50) in plain sight
    f.i = 3  # the goal (50, 90) from (30, 50): the block's bottom y = 54.5 is in the way
    assert f.lost(30.0, 50.0)
    # from (42, 50) the line to (50, 90) passes the block's corner (40.5, 54.5) 2.35 cells
    # off: in sight for a thin line, though the robot's disc (radius 3) would touch it
    assert not f.lost(42.0, 50.0)
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 20.0)
    # from (45, 50) guide point 2 (50, 50), the first after the next, is in sight: the
    # robot passed point 1 and goes on from its arc length, 40
    assert f.rejoin(45.0, 50.0) and (f.i, f.s) == (2, 40.0)
    f = follower(walled, narrow_clearance=0.0)
    f.target(10.0, 20.0)
    # from (30, 95), above the block: point 2 (50, 50) is hidden, the goal after it seen
    assert not f.rejoin(30.0, 95.0, ahead=1) and f.i == 1
    assert f.rejoin(30.0, 95.0) and (f.i, f.s) == (3, 80.0)


GOAL = (90.0, 90.0)


def test_progress_is_stalled_after_stall_steps_without_stall_progress_and_replans_when_blind():
    p = PlannerParams(stall_steps=6, stall_progress=1.0, blind_steps=3).resolved(PAPER, 50, 100)
    w = _Progress(100.0, p, None, None)
    # progress means remaining < best - 1: 99.0 is not (equal), 98.99 is (best 98.99 at step
    # 4); then nothing: 6 steps since step 4 at step 10 -> stalled
    seq = [(2, 99.5), (3, 99.0), (4, 98.99), (5, 98.5), (9, 97.99), (10, 98.0)]
    assert [w.stalled(k, rem) for k, rem in seq] == [False] * 5 + [True]

    class Blind:
        """A follower that never sees its next guide point; rejoin() is counted."""

        locked, robot, i = False, PAPER, 7

        def __init__(self):
            self.rejoins = []

        def lost(self, x, y):
            return True

        def rejoin(self, x, y):
            self.rejoins.append((x, y))
            return True

        def target(self, x, y, v, a):
            return Target(x, y, "blend", ["new"])

    blind = Blind()
    p = PlannerParams(stall_steps=20, blind_steps=3).resolved(PAPER, 50, 100)  # slow at 10
    w = _Progress(100.0, p, object(), None)
    old = Target(1.0, 2.0, "blend", ["old"])
    # blind for 1, 2 steps: nothing; the third blind step rejoins (blind_steps = 3)
    for step in (2, 3):
        assert w.replanned(step, (5.0, 6.0, 0.0, 1.0), blind, old, GOAL) == (blind, old)
    follower, t = w.replanned(4, (5.0, 6.0, 0.0, 1.0), blind, old, GOAL)
    assert follower is blind and blind.rejoins == [(5.0, 6.0)]
    assert t == Target(
        5.0, 6.0, "blend", ["old", "guide point 7 in sight: the next ones skipped", "new"]
    )
    # with no later point in sight and no re-plan left (max_replans 0) it goes on as it is
    blind.rejoin = lambda x, y: False
    none_left = PlannerParams(stall_steps=20, max_replans=0).resolved(PAPER, 50, 100)
    w = _Progress(100.0, none_left, object(), None)
    for step in range(2, 12):
        assert w.replanned(step, (5.0, 6.0, 0.0, 1.0), blind, old, GOAL) == (blind, old)
    # a locked follower or no search space: never
    no_search = _Progress(100.0, p, None, None)
    assert no_search.replanned(9, (0, 0, 0, 1), blind, old, GOAL) == (blind, old)
    blind.locked = True
    assert w.replanned(12, (0, 0, 0, 1), blind, old, GOAL) == (blind, old)


def test_no_progress_for_half_of_stall_steps_searches_the_guide_again():
    """stall_steps 20: with no progress since step 1 the guide is searched again from the
    robot's pose at step 11 (11 - 1 >= 20 // 2), not before, though the next guide point
    is in sight; the new guide starts at the robot. A wall hides the goal."""
    g = np.zeros((100, 100), np.uint8)
    g[50:61, 0:50] = 1
    c = clearance_map(g)
    space = build_search_space(g, SMALL, (20.0, 20.0), (20.0, 80.0), 0.0, clearance=c)
    p = PlannerParams(stall_steps=20).resolved(SMALL, space.guide.length, 200.0)
    fp_ = fp.FootprintOnGrid(g, SMALL.length, SMALL.width, clearance=c)
    f = GuideFollower(np.asarray(space.guide.points), c, g, SMALL, p)
    progress = _Progress(f.remaining(20.0, 20.0), p, space, fp_)
    pose = (30.0, 40.0, 0.0, 2.0)
    t = f.target(30.0, 40.0, 2.0)
    assert not f.lost(30.0, 40.0)
    assert progress.replanned(10, pose, f, t, (20.0, 80.0)) == (f, t)
    new, t2 = progress.replanned(11, pose, f, t, (20.0, 80.0))
    assert new is not f and progress.replans == 1 and new.g[0] == (30.0, 40.0)
    assert any(e.startswith("guide sequence searched again (no progress)") for e in t2.events)


@pytest.mark.parametrize(
    "corner_deg, clearance, fixed",
    [
        (75.5, 19.99, True),  # sharper than 75 deg, narrower than 2 diagonals (20)
        (-75.5, 19.99, True),  # either way round
        (74.5, 19.99, False),  # not sharp enough
        (75.5, 20.0, False),  # not narrower than 20
        (75.5, 20.01, False),
    ],
)
def test_a_narrow_sharp_corner_fixes_the_target(corner_deg, clearance, fixed):
    a = DEG(corner_deg)
    guide = np.array([[20.0, 10.0], [20.0, 30.0], [20 + 20 * math.sin(a), 30 + 20 * math.cos(a)]])
    g = np.zeros((60, 60), np.uint8)
    p = PlannerParams().resolved(SMALL, 40.0, 120.0)
    f = GuideFollower(guide, np.full(g.shape, clearance), g, SMALL, p)
    assert f.fixed == [False, fixed, False]


def test_a_sharp_turn_split_over_close_guide_points_is_one_corner():
    # SMALL: switch radius 10, lookahead 12 -> guide points under 12 apart are one corner.
    # A right angle (+y to +x) split into two 45 deg points 6 apart: the first carries the
    # whole 90 deg (so a narrow one is held, and the speed is 5 cos^2 45 = 2.5), the second
    # its own 45; 13 apart they are two corners of 45 deg (5 cos^2 22.5 = 4.27), none held
    p = PlannerParams().resolved(SMALL, 100.0, 200.0)
    assert _corner_reach(p) == 12.0
    g = np.zeros((80, 80), np.uint8)
    narrow = np.full(g.shape, 15.0)  # under 2 diagonals (20)
    for gap, first in ((6.0, 90.0), (13.0, 45.0)):
        d = gap / math.sqrt(2.0)
        guide = np.array([[20.0, 10.0], [20.0, 40.0], [20.0 + d, 40.0 + d], [60.0, 40.0 + d]])
        turns = _corner_turns(guide, _corner_reach(p))
        assert [math.degrees(t) for t in turns] == pytest.approx([0.0, first, 45.0, 0.0])
        f = GuideFollower(guide, narrow, g, SMALL, p)
        assert f.fixed == [False, first > 75.0, False, False]
        roomy = GuideFollower(guide, np.full(g.shape, 30.0), g, SMALL, p)
        assert roomy.fixed == [False] * 4
        half = 0.5 * DEG(first)
        assert roomy.corner_speed[1] == pytest.approx(max(2.0, 5.0 * math.cos(half) ** 2))
        assert roomy.corner_speed[2] == pytest.approx(5.0 * math.cos(DEG(22.5)) ** 2)


# -- step budget, stall detector, goal region: real plans on an open map ---------------------
@pytest.fixture(scope="module")
def open_road():
    """400 x 400 and empty: the paper's robot from (200, 50) facing +y at speed 4 toward the
    goal (200, 350), 300 cells straight ahead (in sight from the start: mode "goal")."""
    g = np.zeros((400, 400), np.uint8)
    return make_scenario(g, (200, 50), (200, 350), PAPER, start_heading=0.0, start_speed=4.0)


def test_step_budget_formula(open_road):
    # 100 + ceil(4 * guide length / cruise floor)
    assert PlannerParams().resolved(PAPER, 601.0, 1000.0).max_steps == 902  # 100 + ceil(801.3)
    assert PlannerParams().resolved(Robot(min_speed=2.0), 601.0, 1000.0).max_steps == 1302
    assert PlannerParams().resolved(PAPER, math.nan, 1000.0).max_steps == 2767  # 2 * 1000 cells
    assert plan(open_road).params.max_steps == 500  # 100 + 4 * 300 / 3
    # the reactive planner budgets for twice the map's height + width: 1600 -> 100 + 2134
    assert plan(open_road, params=PlannerParams(use_guide=False)).params.max_steps == 2234


def test_a_straight_run_into_the_goal_region(open_road):
    """Speeds by hand: 4 (start), 7, then 10 until the goal approach law
    sqrt(3^2 + 2 * 3 * (distance - 14.142)) drops below 10. From y = 317 (distance 33) it is
    sqrt(9 + 6 * 18.858) = 11.05: 10. From 327 (23): sqrt(9 + 6 * 8.858) = 7.883. From 334.883
    (15.117): sqrt(9 + 6 * 0.975) = 3.853, held at 7.883 - 3 = 4.883 by the acceleration
    limit: y = 339.767, 10.233 from the goal, inside the region (14.142): done at step 31."""
    res = plan(open_road)
    t = res.table
    assert (res.success, res.reason, res.steps) == (True, REACHED, 31)
    v_approach = math.sqrt(9 + 6 * (23 - math.hypot(10, 10)))
    want = [4.0, 7.0] + [10.0] * 27 + [v_approach, v_approach - 3.0]
    np.testing.assert_allclose(t.speed, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(t.y, 50.0 + np.concatenate([[0.0], np.cumsum(want[1:])]), atol=1e-9)
    assert np.all(t.x == 200.0) and set(t.mode.tolist()) == {"start", "goal"}
    # the goal region: every step before the last outside it, the last inside
    dist = np.hypot(t.x - 200.0, t.y - 350.0)
    assert np.all(dist[:-1] > PAPER.goal_region_radius)
    assert (
        dist[-1] == pytest.approx(10.233302659, abs=1e-9) and dist[-1] <= PAPER.goal_region_radius
    )


def test_the_obstacle_inputs_are_steps_at_the_pace_capped_at_six_steps_at_full_speed(open_road):
    """sensor_range 6: distances are capped at 6 * 10 = 60 cells (the nearest edge ahead is
    294.5 cells away), read in steps at the pace max(speed, cruise floor): 60 / 4 = 15 at
    the start's speed 4, 60 / 7 at 7. DG, the distance to the target, is 300 / 10."""
    res = plan(open_road)
    names = FuzzySystem.from_toml().input_names
    rows = [dict(zip(names, res.fuzzy.inputs[k].tolist())) for k in (1, 2)]
    sensors = ("F", "LFN", "RFN", "LFE", "RFE")
    assert {k: rows[0][k] for k in sensors} == dict.fromkeys(sensors, 15.0)
    assert {k: rows[1][k] for k in sensors} == dict.fromkeys(sensors, 60.0 / 7.0)
    assert (rows[0]["HE"], rows[0]["DG"], rows[0]["PT"]) == (0.0, 30.0, 0.0)
    # the clearances are capped there too: at y = 67 every side is over 60 cells off
    assert res.table.clearance[2] == 60.0 and np.all(res.table.clearance <= 60.0)
    # at rest the pace is the cruise floor: 60 / 3 = 20 (a robot at rest reads no wall near)
    rest = make_scenario(
        np.zeros((400, 400), np.uint8), (200, 50), (200, 350), PAPER, start_speed=0.0
    )
    first = dict(zip(names, plan(rest).fuzzy.inputs[1].tolist()))
    assert {k: first[k] for k in sensors} == dict.fromkeys(sensors, 20.0)


def test_the_stall_detector_fires_at_its_exact_step(open_road):
    # the progress asked for is at most a quarter of what the robot covers at max speed in
    # stall_steps steps (a slow robot moving as fast as it can is not stalled):
    # 1e6 cells over 5 steps of the paper's robot (max speed 10) becomes 0.25 * 5 * 10
    p = PlannerParams(stall_steps=5, stall_progress=1e6).resolved(PAPER, 300.0, 400.0)
    assert p.stall_progress == 12.5
    # no progress of 12.5 cells: the best stays the start (step 1) and the detector fires at
    # the first step k with k - 1 >= 5, step 6; progress of 12.5 or less does not reset it
    guard = _Progress(100.0, p, None, None)
    assert [guard.stalled(k, 100.0 - 12.0 * (k == 3)) for k in range(2, 7)] == [
        False, False, False, False, True,
    ]  # fmt: skip
    guard = _Progress(100.0, p, None, None)
    assert not any(guard.stalled(k, 100.0 - 12.6 * (k - 1)) for k in range(2, 30))
    # in a plan: the default (80 steps, 1 cell) lets the 31-step run through
    assert plan(open_road).success
    # and 1e6 cells in 5 steps, capped to 12.5, does not stop a robot driving at 4-10 a step
    assert plan(open_road, params=PlannerParams(stall_steps=5, stall_progress=1e6)).success


# -- the fuzzy system -------------------------------------------------------------------------
def test_the_rule_base_declares_8_inputs_25_terms_31_rules_and_turn():
    fis = FuzzySystem.from_toml()
    assert fis.input_names == ["F", "LFN", "RFN", "LFE", "RFE", "HE", "DG", "PT"]
    assert (fis.n_terms, fis.n_rules) == (25, 31)
    assert fis.as_dict()["output"]["name"] == "TURN"
