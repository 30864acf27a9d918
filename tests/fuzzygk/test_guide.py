"""Search graph and guide sequence: exhaustive search, hand cases, pruning, the stages."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError
from fuzzygk.guide import (
    PULL_HALVINGS,
    PULL_PASSES,
    graph_nodes,
    guide_sequence,
    lazy_guide,
    pull_guide,
    search_graph,
    turning_price,
)
from fuzzygk.maps import load_map
from fuzzygk.records import BoundaryPoints, GuideSequence, Markers, SearchGraph, StageTiming
from fuzzygk.robot import Robot
from fuzzygk.search_space import point_clearance, segment_clear
from fuzzygk.stages import STAGES, build_search_space
from tests import naive, naive_guide
from tests.conftest import MAPS, MOVINGAI


def graph_of(nodes, edges, r) -> SearchGraph:
    nodes = np.asarray(nodes, dtype=np.float64)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    d = nodes[edges[:, 1]] - nodes[edges[:, 0]]
    return SearchGraph(
        nodes=nodes,
        edges=edges,
        weights=np.hypot(d[:, 0], d[:, 1]),
        start_index=0,
        goal_index=1,
        turning_radius=r,
    )


def heading_to(p, q):
    return math.atan2(q[0] - p[0], q[1] - p[1])


# -- eq. 3 and hand cases ----------------------------------------------------------------
def test_turning_price_wraps_and_is_symmetric():
    assert turning_price(0.0, 3.0) == 0.0
    assert turning_price(math.pi, 1.0) == pytest.approx(2 * math.pi)
    assert turning_price(-0.5, 2.0) == pytest.approx(2.0)  # 2 pi r |d| / pi = 2 r |d|
    assert turning_price(2 * math.pi - 0.1, 1.0) == pytest.approx(0.2)


def test_turning_price_changes_the_answer():
    # start S, goal G; no direct edge. Via A (5, 3) is shorter than via B (5, -3.5), but
    # the robot starts heading straight at B.
    nodes = [(0, 0), (10, 0), (5, 3), (5, -3.5)]
    edges = [(0, 2), (2, 1), (0, 3), (3, 1)]
    h0 = heading_to(nodes[0], nodes[3])
    g = guide_sequence(graph_of(nodes, edges, 0.0), h0)
    assert g.found and g.node_indices.tolist() == [0, 2, 1] and g.turning_cost == 0.0
    g = guide_sequence(graph_of(nodes, edges, 5.0), h0)
    assert g.node_indices.tolist() == [0, 3, 1]
    np.testing.assert_array_equal(g.points, [nodes[0], nodes[3], nodes[1]])
    length, turning = naive.path_cost(nodes, [0, 3, 1], h0, 5.0)
    assert g.length == pytest.approx(length) and g.turning_cost == pytest.approx(turning)
    assert g.cost == pytest.approx(length + turning)


def test_turning_price_prefers_fewer_turns_over_a_shorter_zigzag():
    # straight but longer: S (0,0) -> M (0, 10.5) -> G (0, 21); zigzag: S -> Z1 -> Z2 -> G
    nodes = [(0, 0), (0, 21), (0, 10.5), (1, 7), (-1, 14)]
    edges = [(0, 2), (2, 1), (0, 3), (3, 4), (4, 1)]
    h0 = 0.0  # heading along +y, straight at the goal
    straight = sum(naive.path_cost(nodes, [0, 2, 1], h0, 2.0))
    zigzag = sum(naive.path_cost(nodes, [0, 3, 4, 1], h0, 2.0))
    assert straight < zigzag
    g = guide_sequence(graph_of(nodes, edges, 2.0), h0)
    assert g.node_indices.tolist() == [0, 2, 1] and g.cost == pytest.approx(21.0)
    # without a turning price the zigzag is no shorter either; move M sideways so it is
    nodes[2] = (3, 10.5)
    g = guide_sequence(graph_of(nodes, edges, 0.0), h0)
    assert g.node_indices.tolist() == [0, 3, 4, 1]
    g = guide_sequence(graph_of(nodes, edges, 2.0), h0)
    assert g.node_indices.tolist() == [0, 2, 1]


def test_first_turn_is_wrapped_against_the_start_heading():
    nodes = [(0, 0), (0, -10)]  # heading of the move: atan2(0, -10) = pi
    g = guide_sequence(graph_of(nodes, [(0, 1)], 1.0), -math.pi + 0.1)
    assert g.turning_cost == pytest.approx(0.2) and g.length == pytest.approx(10.0)


def test_no_path_is_reported_not_raised():
    g = guide_sequence(graph_of([(0, 0), (5, 5), (1, 1)], [(0, 2)], 1.0), 0.0)
    assert isinstance(g, GuideSequence) and not g.found
    assert g.points.shape == (0, 2) and g.node_indices.shape == (0,)
    assert math.isinf(g.cost)
    g = guide_sequence(graph_of([(0, 0), (5, 5)], np.zeros((0, 2)), 1.0), 0.0)
    assert not g.found


def test_start_on_the_goal():
    g = guide_sequence(graph_of([(3, 3), (3, 3)], np.zeros((0, 2)), 1.0), 0.0)
    assert g.found and g.cost == 0.0 and g.node_indices.tolist() == [0, 1]


def test_guide_rejects_bad_input():
    with pytest.raises(InputError, match="start_heading"):
        guide_sequence(graph_of([(0, 0), (1, 1)], [(0, 1)], 1.0), math.nan)
    with pytest.raises(InputError, match="edges"):
        bad = graph_of([(0, 0), (1, 1)], [(0, 1)], 1.0)
        guide_sequence(SearchGraph(bad.nodes, np.array([[0, 5]]), bad.weights, 0, 1, 1.0), 0.0)


# -- exhaustive search on small random graphs ------------------------------------------
@st.composite
def small_graphs(draw):
    n = draw(st.integers(2, 7))
    coords = st.integers(-8, 8)
    pts = draw(st.lists(st.tuples(coords, coords), min_size=n, max_size=n, unique=True))
    pairs = list(itertools.combinations(range(n), 2))
    keep = draw(st.lists(st.booleans(), min_size=len(pairs), max_size=len(pairs)))
    edges = [p for p, k in zip(pairs, keep, strict=True) if k]
    heading = draw(st.floats(-4.0, 4.0))
    r = draw(st.sampled_from([0.0, 0.5, 2.0, 10.0]))
    return pts, edges, heading, r


@settings(max_examples=300, deadline=None)
@given(small_graphs())
def test_guide_is_the_exhaustive_minimum(case):
    pts, edges, heading, r = case
    nodes = np.asarray(pts, dtype=np.float64) / 2.0
    best, best_path = naive.exhaustive_guide(nodes, edges, 0, 1, heading, r)
    g = guide_sequence(graph_of(nodes, edges, r), heading)
    if best_path is None:
        assert not g.found
        return
    assert g.found
    assert g.cost == pytest.approx(best, rel=1e-9, abs=1e-9)
    path = g.node_indices.tolist()
    assert path[0] == 0 and path[-1] == 1 and len(set(path)) == len(path)
    assert all((min(a, b), max(a, b)) in set(edges) for a, b in itertools.pairwise(path))
    length, turning = naive.path_cost(nodes, path, heading, r)
    assert g.length == pytest.approx(length) and g.turning_cost == pytest.approx(turning)


# -- the graph -------------------------------------------------------------------------
def with_clearance(g):
    """(grid, its clearance map, the 4 x 4 robot): what most cases here start from."""
    return g, clearance_map(g), Robot(length=4, width=4)


def corridor_map():
    """A 60 x 40 room with a wall across the middle and a gap at the bottom."""
    g = np.zeros((40, 60), dtype=np.uint8)
    g[0:28, 28:32] = 1
    return g


def test_graph_edges_are_exactly_the_clear_pairs_and_pruning_keeps_the_optimum():
    g, c, robot = with_clearance(corridor_map())
    markers = np.array([[15, 33.5], [45, 33.5], [30, 33.5], [10, 10], [50, 10], [20, 33.5]])
    start, goal = (8.0, 5.0), (52.0, 5.0)
    # without the grid: the conservative test's pairs
    loose = search_graph(c, robot, start, goal, markers, prune=False)
    nodes = loose.nodes
    pairs = list(itertools.combinations(range(len(nodes)), 2))
    expected = [(i, j) for i, j in pairs if segment_clear(c, nodes[i], nodes[j], robot.width / 2)]
    assert loose.edges.tolist() == [list(e) for e in expected]
    # with the grid: exactly the pairs that are clear by definition (brute force)
    full = search_graph(c, robot, start, goal, markers, prune=False, grid=g)
    expected = [(i, j) for i, j in pairs if naive.segment_clear(g, nodes[i], nodes[j], 2.0)]
    assert full.edges.tolist() == [list(e) for e in expected]
    assert set(map(tuple, loose.edges.tolist())) <= set(expected)
    assert full.pruned_edges == 0 and (0, 1) not in expected  # the wall blocks start-goal
    np.testing.assert_allclose(
        full.weights, np.hypot(*(nodes[full.edges[:, 1]] - nodes[full.edges[:, 0]]).T)
    )
    pruned = search_graph(c, robot, start, goal, markers, grid=g)
    a_radius = 3.0 / (2.0 * math.sin(math.radians(25.5)))
    # (20, 33.5) lies between (15, 33.5) and (30, 33.5), which lie on (15..45, 33.5)
    assert pruned.pruned_edges > 0
    assert len(pruned.edges) + pruned.pruned_edges == len(full.edges)
    assert [2 + 0, 2 + 1] not in pruned.edges.tolist()  # (15,33.5)-(45,33.5) via (30,33.5)
    for h0 in (0.0, 1.0, math.pi / 2, -2.5):
        a = guide_sequence(full, h0)
        b = guide_sequence(pruned, h0)
        assert a.found and b.found
        assert b.cost == pytest.approx(a.cost, rel=1e-12)
        # eq. 1-3: the cost is the length plus 2 pi r |dtheta| / pi at every turn, the first
        # from the start heading
        heads = np.arctan2(*np.diff(a.points, axis=0).T)
        turns = np.diff(np.concatenate([[h0], heads]))
        turning = 2.0 * a_radius * np.abs(np.arctan2(np.sin(turns), np.cos(turns))).sum()
        assert a.turning_cost == pytest.approx(turning, rel=1e-12)
        assert a.cost == pytest.approx(a.length + turning, rel=1e-12)
    # r = v_min / (2 sin(turn_limit(v_min) / 2)) with v_min = 3 and the limit 51 deg
    assert pruned.turning_radius == pytest.approx(3.484230746, abs=1e-9)


def test_graph_and_guide_on_a_real_map_match_exhaustive_edges():
    grid = load_map(MOVINGAI / "den312d.map").grid
    c = clearance_map(grid)
    robot = Robot(length=1.0, width=1.0, max_speed=2.0, max_acceleration=1.0)
    space = build_search_space(grid, robot, (23, 67), (57, 72), 0.0, clearance=c)
    pts = space.markers.points
    full = search_graph(c, robot, (23, 67), (57, 72), pts, prune=False, grid=grid)
    a, b = guide_sequence(full, 0.0), space.guide
    assert a.found and b.found and b.cost == pytest.approx(a.cost, rel=1e-12)
    # every guide leg is drivable by the swept disc (brute force)
    for p, q in itertools.pairwise(b.points):
        assert naive.segment_clear(grid, p, q, robot.width / 2)


# -- the stages ------------------------------------------------------------------------
def test_build_search_space_emits_every_record_and_timing():
    g = corridor_map()
    robot = Robot(length=4, width=4)
    seen = []
    t0 = time.perf_counter()
    space = build_search_space(g, robot, (8, 5), (52, 5), 0.0, emit=seen.append)
    wall = time.perf_counter() - t0
    kinds = [type(r) for r in seen]
    assert kinds == [
        StageTiming,
        BoundaryPoints,
        StageTiming,
        Markers,
        StageTiming,
        SearchGraph,
        StageTiming,
        GuideSequence,
        StageTiming,
    ]
    assert [r.stage for r in seen if isinstance(r, StageTiming)] == list(STAGES)
    # each stage timed on the wall clock, within the call, the same figures emitted
    assert tuple(space.timings) == STAGES and all(t > 0 for t in space.timings.values())
    assert sum(space.timings.values()) <= wall
    assert [r.seconds for r in seen if isinstance(r, StageTiming)] == list(space.timings.values())
    assert space.guide.found and space.guide.node_indices[0] == 0
    np.testing.assert_array_equal(space.boundary.points[0], [28, 27])
    hd = robot.half_diagonal
    assert all(naive.obstacle_distance(g, x, y) > hd for x, y in space.markers.points)
    # the guide goes round the wall, through the gap below it
    assert space.guide.points[:, 1].max() > 28
    quiet = build_search_space(g, robot, (8, 5), (52, 5), 0.0, clearance=space.clearance)
    assert quiet.guide.cost == space.guide.cost
    # by default the graph record holds the evaluated pairs only; full_graph: all of them
    assert not space.graph.complete
    seen = []
    full = build_search_space(g, robot, (8, 5), (52, 5), 0.0, emit=seen.append, full_graph=True)
    assert [type(r) for r in seen] == kinds
    assert full.graph.complete and full.guide.cost == pytest.approx(space.guide.cost)
    want = search_graph(full.clearance, robot, (8, 5), (52, 5), full.markers.points, grid=g)
    np.testing.assert_array_equal(full.graph.edges, want.edges)
    assert {tuple(e) for e in space.graph.edges} <= {
        tuple(e) for e in search_graph(
            full.clearance, robot, (8, 5), (52, 5), full.markers.points, prune=False, grid=g
        ).edges
    }  # fmt: skip


def test_build_search_space_unreachable_goal():
    g = corridor_map()
    g[:, 28:32] = 1  # the wall now closes the gap
    space = build_search_space(g, Robot(length=4, width=4), (8, 5), (52, 5), 0.0)
    assert not space.guide.found and space.guide.points.shape == (0, 2)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"grid": np.zeros((3, 3, 3))}, "2-D"),
        ({"start": (-3, 5)}, "start"),
        ({"goal": (5, 99)}, "goal"),
        ({"start": (1, 2, 3)}, "start"),
        ({"start_heading": math.inf}, "start_heading"),
    ],
)
def test_build_search_space_checks_inputs(kwargs, match):
    args = {
        "grid": corridor_map(),
        "robot": Robot(length=4, width=4),
        "start": (8, 5),
        "goal": (52, 5),
        "start_heading": 0.0,
    }
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        build_search_space(**args)


# -- lazy visibility: the same minimum as the full graph ---------------------------------
def assert_lazy_matches_full(c, robot, start, goal, markers, h0, grid=None):
    """Lazy and full searches agree; the lazy record holds only truly visible pairs."""
    full_graph = search_graph(c, robot, start, goal, markers, grid=grid)
    full = guide_sequence(full_graph, h0)
    graph, lazy, stats = lazy_guide(c, robot, graph_nodes(start, goal, markers), h0, grid=grid)
    assert lazy.found == full.found
    assert not graph.complete and graph.pruned_edges == 0 and full_graph.complete
    unpruned = search_graph(c, robot, start, goal, markers, prune=False, grid=grid)
    unpruned = {tuple(e) for e in unpruned.edges}
    tested = {tuple(e) for e in graph.edges}
    assert tested <= unpruned  # every recorded edge is a visible pair of the full graph
    if not full.found:
        assert math.isinf(lazy.cost) and lazy.points.shape == (0, 2)
        return full, lazy, stats
    assert lazy.cost == pytest.approx(full.cost, rel=1e-9, abs=1e-9)
    path = lazy.node_indices.tolist()
    if path != full.node_indices.tolist():  # only when two sequences tie
        assert sum(naive.path_cost(graph.nodes, path, h0, graph.turning_radius)) == (
            pytest.approx(full.cost, rel=1e-9)
        )
    assert all((min(a, b), max(a, b)) in tested for a, b in itertools.pairwise(path))
    length, turning = naive.path_cost(graph.nodes, path, h0, graph.turning_radius)
    assert lazy.length == pytest.approx(length) and lazy.turning_cost == pytest.approx(turning)
    # the recorded edges hold an optimal path: searching them gives the same minimum
    again = guide_sequence(graph, h0)
    assert again.cost == pytest.approx(full.cost, rel=1e-9)
    assert stats["pair_tests"] <= len(unpruned) + len(full_graph.nodes) ** 2
    return full, lazy, stats


def random_room(rng, h, w):
    g = np.zeros((h, w), dtype=np.uint8)
    for _ in range(rng.integers(2, 9)):
        y, x = rng.integers(0, h - 4), rng.integers(0, w - 4)
        g[y : y + rng.integers(2, h // 3), x : x + rng.integers(2, w // 3)] = 1
    return g


def random_space(rng, lo: int, hi: int):
    """A random room of lo..hi cells a side, a 2 x 1.5 robot, the clearance map, the search
    space (its markers) and the cells where the robot fits with half a cell to spare."""
    g = random_room(rng, int(rng.integers(lo, hi)), int(rng.integers(lo, hi)))
    robot = Robot(length=2, width=1.5)
    c = clearance_map(g)
    space = build_search_space(g, robot, (0, 0), (0, 0), 0.0, clearance=c)
    return g, robot, c, space, np.argwhere(c >= robot.half_diagonal + 0.5)


@pytest.mark.parametrize("seed", range(12))
def test_lazy_guide_matches_the_full_graph_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    g, robot, c, space, free = random_space(rng, 30, 70)
    assert len(free) >= 2, "every seed's map has room for the robot"
    for _ in range(4):
        (sy, sx), (gy, gx) = free[rng.choice(len(free), size=2, replace=False)]
        h0 = float(rng.uniform(-math.pi, math.pi))
        for bucket_markers in (space.markers.points, space.markers.points[::3]):
            for grid in (g, None):  # exact and conservative visibility
                assert_lazy_matches_full(
                    c, robot, (sx, sy), (gx, gy), bucket_markers, h0, grid=grid
                )


@st.composite
def small_maps(draw):
    h, w = draw(st.integers(8, 20)), draw(st.integers(8, 20))
    cells = draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    g = (np.array(cells).reshape(h, w) & (np.arange(h * w).reshape(h, w) % 3 == 0)).astype(np.uint8)
    n = draw(st.integers(2, 7))
    coords = st.tuples(st.integers(0, 2 * w - 2), st.integers(0, 2 * h - 2))
    pts = draw(st.lists(coords, min_size=n, max_size=n))
    return g, np.asarray(pts, dtype=np.float64) / 2.0, draw(st.floats(-4, 4))


@settings(max_examples=150, deadline=None)
@given(small_maps(), st.sampled_from([0.0, 0.3, 0.8]), st.sampled_from([0.25, 8.0]))
def test_lazy_guide_is_the_exhaustive_minimum_over_visible_pairs(case, half_width, bucket):
    g, pts, h0 = case
    c = clearance_map(g)
    robot = Robot(length=max(2 * half_width, 0.1), width=max(2 * half_width, 0.1))
    radius = robot.width / 2
    edges = [
        (i, j)
        for i, j in itertools.combinations(range(len(pts)), 2)
        if (pts[i] != pts[j]).any() and naive.segment_clear(g, pts[i], pts[j], radius)
    ]
    r = robot.min_turning_radius
    best, best_path = naive.exhaustive_guide(pts, edges, 0, 1, h0, r)
    graph, lazy, _ = lazy_guide(c, robot, pts, h0, bucket=bucket, grid=g)
    assert {tuple(e) for e in graph.edges} <= set(edges)
    if (pts[0] == pts[1]).all():
        assert lazy.found and lazy.cost == 0.0
        return
    if best_path is None:
        assert not lazy.found
        return
    assert lazy.found and lazy.cost == pytest.approx(best, rel=1e-9, abs=1e-9)
    path = lazy.node_indices.tolist()
    assert path[0] == 0 and path[-1] == 1 and len(set(path)) == len(path)


@pytest.mark.parametrize("name", ["env1", "env2", "env3", "mk"])
def test_lazy_guide_matches_the_full_graph_on_the_shipped_maps(name):
    from fuzzygk.scenario import load_scenario

    scn = load_scenario(MAPS / f"{name}.yaml")
    grid = np.asarray(scn.map.grid)
    lazy = build_search_space(grid, scn.robot, scn.start, scn.goal, scn.start_heading)
    full = build_search_space(
        grid, scn.robot, scn.start, scn.goal, scn.start_heading,
        clearance=lazy.clearance, full_graph=True,
    )  # fmt: skip
    assert full.graph.complete and not lazy.graph.complete
    assert lazy.guide.found and full.guide.found
    assert lazy.guide.cost == pytest.approx(full.guide.cost, rel=1e-9)
    assert lazy.guide.node_indices.tolist() == full.guide.node_indices.tolist()
    # far fewer pairs than the whole graph are needed where there are many markers
    if len(full.graph.nodes) > 200:
        assert len(lazy.graph.edges) < len(full.graph.edges) / 2
    for h0 in (0.0, 2.0):
        assert_lazy_matches_full(
            lazy.clearance, scn.robot, scn.start, scn.goal, lazy.markers.points, h0, grid=grid
        )


def test_lazy_guide_matches_the_full_graph_on_berlin_2x():
    grid = load_map(MOVINGAI / "Berlin_1_256.map", upscale=2).grid
    robot = Robot(length=10, width=10)
    c = clearance_map(grid)
    start, goal = (16.0, 424.0), (500.0, 34.0)  # benchmarks/bench_guide.py's case
    assert point_clearance(c, [start, goal]).min() >= robot.half_diagonal
    space = build_search_space(grid, robot, start, goal, 0.0, clearance=c)
    for h0 in (0.0, math.atan2(goal[0] - start[0], goal[1] - start[1])):
        full, lazy, _ = assert_lazy_matches_full(
            c, robot, start, goal, space.markers.points, h0, grid=grid
        )
        assert full.found
        assert lazy.node_indices.tolist() == full.node_indices.tolist()


def test_lazy_guide_start_on_goal_and_bad_input():
    c = clearance_map(corridor_map())
    robot = Robot(length=4, width=4)
    graph, g, _ = lazy_guide(c, robot, [(8, 5), (8, 5), (20, 20)], 0.0)
    assert g.found and g.cost == 0.0 and g.node_indices.tolist() == [0, 1]
    assert graph.edges.shape == (0, 2)
    with pytest.raises(InputError, match="start_heading"):
        lazy_guide(c, robot, [(8, 5), (52, 5)], math.nan)
    with pytest.raises(InputError, match="nodes"):
        lazy_guide(c, robot, [(8, 5)], 0.0)
    with pytest.raises(InputError, match="bucket"):
        lazy_guide(c, robot, [(8, 5), (52, 5)], 0.0, bucket=0.0)


# -- the string-pull of the guide ------------------------------------------------------------
def _guide_of(points) -> GuideSequence:
    pts = np.asarray(points, dtype=np.float64)
    d = np.diff(pts, axis=0)
    length = float(np.hypot(d[:, 0], d[:, 1]).sum())
    return GuideSequence(pts, np.arange(len(pts), dtype=np.int64), length, length, 0.0, True)


def test_pull_straightens_a_zigzag_in_open_space():
    # a walled 100 x 100 room: the zigzag's points are dropped or pulled onto the straight
    # line, until less than a sample spacing (0.5) of length is left to gain
    g = np.zeros((100, 100), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    c = clearance_map(g)
    robot = Robot(length=4, width=4)
    zig = _guide_of([(10, 50), (30, 35), (50, 65), (70, 35), (90, 50)])
    assert zig.points.shape == (5, 2)
    pulled = pull_guide(zig, c, g, robot)
    assert pulled.points[0].tolist() == [10.0, 50.0] and pulled.points[-1].tolist() == [90, 50]
    assert len(pulled.points) <= 3 and set(pulled.node_indices[1:-1].tolist()) <= {-1}
    assert 80.0 <= pulled.length < 80.5
    d = np.diff(pulled.points, axis=0)
    assert pulled.length == pytest.approx(np.hypot(d[:, 0], d[:, 1]).sum())
    # the turning price (eq. 3) of the pulled points, from a given start heading too
    r = robot.min_turning_radius
    heads = [heading_to(p, q) for p, q in itertools.pairwise(pulled.points)]
    turns = [b - a for a, b in itertools.pairwise(heads)]
    assert pulled.turning_cost == pytest.approx(sum(turning_price(t, r) for t in turns))
    headed = pull_guide(zig, c, g, robot, start_heading=0.0)
    first = turning_price(heads[0] - 0.0, r)  # +y to about +x: about 90 deg
    assert headed.turning_cost == pytest.approx(pulled.turning_cost + first)
    assert headed.cost == pytest.approx(headed.length + headed.turning_cost)


def block_room():
    """A walled 80 x 60 room with a block in the middle (x 30..49, y 20..39)."""
    g = np.zeros((60, 80), np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[20:40, 30:50] = 1
    return g


def test_pull_moves_a_wide_detour_toward_the_obstacle_but_no_nearer_than_its_legs_ran():
    g, c, robot = with_clearance(block_room())
    # round the block's top hugging the room's wall: through (40, 4), 3.5 cells from it;
    # the legs may come as near the block's corners as that
    wide = _guide_of([(10, 30), (40, 4), (70, 30)])
    pulled = pull_guide(wide, c, g, robot)
    (a, p, b) = wide.points
    q = pulled.points[1]
    assert pulled.node_indices.tolist() == [0, -1, 2]
    assert pulled.length < wide.length - 1.0
    assert q[0] == 40.0 and q[1] > p[1] + 2.0  # toward the block
    # the new legs are clear for the robot's width and run no nearer the obstacles than
    # the old ones (the clearance lower bound along each), and the point keeps room to turn
    old = min(naive_guide.leg_clearance(c, a, p), naive_guide.leg_clearance(c, p, b))
    for u, v in ((a, q), (q, b)):
        assert segment_clear(c, u, v, robot.width / 2, g)
        assert naive_guide.leg_clearance(c, u, v) >= old
    assert segment_clear(c, q, q, robot.half_diagonal, g)
    # pulled again against the search's floors, the point stays: any farther and a leg
    # would run nearer the block than the search's did
    floors = (naive_guide.leg_clearance(c, a, p), naive_guide.leg_clearance(c, p, b), 0.0)
    assert naive_guide.pulled_point(g, c, robot, floors, a, q, b, PULL_HALVINGS)[0] == "kept"


def test_pull_keeps_the_room_a_corner_had():
    # a pillar hangs from the top wall between the neighbours (x 37.5..42.5, y ..6.5);
    # the guide point (40, 13) below it, 6.5 cells from it, slides up toward it
    g = block_room()
    g[0:7, 38:43] = 1
    g, c, robot = with_clearance(g)
    wide = _guide_of([(10, 4), (40, 13), (70, 4)])
    room = float(point_clearance(c, [(40, 13)])[0])  # the clearance it had (lower bound)
    assert 6.0 < room <= 6.5
    roomy = pull_guide(wide, c, g, robot, room=room).points[1]
    bare = pull_guide(wide, c, g, robot, room=0.0).points[1]
    assert segment_clear(c, roomy, roomy, room, g)  # it keeps the room it had
    assert bare[1] < roomy[1] < 13.0  # with none to keep it slides on
    assert segment_clear(c, bare, bare, robot.half_diagonal, g)  # but keeps room to turn


def test_pull_leaves_a_straight_guide_and_needs_the_grid():
    g, c, robot = with_clearance(block_room())
    straight = _guide_of([(10, 10), (40, 10), (70, 10)])
    assert pull_guide(straight, c, g, robot) is straight  # less than a sample to gain
    with pytest.raises(InputError, match="grid"):
        pull_guide(straight, c, None, robot)


def test_pull_kernel_matches_the_plain_reference():
    pulled = 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        g, robot, c, space, free = random_space(rng, 40, 80)
        for _ in range(6):
            (sy, sx), (gy, gx) = free[rng.choice(len(free), size=2, replace=False)]
            nodes = graph_nodes((sx, sy), (gx, gy), space.markers.points)
            _, guide, _ = lazy_guide(c, robot, nodes, None, grid=g)
            if not guide.found:
                continue
            room = float(rng.uniform(0.0, 3.0 * robot.diagonal))
            got = pull_guide(guide, c, g, robot, room=room)
            want, idx = naive_guide.pull(
                g, c, robot, room, guide.points, guide.node_indices, PULL_PASSES, PULL_HALVINGS
            )
            np.testing.assert_array_equal(got.points, want)
            assert got.node_indices.tolist() == idx.tolist()
            assert got.length <= guide.length + 1e-9
            pulled += got is not guide
    assert pulled >= 5, "the maps' guides were pulled"
