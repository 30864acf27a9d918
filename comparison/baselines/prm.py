"""Probabilistic roadmap (PRM) with Dijkstra, the paper's section 5 baseline "PRM combined
with the Dijkstra algorithm" (Table 2).

Kavraki, Svestka, Latombe and Overmars, "Probabilistic roadmaps for path planning in
high-dimensional configuration spaces", IEEE Trans. Robotics and Automation 12(4), 1996.
Configurations are drawn uniformly over the map and kept when the footprint disc is free;
each roadmap node (start and goal included) is joined to its ``k`` nearest neighbours by a
straight edge when the disc swept along it is free (:class:`.collision.DiscChecker`);
Dijkstra finds the shortest roadmap path. Seeded: the same seed gives the same roadmap and path.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from fuzzygk.checks import check_count, check_positive, check_seed
from fuzzygk.docstrings import shared_parameters

from .collision import DiscChecker, disc_problem
from .result import BaselineResult, failure, success, walk_back

PLANNER = "prm"
#: Sampling gives up after this many draws per requested sample (a map almost all obstacle).
MAX_DRAWS_PER_SAMPLE = 50
#: Configurations drawn per batch.
BATCH = 1024


@shared_parameters("grid", "start, goal", "radius")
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
    disc, s, g = disc_problem(grid, start, goal, radius)
    seed = check_seed(seed)
    samples = check_count(samples, "samples")
    k = check_count(k, "k")
    if goal_radius is not None:
        goal_radius = check_positive(goal_radius, "goal_radius")
    blocked = disc.blocked_ends(s, g)
    if blocked:
        return _result(None, blocked, t0, 0, seed)
    if np.array_equal(s, g):
        return _result(s[None, :], None, t0, 0, seed)
    free, drawn = _sample(disc, samples, np.random.default_rng(seed))
    if len(free) == 0:
        reason = f"no free configuration in {drawn} draws (radius {disc.radius:g})"
        return _result(None, reason, t0, drawn, seed)
    nodes = np.concatenate([np.stack([s, g]), free])  # node 0 = start, node 1 = goal
    path, reason = _roadmap_path(disc, nodes, k, goal_radius)
    return _result(path, reason, t0, drawn, seed)


def _result(path, reason, t0, drawn, seed) -> BaselineResult:
    seconds = time.perf_counter() - t0
    if path is None:
        return failure(PLANNER, reason, seconds, drawn, seed)
    return success(PLANNER, path, seconds, drawn, seed)


def _sample(disc: DiscChecker, samples: int, rng) -> tuple[np.ndarray, int]:
    """(free configurations (N, 2), draws): uniform draws over the map, in batches of
    :data:`BATCH`, until ``samples`` are free or :data:`MAX_DRAWS_PER_SAMPLE` per sample
    were drawn. Draws after the last kept one of the last batch are not counted."""
    h, w = disc.grid.shape
    kept: list[np.ndarray] = [np.empty((0, 2))]
    n_kept = drawn = 0
    max_draws = MAX_DRAWS_PER_SAMPLE * samples
    while n_kept < samples and drawn < max_draws:
        n = min(BATCH, max_draws - drawn)
        cand = np.column_stack([rng.uniform(-0.5, w - 0.5, n), rng.uniform(-0.5, h - 0.5, n)])
        idx = np.flatnonzero(disc.segments_free(cand, cand))[: samples - n_kept]
        drawn += n if idx.size + n_kept < samples else int(idx[-1]) + 1
        kept.append(cand[idx])
        n_kept += idx.size
    return np.concatenate(kept), drawn


def _roadmap_path(disc: DiscChecker, nodes: np.ndarray, k: int, goal_radius):
    """(path, None), or (None, why not): Dijkstra from node 0 to node 1 over the free edges
    of the roadmap on ``nodes``."""
    n_kept = len(nodes) - 2
    pairs = _candidate_edges(nodes, k, goal_radius)
    pairs = pairs[disc.segments_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]])]
    if pairs.size == 0:
        return None, f"no free roadmap edge ({n_kept} samples, k={k})"
    lengths = np.hypot(*(nodes[pairs[:, 1]] - nodes[pairs[:, 0]]).T)
    m = nodes.shape[0]
    graph = coo_matrix((lengths, (pairs[:, 0], pairs[:, 1])), shape=(m, m)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        return None, f"start and goal not connected by the roadmap ({n_kept} samples, k={k})"
    return nodes[walk_back(pred, 1)], None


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
