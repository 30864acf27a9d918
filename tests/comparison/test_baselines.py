"""Baseline planners: A* against the MovingAI optima and a heapq reference, exact inflation
and collision kernels against brute force, PRM and RRT reproducible and collision-free, and
the path-quality measures on hand-made paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.clearance import clearance_map
from fuzzygk.comparison.baselines import (
    BaselineResult,
    astar,
    inflate,
    path_quality,
    prm,
    resample,
    rrt,
)
from fuzzygk.comparison.baselines._astar_kernel import (
    MOVES_DX,
    MOVES_DY,
    astar_kernel,
    astar_reference,
)
from fuzzygk.comparison.baselines._collision import (
    point_clearance_reference,
    segment_free_exact,
    segment_free_reference,
    segments_free,
)
from fuzzygk.comparison.baselines._rrt_kernel import rrt_kernel, rrt_reference
from fuzzygk.comparison.baselines.astar import inflate_reference
from fuzzygk.comparison.baselines.prm import MAX_DRAWS_PER_SAMPLE
from fuzzygk.comparison.baselines.quality import path_clearance
from fuzzygk.errors import InputError
from fuzzygk.maps import load_map, load_movingai_scen
from fuzzygk.robot import Robot

MOVINGAI = ["Berlin_1_256", "arena2", "den312d", "room-64-64-8"]
SCENARIOS_PER_MAP = 50


def random_grid(rng, h, w, density):
    return (rng.random((h, w)) < density).astype(np.uint8)


def walled_grid(h=60, w=80):
    """Open map with three bars: a winding free corridor from the top left to the bottom right."""
    g = np.zeros((h, w), dtype=np.uint8)
    g[15:19, 0:60] = 1
    g[30:34, 20:80] = 1
    g[45:49, 0:60] = 1
    return g


def assert_collision_free(grid, path, r, spacing=0.05):
    """Every segment of ``path`` is farther than ``r`` from every obstacle square: the exact
    segment test, and the exact clearance at points ``spacing`` apart."""
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert segment_free_reference(grid, a, b, r), (a, b)
    dense = resample(path, spacing)
    assert point_clearance_reference(grid, dense).min() > r


# -- A* ----------------------------------------------------------------------------------------
def scen_decimals(path):
    """Decimals printed for each scenario's optimal length (arena2.scen truncates to 6
    significant digits, the others print 8 decimals)."""
    lines = path.read_text().splitlines()[1:]
    return [len(line.split()[-1].partition(".")[2]) for line in lines if line.strip()]


@pytest.mark.parametrize("name", MOVINGAI)
def test_astar_reproduces_movingai_optima(movingai, name):
    grid = load_map(movingai / f"{name}.map").grid
    scen_path = movingai / f"{name}.scen"
    scens = load_movingai_scen(scen_path)
    decimals = scen_decimals(scen_path)
    assert len(decimals) == len(scens)
    order = np.argsort([s.optimal_length for s in scens], kind="stable")
    pick = order[np.unique(np.linspace(0, len(scens) - 1, SCENARIOS_PER_MAP).round().astype(int))]
    assert scens[pick[-1]].optimal_length == max(s.optimal_length for s in scens)
    assert len({scens[i].bucket for i in pick}) >= 10  # spread over the buckets
    for i in pick:
        s = scens[i]
        res = astar(grid, s.start, s.goal)
        tol = max(1e-4, 10.0 ** -decimals[i])
        assert res.success, (s, res.reason)
        assert abs(res.length - s.optimal_length) <= tol, (s, res.length)
        assert tuple(res.path[0]) == s.start and tuple(res.path[-1]) == s.goal


def assert_legal_grid_path(usable, path):
    steps = np.diff(path, axis=0).astype(int)
    assert (np.abs(steps).max(axis=1) == 1).all()
    for (x, y), (dx, dy) in zip(path[:-1].astype(int), steps, strict=True):
        assert usable[y + dy, x + dx]
        if dx and dy:  # no corner cutting
            assert usable[y, x + dx] and usable[y + dy, x]


@pytest.mark.parametrize("radius", [0.0, 1.0])
def test_astar_matches_reference_on_random_grids(radius):
    rng = np.random.default_rng(7)
    for _ in range(40):
        grid = random_grid(rng, 12, 15, 0.25)
        usable = inflate(grid, radius) == 0
        free = np.argwhere(usable)
        if len(free) < 2:
            continue
        (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
        ref_cost, ref_path = astar_reference(usable, (sx, sy), (gx, gy))
        res = astar(grid, (sx, sy), (gx, gy), radius)
        # the kernel's own cost, not only the length of the path it returns
        found, cost, _, expanded = astar_kernel(
            usable.astype(np.uint8), int(sx), int(sy), int(gx), int(gy), MOVES_DX, MOVES_DY
        )
        assert expanded == res.expanded
        if math.isinf(ref_cost):
            assert not found and math.isinf(cost)
            assert not res.success and "unreachable" in res.reason
            assert res.path.shape == (0, 2) and math.isnan(res.length)
            continue
        assert found and res.success
        assert cost == pytest.approx(ref_cost, abs=1e-9)
        assert res.length == pytest.approx(ref_cost, abs=1e-9)
        assert_legal_grid_path(usable, res.path)
        assert_legal_grid_path(usable, np.array(ref_path, dtype=float))
        again = astar(grid, (sx, sy), (gx, gy), radius)
        assert np.array_equal(again.path, res.path)


def test_astar_no_corner_cutting():
    grid = np.array([[0, 1], [1, 0]], dtype=np.uint8)
    res = astar(grid, (0, 0), (1, 1))
    assert not res.success and "unreachable" in res.reason
    grid = np.array([[0, 0], [1, 0]], dtype=np.uint8)
    res = astar(grid, (0, 0), (1, 1))
    assert res.length == pytest.approx(2.0)


def test_astar_failures_carry_reasons():
    grid = walled_grid()
    grid[30:34, 0:20] = 1  # close the middle bar: bottom half unreachable
    res = astar(grid, (2, 2), (70, 55))
    assert isinstance(res, BaselineResult)
    # with the goal unreachable A* expands every cell it can reach: rows 0-29 of 80 columns
    # less the bar of rows 15-18, columns 0-59: 30 * 80 - 4 * 60 = 2160
    assert not res.success and res.expanded == 2160
    assert res.reason == "goal unreachable from start (radius 0; 2160 cells expanded)"
    res = astar(grid, (2, 16), (70, 55))
    assert not res.success and "start" in res.reason and "obstacle" in res.reason
    res = astar(walled_grid(), (5, 5), (50, 13), radius=2.5)  # goal 1.5 cells from a bar
    assert not res.success and "goal" in res.reason
    with pytest.raises(InputError, match="outside"):
        astar(grid, (-3, 2), (5, 5))
    with pytest.raises(InputError, match="radius"):
        astar(grid, (2, 2), (5, 5), radius=-1)


def test_astar_footprint_keeps_clear_of_obstacles():
    grid = walled_grid()
    res = astar(grid, (5, 5), (75, 55), radius=3.0)
    assert res.success and res.length > astar(grid, (5, 5), (75, 55)).length
    assert_collision_free(grid, res.path, 3.0)


# -- inflation and collision kernels -----------------------------------------------------------
def test_inflate_matches_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(15):
        grid = random_grid(rng, 14, 17, 0.12)
        assert np.array_equal(inflate(grid, 0.0), grid)
        for r in (0.5, 0.7, 1.0, 1.5, 2.2, 3.6):
            assert np.array_equal(inflate(grid, r), inflate_reference(grid, r)), r


def test_inflate_exact_geometry():
    grid = np.zeros((9, 9), dtype=np.uint8)
    grid[4, 4] = 1
    # the cell two to the right is 1.5 from the square's edge; diagonal neighbour 0.5*sqrt(2)
    assert inflate(grid, 1.49)[4, 6] == 0 and inflate(grid, 1.5)[4, 6] == 1
    assert inflate(grid, 0.70)[5, 5] == 0 and inflate(grid, 0.71)[5, 5] == 1
    assert inflate(grid, 0.4)[0, 4] == 0 and inflate(grid, 0.5)[0, 4] == 1  # map outside


def test_segment_kernel_matches_reference():
    rng = np.random.default_rng(11)
    grid = random_grid(rng, 20, 24, 0.08)
    clear = clearance_map(grid)
    a = rng.uniform(-0.5, [23.5, 19.5], size=(400, 2))
    b = a + rng.normal(0, 4, size=(400, 2))
    b = np.clip(b, -0.5, [23.5, 19.5])
    b[:40] = a[:40]  # points
    for r in (0.0, 0.6, 1.7):
        fast = segments_free(grid, clear, a, b, r)
        for i in range(len(a)):
            ref = segment_free_reference(grid, a[i], b[i], r)
            assert fast[i] == ref == segment_free_exact(grid, *a[i], *b[i], r), (i, r)
        assert 0 < fast.sum() < len(a)  # both outcomes occur


def test_exact_disc_kernels_exist_once():
    """The baselines use the core's exact disc kernels (fuzzygk._disc_kernels), no copy."""
    from fuzzygk import _disc_kernels
    from fuzzygk.comparison.baselines import _collision

    for name in ("segment_free_exact", "cells_free_exact", "seg_box_dist", "point_box_dist"):
        assert getattr(_collision, name) is getattr(_disc_kernels, name)
    # and they answer: the segment y = 5 passes 1.5 from the square of cell (5, 7)
    grid = np.zeros((12, 12), dtype=np.uint8)
    grid[7, 5] = 1
    assert _collision.segment_free_exact(grid, 1.0, 5.0, 9.0, 5.0, 1.49)
    assert not _collision.segment_free_exact(grid, 1.0, 5.0, 9.0, 5.0, 1.51)
    assert _disc_kernels.seg_box_dist(1.0, 5.0, 9.0, 5.0, 5.0, 7.0) == pytest.approx(1.5)
    assert _disc_kernels.point_box_dist(8.0, 11.0, 5.0, 7.0) == pytest.approx(math.hypot(2.5, 3.5))


