"""The gap: the exact distance between the robot's footprint and the nearest obstacle.

The footprint is the rectangle ``length`` x ``width`` centred on the pose, ``length``
along the heading (:mod:`fuzzygk.robot`'s convention: heading ``a`` points along
``(sin a, cos a)``). Cells are unit squares centred on integer coordinates: cell
``(x, y)`` covers ``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]``.

The map's outside counts as obstacle, as everywhere in the planner: a footprint that
leaves the map's outer cell edges collides (:class:`fuzzygk.footprint.FootprintOnGrid`),
and the clearance map puts a ring of obstacle cells around the map. The gap to the outside
is the distance from the footprint to those edges.

:func:`footprint_gap` is the checked entry (a numba kernel, a few microseconds a pose);
:func:`footprint_gap_reference` is the same number by brute force over every obstacle cell
in plain numpy, for the tests.
"""

from __future__ import annotations

import math

import numpy as np

from . import _gap_kernels as _k
from .checks import check_clearance, check_grid, check_number, check_positive, kernel_grid

__all__ = ["footprint_gap", "footprint_gap_reference"]


def footprint_gap(grid, clearance_map, x, y, heading, length, width, max_range) -> float:
    """The Euclidean distance (cells) from the footprint at pose (x, y, heading) to the
    nearest obstacle square or the map's outside; 0 when it touches or overlaps one; at
    most ``max_range``.

    Parameters
    ----------
    grid : (H, W) array
        Occupancy grid, nonzero = obstacle (:func:`fuzzygk.checks.check_grid`).
    clearance_map : (H, W) float64 or None
        :func:`fuzzygk.clearance.clearance_map` of ``grid``: it bounds the search and
        never changes the answer. None: every cell within ``max_range`` is looked at.
    x, y, heading : float
        The pose; heading in radians, paper convention.
    length, width : float
        Footprint in cells, ``length`` along the heading.
    max_range : float
        The cap (cells), >= 0.

    Raises
    ------
    InputError
        A bad grid or clearance map, a pose or size that is not a finite number, a size
        not > 0 or a negative ``max_range``.
    """
    g = kernel_grid(grid)
    clr = np.zeros((0, 0)) if clearance_map is None else check_clearance(clearance_map, g.shape)
    return _k.footprint_gap(
        g,
        clr,
        check_number(x, "x"),
        check_number(y, "y"),
        check_number(heading, "heading"),
        check_positive(length, "length"),
        check_positive(width, "width"),
        check_positive(max_range, "max_range", allow_zero=True),
    )


def _rectangle(x, y, heading, length, width):
    """Unit axes f (heading) and l (left), half sizes and the (4, 2) corners."""
    f = np.array([math.sin(heading), math.cos(heading)])
    left = np.array([f[1], -f[0]])
    hl, hw = 0.5 * length, 0.5 * width
    centre = np.array([x, y], dtype=np.float64)
    signs = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=np.float64)
    corners = centre + signs[:, :1] * hl * f + signs[:, 1:] * hw * left
    return f, left, hl, hw, corners


def footprint_gap_reference(grid, x, y, heading, length, width, max_range) -> float:
    """:func:`footprint_gap` by brute force: every obstacle cell of ``grid`` at once.

    Two convex polygons overlap (or touch) when no axis among their edge normals separates
    them; otherwise their distance is reached at a vertex of one of them. For each obstacle
    square: the separating-axis test on x, y and the rectangle's two axes, then the least
    of its corners' distances to the rectangle and the rectangle's corners' distances to
    it (for the squares within the cap of the rectangle's bounding box). The outside: the
    distance from the rectangle's extreme x and y to the outer cell edges.
    """
    g = check_grid(grid)
    h, w = g.shape
    f, left, hl, hw, corners = _rectangle(x, y, heading, length, width)
    centre = np.array([x, y], dtype=np.float64)
    ext = hl * np.abs(f) + hw * np.abs(left)  # half extents along x and y
    edge = min(x - ext[0] + 0.5, w - 0.5 - x - ext[0], y - ext[1] + 0.5, h - 0.5 - y - ext[1])
    if edge <= 0.0 or max_range <= 0.0:
        return 0.0
    cap = min(edge, max_range)
    rows, cols = np.nonzero(g)
    sq = np.column_stack([cols, rows]).astype(np.float64)  # (N, 2) square centres
    rel = sq - centre
    # the distance to the rectangle's bounding box is at most the gap: only the squares
    # within the cap of the box can count
    box = np.hypot(*np.maximum(np.abs(rel) - ext - 0.5, 0.0).T)
    sq, rel = sq[box <= cap], rel[box <= cap]
    if sq.shape[0] == 0:
        return float(cap)
    du, dt = rel @ f, rel @ left
    overlap = (
        (np.abs(rel[:, 0]) <= ext[0] + 0.5)
        & (np.abs(rel[:, 1]) <= ext[1] + 0.5)
        & (np.abs(du) <= hl + 0.5 * np.abs(f).sum())
        & (np.abs(dt) <= hw + 0.5 * np.abs(left).sum())
    )
    if overlap.any():
        return 0.0
    # the rectangle's corners to each square: (N, 4)
    gap = np.maximum(np.abs(corners[None, :, :] - sq[:, None, :]) - 0.5, 0.0)
    to_square = np.hypot(gap[..., 0], gap[..., 1]).min(axis=1)
    # each square's corners to the rectangle: (N, 4)
    offsets = np.array([[0.5, 0.5], [0.5, -0.5], [-0.5, 0.5], [-0.5, -0.5]])
    q = rel[:, None, :] + offsets[None, :, :]
    gu = np.maximum(np.abs(q @ f) - hl, 0.0)
    gt = np.maximum(np.abs(q @ left) - hw, 0.0)
    to_rect = np.hypot(gu, gt).min(axis=1)
    return float(min(cap, np.minimum(to_square, to_rect).min()))
