"""Rapidly-exploring random tree (RRT), the paper's section 5 baseline (Table 2).

LaValle, "Rapidly-exploring random trees: a new tool for path planning", TR 98-11, Iowa
State University, 1998. Each iteration draws a target (the goal with probability
``goal_bias``, else uniform over the map), extends the nearest tree node towards it by at
most ``step`` cells, and keeps the new node when the footprint disc swept along the edge is
free (:mod:`._collision`). The plan succeeds when a new node lies within ``goal_radius`` of
the goal and the straight edge to the goal is free; the goal is then the path's last point.
Seeded: the uniforms come from ``numpy.random.default_rng(seed)``, drawn before the loop.
"""

from __future__ import annotations

import time

import numpy as np

from fuzzygk.checks import check_count, check_positive, check_seed
from fuzzygk.docstrings import shared_parameters
from fuzzygk.errors import InputError

from ._rrt_kernel import rrt_kernel
from .collision import disc_problem
from .result import BaselineResult, failure, success, walk_back

PLANNER = "rrt"


@shared_parameters("grid", "start, goal", "radius")
def rrt(
    grid,
    start,
    goal,
    radius: float = 0.0,
    *,
    seed: int = 0,
    step: float = 15.0,
    goal_bias: float = 0.05,
    max_iters: int = 20000,
    goal_radius: float | None = None,
) -> BaselineResult:
    """Plan with an RRT grown from ``start``.

    Parameters
    ----------
    seed : int
        Seed of the ``numpy.random.Generator`` that draws the targets.
    step : float
        Longest tree edge, in cells; range (0, inf).
    goal_bias : float
        Probability of drawing the goal as target; range [0, 1].
    max_iters : int
        Iterations before giving up; range [1, inf).
    goal_radius : float, optional
        A node this near the goal may connect to it (default: ``step``).

    Returns
    -------
    BaselineResult
        ``path`` from start to goal along the tree; ``expanded`` = iterations run.
    """
    t0 = time.perf_counter()
    disc, s, g = disc_problem(grid, start, goal, radius)
    seed = check_seed(seed)
    step = check_positive(step, "step")
    goal_bias = check_positive(goal_bias, "goal_bias", allow_zero=True)
    if goal_bias > 1:
        raise InputError(f"goal_bias = {goal_bias} must be in [0, 1]", field="goal_bias")
    max_iters = check_count(max_iters, "max_iters")
    goal_radius = step if goal_radius is None else check_positive(goal_radius, "goal_radius")
    blocked = disc.blocked_ends(s, g)
    if blocked:
        return failure(PLANNER, blocked, time.perf_counter() - t0, 0, seed)
    h, w = disc.grid.shape
    u = np.random.default_rng(seed).random((max_iters, 3))
    lo = np.array([-0.5, -0.5])
    hi = np.array([w - 0.5, h - 0.5])
    found, nodes, parent, iterations = rrt_kernel(
        disc.grid, disc.clearance, disc.radius, *s, *g, step, goal_bias, goal_radius, u, lo, hi
    )
    if not found:
        reason = f"goal not reached in {iterations} iterations ({nodes.shape[0]} tree nodes)"
        return failure(PLANNER, reason, time.perf_counter() - t0, iterations, seed)
    path = nodes[walk_back(parent, nodes.shape[0] - 1)]
    return success(PLANNER, path, time.perf_counter() - t0, iterations, seed)
