"""Search graph and guide sequence: exhaustive search, hand cases, pruning, the stages."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError
from fuzzygk.guide import guide_sequence, search_graph, turning_price
from fuzzygk.maps import load_map
from fuzzygk.records import BoundaryPoints, GuideSequence, Markers, SearchGraph, StageTiming
from fuzzygk.robot import Robot
from fuzzygk.search_space import point_clearance, segment_clear
from fuzzygk.stages import STAGES, build_search_space
from tests import naive

MOVINGAI = Path("/work/shared/data/movingai")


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
def corridor_map():
    """A 60 x 40 room with a wall across the middle and a gap at the bottom."""
    g = np.zeros((40, 60), dtype=np.uint8)
    g[0:28, 28:32] = 1
    return g


def test_graph_edges_are_exactly_the_clear_pairs_and_pruning_keeps_the_optimum():
    g = corridor_map()
    c = clearance_map(g)
    robot = Robot(length=4, width=4)
    markers = np.array([[15, 33.5], [45, 33.5], [30, 33.5], [10, 10], [50, 10], [20, 33.5]])
    start, goal = (8.0, 5.0), (52.0, 5.0)
    full = search_graph(c, robot, start, goal, markers, prune=False)
    nodes = full.nodes
    expected = [
        (i, j)
        for i, j in itertools.combinations(range(len(nodes)), 2)
        if segment_clear(c, nodes[i], nodes[j], robot.width / 2)
    ]
    assert full.edges.tolist() == [list(e) for e in expected]
    assert full.pruned_edges == 0 and (0, 1) not in expected  # the wall blocks start-goal
    np.testing.assert_allclose(
        full.weights, np.hypot(*(nodes[full.edges[:, 1]] - nodes[full.edges[:, 0]]).T)
    )
    pruned = search_graph(c, robot, start, goal, markers)
    # (20, 33.5) lies between (15, 33.5) and (30, 33.5), which lie on (15..45, 33.5)
    assert pruned.pruned_edges > 0
    assert len(pruned.edges) + pruned.pruned_edges == len(full.edges)
    assert [2 + 0, 2 + 1] not in pruned.edges.tolist()  # (15,33.5)-(45,33.5) via (30,33.5)
    for h0 in (0.0, 1.0, math.pi / 2, -2.5):
        a = guide_sequence(full, h0)
        b = guide_sequence(pruned, h0)
        assert a.found and b.found
        assert b.cost == pytest.approx(a.cost, rel=1e-12)
    assert pruned.turning_radius == robot.min_turning_radius


def test_graph_and_guide_on_a_real_map_match_exhaustive_edges():
    path = MOVINGAI / "den312d.map"
    if not path.exists():
        pytest.skip("den312d.map not available")
    grid = load_map(path).grid
    c = clearance_map(grid)
    robot = Robot(length=1.0, width=1.0, max_speed=2.0, max_acceleration=1.0)
    space = build_search_space(grid, robot, (23, 67), (57, 72), 0.0, clearance=c)
    full = search_graph(c, robot, (23, 67), (57, 72), space.markers.points, prune=False)
    a, b = guide_sequence(full, 0.0), space.guide
    assert a.found and b.found and b.cost == pytest.approx(a.cost, rel=1e-12)
    # every guide leg is drivable by the swept disc
    for p, q in itertools.pairwise(b.points):
        assert segment_clear(c, p, q, robot.width / 2)


# -- the stages ------------------------------------------------------------------------
def test_build_search_space_emits_every_record_and_timing():
    g = corridor_map()
    robot = Robot(length=4, width=4)
    seen = []
    space = build_search_space(g, robot, (8, 5), (52, 5), 0.0, emit=seen.append)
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
    assert tuple(space.timings) == STAGES and all(t >= 0 for t in space.timings.values())
    assert space.guide.found and space.guide.node_indices[0] == 0
    np.testing.assert_array_equal(space.boundary.points[0], [28, 27])
    assert (point_clearance(space.clearance, space.markers.points) >= robot.half_diagonal).all()
    # the guide goes round the wall, through the gap below it
    assert space.guide.points[:, 1].max() > 28
    quiet = build_search_space(g, robot, (8, 5), (52, 5), 0.0, clearance=space.clearance)
    assert quiet.guide.cost == space.guide.cost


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
