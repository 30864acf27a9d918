"""Starts that do not face the route, corridors, re-plans: the mechanisms of the step loop
that keep real maps from boxing the robot in, making it circle, or zigzag."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.guide import graph_nodes, lazy_guide
from fuzzygk.params import PlannerParams
from fuzzygk.planner import REACHED, _Progress, plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.stages import build_search_space
from fuzzygk.target import GuideFollower
from tests.fuzzygk.test_planner import assert_every_step_within_limits

ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5, max_rotation=math.radians(60))


def corridor_dead_end():
    """A corridor 10 cells wide along x, closed at x = 80: the 4 x 4 robot can turn on the
    spot (disc radius 2.83) but not drive a U-turn arc at speed (radius 1.82 at the floor
    needs its swept footprint too)."""
    g = np.ones((30, 90), np.uint8)
    g[10:20, 5:80] = 0
    return g


def test_a_start_at_rest_facing_the_dead_end_turns_on_the_spot_then_drives_straight():
    g = corridor_dead_end()
    scn = make_scenario(
        g, (74.5, 14.5), (12.5, 14.5), ROBOT, start_heading=math.pi / 2, start_speed=0.0
    )
    res = plan(scn)
    assert res.success, res.reason
    t = res.table
    spot = [k for k in range(len(t)) if "turn on the spot" in t.fallback[k]]
    # it turns on the spot first, at half of max_rotation (30 deg) a step, until the target
    # is within what it can correct driving off (48.75 deg): 180 - 48.75 -> 5 turns
    n = len(spot)
    assert spot == list(range(1, n + 1)) and n == 5
    assert np.all(t.speed[1 : n + 1] == 0.0)
    assert np.all((t.x[1 : n + 1] == 74.5) & (t.y[1 : n + 1] == 14.5))
    assert np.all(np.abs(t.turn[1 : n + 1]) <= math.radians(30.0) + 1e-12)
    assert math.degrees(abs(t.turn[1 : n + 1].sum())) >= 180.0 - 48.75
    assert t.speed[n + 1] == ROBOT.max_acceleration  # then it drives off
    # and goes straight down the corridor: no detour
    straight = 74.5 - 12.5
    assert res.path_length + math.hypot(t.x[-1] - 12.5, t.y[-1] - 14.5) == pytest.approx(
        straight, rel=0.01
    )
    assert_every_step_within_limits(res)


def test_a_car_like_robot_cannot_turn_round_in_the_dead_end():
    g = corridor_dead_end()
    car = Robot(**{**ROBOT.__dict__, "turn_in_place": False})
    scn = make_scenario(
        g, (74.5, 14.5), (12.5, 14.5), car, start_heading=math.pi / 2, start_speed=0.0
    )
    res = plan(scn)
    assert not res.success
    assert res.reason.startswith(("boxed in", "stalled"))
    assert_every_step_within_limits(res)


def test_the_guide_search_from_rest_pays_no_turning_price_for_its_first_move():
    g = corridor_dead_end()
    c = clearance_map(g)
    free = build_search_space(g, ROBOT, (74.5, 14.5), (12.5, 14.5), None, clearance=c)
    facing = build_search_space(g, ROBOT, (74.5, 14.5), (12.5, 14.5), math.pi / 2, clearance=c)
    assert free.guide.found and facing.guide.found
    # a straight corridor: the guide runs straight to the goal, and the first move's
    # U-turn (pi) costs 2 pi r / pi * pi = 2 pi r only when the heading is given
    assert free.guide.turning_cost == pytest.approx(0.0, abs=1e-9)
    r = ROBOT.min_turning_radius
    assert facing.guide.turning_cost == pytest.approx(2.0 * math.pi * r, rel=1e-9)


def test_a_start_at_rest_plans_its_guide_with_a_free_heading():
    g = corridor_dead_end()
    scn = make_scenario(
        g, (74.5, 14.5), (12.5, 14.5), ROBOT, start_heading=math.pi / 2, start_speed=0.0
    )
    assert plan(scn).search.guide.turning_cost == pytest.approx(0.0, abs=1e-9)
    moving = make_scenario(g, (74.5, 14.5), (12.5, 14.5), ROBOT, start_heading=-math.pi / 2)
    assert plan(moving).search.guide.turning_cost == pytest.approx(0.0, abs=1e-9)  # facing it


def two_rooms():
    """Two rooms joined by a door in a wall at x = 40..44, the door at y = 10..20."""
    g = np.zeros((60, 90), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[:, 40:45] = 1
    g[10:20, 40:45] = 0
    return g


def test_the_guide_is_searched_again_when_the_robot_loses_sight_of_its_next_point():
    g = two_rooms()
    c = clearance_map(g)
    space = build_search_space(g, ROBOT, (20.5, 15.5), (70.5, 45.5), 0.0, clearance=c)
    p = PlannerParams(blind_steps=2).resolved(ROBOT, space.guide.length, 150.0)
    fp = FootprintOnGrid(g, 4, 4, clearance=c)
    follower = GuideFollower(np.asarray(space.guide.points), c, g, ROBOT, p)
    progress = _Progress(follower.remaining(20.5, 15.5), p, space, fp)
    # a pose deep in the left room, behind the wall from the door's guide point
    pose = (20.5, 50.5, 0.0, 2.0)
    t = follower.target(pose[0], pose[1], 2.0)
    assert follower.lost(pose[0], pose[1])
    same, _ = progress.replanned(2, pose, follower, t, (70.5, 45.5))
    assert same is follower  # one step blind: not yet
    new, t2 = progress.replanned(3, pose, follower, t, (70.5, 45.5))
    assert new is not follower and progress.replans == 1
    assert new.g[0] == (20.5, 50.5)  # the new guide starts at the robot
    assert any("guide sequence searched again" in e for e in t2.events)
    assert not new.lost(pose[0], pose[1])
    # the search again is the lazy guide from that pose with the heading given
    nodes = graph_nodes((20.5, 50.5), (70.5, 45.5), space.markers.points)
    _, again, _ = lazy_guide(c, ROBOT, nodes, 0.0, grid=g)
    assert [tuple(q) for q in again.points.tolist()] == new.g
    # and no more than max_replans times
    capped = _Progress(1e9, PlannerParams(max_replans=0).resolved(ROBOT, 100.0, 150.0), space, fp)
    for step in range(2, 10):
        assert capped.replanned(step, pose, follower, t, (70.5, 45.5))[0] is follower


def corridor(w, a, b, c):
    """A corridor ``w`` wide with two right-angle bends: legs ``a`` along x, ``b`` along y,
    ``c`` along x again; (grid, start at one end, goal at the other)."""
    h, wd = b + 2 * w + 10, a + c + w + 10
    g = np.ones((h, wd), np.uint8)
    y0 = 5
    g[y0 : y0 + w, 5 : 5 + a + w] = 0
    g[y0 : y0 + b + 2 * w, 5 + a : 5 + a + w] = 0
    g[y0 + b + w : y0 + b + 2 * w, 5 + a : 5 + a + w + c] = 0
    return g, (5 + w / 2, y0 + w / 2), (5 + a + w + c - w / 2, y0 + b + 1.5 * w)


def turn_chatter(res) -> float:
    """Mean |change of turn| per step, degrees (the robustness benchmark's measure)."""
    return math.degrees(np.abs(np.diff(res.table.turn[1:])).mean())


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(10, 20),
    st.integers(40, 100),
    st.integers(30, 80),
    st.integers(40, 100),
    st.floats(-math.pi, math.pi),
)
def test_random_corridors_from_rest_succeed_within_every_limit_without_zigzag(w, a, b, c, heading):
    """Every plan in a random bent corridor, from rest with any heading, succeeds within
    every limit, and its mean |change of turn| stays under the benchmark's p95 target."""
    g, start, goal = corridor(w, a, b, c)
    res = plan(make_scenario(g, start, goal, ROBOT, start_heading=heading, start_speed=0.0))
    assert res.success and res.reason == REACHED
    assert_every_step_within_limits(res)
    assert turn_chatter(res) <= 10.0


