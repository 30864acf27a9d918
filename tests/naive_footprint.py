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


def footprint_distance(grid, x, y, a, length, width, n=200):
    """Distance from the rectangle's perimeter (sampled densely) to obstacle squares and
    to the map's outside (numpy broadcasting over every obstacle cell)."""
    h, w = grid.shape
    cs = np.array(corners(x, y, a, length, width) + [corners(x, y, a, length, width)[0]])
    t = np.arange(n) / n
    pts = np.concatenate([cs[i] + t[:, None] * (cs[i + 1] - cs[i]) for i in range(4)])
    px, py = pts[:, 0:1], pts[:, 1:2]
    edge = np.minimum.reduce([px + 0.5, py + 0.5, w - 0.5 - px, h - 0.5 - py]).min()
    rows, cols = np.nonzero(grid)
    if len(rows) == 0:
        return float(edge)
    ddx = np.maximum(np.abs(px - cols[None, :]) - 0.5, 0.0)
    ddy = np.maximum(np.abs(py - rows[None, :]) - 0.5, 0.0)
    return float(min(edge, np.hypot(ddx, ddy).min()))
