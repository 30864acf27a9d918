"""Plain-Python references for fuzzygk._footprint_kernels (slow, obvious, independent)."""

from __future__ import annotations

import math

import numpy as np


def corners(x, y, a, length, width):
    fx, fy = math.sin(a), math.cos(a)
    lx, ly = fy, -fx
    hl, hw = length / 2, width / 2
    return [
        (x + sf * hl * fx + sl * hw * lx, y + sf * hl * fy + sl * hw * ly)
        for sf, sl in ((1, 1), (1, -1), (-1, -1), (-1, 1))
    ]


def _proj(points, ax):
    vals = [p[0] * ax[0] + p[1] * ax[1] for p in points]
    return min(vals), max(vals)


def polygons_touch(p, q):
    """Separating-axis test for two convex polygons (touching counts)."""
    for poly in (p, q):
        for i in range(len(poly)):
            (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % len(poly)]
            ax = (y0 - y1, x1 - x0)
            a0, a1 = _proj(p, ax)
            b0, b1 = _proj(q, ax)
            if a1 < b0 - 1e-12 or b1 < a0 - 1e-12:
                return False
    return True


def rect_collides(grid, x, y, a, length, width):
    h, w = grid.shape
    rect = corners(x, y, a, length, width)
    if any(px < -0.5 or px > w - 0.5 or py < -0.5 or py > h - 0.5 for px, py in rect):
        return True
    for r, c in zip(*np.nonzero(grid)):
        sq = [(c - 0.5, r - 0.5), (c + 0.5, r - 0.5), (c + 0.5, r + 0.5), (c - 0.5, r + 0.5)]
        if polygons_touch(rect, sq):
            return True
    return False


def ray_distance(grid, x, y, a, max_range, dt=1e-3):
    """March along the ray in tiny steps until a sample falls in an obstacle cell."""
    h, w = grid.shape
    dx, dy = math.sin(a), math.cos(a)
    t = 0.0
    while t < max_range:
        px, py = x + t * dx, y + t * dy
        c, r = math.floor(px + 0.5), math.floor(py + 0.5)
        if c < 0 or r < 0 or c >= w or r >= h or grid[r, c]:
            return t
        t += dt
    return max_range


def point_square_distance(px, py, c, r):
    ddx = max(abs(px - c) - 0.5, 0.0)
    ddy = max(abs(py - r) - 0.5, 0.0)
    return math.hypot(ddx, ddy)


def footprint_distance(grid, x, y, a, length, width, n=200, reach=None):
    """Distance from the rectangle's perimeter (sampled densely) to obstacle squares and
    to the map's outside (numpy broadcasting over every obstacle cell, or over those within
    ``reach`` of (x, y) along each axis: then the answer is exact up to about ``reach``
    less the half diagonal, and larger beyond)."""
    h, w = grid.shape
    cs = np.array(corners(x, y, a, length, width) + [corners(x, y, a, length, width)[0]])
    t = np.arange(n) / n
    pts = np.concatenate([cs[i] + t[:, None] * (cs[i + 1] - cs[i]) for i in range(4)])
    px, py = pts[:, 0:1], pts[:, 1:2]
    edge = np.minimum.reduce([px + 0.5, py + 0.5, w - 0.5 - px, h - 0.5 - py]).min()
    rows, cols = np.nonzero(grid)
    if reach is not None:
        near = (np.abs(cols - x) <= reach) & (np.abs(rows - y) <= reach)
        rows, cols = rows[near], cols[near]
    if len(rows) == 0:
        return float(edge)
    ddx = np.maximum(np.abs(px - cols[None, :]) - 0.5, 0.0)
    ddy = np.maximum(np.abs(py - rows[None, :]) - 0.5, 0.0)
    return float(min(edge, np.hypot(ddx, ddy).min()))