# -- PRM and RRT ---------------------------------------------------------------------------------
@pytest.mark.parametrize("planner", [prm, rrt])
def test_sampling_planners_reproducible_and_collision_free(planner):
    grid = walled_grid()
    r = 1.5
    kwargs = {"samples": 300} if planner is prm else {"step": 8.0}
    res = planner(grid, (5, 5), (75, 55), r, seed=4, **kwargs)
    assert res.success, res.reason
    assert res.seed == 4
    if planner is prm:
        # expanded = configurations drawn, uniformly over the map: the 300 kept are about
        # the share of the map where the disc fits (at the cell centres: inflate)
        assert 300 <= res.expanded <= MAX_DRAWS_PER_SAMPLE * 300
        share = (inflate(grid, r) == 0).mean()
        assert 300 / res.expanded == pytest.approx(share, rel=0.1), share
    else:
        # expanded = iterations run: one fewer and the goal is not reached, the same path
        assert res.path.shape[0] - 1 <= res.expanded
        short = rrt(grid, (5, 5), (75, 55), r, seed=4, max_iters=res.expanded - 1, **kwargs)
        assert not short.success and short.expanded == res.expanded - 1
        assert short.reason.startswith(f"goal not reached in {res.expanded - 1} iterations")
        exact = rrt(grid, (5, 5), (75, 55), r, seed=4, max_iters=res.expanded, **kwargs)
        assert exact.success and np.array_equal(exact.path, res.path)
    assert np.array_equal(res.path[0], [5, 5]) and np.array_equal(res.path[-1], [75, 55])
    assert res.length == pytest.approx(np.hypot(*np.diff(res.path, axis=0).T).sum())
    assert_collision_free(grid, res.path, r)
    again = planner(grid, (5, 5), (75, 55), r, seed=4, **kwargs)
    assert np.array_equal(again.path, res.path) and again.expanded == res.expanded
    other = planner(grid, (5, 5), (75, 55), r, seed=5, **kwargs)
    assert not np.array_equal(other.path, res.path)


