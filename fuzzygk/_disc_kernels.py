"""Exact numba kernels for a disc of radius ``r`` among obstacle squares (private).

Cells are unit squares centred on integer coordinates: obstacle cell ``(x, y)`` covers
``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]``, and everything outside the map,
``[-0.5, W - 0.5] x [-0.5, H - 0.5]``, counts as obstacle (:mod:`fuzzygk.clearance`).

**Convention.** A point (or a segment) is *free* for radius ``r`` when its Euclidean
distance to every obstacle square and to the map's outside is **greater than** ``r``: the
disc (or the capsule the disc sweeps along the segment) does not even touch an obstacle.
A distance of exactly ``r`` (grazing contact) is *not* free.

These kernels decide that square by square, with no tolerance; they are shared by the
search space (:mod:`fuzzygk._visibility_kernels`, :mod:`fuzzygk._grid_kernels`) and the
baselines (:mod:`fuzzygk.comparison.baselines._collision`, which also holds the plain numpy
reference the tests compare against).
"""

from __future__ import annotations

import math

import numpy as np

from ._numba import njit

#: A square whose centre is farther than ``r + REACH_SLACK`` from a segment cannot be within
#: ``r`` of it (half a cell diagonal, ~0.70711, rounded up).
REACH_SLACK = 0.7072
#: :func:`squares_clear_near` skips the cells of a row whose centre is farther than
#: ``r + REACH_SLACK + BAND_MARGIN`` from the segment's line (far above rounding).
BAND_MARGIN = 1e-6


@njit
def point_box_dist(px, py, cx, cy):
    """Distance from (px, py) to the unit square centred on (cx, cy) (0 inside)."""
    dx = max(abs(px - cx) - 0.5, 0.0)
    dy = max(abs(py - cy) - 0.5, 0.0)
    return math.sqrt(dx * dx + dy * dy)


@njit
def point_seg_dist(px, py, ax, ay, bx, by):
    """Distance from (px, py) to the segment ab (a point when a == b)."""
    vx = bx - ax
    vy = by - ay
    l2 = vx * vx + vy * vy
    t = 0.0
    if l2 > 0.0:
        t = min(max(((px - ax) * vx + (py - ay) * vy) / l2, 0.0), 1.0)
    qx = ax + t * vx - px
    qy = ay + t * vy - py
    return math.sqrt(qx * qx + qy * qy)


@njit
def _clip(p, q, t0, t1):
    """One Liang-Barsky step; returns (t0, t1) (t0 > t1 means empty)."""
    if p == 0.0:
        if q < 0.0:
            return 1.0, 0.0
        return t0, t1
    t = q / p
    if p < 0.0:
        t0 = max(t0, t)
    else:
        t1 = min(t1, t)
    return t0, t1


@njit
def seg_hits_box(ax, ay, bx, by, cx, cy):
    """True when segment ab meets the closed unit square centred on (cx, cy)."""
    dx = bx - ax
    dy = by - ay
    t0, t1 = _clip(-dx, ax - (cx - 0.5), 0.0, 1.0)
    t0, t1 = _clip(dx, (cx + 0.5) - ax, t0, t1)
    t0, t1 = _clip(-dy, ay - (cy - 0.5), t0, t1)
    t0, t1 = _clip(dy, (cy + 0.5) - ay, t0, t1)
    return t0 <= t1


@njit
def seg_box_dist(ax, ay, bx, by, cx, cy):
    """Distance between segment ab and the unit square centred on (cx, cy).

    0 when they meet; otherwise the least of the end points' distances to the square and
    the square's corners' distances to the segment (the nearest pair of two disjoint convex
    polygons always involves a vertex of one of them).
    """
    if seg_hits_box(ax, ay, bx, by, cx, cy):
        return 0.0
    d = min(point_box_dist(ax, ay, cx, cy), point_box_dist(bx, by, cx, cy))
    for sx in (-0.5, 0.5):
        for sy in (-0.5, 0.5):
            d = min(d, point_seg_dist(cx + sx, cy + sy, ax, ay, bx, by))
    return d


@njit
def border_dist(ax, ay, bx, by, h, w):
    """Distance from segment ab to the outside of an (h, w) map (<= 0 when it leaves the
    map): each side's distance is linear along the segment, so the least is at an end."""
    return min(min(ax, bx) + 0.5, w - 0.5 - max(ax, bx), min(ay, by) + 0.5, h - 0.5 - max(ay, by))


@njit
def squares_clear_near(grid, ax, ay, bx, by, r, ux, uy, vx, vy):
    """False when an obstacle square near the piece uv of segment ab is within ``r`` of ab.

    The squares looked at are those of the bounding box of uv grown by ``r + 0.5`` whose
    centre lies within ``r + REACH_SLACK`` of ab; each is measured against the whole segment
    ab (:func:`seg_box_dist`), so the answer for a square does not depend on the piece.
    Every square within ``r`` of the piece uv is looked at. The map's outside is not
    (:func:`border_dist`).
    """
    h, w = grid.shape
    x0 = max(int(math.floor(min(ux, vx) - r - 0.5)), 0)
    x1 = min(int(math.ceil(max(ux, vx) + r + 0.5)), w - 1)
    y0 = max(int(math.floor(min(uy, vy) - r - 0.5)), 0)
    y1 = min(int(math.ceil(max(uy, vy) + r + 0.5)), h - 1)
    reach = r + REACH_SLACK
    vx = bx - ax
    vy = by - ay
    length = math.sqrt(vx * vx + vy * vy)
    # Per row, the centres within reach of ab's line (a margin above rounding) are an
    # interval of x when the line is not horizontal: the rest of the box is skipped.
    band = (reach + BAND_MARGIN) * length / abs(vy) if vy != 0.0 else math.inf
    for y in range(y0, y1 + 1):
        xa, xb = x0, x1
        if band < x1 - x0:
            xm = ax + (y - ay) * vx / vy
            xa = max(xa, int(math.ceil(xm - band)))
            xb = min(xb, int(math.floor(xm + band)))
        for x in range(xa, xb + 1):
            if grid[y, x] == 0:
                continue
            if point_seg_dist(float(x), float(y), ax, ay, bx, by) > reach:
                continue
            if seg_box_dist(ax, ay, bx, by, float(x), float(y)) <= r:
                return False
    return True


@njit
def segment_free_exact(grid, ax, ay, bx, by, r):
    """True when segment ab (a point when a == b) is farther than ``r`` from every obstacle
    square of ``grid`` (H, W) and from the map's outside (see the module's convention).

    Every obstacle cell of the bounding box of the segment grown by ``r + 0.5`` is looked
    at; those whose centre is within ``r + REACH_SLACK`` of the segment are measured.
    """
    h, w = grid.shape
    if border_dist(ax, ay, bx, by, h, w) <= r:
        return False
    return squares_clear_near(grid, ax, ay, bx, by, r, ax, ay, bx, by)


@njit
def point_free_exact(grid, x, y, r):
    """True when the disc of radius ``r`` about (x, y) is free (distance > ``r``)."""
    return segment_free_exact(grid, x, y, x, y, r)


@njit
def cells_free_exact(grid, xs, ys, r):
    """(M,) bool: is the disc of radius ``r`` about cell centre ``(xs[i], ys[i])`` free?"""
    m = xs.shape[0]
    out = np.empty(m, dtype=np.bool_)
    for i in range(m):
        x = float(xs[i])
        y = float(ys[i])
        out[i] = segment_free_exact(grid, x, y, x, y, r)
    return out
