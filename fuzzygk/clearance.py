"""Clearance: how far a point is from the nearest obstacle.

Cells are unit squares centred on integer coordinates: cell ``(x, y)`` covers
``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]``. Everything outside the map counts as obstacle.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import _clearance_kernels as _k
from .checks import kernel_grid
from .errors import InputError

#: Distance from a cell's centre to any point of its square is at most this.
HALF_CELL_DIAGONAL = math.sqrt(0.5)
#: Maps of at least this many cells have their distance transform split into blocks of
#: columns, then of rows, on up to :data:`MAX_THREADS` threads (the kernels release the
#: GIL); smaller maps are done in one call (a thread costs more than it saves there).
THREADED_CELLS = 1 << 20
MAX_THREADS = 4
#: Environment variable that caps those threads (e.g. 1 in each worker of a sweep).
THREADS_ENV = "FUZZYGK_THREADS"


def _threads(cells: int) -> int:
    """Threads for a distance transform of ``cells`` cells: 1 below
    :data:`THREADED_CELLS`, else the CPUs this process may use, at most
    :data:`MAX_THREADS` and at most ``FUZZYGK_THREADS`` when that is set (a process that
    shares the cores with others of its kind, such as a Dask worker of a sweep, sets 1).

    Raises
    ------
    InputError
        ``FUZZYGK_THREADS`` is set but not a whole number >= 1.
    """
    if cells < THREADED_CELLS:
        return 1
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cpus = os.cpu_count() or 1
    limit = os.environ.get(THREADS_ENV)
    if limit is not None:
        if not limit.strip().isdigit() or int(limit) < 1:
            raise InputError(
                f"{THREADS_ENV}={limit!r} must be a whole number >= 1", field=THREADS_ENV
            )
        cpus = min(cpus, int(limit))
    return max(1, min(MAX_THREADS, cpus))


def _blocks(n: int, parts: int) -> list[tuple[int, int]]:
    """``[0, n)`` cut into ``parts`` nearly equal consecutive ranges."""
    edges = [n * i // parts for i in range(parts + 1)]
    return [(a, b) for a, b in zip(edges, edges[1:]) if b > a]


def _distance_map(grid: np.ndarray, bias: float) -> np.ndarray:
    """``_k.distance_map(grid, bias)``, the same numbers, on :func:`_threads` threads for a
    large map: the result's memory mapped in blocks of rows, the column pass in blocks of
    columns, then the row pass in blocks of rows."""
    h, w = grid.shape
    n = _threads(h * w)
    if n == 1:
        return _k.distance_map(grid, bias)
    out = np.empty((h, w))
    touch = [(_k.touch, out, a, b) for a, b in _blocks(h, n)]
    if max(h, w) >= _k.MAX_SIDE:
        cols = [(_k.column_pass_wide, grid, out, a, b) for a, b in _blocks(w, n)]
        rows = [(_k.row_pass_wide, out, bias, a, b) for a, b in _blocks(h, n)]
    else:
        tf, stride = _k.column_store(out)
        g1 = grid.reshape(-1)
        cols = [(_k.column_pass, g1, tf, w, stride, a, b) for a, b in _blocks(w, n)]
        rows = [(_k.row_pass, tf, stride, out, bias, a, b) for a, b in _blocks(h, n)]
    with ThreadPoolExecutor(n) as pool:
        for stage in (touch, cols, rows):
            for f in [pool.submit(*job) for job in stage]:
                f.result()
    return out


def center_distance_map(grid: np.ndarray) -> np.ndarray:
    """(H, W) float64: Euclidean distance from each cell centre to the nearest obstacle
    cell centre (0 on obstacles); the map's outside is a ring of obstacle cells.

    Raises
    ------
    InputError
        ``grid`` is not a non-empty 2-D array of numbers (:func:`fuzzygk.checks.check_grid`).
    """
    return _distance_map(kernel_grid(grid), 0.0)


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
    return clearance_of_kernel_grid(kernel_grid(grid))


def clearance_of_kernel_grid(g: np.ndarray) -> np.ndarray:
    """:func:`clearance_map` of a grid already checked for the kernels
    (:func:`fuzzygk.checks.kernel_grid`): the planner's stages, which check it once."""
    return _distance_map(g, HALF_CELL_DIAGONAL)