@pytest.mark.parametrize("planner", [prm, rrt])
def test_sampling_planners_on_movingai_map(movingai, planner):
    grid = load_map(movingai / "den312d.map").grid
    start, goal = (7, 75), (60, 38)  # a den312d.scen pair, 8-connected optimum 78.5
    res = planner(grid, start, goal, 0.5, seed=0)
    assert res.success, res.reason
    assert np.array_equal(res.path[0], start) and np.array_equal(res.path[-1], goal)
    assert res.length == pytest.approx(np.hypot(*np.diff(res.path, axis=0).T).sum(), abs=1e-9)
    # any-angle edges may beat the 8-connected optimum (78.5); a path 30 % over it is a
    # detour (measured: PRM 79.0, RRT 96.7)
    assert math.dist(start, goal) < res.length < 1.3 * 78.5
    assert res.path.shape[0] >= 3  # the straight line is blocked
    assert_collision_free(grid, res.path, 0.5)


@pytest.mark.parametrize("planner", [prm, rrt])
def test_sampling_planners_report_unreachable_goal(planner):
    grid = walled_grid()
    grid[30:34, 0:20] = 1
    kwargs = {"samples": 200} if planner is prm else {"max_iters": 1500}
    res = planner(grid, (5, 5), (75, 55), 1.0, seed=1, **kwargs)
    assert not res.success and res.reason and res.reason != "found"
    assert res.path.shape == (0, 2) and math.isnan(res.length)
    res = planner(grid, (5, 16), (75, 55), 1.0, seed=1, **kwargs)
    assert not res.success and "start" in res.reason


