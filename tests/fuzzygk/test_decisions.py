"""One test per decision the paper leaves open (README, "Decisions the paper leaves open")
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
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.guide import search_graph, turning_price
from fuzzygk.motion import choose_step, governor, speed_law, viable
from fuzzygk.params import PlannerParams
from fuzzygk.planner import REACHED, _StallWatch, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.search_space import default_merge_radius, marker_fits
from fuzzygk.stages import build_search_space
from fuzzygk.target import GuideFollower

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
    # sqrt(24) = 4.899; the next speed is held to 10 - 3 = 7 by the acceleration limit
    v_next, v_target = speed_law(PAPER, 10.0, 0.0, 5.0, 1000.0)
    assert v_target == pytest.approx(math.sqrt(24.0), abs=1e-12)
    assert v_next == 7.0
    # from 5 the same ceiling is reached: max(4.899, 5 - 3)
    assert speed_law(PAPER, 5.0, 0.0, 5.0, 1000.0)[0] == pytest.approx(math.sqrt(24), abs=1e-12)
    # nothing ahead within a cell: ceiling 0, the cruise floor holds the speed at 3
    assert speed_law(PAPER, 3.0, 0.0, 0.5, 1000.0) == (3.0, 0.0)


def test_turn_ceiling_and_acceleration():
    # a turn of 40 deg is 2/3 of max_rotation: v_turn = 10 (1 - 2/3) / (1 - 0.5) = 6.667, the
    # speed at which 40 deg is the limit (60 (1 - 0.5 * 0.6667) = 40)
    v_next, v_target = speed_law(PAPER, 10.0, DEG(40.0), 100.0, 1000.0)
    assert v_target == pytest.approx(20.0 / 3.0, abs=1e-12)
    assert v_next == 7.0  # max(6.667, 10 - 3)
    assert PAPER.turn_limit(v_target) == pytest.approx(DEG(40.0), abs=1e-12)
    # open road from 4: 4 + 3 = 7, then 10 (Table 1: speeds 4, 7, 10)
    assert speed_law(PAPER, 4.0, 0.0, 100.0, 1000.0) == (7.0, 10.0)
    assert speed_law(PAPER, 7.0, 0.0, 100.0, 1000.0) == (10.0, 10.0)


def test_goal_approach_ceiling():
    # d_goal = 2 cells to the goal region: sqrt(v_floor^2 + 2 a d) = sqrt(9 + 12) = sqrt(21)
    v_next, v_target = speed_law(PAPER, 5.0, 0.0, 100.0, 2.0)
    assert v_target == pytest.approx(math.sqrt(21.0), abs=1e-12)
    assert v_next == pytest.approx(math.sqrt(21.0), abs=1e-12)
    # at the region's edge it is the cruise floor, sqrt(9) = 3
    assert speed_law(PAPER, 3.0, 0.0, 100.0, 0.0) == (3.0, 3.0)


# -- the step and the governor -----------------------------------------------------------------
class Footprint:
    """A stand-in for FootprintOnGrid whose collisions are given by rules: ``blocked(turn,
    speed)`` for the steps from ``start``, ``dead(x, y)`` for poses from which every step
    collides (dead ends)."""

    def __init__(self, start, blocked=lambda t, s: False, dead=lambda x, y: False):
        self.start, self.blocked, self.dead = start, blocked, dead

    def step_collides(self, x0, y0, a0, x1, y1, a1):
        if (x0, y0) == self.start:
            return self.blocked(a1 - a0, math.hypot(x1 - x0, y1 - y0))
        return self.dead(x0, y0)


START = (50.0, 50.0)
TURNS = PlannerParams().governor_turns  # 12 turns per side


def test_the_turn_limit_is_taken_at_the_new_speed():
    """From v = 4 a fuzzy turn of 1 rad (57 deg) asks for v_turn = 10 (1 - 0.955) / 0.5 =
    0.90, held at the cruise floor 3: the turn is clipped to turn_limit(3) = 51 deg, not to
    turn_limit(4) = 48 deg."""
    step = choose_step(Footprint(START), PAPER, (*START, 0.0, 4.0), 1.0, 100.0, 1000.0, TURNS)
    assert step.speed == 3.0
    assert step.turn == pytest.approx(DEG(51.0), abs=1e-12)
    assert step.governor == ""
    assert (step.x, step.y) == pytest.approx(
        (50 + 3 * math.sin(DEG(51)), 50 + 3 * math.cos(DEG(51)))
    )


def test_the_governor_takes_the_nearest_clear_turn_at_the_highest_speed():
    # at v = 10: 2 * 12 + 1 turns over +-30 deg, 2.5 deg apart. Every turn right of -11 deg
    # collides; nearest to the fuzzy +5 deg of those left is -12.5 deg
    fpt = Footprint(START, blocked=lambda t, s: t > DEG(-11.0))
    step = choose_step(fpt, PAPER, (*START, 0.0, 10.0), DEG(5.0), 100.0, 1000.0, TURNS)
    assert step.turn == pytest.approx(DEG(-12.5), abs=1e-12) and step.speed == 10.0
    assert step.governor == "governor: fuzzy step collided"
    # every turn at 10 collides: the next speed tried is 8.5 (10 down to 10 - 3 in 2 steps),
    # where the limit is 60 (1 - 0.425) = 34.5 deg, the turns 34.5 / 12 = 2.875 deg apart:
    # nearest to 5 deg is 5.75 deg (0.75 away; 2.875 is 2.125 away)
    fpt = Footprint(START, blocked=lambda t, s: s > 9.0)
    t, s = governor(fpt, PAPER, *START, 0.0, 10.0, 10.0, DEG(5.0), TURNS)
    assert s == 8.5 and t == pytest.approx(DEG(5.75), abs=1e-12)
    # then 7; nothing clear at all: boxed in
    fpt = Footprint(START, blocked=lambda t, s: s > 7.5)
    assert governor(fpt, PAPER, *START, 0.0, 10.0, 10.0, 0.0, TURNS)[1] == 7.0
    assert (
        choose_step(
            Footprint(START, blocked=lambda t, s: True),
            PAPER,
            (*START, 0.0, 10.0),
            0.0,
            100.0,
            1000.0,
            TURNS,
        )
        is None
    )


def test_the_governor_prefers_a_step_that_is_not_a_dead_end():
    """A robot whose turns are exact binary fractions: max rotation 1.5 rad, so at full speed
    the limit is 1.5 (1 - 0.5) = 0.75 and the 25 candidate turns are 0.0625 apart, exactly.
    The straight step ends at (50, 60), from where every step collides; of the other turns
    -0.0625 and +0.0625 are equally near 0: the tie goes to the smaller, the right turn."""
    robot = Robot(max_rotation=1.5)

    def dead(x, y):
        return (x, y) == (50.0, 60.0)

    pose = (*START, 0.0, 10.0)
    step = choose_step(Footprint(START, dead=dead), robot, pose, 0.0, 100.0, 1000.0, TURNS)
    assert (step.turn, step.speed) == (-0.0625, 10.0)
    assert step.governor == "governor: fuzzy step led to a dead end"
    # when every step is a dead end the nearest merely clear one is taken: straight on
    everywhere = Footprint(START, dead=lambda x, y: True)
    step = choose_step(everywhere, robot, pose, 0.0, 100.0, 1000.0, TURNS)
    assert (step.turn, step.speed) == (0.0, 10.0)
    assert step.governor == "governor: fuzzy step led to a dead end"


def test_a_pose_is_viable_when_a_step_at_the_slowest_reachable_speed_is_clear():
    """From v = 10 the slowest next speed is 10 - 3 = 7, where the limit is 60 (1 - 0.35) =
    39 deg; the look-ahead tries 0, +-1/4, +-1/2, +-3/4 and +-1 of it."""
    assert viable(Footprint(START, blocked=lambda t, s: s > 7.5), PAPER, *START, 0.0, 10.0)
    assert not viable(Footprint(START, blocked=lambda t, s: s < 7.5), PAPER, *START, 0.0, 10.0)
    for share, tried in [(1.0, True), (-0.75, True), (0.25, True), (0.6, False)]:

        def only(t, s, share=share):
            return abs(t - share * DEG(39.0)) > 1e-9

        assert viable(Footprint(START, blocked=only), PAPER, *START, 0.0, 10.0) == tried, share
    # from v = 4 the slowest is the cruise floor 3 (not 4 - 3 = 1): limit 51 deg
    at_floor = Footprint(START, blocked=lambda t, s: abs(s - 3.0) > 1e-9)
    assert viable(at_floor, PAPER, *START, 0.0, 4.0)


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


# -- guide following ------------------------------------------------------------------------
#: An 8 x 6 robot with max speed 5: diagonal 10, so the switch radius is max(5, 10) = 10,
#: the blend distance 3 * 5 = 15 and the narrow clearance 2 * 10 = 20.
SMALL = Robot(length=8, width=6, max_speed=5, max_acceleration=2)
GUIDE = np.array([[10.0, 10.0], [10.0, 50.0], [50.0, 50.0], [50.0, 90.0]])


@pytest.fixture(scope="module")
def walled():
    """100 x 100, a block x in [19.5, 40.5], y in [54.5, 85.5] hiding the goal (50, 90) from
    the first leg of GUIDE; its clearance map."""
    g = np.zeros((100, 100), np.uint8)
    g[55:86, 20:41] = 1
    return g, clearance_map(g)


def follower(walled, **params):
    g, c = walled
    p = PlannerParams(**params).resolved(SMALL, 120.0, 200.0)
    return GuideFollower(GUIDE, c, g, SMALL, p)


def test_resolved_radii_of_the_small_robot():
    p = PlannerParams().resolved(SMALL, 120.0, 200.0)
    assert (p.switch_radius, p.blend_distance, p.narrow_clearance) == (10.0, 15.0, 20.0)
    # the max of speed and diagonal: a fast small robot switches at its speed
    fast = Robot(length=4, width=3, max_speed=8, max_acceleration=2)  # diagonal 5
    assert PlannerParams().resolved(fast, 120.0, 200.0).switch_radius == 8.0


def test_a_guide_point_counts_as_reached_just_inside_the_switch_radius(walled):
    # approaching (10, 50) along x = 10 (not passed: (x - 10) * 40 = 0), goal not in sight
    inside = follower(walled, narrow_clearance=0.0)
    t = inside.target(10.0, 50.0 - 9.99)
    assert inside.i == 2 and t.events == ["guide point 1 reached; next is 2"]
    assert (t.x, t.y, t.mode) == (50.0, 50.0, "blend")  # 41.2 from (50, 50): no blending yet
    for d in (10.0, 10.01):  # on the radius (d < 10 is the test) and just outside
        out = follower(walled, narrow_clearance=0.0)
        assert out.target(10.0, 50.0 - d).events == [] and out.i == 1, d


def test_the_temporary_target_blends_within_three_steps_at_full_speed(walled):
    # w = 1 - d / 15 of the way from (10, 50) toward (50, 50)
    cases = {
        10.0: 10 + 40 / 3,
        10.01: 10 + 40 * (1 - 10.01 / 15),
        12.0: 18.0,
        15.0: 10.0,
        30.0: 10.0,
    }
    for d, x in cases.items():
        t = follower(walled, narrow_clearance=0.0).target(10.0, 50.0 - d)
        assert (t.x, t.y, t.mode) == (pytest.approx(x, abs=1e-12), 50.0, "blend"), d


def test_the_target_locks_on_the_goal_once_it_is_in_sight(walled):
    f = follower(walled, narrow_clearance=0.0)
    assert f.target(10.0, 20.0).mode == "blend"
    t = f.target(48.0, 50.0)  # the segment to (50, 90) stays 7.5 cells right of the block
    assert (t.x, t.y, t.mode, f.i) == (50.0, 90.0, "goal", 3)
    assert t.events == ["goal in line of sight: target locked on the goal"]
    assert f.target(10.0, 20.0).mode == "goal"  # and stays locked
    reactive = follower(walled, use_guide=False).target(10.0, 20.0)
    assert (reactive.x, reactive.y, reactive.mode) == (50.0, 90.0, "reactive")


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


def test_the_sensors_read_six_steps_at_full_speed_and_no_more(open_road):
    """sensor_range 6: distances are capped at 6 * 10 = 60 cells, read as 6.0 steps; the
    nearest edge ahead is 294.5 cells away. DG, the distance to the target, is 300 / 10."""
    res = plan(open_road)
    names = FuzzySystem.from_toml().input_names
    step2 = dict(zip(names, res.fuzzy.inputs[1].tolist()))
    assert {k: step2[k] for k in ("F", "LFN", "RFN", "LFE", "RFE")} == dict.fromkeys(
        ("F", "LFN", "RFN", "LFE", "RFE"), 6.0
    )
    assert (step2["HE"], step2["DG"], step2["PT"]) == (0.0, 30.0, 0.0)
    # the clearances are capped there too: at y = 67 every side is over 60 cells off
    assert res.table.clearance[2] == 60.0 and np.all(res.table.clearance <= 60.0)


def test_the_stall_detector_fires_at_its_exact_step(open_road):
    # no step makes 1e6 cells of progress: the best stays the start (step 1) and the plan
    # stops at the first step k with k - 1 >= 5, step 6
    res = plan(open_road, params=PlannerParams(stall_steps=5, stall_progress=1e6))
    assert (res.success, res.steps) == (False, 6)
    assert res.reason == "stalled: no progress along the guide sequence for 5 steps (guide point 1)"
    # the default (80 steps, 1 cell) lets the 31-step run through
    assert plan(open_road).success


def test_the_stall_watch_counts_steps_since_the_last_real_progress():
    w = _StallWatch(100.0, 1.0)
    # progress means remaining < best - 1: 99.0 is not (equal), 98.99 is (best 98.99 at step
    # 4); then 97.99 is not: 3 steps since step 4 at step 7 -> stalled
    seq = [(2, 99.5), (3, 99.0), (4, 98.99), (5, 98.5), (6, 98.0), (7, 97.99)]
    assert [w.stalled(k, rem, 3) for k, rem in seq] == [False] * 5 + [True]


# -- the fuzzy system -------------------------------------------------------------------------
def test_the_rule_base_declares_8_inputs_25_terms_31_rules_and_turn():
    fis = FuzzySystem.from_toml()
    assert fis.input_names == ["F", "LFN", "RFN", "LFE", "RFE", "HE", "DG", "PT"]
    assert (fis.n_terms, fis.n_rules) == (25, 31)
    assert fis.as_dict()["output"]["name"] == "TURN"
