"""Peer planners for the comparison (optional): OMPL's RRTConnect, PRM and RRT*, and
scipy's ``csgraph`` Dijkstra on the grid graph.

* :func:`csgraph_plan`: Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`) on the 8-connected
  grid graph of the map inflated by the footprint disc
  (:func:`fuzzygk.comparison.baselines.inflate`),
  the same moves and costs as :func:`fuzzygk.comparison.baselines.astar` (1 and sqrt(2), no corner
  cutting). Its length equals A*'s: both are optimal on the same graph. The graph is built
  with numpy for each call (its time is included).
* :func:`ompl_plan`: OMPL's geometric planners (``pip install ompl``; the extra
  ``fuzzygk[peers]``) in the R^2 state space ``[-0.5, W - 0.5] x [-0.5, H - 0.5]``, a state
  valid when the disc of ``radius`` about it touches no obstacle square (the exact check of
  the baselines, :class:`fuzzygk.comparison.baselines.DiscChecker`). Motions are checked by OMPL's
  discrete motion validator at states :data:`OMPL_MOTION_SPACING` cells apart, so a motion
  may graze a corner between two checked states by a few hundredths of a cell; the returned
  path is re-checked with the exact swept-disc test and a path failing it is reported as a
  failure. OMPL plans within a fixed time budget; RRT* keeps improving until the budget
  ends. RRTConnect and PRM are given no objective (an infinite cost threshold): RRTConnect
  stops at its first solution; PRM is meant to stop once its roadmap connects start and
  goal, and does so in some runs, in others it runs the whole budget (docs/comparison.md).
  ``simplify=True`` runs OMPL's path simplifier (shortcutting and smoothing) on the
  solution, within a second budget of ``time_limit``.

OMPL runs are not reproducible under a seed: OMPL seeds its generators once per process
(``ompl.util.RNG.setSeed`` only takes effect before the first sampler exists) and the time
budget makes the outcome depend on the machine's speed. The seed is recorded only to index
the repetition.
"""

from __future__ import annotations

import math
import time
from types import MappingProxyType

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from fuzzygk.checks import check_grid, check_point, check_positive, check_seed, nearest_cell
from fuzzygk.comparison.baselines import (
    BaselineResult,
    DiscChecker,
    disc_problem,
    failure,
    inflate,
    success,
    walk_back,
)
from fuzzygk.docstrings import shared_parameters
from fuzzygk.errors import InputError

#: OMPL planners by bench name.
OMPL_PLANNERS = MappingProxyType(
    {"ompl-rrtconnect": "RRTConnect", "ompl-prm": "PRM", "ompl-rrtstar": "RRTstar"}
)
#: Spacing of the states OMPL's motion validator checks along a motion, in cells.
OMPL_MOTION_SPACING = 0.2
#: Default planning time budget of the OMPL planners, seconds.
OMPL_TIME_LIMIT = 0.5

_SQRT2 = math.sqrt(2.0)


class PeerUnavailable(InputError):
    """A peer planner's package is not installed."""


def ompl_available() -> bool:
    """True when OMPL's Python bindings import."""
    try:
        _import_ompl()
    except PeerUnavailable:
        return False
    return True


def _import_ompl():
    """OMPL's ``base``, ``geometric`` and ``util`` modules, or PeerUnavailable."""
    try:
        from ompl import base, geometric, util
    except ImportError as exc:
        raise PeerUnavailable(
            "OMPL's Python bindings are not installed (pip install ompl, or .[peers])",
            field="planner",
        ) from exc
    return base, geometric, util


def grid_graph(usable: np.ndarray):
    """The 8-connected grid graph of the ``usable`` cells as a sparse matrix.

    Parameters
    ----------
    usable : (H, W) bool array
        Cells the footprint may stand on.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (H * W, H * W)
        Edge weights 1 (orthogonal) and sqrt(2) (diagonal, only when both orthogonal cells
        it passes between are usable), node ``y * W + x``; each edge stored once (use it as
        an undirected graph).
    """
    u = np.asarray(usable, dtype=bool)
    h, w = u.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, wts = [], [], []

    def add(mask, a, b, weight):
        rows.append(a[mask])
        cols.append(b[mask])
        wts.append(np.full(int(mask.sum()), weight))

    add(u[:, :-1] & u[:, 1:], idx[:, :-1], idx[:, 1:], 1.0)  # right
    add(u[:-1, :] & u[1:, :], idx[:-1, :], idx[1:, :], 1.0)  # down
    orth = u[:-1, :-1] & u[1:, 1:] & u[:-1, 1:] & u[1:, :-1]
    add(orth, idx[:-1, :-1], idx[1:, 1:], _SQRT2)  # down-right
    add(orth, idx[:-1, 1:], idx[1:, :-1], _SQRT2)  # down-left
    r, c, d = np.concatenate(rows), np.concatenate(cols), np.concatenate(wts)
    return coo_matrix((d, (r, c)), shape=(h * w, h * w)).tocsr()


