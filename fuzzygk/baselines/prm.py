"""Probabilistic roadmap (PRM) with Dijkstra, the paper's section 5 baseline "PRM combined
with the Dijkstra algorithm" (Table 2).

Kavraki, Svestka, Latombe and Overmars, "Probabilistic roadmaps for path planning in
high-dimensional configuration spaces", IEEE Trans. Robotics and Automation 12(4), 1996.
Configurations are drawn uniformly over the map and kept when the footprint disc is free;
each roadmap node (start and goal included) is joined to its ``k`` nearest neighbours by a
straight edge when the disc swept along it is free (:mod:`._collision`); Dijkstra finds the
shortest roadmap path. Seeded: the same seed gives the same roadmap and path.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from ..clearance import clearance_map
from ._collision import segments_free
from ._common import check_count, check_grid, check_point, check_positive, check_seed
from .result import BaselineResult, failure, success

PLANNER = "prm"
#: Sampling gives up after this many draws per requested sample (a map almost all obstacle).
MAX_DRAWS_PER_SAMPLE = 50
#: Configurations drawn per batch.
BATCH = 1024


def prm(
    grid,
    start,
    goal,
    radius: float = 0.0,
    *,
    seed: int = 0,
    samples: int = 600,
    k: int = 10,
    goal_radius: float | None = None,
) -> BaselineResult:
    """Plan with a PRM roadmap of ``samples`` free configurations and Dijkstra.

    Parameters
    ----------
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.
    start, goal : (2,) array_like
        (x, y) on the map.
    radius : float
        Footprint disc radius in cells (0 = point robot).
    seed : int
        Seed of the ``numpy.random.Generator`` that draws the samples.
    samples : int
        Free configurations in the roadmap (besides start and goal); range [1, inf).
    k : int
        Each node is joined to its ``k`` nearest neighbours; range [1, inf).
    goal_radius : float, optional
        Start and goal are also joined to every sample within this distance (default: only
        their ``k`` nearest).

    Returns
    -------
    BaselineResult
        ``path`` from start to goal through roadmap nodes; ``expanded`` = configurations
        drawn. A start or goal in collision, or no roadmap path, gives ``success=False``.
    """
    t0 = time.perf_counter()
    grid = check_grid(grid)
    s = check_point(start, "start", grid)
    g = check_point(goal, "goal", grid)
    radius = check_positive(radius, "radius", allow_zero=True)
    seed = check_seed(seed)
    samples = check_count(samples, "samples")
    k = check_count(k, "k")
    if goal_radius is not None:
        goal_radius = check_positive(goal_radius, "goal_radius")
    clear = clearance_map(grid)

    def fail(reason, drawn=0):
        return failure(PLANNER, reason, time.perf_counter() - t0, drawn, seed)

    ends = np.stack([s, g])
    ok = segments_free(grid, clear, ends, ends, radius)
    for name, p, free in (("start", s, ok[0]), ("goal", g, ok[1])):
        if not free:
            return fail(f"{name} ({p[0]:g}, {p[1]:g}) is within {radius:g} of an obstacle")
    if np.array_equal(s, g):
        return success(PLANNER, s[None, :], time.perf_counter() - t0, 0, seed)

    rng = np.random.default_rng(seed)
    h, w = grid.shape
    kept: list[np.ndarray] = []
    n_kept = drawn = 0
    max_draws = MAX_DRAWS_PER_SAMPLE * samples
    while n_kept < samples and drawn < max_draws:
        n = min(BATCH, max_draws - drawn)
        cand = np.column_stack([rng.uniform(-0.5, w - 0.5, n), rng.uniform(-0.5, h - 0.5, n)])
        free = segments_free(grid, clear, cand, cand, radius)
        idx = np.flatnonzero(free)[: samples - n_kept]
        used = n if idx.size + n_kept < samples else int(idx[-1]) + 1
        drawn += used
        kept.append(cand[idx])
        n_kept += idx.size
    nodes = np.concatenate([ends] + kept)  # node 0 = start, node 1 = goal
    if n_kept == 0:
        return fail(f"no free configuration in {drawn} draws (radius {radius:g})", drawn)

    pairs = _candidate_edges(nodes, k, goal_radius)
    free = segments_free(grid, clear, nodes[pairs[:, 0]], nodes[pairs[:, 1]], radius)
    pairs = pairs[free]
    if pairs.size == 0:
        return fail(f"no free roadmap edge ({n_kept} samples, k={k})", drawn)
    lengths = np.hypot(*(nodes[pairs[:, 1]] - nodes[pairs[:, 0]]).T)
    m = nodes.shape[0]
    graph = coo_matrix((lengths, (pairs[:, 0], pairs[:, 1])), shape=(m, m)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        return fail(f"start and goal not connected by the roadmap ({n_kept} samples, k={k})", drawn)
    order = [1]
    for _ in range(m):  # a predecessor chain is at most m long
        if order[-1] == 0:
            break
        order.append(int(pred[order[-1]]))
    return success(PLANNER, nodes[order[::-1]], time.perf_counter() - t0, drawn, seed)


def _candidate_edges(nodes: np.ndarray, k: int, goal_radius: float | None) -> np.ndarray:
    """(E, 2) int64 node pairs (i < j, sorted, unique): k nearest neighbours of each node,
    plus start/goal to every node within ``goal_radius``."""
    m = nodes.shape[0]
    tree = cKDTree(nodes)
    kk = min(k + 1, m)
    _, nbr = tree.query(nodes, k=kk)
    nbr = nbr.reshape(m, kk)
    i = np.repeat(np.arange(m), kk - 1)
    j = nbr[:, 1:].ravel()
    parts = [np.column_stack([i, j])]
    if goal_radius is not None:
        for end in (0, 1):
            near = np.asarray(tree.query_ball_point(nodes[end], goal_radius), dtype=np.int64)
            parts.append(np.column_stack([np.full(near.size, end), near]))
    pairs = np.concatenate(parts).astype(np.int64)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    pairs = np.sort(pairs, axis=1)
    return np.unique(pairs, axis=0)