def test_the_median_corridor_run_changes_its_turn_by_at_most_5_deg_a_step():
    """The benchmark's median target on 21 seeded random corridors."""
    rng = np.random.default_rng(2026)
    chatter = []
    for _ in range(21):
        w, a, b, c = (
            rng.integers(10, 21),
            rng.integers(40, 101),
            rng.integers(30, 81),
            rng.integers(40, 101),
        )
        g, start, goal = corridor(int(w), int(a), int(b), int(c))
        scn = make_scenario(
            g, start, goal, ROBOT, start_heading=rng.uniform(-math.pi, math.pi), start_speed=0.0
        )
        res = plan(scn)
        assert res.success
        chatter.append(turn_chatter(res))
    assert float(np.median(chatter)) <= 5.0, sorted(chatter)


def _room_case(name, entry, heading_deg, k=8):
    from fuzzygk.maps import load_map, load_movingai_scen
    from tests.golden import MOVINGAI

    e = load_movingai_scen(MOVINGAI / f"{name}.scen")[entry]
    grid = load_map(MOVINGAI / f"{name}.map", upscale=k)
    off = (k - 1) / 2
    robot = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5)
    start = (e.start[0] * k + off, e.start[1] * k + off)
    goal = (e.goal[0] * k + off, e.goal[1] * k + off)
    heading = math.radians(heading_deg)
    return make_scenario(grid, start, goal, robot, start_heading=heading, start_speed=0.0)


def test_a_held_corner_is_not_settled_once_the_goal_is_locked():
    """room-64-64-8 x8, entry 271, from rest at -24 deg: the goal comes into sight while a
    corner is held. Were the robot still settling (turn 0) then, it drove straight past
    the corner into a nook and turned to and fro on the spot until it stalled."""
    res = plan(_room_case("room-64-64-8", 271, -23.99232912511514))
    assert res.success, res.reason
    t = res.table
    settling = [j for j, how in enumerate(t.fallback) if how.startswith("settling")]
    assert settling and all(t.mode[j] == "fixed" for j in settling)


