"""The reach test: a walled-off goal fails at once, and no reachable goal is ever refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from fuzzygk import _lazy_kernels as lz
from fuzzygk import guide as gd
from fuzzygk.checks import kernel_grid
from fuzzygk.clearance import clearance_map
from fuzzygk.guide import SAMPLE_SPACING, graph_nodes, open_cells, reach
from fuzzygk.maps import GridMap, load_map, load_movingai_scen
from fuzzygk.planner import plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario
from fuzzygk.search_space import markers
from tests import naive
from tests.conftest import MAPS, MOVINGAI

UNREACHABLE = "the goal is not reachable from the start: "
ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=2)


def _cell(p, shape):
    """(row, column) of the cell whose square holds p (x, y); the map's last cell for a
    point on its far edge."""
    h, w = shape
    return min(math.floor(p[1] + 0.5), h - 1), min(math.floor(p[0] + 0.5), w - 1)


def _reference(grid, clearance, start, goal, radius):
    """(joined, {side: cells of its region}) from scipy's labelling of the open cells, the
    start's and the goal's cells entered whether open or not."""
    mask = open_cells(grid, clearance, radius)
    s, g = _cell(start, grid.shape), _cell(goal, grid.shape)
    mask[s] = mask[g] = True
    labels, _ = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    sizes = {side: int((labels == labels[c]).sum()) for side, c in (("start", s), ("goal", g))}
    return labels[s] == labels[g], sizes


def _full_search_finds(grid, clearance, robot, start, goal, points) -> bool:
    """The lazy guide search run to its end in one call (no slices, no reach test)."""
    nodes = graph_nodes(start, goal, points)
    if np.array_equal(nodes[0], nodes[1]):
        return True
    path, *_ = lz.lazy_guide_kernel(
        kernel_grid(grid), clearance, nodes, 0.5 * robot.width, SAMPLE_SPACING, 0, 1,
        math.nan, float(robot.min_turning_radius), lz.DETOUR_BUCKET, True,
    )  # fmt: skip
    return path.shape[0] > 0


@st.composite
def maps_and_ends(draw):
    h = draw(st.integers(4, 28))
    w = draw(st.integers(4, 28))
    density = draw(st.sampled_from([0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**31 - 1))
    grid = (np.random.default_rng(seed).random((h, w)) < density).astype(np.uint8)
    point = st.tuples(st.floats(-0.5, w - 0.5), st.floats(-0.5, h - 0.5))
    radius = draw(st.sampled_from([0.0, 0.3, 0.5, 1.0, 1.2, 2.0, 3.5]))
    return grid, np.array(draw(point)), np.array(draw(point)), radius


@settings(max_examples=300, deadline=None)
@given(maps_and_ends())
def test_reach_is_scipy_label_of_the_open_cells(case):
    grid, start, goal, radius = case
    c = clearance_map(grid)
    got = reach(c, grid, start, goal, radius)
    joined, sizes = _reference(grid, c, start, goal, radius)
    assert got.joined == joined
    if not joined:
        assert got.closed in ("start", "goal")
        assert got.cells == sizes[got.closed]


@settings(max_examples=80, deadline=None)
@given(maps_and_ends(), st.integers(0, 2**31 - 1))
def test_every_point_far_enough_lies_in_an_open_cell(case, seed):
    grid, _, _, radius = case
    c = clearance_map(grid)
    is_open = open_cells(grid, c, radius)
    h, w = grid.shape
    rng = np.random.default_rng(seed)
    # corners and edge midpoints of cells (where the bound is tightest), and random points
    lattice = [(x / 2 - 0.5, y / 2 - 0.5) for x in range(2 * w + 1) for y in range(2 * h + 1)]
    random = zip(rng.uniform(-0.5, w - 0.5, 200), rng.uniform(-0.5, h - 0.5, 200), strict=True)
    for x, y in [*lattice, *random]:
        if naive.obstacle_distance(grid, x, y) > radius:
            assert is_open[_cell((x, y), grid.shape)], (x, y)


@settings(max_examples=60, deadline=None)
@given(maps_and_ends(), st.sampled_from([2.0, 3.0, 4.0]))
def test_reach_never_refuses_a_goal_the_search_reaches(case, width):
    grid, start, goal, _ = case
    robot = Robot(length=width, width=width, max_speed=2, max_acceleration=1)
    c = clearance_map(grid)
    if not reach(c, grid, start, goal, 0.5 * robot.width).joined:
        points = markers(grid, robot, clearance=c).points
        assert not _full_search_finds(grid, c, robot, start, goal, points)


def test_reach_on_the_shipped_maps_and_movingai_entries():
    """Every shipped scenario is joined; of the first 300 entries of Berlin_1_256 for the
    10 x 10 robot (most refused: its streets are narrower), every refused one the full
    search fails too."""
    for path in sorted(MAPS.glob("*.yaml")):
        scn = load_scenario(path)
        assert reach(scn.map.clearance, scn.map.grid, scn.start, scn.goal, scn.robot.width / 2)
    grid = load_map(MOVINGAI / "Berlin_1_256.map").grid
    c = clearance_map(grid)
    robot = Robot()
    points = markers(grid, robot, clearance=c).points
    refused = 0
    for e in load_movingai_scen(MOVINGAI / "Berlin_1_256.scen")[:300]:
        s, q = np.array(e.start, float), np.array(e.goal, float)
        if not reach(c, grid, s, q, robot.width / 2).joined:
            refused += 1
            assert not _full_search_finds(grid, c, robot, s, q, points), e
    assert refused > 100  # the cases are real refusals


def _walled_off(size=200, ring=30):
    """A map of scattered blocks (many markers) with a closed square ring round the goal."""
    rng = np.random.default_rng(7)
    grid = np.zeros((size, size), dtype=np.uint8)
    for x, y in rng.integers(0, size - 8, (size // 4, 2)):
        grid[y : y + 6, x : x + 6] = 1
    cx = cy = size - ring - 10
    grid[cy - ring : cy + ring, cx - ring : cx + ring] = 1
    grid[cy - ring + 3 : cy + ring - 3, cx - ring + 3 : cx + ring - 3] = 0
    grid[:12, :12] = 0
    return grid, (5.0, 5.0), (float(cx), float(cy))


def test_a_walled_off_goal_fails_with_the_reason():
    grid, start, goal = _walled_off()
    scn = make_scenario(GridMap(grid), start, goal, ROBOT, start_heading=0.0)
    res = plan(scn)
    assert not res.success
    assert res.reason.startswith(UNREACHABLE), res.reason
    assert "the goal lies in a region of" in res.reason
    assert res.search.unreachable == res.reason
    assert not res.search.guide.found


def test_the_search_stops_after_its_first_slice(monkeypatch):
    """With slices of 16 units of work, the walled-off goal's search gives up after its
    first slice (no further one); a reachable goal's search takes many and finds what the
    one-call kernel finds."""
    calls = []
    step = lz.lazy_guide_step

    def counted(*args):
        calls.append(1)
        return step(*args)

    monkeypatch.setattr(gd, "SLICE_WORK", 16)
    monkeypatch.setattr(gd, "FIRST_WORK", 16)
    monkeypatch.setattr(lz, "lazy_guide_step", counted)
    grid, start, goal = _walled_off()
    res = plan(make_scenario(GridMap(grid), start, goal, ROBOT, start_heading=0.0))
    assert res.reason.startswith(UNREACHABLE) and len(calls) == 0
    calls.clear()
    c = clearance_map(grid)
    nodes = graph_nodes(start, (150.0, 30.0), markers(grid, ROBOT, clearance=c).points)
    _, sliced, stats = gd.lazy_guide(c, ROBOT, nodes, 0.0, grid=grid)
    assert sliced.found and len(calls) > 10
    bound, slack = gd.distance_bounds(kernel_grid(grid), c, ROBOT, nodes)
    _, path, cost, length, turning, state = lz.lazy_guide_first(
        kernel_grid(grid), c, nodes, 2.0, SAMPLE_SPACING, 0, 1, 0.0,
        float(ROBOT.min_turning_radius), lz.DETOUR_BUCKET, True, 1 << 62,
        np.zeros((0, 0), dtype=np.uint8), bound, slack,
        gd.pair_marks(kernel_grid(grid), c, ROBOT, nodes),
    )  # fmt: skip
    st = state[1]
    assert np.array_equal(sliced.node_indices, path)
    assert (sliced.cost, sliced.length, sliced.turning_cost) == (cost, length, turning)
    assert stats["pair_tests"] == st[1] and stats["expanded"] == st[0]


def test_a_goal_in_a_wall_gap_too_narrow_fails_with_the_reason():
    """The goal's room opens through a 3-cell gap: a 2-cell robot gets through, a
    6-cell one is refused with the reason."""
    grid = np.zeros((60, 60), dtype=np.uint8)
    grid[:, 30] = 1
    grid[28:31, 30] = 0
    for width, found in ((2.0, True), (6.0, False)):
        robot = Robot(length=width, width=width, max_speed=2, max_acceleration=1)
        res = plan(make_scenario(GridMap(grid), (10.0, 29.0), (50.0, 29.0), robot, start_heading=0))
        assert res.search.guide.found == found
        assert res.reason.startswith(UNREACHABLE) != found, res.reason


@pytest.mark.parametrize("command", ["plan", "guide"])
def test_the_command_line_says_why(command, tmp_path, capsys):
    from fuzzygk.cli import main

    grid = np.zeros((40, 40), np.uint8)
    grid[:, 20] = 1
    np.save(tmp_path / "wall.npy", grid)
    args = [command, str(tmp_path / "wall.npy"), "--start", "5", "20", "--goal", "35", "20"]
    args += ["--length", "2", "--width", "2", "--max-speed", "1", "--max-acceleration", "1"]
    assert main(args) == 1
    out = capsys.readouterr().out
    assert UNREACHABLE + "the goal lies in a region of 760 cells" in out
