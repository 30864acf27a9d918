"""Collision kernels for a disc-shaped footprint of radius ``r`` among obstacle squares.

Cells are unit squares centred on integer coordinates and the map's outside is obstacle
(:mod:`fuzzygk.clearance`). A point (or segment) is *free* for radius ``r`` when its distance
to every obstacle square (and to the map's outside) is greater than ``r``: the disc (or the
capsule the disc sweeps along the segment) touches no obstacle.

The check is exact, made fast by a certificate: samples at most ``SAMPLE_SPACING`` apart along
the segment whose clearance lower bound (``clearance_map`` at the nearest cell minus the
distance to that cell's centre, minus half the sample spacing) exceeds ``r`` prove the
segment free (the distance to obstacles is 1-Lipschitz). Only segments the certificate cannot
prove are tested square by square. The exact disc-vs-squares kernels
(:func:`segment_free_exact`, :func:`cells_free_exact`) live in :mod:`fuzzygk._disc_kernels`,
shared with the search space; they are imported here. :func:`segment_free_reference` is the
plain numpy check the tests compare against.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzygk._disc_kernels import (  # noqa: F401  (re-exported: the baselines' collision API)
    cells_free_exact,
    point_box_dist,
    point_seg_dist,
    seg_box_dist,
    seg_hits_box,
    segment_free_exact,
)
from fuzzygk._numba import njit

#: Largest spacing of the certificate samples along a segment, in cells.
SAMPLE_SPACING = 0.5


@njit
def segment_certified(clear, ax, ay, bx, by, r):
    """True when clearance samples prove segment ab free for radius ``r`` (False: unknown)."""
    h, w = clear.shape
    length = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    n = int(math.ceil(length / SAMPLE_SPACING)) + 1
    spacing = length / (n - 1) if n > 1 else 0.0
    for i in range(n):
        t = i / (n - 1) if n > 1 else 0.0
        px = ax + t * (bx - ax)
        py = ay + t * (by - ay)
        cx = min(max(int(math.floor(px + 0.5)), 0), w - 1)
        cy = min(max(int(math.floor(py + 0.5)), 0), h - 1)
        off = math.sqrt((px - cx) ** 2 + (py - cy) ** 2)
        if clear[cy, cx] - off - 0.5 * spacing <= r:
            return False
    return True


@njit
def segment_free(grid, clear, ax, ay, bx, by, r):
    """Exact free test of segment ab, using the clearance certificate first."""
    if segment_certified(clear, ax, ay, bx, by, r):
        return True
    return segment_free_exact(grid, ax, ay, bx, by, r)


@njit
def segments_free(grid, clear, a, b, r):
    """(M,) bool: ``segment_free`` of each pair ``a[i]``, ``b[i]`` ((M, 2) arrays)."""
    m = a.shape[0]
    out = np.empty(m, dtype=np.bool_)
    for i in range(m):
        out[i] = segment_free(grid, clear, a[i, 0], a[i, 1], b[i, 0], b[i, 1], r)
    return out


# -- plain reference ---------------------------------------------------------------------------
def obstacle_centres(grid: np.ndarray) -> np.ndarray:
    """(M, 2) float64 (x, y) centres of the obstacle cells of ``grid`` plus a one-cell ring of
    outside cells around it (which is as near as the outside ever gets to a point on the map)."""
    padded = np.pad(np.asarray(grid) != 0, 1, constant_values=True)
    ys, xs = np.nonzero(padded)
    return np.column_stack([xs - 1.0, ys - 1.0])


def point_clearance_reference(grid: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N,) exact distance from each (x, y) point to the nearest obstacle square (brute force)."""
    c = obstacle_centres(grid)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    dx = np.maximum(np.abs(p[:, None, 0] - c[None, :, 0]) - 0.5, 0.0)
    dy = np.maximum(np.abs(p[:, None, 1] - c[None, :, 1]) - 0.5, 0.0)
    return np.hypot(dx, dy).min(axis=1)


def segment_free_reference(grid: np.ndarray, a, b, r: float) -> bool:
    """Plain numpy version of :func:`segment_free_exact`, over every obstacle square.

    Intersection by the separating-axis test (axes x, y and the segment's normal), distance
    as the least vertex-to-edge distance between the segment and each square.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c = obstacle_centres(grid)
    lo, hi = c - 0.5, c + 0.5
    sep = (np.maximum(a[0], b[0]) < lo[:, 0]) | (np.minimum(a[0], b[0]) > hi[:, 0])
    sep |= (np.maximum(a[1], b[1]) < lo[:, 1]) | (np.minimum(a[1], b[1]) > hi[:, 1])
    n = np.array([-(b[1] - a[1]), b[0] - a[0]])
    corners = np.stack(
        [c + [sx, sy] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)], axis=1
    )  # (M, 4, 2)
    proj = corners @ n
    s = a @ n
    sep |= (proj.min(axis=1) > s) | (proj.max(axis=1) < s)
    if (~sep).any():
        return False
    # distances: segment end points to squares, square corners to the segment
    d = np.minimum(_ref_point_box(a, c), _ref_point_box(b, c))
    v = b - a
    l2 = float(v @ v)
    t = np.zeros(corners.shape[:2]) if l2 == 0 else np.clip(((corners - a) @ v) / l2, 0, 1)
    q = a + t[..., None] * v
    d = np.minimum(d, np.linalg.norm(corners - q, axis=2).min(axis=1))
    return bool(d.min() > r)


def _ref_point_box(p, c):
    dx = np.maximum(np.abs(p[0] - c[:, 0]) - 0.5, 0.0)
    dy = np.maximum(np.abs(p[1] - c[:, 1]) - 0.5, 0.0)
    return np.hypot(dx, dy)
