"""A* on the occupancy grid, for a point or a disc-shaped robot footprint.

The A* baseline of the paper's section 5 (Table 2): 8-connected grid search, diagonal
moves cost sqrt(2), no corner cutting, octile heuristic. For a robot with a footprint the
obstacles are inflated first (:func:`inflate`): a cell is usable when the disc of radius
``radius`` about its centre touches no obstacle square. With ``radius = 0`` this is the
MovingAI benchmark's setting, and :func:`astar` reproduces the ``.scen`` optimal lengths.
"""

from __future__ import annotations

import time

import numpy as np

from fuzzygk.checks import check_grid, check_point, check_positive, nearest_cell
from fuzzygk.clearance import center_distance_map, clearance_map
from fuzzygk.docstrings import shared_parameters

from ._astar_kernel import MOVES_DX, MOVES_DY, astar_kernel
from ._collision import cells_free_exact, point_clearance_reference
from .result import BaselineResult, failure, success

PLANNER = "astar"


def inflate(grid, radius: float = 0.0) -> np.ndarray:
    """Occupancy grid of the cells a disc of ``radius`` cannot be centred on.

    Parameters
    ----------
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.
    radius : float
        Footprint radius in cells, >= 0.

    Returns
    -------
    (H, W) ndarray of uint8
        1 where the disc of radius ``radius`` about the cell centre touches an obstacle
        square or the map's outside (distance <= radius), 0 elsewhere. ``radius = 0``
        gives the grid itself.

    Notes
    -----
    Exact, in three parts: cells whose ``clearance_map`` (a lower bound on the distance to
    obstacle squares) exceeds ``radius`` are usable; cells whose obstacle-centre distance
    minus 0.5 (an upper bound) is at most ``radius`` are blocked; the thin band in between
    is tested square by square.
    """
    grid = check_grid(grid)
    radius = check_positive(radius, "radius", allow_zero=True)
    if radius == 0.0:
        return grid.copy()
    usable = clearance_map(grid) > radius
    blocked = center_distance_map(grid) - 0.5 <= radius
    ys, xs = np.nonzero(~usable & ~blocked)
    if xs.size:
        usable[ys, xs] = cells_free_exact(grid, xs.astype(np.int64), ys.astype(np.int64), radius)
    return (~usable).astype(np.uint8)


def inflate_reference(grid, radius: float) -> np.ndarray:
    """Plain numpy :func:`inflate`: the exact distance of every cell centre, brute force."""
    grid = check_grid(grid)
    ys, xs = np.mgrid[0 : grid.shape[0], 0 : grid.shape[1]]
    pts = np.column_stack([xs.ravel(), ys.ravel()]).astype(np.float64)
    d = point_clearance_reference(grid, pts).reshape(grid.shape)
    return ((d <= radius) | (grid != 0)).astype(np.uint8)


@shared_parameters("grid")
def astar(grid, start, goal, radius: float = 0.0) -> BaselineResult:
    """Shortest 8-connected grid path from ``start`` to ``goal`` for a disc of ``radius``.

    Parameters
    ----------
    start, goal : (2,) array_like
        (x, y) on the map; each is snapped to the nearest cell centre.
    radius : float
        Footprint radius in cells (0 = point robot).

    Returns
    -------
    BaselineResult
        ``path`` holds every cell centre visited, start cell first; ``length`` is the path
        cost (moves of 1 and sqrt(2)); ``expanded`` the nodes expanded. A start or goal on
        an inflated obstacle, or no path, gives ``success=False`` with the reason.
    """
    t0 = time.perf_counter()
    grid = check_grid(grid)
    s = nearest_cell(*check_point(start, "start", grid.shape), grid.shape)
    g = nearest_cell(*check_point(goal, "goal", grid.shape), grid.shape)
    blocked = inflate(grid, radius)
    for name, cell in (("start", s), ("goal", g)):
        if blocked[cell[1], cell[0]]:
            what = (
                "on an obstacle" if grid[cell[1], cell[0]] else f"within {radius:g} of an obstacle"
            )
            return failure(
                PLANNER,
                f"{name} cell ({cell[0]}, {cell[1]}) is {what}",
                time.perf_counter() - t0,
                0,
            )
    usable = (blocked == 0).astype(np.uint8)
    found, _cost, nodes, expanded = astar_kernel(
        usable, int(s[0]), int(s[1]), int(g[0]), int(g[1]), MOVES_DX, MOVES_DY
    )
    if not found:
        return failure(
            PLANNER,
            f"goal unreachable from start (radius {radius:g}; {expanded} cells expanded)",
            time.perf_counter() - t0,
            expanded,
        )
    w = grid.shape[1]
    path = np.column_stack([nodes % w, nodes // w]).astype(np.float64)
    return success(PLANNER, path, time.perf_counter() - t0, expanded)
