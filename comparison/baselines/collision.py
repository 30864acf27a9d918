"""The baselines' exact collision test for a disc-shaped footprint, as one checked object.

A disc of ``radius`` centred on a point is *free* when it touches no obstacle square (nor the
map's outside); a straight motion is free when the disc swept along it (a capsule) is. The
test is exact: a clearance certificate first, then disc against squares
(:mod:`fuzzygk.comparison.baselines._collision`). :class:`DiscChecker` checks the grid and builds
its
clearance map once, then answers many point and motion queries, as a planner's validity
checker does (OMPL's ``StateValidityChecker`` and motion validator; the comparison's string
pulling).
"""

from __future__ import annotations

import numpy as np

from fuzzygk.checks import check_clearance, check_grid, check_point, check_positive
from fuzzygk.clearance import clearance_map

from ._collision import segment_free, segments_free

__all__ = ["DiscChecker", "disc_problem"]


class DiscChecker:
    """Exact free test of points and straight motions for a disc of ``radius``.

    Parameters
    ----------
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.
    radius : float
        Disc radius in cells, >= 0 (0 = a point robot).
    clearance : (H, W) float64, optional
        :func:`fuzzygk.clearance.clearance_map` of ``grid`` (computed when not given).

    Attributes
    ----------
    grid : (H, W) ndarray of uint8
    radius : float
    clearance : (H, W) ndarray of float64
    """

    __slots__ = ("grid", "radius", "clearance")

    def __init__(self, grid, radius: float, clearance=None):
        self.grid = check_grid(grid)
        self.radius = check_positive(radius, "radius", allow_zero=True)
        self.clearance = (
            clearance_map(self.grid)
            if clearance is None
            else check_clearance(clearance, self.grid.shape)
        )

    def point_free(self, x: float, y: float) -> bool:
        """True when the disc centred on ``(x, y)`` touches no obstacle square."""
        x, y = float(x), float(y)
        return bool(segment_free(self.grid, self.clearance, x, y, x, y, self.radius))

    def segment_free(self, ax: float, ay: float, bx: float, by: float) -> bool:
        """True when the disc swept from ``(ax, ay)`` to ``(bx, by)`` touches no obstacle."""
        return bool(
            segment_free(
                self.grid, self.clearance, float(ax), float(ay), float(bx), float(by), self.radius
            )
        )

    def segments_free(self, a, b) -> np.ndarray:
        """(M,) bool: :meth:`segment_free` of each pair ``a[i]``, ``b[i]`` ((M, 2) arrays)."""
        a = np.ascontiguousarray(a, dtype=np.float64).reshape(-1, 2)
        b = np.ascontiguousarray(b, dtype=np.float64).reshape(-1, 2)
        return segments_free(self.grid, self.clearance, a, b, self.radius)

    def blocked_ends(self, start, goal) -> str | None:
        """Why no motion can begin or end: the first of ``start``, ``goal`` ((x, y)) whose
        disc is not free, in a sentence; None when both are free."""
        for name, p in (("start", start), ("goal", goal)):
            if not self.point_free(p[0], p[1]):
                return f"{name} ({p[0]:g}, {p[1]:g}) is within {self.radius:g} of an obstacle"
        return None

    def first_collision(self, path) -> int | None:
        """Index of the first segment of a (K, 2) polyline the swept disc collides on (a
        single point: 0 when it collides); None when the whole path is free."""
        p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if len(p) == 1:
            return None if self.point_free(*p[0]) else 0
        bad = np.flatnonzero(~self.segments_free(p[:-1], p[1:]))
        return int(bad[0]) if bad.size else None


def disc_problem(grid, start, goal, radius: float) -> tuple[DiscChecker, np.ndarray, np.ndarray]:
    """The checked inputs of a planning problem for a disc of ``radius``.

    Returns
    -------
    checker : DiscChecker
    start, goal : (2,) ndarray of float64
        (x, y), each on the map.

    Raises
    ------
    InputError
        A bad grid, radius, start or goal.
    """
    disc = DiscChecker(grid, radius)
    shape = disc.grid.shape
    return disc, check_point(start, "start", shape), check_point(goal, "goal", shape)