def test_rrt_kernel_matches_reference():
    grid = walled_grid(40, 50)[:, :50]
    clear = clearance_map(grid)
    u = np.random.default_rng(2).random((800, 3))
    lo, hi = np.array([-0.5, -0.5]), np.array([49.5, 39.5])
    args = (45.0, 35.0, 6.0, 0.05, 6.0, u, lo, hi)
    found, nodes, parent, it = rrt_kernel(grid, clear, 1.0, 3.0, 3.0, *args)

    def free_edge(ax, ay, bx, by):
        return segment_free_reference(grid, (ax, ay), (bx, by), 1.0)

    ref = rrt_reference(free_edge, 3.0, 3.0, *args)
    assert found == ref[0] and it == ref[3]
    assert np.array_equal(parent, ref[2]) and np.allclose(nodes, ref[1], rtol=0, atol=0)


def test_same_start_and_goal():
    grid = walled_grid()
    for planner in (astar, prm, rrt):
        res = planner(grid, (5, 5), (5, 5))
        assert res.success and res.length == 0 and res.path.shape == (1, 2)


# -- quality ---------------------------------------------------------------------------------------
def test_resample_spacing_and_end():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [10.0, 10.0], [10.0, 12.5]])
    pts = resample(path, 2.0)
    assert pts.shape == (13, 2)
    assert np.array_equal(pts[5], [10.0, 0.0]) and np.array_equal(pts[-1], [10.0, 12.5])
    gaps = np.hypot(*np.diff(pts, axis=0).T)
    assert np.allclose(gaps[:-1], 2.0) and gaps[-1] == pytest.approx(0.5)


def test_quality_square_corner():
    grid = np.zeros((30, 30), dtype=np.uint8)
    grid[20:, 20:] = 1
    path = resample(np.array([[2.0, 2.0], [12.0, 2.0], [12.0, 12.0]]), 1.0)
    robot = Robot(max_speed=1.0, max_rotation=math.radians(60))
    q = path_quality(path, grid, robot)
    assert q["max_abs_dtheta"] == math.pi / 2
    assert q["mean_abs_dtheta"] == pytest.approx((math.pi / 2) / 19)
    assert q["share_over_turn_limit"] == pytest.approx(1 / 19)  # pi/2 > 30 degrees at speed 1
    assert q["length"] == pytest.approx(20.0) and q["n_points"] == 21
    # nearest obstacle: the map's outside, 2.5 from (2, 2) and the whole first leg
    assert q["min_clearance"] <= 2.5 and q["min_clearance"] >= 2.5 - (math.sqrt(0.5) - 0.5)


def test_quality_takes_the_turn_limit_at_the_speed_turned_into():
    """max speed 4, max rotation 60 deg: the limit is 30 deg at 4 and 45 deg at 2. A turn
    of 40 deg onto a step of 2 after a step of 4 is within the limit at 2 (the speed the
    robot turns into); the same turn onto a step of 4 after one of 2 is over the limit."""
    robot = Robot(length=2, width=2, max_speed=4.0, max_rotation=math.radians(60))
    assert robot.turn_limit(2.0) == pytest.approx(math.radians(45.0))
    a = math.radians(40.0)
    grid = np.zeros((40, 40), dtype=np.uint8)
    for first, second, over in [(4.0, 2.0, 0.0), (2.0, 4.0, 1.0)]:
        p1 = (10.0, 10.0 + first)
        p2 = (p1[0] + second * math.sin(a), p1[1] + second * math.cos(a))
        q = path_quality(np.array([(10.0, 10.0), p1, p2]), grid, robot)
        assert q["max_abs_dtheta"] == pytest.approx(a, abs=1e-12)
        assert q["share_over_turn_limit"] == over, (first, second)


def test_quality_turn_sign_and_wrap():
    # a heading change across +-pi (west to south-west) is small, not ~2 pi
    path = np.array([[10.0, 10.0], [9.0, 10.0 + 1e-9], [8.0, 10.0 - 1e-9], [7.0, 11.0]])
    grid = np.zeros((20, 20), dtype=np.uint8)
    q = path_quality(path, grid, Robot())
    assert q["max_abs_dtheta"] == pytest.approx(math.pi / 4, abs=1e-6)


def test_path_clearance_is_a_lower_bound():
    rng = np.random.default_rng(5)
    grid = random_grid(rng, 20, 20, 0.1)
    pts = rng.uniform(-0.5, 19.5, size=(300, 2))
    exact = point_clearance_reference(grid, pts)
    bound = path_clearance(pts, grid)
    assert (bound <= exact + 1e-12).all()
    # slack: the point's offset from its cell centre counts twice, plus the centre's own slack
    slack = 2 * math.sqrt(0.5) + (math.sqrt(0.5) - 0.5)
    assert (exact - bound).max() <= slack + 1e-9
