"""The footprint-aware optimum of a scenario, the reference of the comparison's ratios.

A* on the map inflated by the robot's half diagonal (:func:`fuzzygk.comparison.baselines.astar`) is
8-connected, so up to ~8 % longer than the shortest any-angle path. Its path, with the true
start and goal attached to the snapped cells (:func:`attach_ends`), is shortened by greedy
line-of-sight string pulling (:func:`string_pull`) with the exact swept-disc test of the
baselines at the same radius (:class:`fuzzygk.comparison.baselines.DiscChecker`). The result is a
collision-free path for the disc, no longer than A*'s and no shorter than the straight
line: the ``optimum_length`` of the scenario (:func:`footprint_optimum`).

It is an upper bound on the true any-angle optimum for the disc (string pulling keeps A*'s
homotopy class and its shortcuts are greedy), so ratios slightly below 1 are possible, all
the more for the rectangular footprint of Fuzzy-GK, which fits where the disc does not, and
which may turn inside the goal region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzygk.comparison.baselines import DiscChecker, astar, polyline_length
from fuzzygk.errors import InputError
from fuzzygk.scenario import Scenario


@dataclass(frozen=True)
class Optimum:
    """The footprint-aware reference of one scenario.

    Attributes
    ----------
    found : bool
        False when A* finds no path for the disc.
    astar_length, length : float
        A*'s length (true start and goal attached) and the string-pulled length (``nan``
        when not found).
    path : (K, 2) float64
        The string-pulled path, start first.
    radius : float
        The disc radius (the robot's half diagonal).
    """

    found: bool
    astar_length: float
    length: float
    path: np.ndarray
    radius: float


def attach_ends(path, start, goal) -> np.ndarray:
    """(K', 2) the path with the true start in front and the goal behind, unless its first
    (last) point already is that point (up to ``np.allclose``)."""
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(start, dtype=np.float64).reshape(1, 2)
    g = np.asarray(goal, dtype=np.float64).reshape(1, 2)
    parts = [s] if not np.allclose(path[0], s[0]) else []
    parts.append(path)
    if not np.allclose(path[-1], g[0]):
        parts.append(g)
    return np.concatenate(parts)


def string_pull(path, grid, radius: float, clearance=None) -> np.ndarray:
    """Greedy line-of-sight shortcutting of a polyline for a disc of ``radius``.

    From each kept point the path runs straight to the farthest later point reached before
    the first one the swept disc cannot reach in a straight line (the exact swept-disc test,
    :meth:`fuzzygk.comparison.baselines.DiscChecker.segment_free`); the next point is always
    reachable
    along the original segment.

    Parameters
    ----------
    path : (K, 2) array_like
        A collision-free polyline for the disc, e.g. an A* path.
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.
    radius : float
        Disc radius, >= 0.
    clearance : (H, W) float64, optional
        :func:`fuzzygk.clearance.clearance_map` of the grid (computed when not given).

    Returns
    -------
    (M, 2) ndarray of float64
        A subsequence of ``path`` with the same first and last points; its length is at most
        the path's and at least the straight distance between the ends.

    Notes
    -----
    :func:`fuzzygk.search_space.segment_clear` (the guide's line of sight, exact with the
    grid) gives the same answers. Without the grid it tests the clearance map alone, which
    is conservative by up to 2.4 cells and keeps detours around every corner: on env1 the
    pulled path is 708.9 that way and 691.7 with the exact test (straight line 678.8).
    """
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
        raise InputError(f"path must be a finite (K, 2) array, got shape {p.shape}", field="path")
    disc = DiscChecker(grid, radius, clearance)
    if len(p) <= 2:
        return p.copy()
    keep = [0]
    i, n = 0, len(p)
    for _ in range(n):  # each pass moves i forward by at least one point
        if i >= n - 1:
            break
        j = i + 1
        while j + 1 < n and disc.segment_free(*p[i], *p[j + 1]):
            j += 1
        keep.append(j)
        i = j
    return p[keep]


def footprint_optimum(scn: Scenario) -> Optimum:
    """A* for the disc of ``robot.half_diagonal``, string-pulled (see the module notes)."""
    grid = scn.map.grid
    r = scn.robot.half_diagonal
    a = astar(grid, scn.start, scn.goal, r)
    if not a.success:
        return Optimum(False, math.nan, math.nan, np.empty((0, 2)), r)
    full = attach_ends(a.path, scn.start, scn.goal)
    pulled = string_pull(full, grid, r)
    return Optimum(True, polyline_length(full), polyline_length(pulled), pulled, r)
