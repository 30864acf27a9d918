"""The guide search's lower bound on the length still to go: a plain breadth-first search
agrees with the kernel, and on real maps the bound never exceeds the true shortest guide
length and is consistent to within its slack over every visible pair."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from fuzzygk import _geodesic_kernels as gk
from fuzzygk.checks import kernel_grid
from fuzzygk.comparison.movingai import movingai_scenarios
from fuzzygk.guide import distance_bounds, graph_nodes, open_cells, search_graph
from fuzzygk.stages import GuideTask, _search_space

MOVINGAI = Path(__file__).resolve().parents[2] / "data" / "movingai"


def plain_hops(blocks, sources):
    """Breadth-first steps between 8-neighbouring open blocks, -1 where none leads."""
    hb, wb = blocks.shape
    hops = np.full((hb, wb), -1, dtype=np.int64)
    queue = deque()
    for x, y in sources:
        if 0 <= x < wb and 0 <= y < hb and blocks[y, x] and hops[y, x] < 0:
            hops[y, x] = 0
            queue.append((x, y))
    while queue:
        x, y = queue.popleft()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                xx, yy = x + dx, y + dy
                if 0 <= xx < wb and 0 <= yy < hb and blocks[yy, xx] and hops[yy, xx] < 0:
                    hops[yy, xx] = hops[y, x] + 1
                    queue.append((xx, yy))
    return hops


def plain_open_blocks(grid, clearance, radius, side):
    mask = open_cells(grid, clearance, radius)
    h, w = mask.shape
    hb, wb = -(-h // side), -(-w // side)
    padded = np.zeros((hb * side, wb * side), dtype=bool)
    padded[:h, :w] = mask
    return padded.reshape(hb, side, wb, side).any(axis=(1, 3))


@pytest.mark.parametrize("seed", range(6))
def test_the_kernels_are_a_plain_breadth_first_search(seed):
    rng = np.random.default_rng(seed)
    grid = (rng.random((41, 57)) < 0.3).astype(np.uint8)
    from fuzzygk.clearance import clearance_map

    c = clearance_map(grid)
    for side in (1, 2, 5):
        blocks = gk.open_blocks_kernel(kernel_grid(grid), c, 0.8, side)
        assert np.array_equal(blocks.astype(bool), plain_open_blocks(grid, c, 0.8, side))
        sources = rng.integers(0, 8, size=(3, 2))
        assert np.array_equal(gk.block_hops_kernel(blocks, sources), plain_hops(blocks, sources))


def test_open_blocks_of_a_real_map_with_wide_blocks():
    from fuzzygk.maps import load_map

    gmap = load_map(MOVINGAI / "den312d.map", upscale=4)
    g, c = kernel_grid(gmap.grid), gmap.clearance
    for side, radius in ((8, 2.0), (16, 5.0), (33, 1.0)):
        got = gk.open_blocks_kernel(g, c, radius, side).astype(bool)
        assert np.array_equal(got, plain_open_blocks(g, c, radius, side))
        assert 0 < got.mean() < 1


def test_the_block_side_keeps_the_blocks_few():
    assert gk.block_side(256, 256) == 1 and gk.block_side(512, 512) == 2
    for h, w in ((2048, 2048), (8192, 8192), (3000, 1313), (100_000, 7)):
        b = gk.block_side(h, w)
        assert -(-h // b) * -(-w // b) <= gk.MAX_BLOCKS
        assert b == 1 or -(-h // (b - 1)) * -(-w // (b - 1)) > gk.MAX_BLOCKS


CASES = [("Berlin_1_256", 2, 0), ("maze-128-128-2", 8, 0), ("den312d", 4, 2)]


@pytest.mark.parametrize(("name", "scale", "entry"), CASES)
def test_the_bound_is_below_the_shortest_guide_and_nearly_consistent(name, scale, entry):
    sel = movingai_scenarios(
        MOVINGAI / f"{name}.map", MOVINGAI / f"{name}.scen", scale=scale, count=entry + 1
    )
    scn = sel.scenarios[entry]
    g, c = kernel_grid(scn.map.grid), scn.map.clearance
    space = _search_space(g, scn.robot, GuideTask(scn.start, scn.goal, None, None), c, None)
    pts = space.markers.points
    graph = search_graph(c, scn.robot, scn.start, scn.goal, pts, prune=False, grid=g)
    nodes = graph_nodes(scn.start, scn.goal, pts)
    n = len(nodes)
    e, wts = graph.edges, graph.weights
    adj = csr_matrix((np.r_[wts, wts], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), (n, n))
    shortest = dijkstra(adj, indices=1)  # the shortest guide length of every node (no turns)
    bound, slack = distance_bounds(g, c, scn.robot, nodes)
    assert slack == gk.block_side(*g.shape) and bound[1] == 0.0
    reach = np.isfinite(shortest)
    assert (bound[reach] <= shortest[reach] + 1e-9).all()  # a lower bound
    straight = np.hypot(*(nodes - nodes[1]).T)
    assert (bound >= straight - 1e-9).all()
    assert (bound[reach] > straight[reach] + 5).mean() > 0.2  # and better than the line
    assert (bound[e[:, 0]] <= bound[e[:, 1]] + wts + slack + 1e-9).all()  # visible pairs
    assert (bound[e[:, 1]] <= bound[e[:, 0]] + wts + slack + 1e-9).all()


@pytest.mark.parametrize(("name", "scale", "entry"), CASES)
def test_the_landmarks_prove_only_blocked_pairs_blocked(name, scale, entry):
    """Every visible pair of the full graph passes the landmarks' proof; most blocked pairs
    the search would test do not."""
    from fuzzygk.guide import pair_marks

    sel = movingai_scenarios(
        MOVINGAI / f"{name}.map", MOVINGAI / f"{name}.scen", scale=scale, count=entry + 1
    )
    scn = sel.scenarios[entry]
    g, c = kernel_grid(scn.map.grid), scn.map.clearance
    space = _search_space(g, scn.robot, GuideTask(scn.start, scn.goal, None, None), c, None)
    nodes = graph_nodes(scn.start, scn.goal, space.markers.points)
    graph = search_graph(
        c, scn.robot, scn.start, scn.goal, space.markers.points, prune=False, grid=g
    )
    marks = pair_marks(g, c, scn.robot, nodes)
    assert marks[0].shape == (len(nodes), gk.LANDMARKS + 1)
    e = graph.edges
    d = nodes[e[:, 1]] - nodes[e[:, 0]]
    proved = [gk.apart(marks, a, b, dx, dy) for (a, b), (dx, dy) in zip(e, d, strict=True)]
    assert not any(proved)  # no visible pair is ever proved blocked
    rng = np.random.default_rng(0)
    pairs = rng.integers(0, len(nodes), size=(4000, 2))
    visible = {tuple(p) for p in e} | {tuple(p[::-1]) for p in e}
    blocked = [(a, b) for a, b in pairs if a != b and (a, b) not in visible]
    hits = [gk.apart(marks, a, b, *(nodes[b] - nodes[a])) for a, b in blocked]
    assert np.mean(hits) > 0.5  # and most blocked ones are