def test_a_held_corner_is_settled_straight_so_the_path_does_not_curl_across_itself():
    """room-32-32-4 x8, entry 338, from rest facing -20 deg: the guide turns 104 deg at a
    narrow corner (87, 115.5). Within the switch radius of the held corner the robot brakes
    straight ahead (turn 0, "settling"), stops, turns on the spot and drives on; steering
    onto the point at a crawl instead curled round it and crossed its own approach."""
    from fuzzygk.comparison.metrics import self_crossings

    scn = _room_case("room-32-32-4", 338, -20.065379397157336)
    res = plan(scn)
    assert res.success, res.reason
    assert_every_step_within_limits(res)
    t = res.table
    settling = [j for j, how in enumerate(t.fallback) if how.startswith("settling")]
    assert settling, "the corner was not settled"
    assert all(t.turn[j] == 0.0 for j in settling)
    assert all(t.mode[j] == "fixed" for j in settling)
    assert t.speed[settling[-1]] == 0.0  # it stops there, then turns on the spot
    assert t.fallback[settling[-1] + 1] == "turn on the spot"
    assert len(self_crossings(np.column_stack([t.x, t.y]))) == 0


def test_the_pulled_guide_runs_straight_through_a_row_of_doors():
    """room-64-64-8 x8, entry 466, from rest at -132.5 deg: the markers are sparse, so the
    cheapest sequence of them zigzags through the doors (1.38 x the optimum) and the robot
    followed it, 1.32 x the footprint-aware optimum (227.82 cells, the robustness
    benchmark's string-pulled A* for the half-diagonal disc). The string-pulled guide is
    shorter and the path well within 1.3 of the optimum (under 1.2)."""

    optimum = 227.82405982215838
    scn = _room_case("room-64-64-8", 466, -132.46916549876556)
    res = plan(scn)
    assert res.success, res.reason
    assert_every_step_within_limits(res)
    t = res.table
    rest = math.hypot(t.x[-1] - scn.goal[0], t.y[-1] - scn.goal[1])
    assert (res.path_length + rest) / optimum < 1.2
    assert -1 in res.search.guide.node_indices.tolist()  # points were pulled off markers
    # the search's own guide, unpulled, is longer
    space = build_search_space(
        np.asarray(scn.map.grid, np.uint8), scn.robot, scn.start, scn.goal, None
    )
    assert space.guide.length == res.search.guide.length
    nodes = graph_nodes(scn.start, scn.goal, space.markers.points)
    _, raw, _ = lazy_guide(
        space.clearance, scn.robot, nodes, None, grid=np.asarray(scn.map.grid, np.uint8)
    )
    assert raw.length > 1.35 * optimum > res.search.guide.length


def test_the_robot_keeps_the_guide_in_sight_rather_than_dodge_into_a_pocket(monkeypatch):
    """random-32-32-10 x4, entry 178, from rest at 67.8 deg, on the search's own guide
    (not pulled): it grazes a block (x 35.5..39.5, y 19.5..23.5) 2.1 cells off, the robot
    drifts 1.3 cells to the block's side, and the fuzzy controller dodged it on the side
    away from the guide, into a pocket it could leave only across its own path. Steps
    that keep the next guide points in sight come first (the governor's nearest safe
    one), so it passes the block on the guide's side."""
    import fuzzygk.guide
    from fuzzygk.comparison.metrics import self_crossings

    monkeypatch.setattr(fuzzygk.guide, "PULL_PASSES", 0)
    res = plan(_room_case("random-32-32-10", 178, 67.82102914842079, k=4))
    assert res.success, res.reason
    assert_every_step_within_limits(res)
    t = res.table
    assert -1 not in res.search.guide.node_indices.tolist()  # the search's guide
    assert len(self_crossings(np.column_stack([t.x, t.y]))) == 0
    assert res.steps < 45  # straight on, not into the pocket and back (56 steps)


def test_sees_guide_is_a_thin_line_to_the_next_guide_points():
    # a wall x 39.5..44.5, y -0.5..19.5 (open below): from (20, 10) the guide point
    # (60, 10) is behind it, the one after it (60, 45) in sight; from (30, 5) neither
    g = np.zeros((60, 80), np.uint8)
    g[0:20, 40:45] = 1
    c = clearance_map(g)
    p = PlannerParams().resolved(ROBOT, 100.0, 140.0)
    f = GuideFollower(np.array([(20.0, 45.0), (60.0, 10.0), (60.0, 45.0)]), c, g, ROBOT, p)
    assert f.i == 1
    assert f.sees_guide(20.0, 45.0) and not f.lost(20.0, 45.0)
    assert f.lost(20.0, 10.0) and f.sees_guide(20.0, 10.0)  # (60, 45) seen under the wall
    assert not f.sees_guide(20.0, 10.0, ahead=0)
    assert f.lost(30.0, 5.0) and not f.sees_guide(30.0, 5.0)
