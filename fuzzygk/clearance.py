"""Clearance: how far a point is from the nearest obstacle.

Cells are unit squares centred on integer coordinates: cell ``(x, y)`` covers
``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]``. Everything outside the map counts as obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from . import _clearance_kernels as _k
from .checks import check_grid

#: Distance from a cell's centre to any point of its square is at most this.
HALF_CELL_DIAGONAL = math.sqrt(0.5)


def _writable_grid(grid) -> np.ndarray:
    g = check_grid(grid)
    if not g.flags.writeable:
        # the kernel only reads it; a writable copy keeps one compiled signature per
        # process (and numba's dispatcher is slower for read-only arrays)
        g = g.copy()
    return g


def center_distance_map(grid: np.ndarray) -> np.ndarray:
    """(H, W) float64: Euclidean distance from each cell centre to the nearest obstacle
    cell centre (0 on obstacles); the map's outside is a ring of obstacle cells.

    Raises
    ------
    InputError
        ``grid`` is not a non-empty 2-D array of numbers (:func:`fuzzygk.checks.check_grid`).
    """
    return _k.distance_map(_writable_grid(grid), 0.0)


def clearance_map(grid: np.ndarray) -> np.ndarray:
    """(H, W) float64: a lower bound on the distance from each cell centre to the nearest
    obstacle *square*: the centre distance minus half a cell diagonal (0 on obstacles).

    A disc of radius ``clearance_map(grid)[y, x]`` centred on cell ``(x, y)`` touches no
    obstacle cell, whatever direction the obstacle lies in. Computed in one array, with the
    same arithmetic as ``np.maximum(center_distance_map(grid) - HALF_CELL_DIAGONAL, 0.0)``.

    Raises
    ------
    InputError
        As :func:`center_distance_map`.
    """
    return _k.distance_map(_writable_grid(grid), HALF_CELL_DIAGONAL)