@shared_parameters("grid")
def csgraph_plan(grid, start, goal, radius: float = 0.0) -> BaselineResult:
    """Shortest 8-connected grid path for a disc of ``radius`` by scipy's Dijkstra.

    Parameters
    ----------
    start, goal : (2,) array_like
        (x, y) on the map, each snapped to the nearest cell centre (as A* does).
    radius : float
        Footprint disc radius in cells.

    Returns
    -------
    BaselineResult
        ``planner = "csgraph"``; ``path`` the cell centres, start first; ``expanded`` the
        number of graph nodes reached.
    """
    t0 = time.perf_counter()
    grid = check_grid(grid)
    radius = check_positive(radius, "radius", allow_zero=True)
    s = nearest_cell(*check_point(start, "start", grid.shape), grid.shape)
    g = nearest_cell(*check_point(goal, "goal", grid.shape), grid.shape)
    usable = inflate(grid, radius) == 0
    for name, cell in (("start", s), ("goal", g)):
        if not usable[cell[1], cell[0]]:
            reason = f"{name} cell ({cell[0]}, {cell[1]}) is within {radius:g} of an obstacle"
            return failure("csgraph", reason, time.perf_counter() - t0, 0)
    w = grid.shape[1]
    src, dst = s[1] * w + s[0], g[1] * w + g[0]
    dist, pred = dijkstra(grid_graph(usable), directed=False, indices=src, return_predecessors=True)
    reached = int(np.isfinite(dist).sum())
    if not np.isfinite(dist[dst]):
        reason = f"goal unreachable from start (radius {radius:g})"
        return failure("csgraph", reason, time.perf_counter() - t0, reached)
    nodes = walk_back(pred, dst)
    path = np.column_stack([nodes % w, nodes // w]).astype(np.float64)
    return success("csgraph", path, time.perf_counter() - t0, reached)


@shared_parameters("grid", "start, goal", "radius")
def ompl_plan(
    grid,
    start,
    goal,
    radius: float = 0.0,
    *,
    planner: str = "ompl-rrtconnect",
    seed: int = 0,
    time_limit: float = OMPL_TIME_LIMIT,
    simplify: bool = False,
) -> BaselineResult:
    """Plan with one of OMPL's geometric planners for a disc of ``radius``.

    Parameters
    ----------
    planner : str
        One of :data:`OMPL_PLANNERS`.
    seed : int
        Recorded only (see the module notes on reproducibility).
    time_limit : float
        Planning budget, seconds.
    simplify : bool
        Run OMPL's path simplifier on the solution.

    Returns
    -------
    BaselineResult
        ``seconds`` the wall time of setup, solve and (optionally) simplification.

    Raises
    ------
    PeerUnavailable
        OMPL is not installed.
    InputError
        Unknown planner name.
    """
    if planner not in OMPL_PLANNERS:
        raise InputError(
            f"unknown OMPL planner {planner!r}; choose from {', '.join(OMPL_PLANNERS)}",
            field="planner",
        )
    ob, og, ou = _import_ompl()
    t0 = time.perf_counter()
    disc, s, g = disc_problem(grid, start, goal, radius)
    seed = check_seed(seed)
    time_limit = check_positive(time_limit, "time_limit")
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ss = _simple_setup(ob, og, disc)
    blocked = disc.blocked_ends(s, g)
    if blocked:
        return failure(planner, blocked, time.perf_counter() - t0, 0, seed)
    path, reason = _solve(ss, getattr(og, OMPL_PLANNERS[planner]), s, g, time_limit, simplify)
    seconds = time.perf_counter() - t0
    if path is None:
        return failure(planner, reason, seconds, 0, seed)
    bad = disc.first_collision(path)
    if bad is not None:
        reason = f"OMPL's path segment {bad} collides under the exact swept-disc check"
        return failure(planner, reason, seconds, len(path), seed)
    return success(planner, path, seconds, len(path), seed)


def _solve(ss, planner_class, start, goal, time_limit: float, simplify: bool):
    """(path (K, 2), None) or (None, why not): plan from ``start`` to ``goal`` with a new
    ``planner_class`` within ``time_limit`` seconds, then simplify when asked."""
    space = ss.getStateSpace()
    a, b = space.allocState(), space.allocState()
    a[0], a[1], b[0], b[1] = float(start[0]), float(start[1]), float(goal[0]), float(goal[1])
    ss.setStartAndGoalStates(a, b)
    ss.setPlanner(planner_class(ss.getSpaceInformation()))
    status = ss.solve(time_limit)
    if not ss.haveExactSolutionPath():
        return None, f"no exact solution within {time_limit:g} s ({status})"
    if simplify:
        ss.simplifySolution(time_limit)
    p = ss.getSolutionPath()
    states = [p.getState(i) for i in range(p.getStateCount())]
    return np.array([[st[0], st[1]] for st in states]), None


def _simple_setup(ob, og, disc: DiscChecker):
    """OMPL's ``SimpleSetup`` over the map's R^2 box, valid states those where the disc is
    free, motions checked every :data:`OMPL_MOTION_SPACING` cells."""
    h, w = disc.grid.shape
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, -0.5)
    bounds.setHigh(0, w - 0.5)
    bounds.setLow(1, -0.5)
    bounds.setHigh(1, h - 0.5)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(state) -> bool:
        return disc.point_free(state[0], state[1])

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(OMPL_MOTION_SPACING / space.getMaximumExtent())
    return ss
