"""Numba kernel: the exact gap between the robot's footprint and the nearest obstacle.

Private: the public, checked entry and the plain numpy reference are in
:mod:`fuzzygk.gap`. Cells are unit squares centred on integer coordinates; the map's outside
counts as obstacle (the footprint must lie inside the map's outer cell edges, as
:func:`fuzzygk._footprint_kernels.rect_collides` requires). Heading ``a`` points along
``(sin a, cos a)``; the robot's left is ``(cos a, -sin a)``.

The distance between two disjoint convex polygons is reached at a vertex of one of them, so
the gap to one obstacle square is the least of its four corners' distances to the rectangle
and the rectangle's four corners' distances to the square. The clearance map bounds which
squares can be nearer than an upper bound taken at the footprint's corners, and its rows
are scanned with free cells skipped (as :func:`fuzzygk._footprint_kernels.
rect_collides_skipping` does).
"""

from __future__ import annotations

import math

from ._numba import njit

#: What :func:`fuzzygk.clearance.clearance_map` takes off a free cell's centre distance
#: (half a cell's diagonal), and the margin kept against rounding when a clearance is
#: turned into a number of cells to skip or into the search's radius.
CENTRE_BIAS = math.sqrt(0.5)
SKIP_EPS = 1e-9
#: Perimeter sample spacing of the search radius's upper bound (cells): only how far the
#: search looks depends on it, never the answer.
BOUND_SPACING = 1.0


@njit(inline="always")
def _square_gap(c, r, x, y, fx, fy, lx, ly, hl, hw, ex, ey, cxs, cys):
    """Distance from the rectangle to the unit square centred on (c, r); 0 when they touch
    or overlap (the separating-axis test on x, y, the heading and the left axis)."""
    dx, dy = c - x, r - y
    du = dx * fx + dy * fy  # the square's centre in the rectangle's frame
    dt = dx * lx + dy * ly
    sq_f = 0.5 * (abs(fx) + abs(fy))  # half extent of the square along f and along l
    sq_l = 0.5 * (abs(lx) + abs(ly))
    if (
        abs(dx) <= ex + 0.5
        and abs(dy) <= ey + 0.5
        and abs(du) <= hl + sq_f
        and abs(dt) <= hw + sq_l
    ):
        return 0.0
    best = 1e300
    for i in range(4):  # the rectangle's corners to the square
        gx = max(abs(cxs[i] - c) - 0.5, 0.0)
        gy = max(abs(cys[i] - r) - 0.5, 0.0)
        d = math.sqrt(gx * gx + gy * gy)
        if d < best:
            best = d
    for i in range(4):  # the square's corners to the rectangle
        sx = 0.5 if i < 2 else -0.5
        sy = 0.5 if i % 2 == 0 else -0.5
        u = du + sx * fx + sy * fy
        t = dt + sx * lx + sy * ly
        gu = max(abs(u) - hl, 0.0)
        gt = max(abs(t) - hw, 0.0)
        d = math.sqrt(gu * gu + gt * gt)
        if d < best:
            best = d
    return best


@njit
def footprint_gap(grid, clearance, x, y, a, length, width, max_range):
    """The Euclidean distance from the rectangle (centre x, y; heading a; ``length`` along
    the heading) to the nearest obstacle square or the map's outside, 0 when it touches or
    overlaps one, at most ``max_range``.

    ``clearance`` (:func:`fuzzygk.clearance.clearance_map` of ``grid``, or a (0, 0) array:
    every cell within ``max_range`` looked at) only makes it faster, never changes the
    answer."""
    h, w = grid.shape
    fx, fy = math.sin(a), math.cos(a)
    lx, ly = fy, -fx
    hl, hw = 0.5 * length, 0.5 * width
    ex = hl * abs(fx) + hw * abs(lx)
    ey = hl * abs(fy) + hw * abs(ly)
    # the map's outside: four half-planes beyond the outer cell edges
    edge = min(x - ex + 0.5, w - 0.5 - x - ex, y - ey + 0.5, h - 0.5 - y - ey)
    if edge <= 0.0 or max_range <= 0.0:
        return 0.0
    cap = min(edge, max_range)
    # corners: front-left, front-right, rear-right, rear-left
    cxs = (
        x + hl * fx + hw * lx,
        x + hl * fx - hw * lx,
        x - hl * fx - hw * lx,
        x - hl * fx + hw * lx,
    )
    cys = (
        y + hl * fy + hw * ly,
        y + hl * fy - hw * ly,
        y - hl * fy - hw * ly,
        y - hl * fy + hw * ly,
    )
    skip = clearance.shape[0] > 0
    radius = cap
    if skip:
        # an upper bound on the gap at perimeter samples: from a sample p in cell c the
        # nearest obstacle square is at most |p - c| + (centre distance of c) - 1/2 away
        for i in range(4):
            j = (i + 1) % 4
            seg = math.hypot(cxs[j] - cxs[i], cys[j] - cys[i])
            n = max(int(math.ceil(seg / BOUND_SPACING)), 1)
            for k in range(n):
                s = k / n
                px = cxs[i] + s * (cxs[j] - cxs[i])
                py = cys[i] + s * (cys[j] - cys[i])
                c = min(max(int(math.floor(px + 0.5)), 0), w - 1)
                r = min(max(int(math.floor(py + 0.5)), 0), h - 1)
                if grid[r, c] != 0:
                    return 0.0  # the sample lies on the obstacle square
                ub = math.hypot(px - c, py - r) + clearance[r, c] + CENTRE_BIAS - 0.5
                if ub < radius:
                    radius = ub
        radius += SKIP_EPS
    best = 1e300  # the least gap to an obstacle square found
    reach = radius + 0.5  # a square counts when its centre lies this near the box
    c0 = max(int(math.floor(x - ex - reach)), 0)
    c1 = min(int(math.ceil(x + ex + reach)), w - 1)
    r0 = max(int(math.floor(y - ey - reach)), 0)
    r1 = min(int(math.ceil(y + ey + reach)), h - 1)
    mid = min(max(int(math.floor(y + 0.5)), r0), r1)
    # rows from the centre's outward, so that the nearest squares are met early
    for k in range(2 * max(mid - r0, r1 - mid) + 1):
        r = mid + (k + 1) // 2 if k % 2 == 1 else mid - k // 2
        if r < r0 or r > r1:
            continue
        limit = min(best, radius)
        gy = max(abs(r - y) - ey - 0.5, 0.0)
        if gy > limit:
            continue
        # the row's squares that can lie within ``limit`` of the rectangle's box
        half = ex + 0.5 + math.sqrt(limit * limit - gy * gy)
        c = max(int(math.floor(x - half)), c0)
        end = min(int(math.ceil(x + half)), c1)
        for _ in range(end - c + 1):  # each pass moves c on by at least one
            if c > end:
                break
            if grid[r, c] == 0:
                c += int(clearance[r, c] + CENTRE_BIAS - SKIP_EPS) + 1 if skip else 1
                continue
            gx = max(abs(c - x) - ex - 0.5, 0.0)
            if gx * gx + gy * gy <= limit * limit:
                d = _square_gap(c, r, x, y, fx, fy, lx, ly, hl, hw, ex, ey, cxs, cys)
                if d < best:
                    best = d
                    if d <= 0.0:
                        return 0.0
                    limit = min(best, radius)
            c += 1
    return min(best, cap)