def footprint_clearance(clearance, x, y, a, length, width, spacing, cap=1e9):
    """fuzzygk.footprint.footprint_clearance's estimate, plainly: perimeter samples
    ``spacing`` apart at most (each side from its first corner), each the clearance of its
    nearest cell less its offset from that cell's centre less ``spacing / 2``; the least,
    at most ``cap`` and at least 0; 0 when a sample is off the map."""
    h, w = clearance.shape
    cs = corners(x, y, a, length, width)
    best = cap
    for (x0, y0), (x1, y1) in zip(cs, cs[1:] + cs[:1]):
        n = max(math.ceil(math.hypot(x1 - x0, y1 - y0) / spacing), 1)
        for k in range(n):
            px, py = x0 + k / n * (x1 - x0), y0 + k / n * (y1 - y0)
            c, r = math.floor(px + 0.5), math.floor(py + 0.5)
            if not (0 <= c < w and 0 <= r < h):
                return 0.0
            best = min(best, clearance[r, c] - math.hypot(px - c, py - r) - 0.5 * spacing)
    return max(float(best), 0.0)


# -- the sensor rays (fuzzygk._footprint_kernels.sensors), exactly -----------------------
def _axis_times(p, d, lo, hi, closed):
    """The (first, last) t >= 0 with ``lo <= p + t d <= hi`` (``<`` when not ``closed``),
    or None."""
    if abs(d) < 1e-200:  # parallel (within any range a map has)
        inside = lo <= p <= hi if closed else lo < p < hi
        return (0.0, math.inf) if inside else None
    a, b = (lo - p) / d, (hi - p) / d
    return max(min(a, b), 0.0), max(a, b)


def ray_entry(x, y, dx, dy, box, closed):
    """The first t >= 0 at which the ray (x, y) + t (dx, dy) is in ``box`` = (x0, x1, y0,
    y1) (bounds may be infinite; the closed box, or only its interior), or inf."""
    x0, x1, y0, y1 = box
    tx = _axis_times(x, dx, x0, x1, closed)
    ty = _axis_times(y, dy, y0, y1, closed)
    if tx is None or ty is None:
        return math.inf
    lo, hi = max(tx[0], ty[0]), min(tx[1], ty[1])
    return lo if (lo <= hi if closed else lo < hi) else math.inf


def ray_distance_bounds(grid, x, y, a, max_range):
    """(touching, entering): the distance along heading ``a`` from (x, y) to the first
    obstacle square or the outside of the map (the four half-planes beyond its outer cell
    edges), at most ``max_range``, when touching a square counts and when only entering its
    interior does. The two differ only for rays that graze a square's edge or corner; an
    exact grid traversal answers within them. Every obstacle square is tried."""
    h, w = grid.shape
    dx, dy = math.sin(a), math.cos(a)
    inf = math.inf
    outside = [
        (-inf, -0.5, -inf, inf),
        (w - 0.5, inf, -inf, inf),
        (-inf, inf, -inf, -0.5),
        (-inf, inf, h - 0.5, inf),
    ]
    squares = [(c - 0.5, c + 0.5, r - 0.5, r + 0.5) for r, c in np.argwhere(grid).tolist()]
    return tuple(
        min([max_range] + [ray_entry(x, y, dx, dy, b, closed) for b in outside + squares])
        for closed in (True, False)
    )


def sensors(grid, x, y, a, v, length, width, max_range):
    """FL, FR, LFN, RFN, LFE, RFE (paper section 4) as ``ray_distance_bounds`` pairs: from
    the front-left and front-right corners straight ahead, along heading + 45 deg (left)
    and - 45 deg (right), and the diagonal ones again after moving ``v`` cells ahead."""
    (flx, fly), (frx, fry) = corners(x, y, a, length, width)[:2]
    sx, sy = v * math.sin(a), v * math.cos(a)
    left, right = a + math.pi / 4, a - math.pi / 4
    rays = [
        (flx, fly, a),
        (frx, fry, a),
        (flx, fly, left),
        (frx, fry, right),
        (flx + sx, fly + sy, left),
        (frx + sx, fry + sy, right),
    ]
    return [ray_distance_bounds(grid, px, py, h, max_range) for px, py, h in rays]
