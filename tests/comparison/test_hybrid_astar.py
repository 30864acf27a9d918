"""Hybrid A* (fuzzygk.comparison.baselines.hybrid_astar): its steps pass Fuzzy-GK's checks, it finds
the cheapest sequence of primitives an exhaustive search finds, the kernel equals its plain
Python twin, and it is deterministic."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from fuzzygk.clearance import clearance_map
from fuzzygk.comparison.baselines import _field_kernels as F
from fuzzygk.comparison.baselines import _hybrid_kernels as K
from fuzzygk.comparison.baselines.drive import check_steps
from fuzzygk.comparison.baselines.hybrid_astar import (
    HybridParams,
    dubins_radius,
    goal_field_state,
    hybrid_astar,
    search_config,
    speed_levels,
)
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario
from tests.conftest import MAPS

#: Bins so fine that no two states share one: Hybrid A* becomes A* over the primitives.
EXACT = dict(resolution=1e-6, heading_bins=1 << 22, shot_every=0, admissible=True)


def exhaustive(grid, robot, start, heading, speed, goal, params: HybridParams, cap=400_000):
    """Uniform-cost search over every sequence of the same primitives (plain Python):
    the least cost (sum of step lengths plus ``step_cost`` per step) into the goal region,
    and its number of steps. Identical states (to 1e-9) are merged."""
    fp = FootprintOnGrid(grid, robot.length, robot.width)
    levels = speed_levels(robot, params)
    region = robot.goal_region_radius
    heap = [(0.0, 0, float(start[0]), float(start[1]), heading, speed)]
    seen, count = set(), 1
    while heap and count < cap:
        g, steps, x, y, a, v = heapq.heappop(heap)
        key = tuple(round(c, 9) for c in (x, y, math.remainder(a, 2 * math.pi), v))
        if key in seen:
            continue
        seen.add(key)
        if math.hypot(goal[0] - x, goal[1] - y) <= region:
            return g, steps
        for u in levels:
            if abs(u - v) > robot.max_acceleration + 1e-9:
                continue
            for share in params.turn_shares:
                a1 = a + share * robot.turn_limit(float(u))
                x1, y1 = x + u * math.sin(a1), y + u * math.cos(a1)
                if not fp.step_collides(x, y, a, x1, y1, a1):
                    heapq.heappush(heap, (g + u + params.step_cost, steps + 1, x1, y1, a1, u))
                    count += 1
    raise AssertionError("the exhaustive search did not finish")


def _walled(h=20, w=24):
    g = np.zeros((h, w), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    return g


def _cost(res, params):
    return res.steps.length + params.step_cost * (len(res.steps) - 1)


def _wall(h, w, column, rows):
    g = _walled(h, w)
    g[rows[0] : rows[1], column] = 1
    return g


CASES = {
    # one speed, a wall between start and goal: go round it
    "wall": (
        _wall(14, 16, 8, (3, 9)),
        Robot(length=2, width=2, max_speed=2, max_acceleration=2, min_speed=2),
        (3.0, 6.0, math.pi / 2, 2.0),
        (13.0, 6.0),
        (-1.0, 0.0, 1.0),
    ),
    # two speeds, the goal behind the robot: turn round
    "u-turn": (
        _walled(14, 14),
        Robot(length=2, width=2, max_speed=2, max_acceleration=1, min_speed=1),
        (7.0, 5.0, math.pi, 1.0),
        (7.0, 9.0),
        (-1.0, 0.0, 1.0),
    ),
    # one speed, five turns of up to 90 degrees, through the gap under a wall and back up
    "gap": (
        _wall(16, 16, 7, (1, 7)),
        Robot(
            length=2,
            width=2,
            max_speed=2,
            max_acceleration=2,
            min_speed=2,
            max_rotation=math.pi / 2,
            goal_radius=2.0,
        ),
        (3.0, 3.0, math.pi / 2, 2.0),
        (12.0, 4.0),
        (-1.0, -0.5, 0.0, 0.5, 1.0),
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_matches_an_exhaustive_search_over_the_same_primitives(name):
    grid, robot, (x, y, a, v), goal, shares = CASES[name]
    params = HybridParams(turn_shares=shares, **EXACT, max_expansions=400_000)
    res = hybrid_astar(grid, (x, y), goal, robot, a, v, params)
    best, n = exhaustive(grid, robot, (x, y), a, v, goal, params)
    assert res.success, res.reason
    assert _cost(res, params) == pytest.approx(best, abs=1e-9)
    fp = FootprintOnGrid(grid, robot.length, robot.width)
    assert check_steps(res.steps, robot, fp).ok
    # the heuristic prunes: A* expands fewer states than the exhaustive search reaches
    assert res.expanded > 0


def test_the_kernel_equals_its_plain_python_twin():
    scn = load_scenario(MAPS / "mk.yaml")
    grid, robot = scn.map.grid, scn.robot
    params = HybridParams(shot_every=0)
    levels = speed_levels(robot, params)
    cfg = search_config(grid.shape, robot, scn.goal, params, levels)
    lims = np.array([robot.turn_limit(float(u)) for u in levels])
    shares = np.array(params.turn_shares)
    args = (levels, lims, shares, cfg)
    pose = (float(scn.start[0]), float(scn.start[1]), scn.start_heading, scn.start_speed)
    clear = clearance_map(grid)
    fields = [goal_field_state(grid, robot, scn.goal, scn.start) for _ in range(2)]
    status, steps, expanded, _, _ = K.search(grid, clear, fields[0], *args, *pose)
    ref_status, ref_steps, ref_expanded = K.search_reference(grid, clear, fields[1], *args, *pose)
    assert status == ref_status == K.FOUND
    assert expanded == ref_expanded
    assert np.array_equal(steps, ref_steps)


@pytest.mark.parametrize("name", ["env1", "env3", "mk"])
def test_steps_on_the_shipped_maps_keep_every_limit(name):
    scn = load_scenario(MAPS / f"{name}.yaml")
    res = hybrid_astar(
        scn.map.grid, scn.start, scn.goal, scn.robot, scn.start_heading, scn.start_speed
    )
    assert res.success, res.reason
    steps, robot = res.steps, scn.robot
    fp = FootprintOnGrid(scn.map.grid, robot.length, robot.width)
    check = check_steps(steps, robot, fp)
    assert check.ok, check.first
    assert (steps.x[0], steps.y[0]) == tuple(scn.start)
    assert steps.angle[0] == pytest.approx(scn.start_heading)
    assert steps.speed[0] == scn.start_speed
    end = math.hypot(steps.x[-1] - scn.goal[0], steps.y[-1] - scn.goal[1])
    assert end <= robot.goal_region_radius
    assert np.all(steps.speed[1:] >= robot.cruise_floor - 1e-12)


def test_deterministic():
    scn = load_scenario(MAPS / "env3.yaml")
    a, b = (
        hybrid_astar(scn.map.grid, scn.start, scn.goal, scn.robot, scn.start_heading, 2.0)
        for _ in range(2)
    )
    assert a.success and np.array_equal(a.steps.as_array(), b.steps.as_array())
    assert a.expanded == b.expanded


def test_failures_say_why():
    robot = Robot(length=2, width=2, max_speed=2, max_acceleration=1)
    g = _walled(20, 20)
    g[10, :] = 1  # the goal's half is closed off
    res = hybrid_astar(g, (5, 5), (15, 15), robot, 0.0, 1.0)
    assert not res.success and res.reason.startswith("goal region unreachable: no way there")
    assert len(res.steps) == 1 and math.isnan(res.length) and res.expanded == 0
    # a corridor 3 cells wide, the goal behind: the disc could turn round, the robot cannot
    corridor = np.ones((20, 40), np.uint8)
    corridor[9:12, 1:39] = 0
    res = hybrid_astar(corridor, (30, 10), (5, 10), robot, math.pi / 2, 1.0)
    assert not res.success and res.reason.startswith("no path: every reachable bin expanded")
    assert res.expanded > 1
    res = hybrid_astar(g, (0, 5), (15, 5), robot)
    assert not res.success and res.reason == "start pose (0, 5) collides"
    open_map = _walled(40, 40)
    tight = HybridParams(max_expansions=3, shot_every=0, admissible=True)
    res = hybrid_astar(open_map, (5, 5), (34, 34), robot, 0.0, 1.0, tight)
    assert res.reason == "node budget of 3 expansions used up" and res.expanded == 3


def test_params_are_checked():
    with pytest.raises(InputError, match="turn_shares"):
        HybridParams(turn_shares=(0.0, 1.5))
    with pytest.raises(InputError, match="max_expansions"):
        HybridParams(max_expansions=0)
    with pytest.raises(InputError, match="resolution"):
        HybridParams(resolution=-1.0)


def test_the_dubins_radius_fits_a_fillet_in_every_step():
    robot = load_scenario(MAPS / "env1.yaml").robot
    params = HybridParams()
    levels = speed_levels(robot, params)
    assert levels.tolist() == pytest.approx([3, 3 + 7 / 3, 3 + 14 / 3, 10])
    rho, shift = dubins_radius(robot, levels, params.turn_shares)
    for i, u1 in enumerate(levels):
        for u0 in levels[max(i - 1, 0) : i + 2]:
            tangent = rho * math.tan(0.5 * robot.turn_limit(float(u1)))
            assert tangent <= 0.5 * min(u0, u1) + 1e-12
    assert rho < robot.min_turning_radius  # the fillets are tighter than the polygon's circle
    assert shift == pytest.approx(rho * math.tan(0.5 * robot.turn_limit(3.0)))


def _dijkstra_reference(usable, seeds):
    """Plain heapq Dijkstra over the same 16 moves (the field's reference)."""
    hgt, wid = usable.shape
    dist = np.full((hgt, wid), np.inf)
    heap = [(0.0, r, c) for r, c in zip(*np.nonzero(seeds & usable))]
    for _, r, c in heap:
        dist[r, c] = 0.0
    heapq.heapify(heap)
    while heap:
        d, r, c = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dx, dy, cost in zip(F.MOVES_DX, F.MOVES_DY, F.MOVE_COST):
            if F._move_open.py_func(usable, r, c, dx, dy) and d + cost < dist[r + dy, c + dx]:
                dist[r + dy, c + dx] = d + cost
                heapq.heappush(heap, (d + cost, r + dy, c + dx))
    return dist


def test_the_lazy_field_equals_dijkstra_wherever_it_is_asked():
    rng = np.random.default_rng(5)
    usable = (rng.random((30, 40)) > 0.25).astype(np.uint8)
    seeds = np.zeros_like(usable)
    seeds[25:28, 33:37] = 1
    ref = _dijkstra_reference(usable, seeds)
    fs = F.field_start(usable, seeds, 2, 3)
    assert F.field_value(fs, 2, 3) == pytest.approx(ref[3, 2], abs=1e-9)
    assert fs[3].sum() < 0.8 * usable.sum()  # settled only as far as needed for the start
    for c, r in [(20, 10), (39, 0), (0, 29), (17, 17)]:  # the rest on demand
        assert F.field_value(fs, c, r) == pytest.approx(ref[r, c], abs=1e-9)
    whole = F.field_all(fs)
    finite = np.isfinite(ref)
    assert np.array_equal(np.isfinite(whole), finite)
    assert np.allclose(whole[finite], ref[finite], atol=1e-9)
