"""Numba kernels of the search space (paper section 3): boundary points, rays, markers.

Private: :mod:`fuzzygk.search_space` checks the inputs and assembles the records; the
plain references the tests compare against are in ``tests/naive.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ._disc_kernels import point_free_exact
from ._numba import njit

#: Upper bound on a cell centre's distance to the nearest obstacle square, from its clearance
#: map value: ``center distance - 1/2 <= clearance + sqrt(1/2) - 1/2`` (see
#: :func:`point_distance_ub`).
UB_SLACK = math.sqrt(0.5) - 0.5
#: Rounding guard of the bound tests: a bound decides only when it clears the radius by at
#: least this much; closer calls go to the exact square-by-square test.
BOUND_EPS = 1e-9

#: Ray directions (dx, dy) in the order they are cast from each boundary point:
#: left, right, up, down.
RAY_DX = np.array([-1, 1, 0, 0], dtype=np.int64)
RAY_DY = np.array([0, 0, -1, 1], dtype=np.int64)


@njit
def _free(grid, x, y):
    """True when cell (x, y) lies on the map and is free (outside counts as obstacle)."""
    h, w = grid.shape
    return 0 <= x < w and 0 <= y < h and grid[y, x] == 0


@njit
def _free_sides(grid, x, y):
    k = 0
    if _free(grid, x - 1, y):
        k += 1
    if _free(grid, x + 1, y):
        k += 1
    if _free(grid, x, y - 1):
        k += 1
    if _free(grid, x, y + 1):
        k += 1
    return k


@njit
def _grown(a, n, size):
    """A new (size,) int64 array holding ``a[:n]`` (a loop: no slicing to compile)."""
    b = np.empty(size, dtype=np.int64)
    for i in range(n):
        b[i] = a[i]
    return b


@njit
def boundary_points_kernel(grid):
    """(N, 2) int64 (x, y) of obstacle cells with >= 2 free 4-neighbours, row-major.

    One pass over the grid, row by row: a row's hit flags (obstacle, and at most 2 of its
    4-neighbours obstacles, outside the map counting as obstacle) in branch-free uint8
    arithmetic that runs on vector registers, then the row's hits are appended, 8 flags at
    a time read as one uint64 word and skipped when it is 0 (most are), to a buffer that
    doubles when a row might not fit (memory in boundary points, not in cells).
    """
    h, w = grid.shape
    wp = (w + 7) // 8 * 8
    hit = np.zeros(wp, dtype=np.uint8)  # bytes w.. stay 0
    words = hit.view(np.uint64)
    wall = np.ones(w, dtype=np.uint8)  # the row outside the map: obstacles
    hits = np.empty(4 * wp, dtype=np.int64)  # flat indices, grown as needed
    k = 0
    for y in range(h):
        if k + wp > hits.shape[0]:  # a row writes at most wp (its words' 8 flags each)
            hits = _grown(hits, k, 2 * hits.shape[0] + wp)
        row = grid[y]
        up = grid[y - 1] if y > 0 else wall
        down = grid[y + 1] if y < h - 1 else wall
        if w == 1:
            hit[0] = (row[0] != 0) & (up[0] == 0) & (down[0] == 0)
        else:
            hit[0] = _boundary_flag(row[0], up[0], down[0], 1, row[1])
            for x in range(1, w - 1):
                hit[x] = _boundary_flag(row[x], up[x], down[x], row[x - 1], row[x + 1])
            hit[w - 1] = _boundary_flag(row[w - 1], up[w - 1], down[w - 1], row[w - 2], 1)
        base = y * w
        for j in range(wp // 8):
            if words[j] != 0:
                for x in range(8 * j, 8 * j + 8):
                    hits[k] = base + x  # unconditional write, only the count moves
                    k += hit[x]
    out = np.empty((k, 2), dtype=np.int64)
    for i in range(k):
        out[i, 0] = hits[i] % w
        out[i, 1] = hits[i] // w
    return out


@njit(inline="always")
def _boundary_flag(c, up, down, left, right):
    """1 when cell value ``c`` is an obstacle with at most 2 of its 4-neighbours ``up``,
    ``down``, ``left``, ``right`` obstacles (nonzero), else 0: uint8 arithmetic, no branch."""
    s = np.uint8(
        np.uint8(up != 0) + np.uint8(down != 0) + np.uint8(left != 0) + np.uint8(right != 0)
    )
    return np.uint8(c != 0) & np.uint8(s <= np.uint8(2))


@njit
def ray_markers_kernel(grid, cells, dxs, dys):
    """Midpoints of the free runs next to each boundary cell, in each ray direction.

    Parameters
    ----------
    grid : (H, W) uint8
    cells : (N, 2) int64 (x, y) boundary points
    dxs, dys : (4,) int64 ray directions

    Returns
    -------
    raw : (M, 2) float64 (x, y) midpoints, ordered by boundary point then direction
    origin : (M,) int64 index of the boundary point each ray started from
    """
    h, w = grid.shape
    n = cells.shape[0]
    nd = dxs.shape[0]
    raw = np.empty((n * nd, 2), dtype=np.float64)
    origin = np.empty(n * nd, dtype=np.int64)
    m = 0
    bound = h + w  # a ray never crosses more cells than this
    for i in range(n):
        bx = cells[i, 0]
        by = cells[i, 1]
        for d in range(nd):
            dx = dxs[d]
            dy = dys[d]
            x = bx + dx
            y = by + dy
            if not _free(grid, x, y):
                continue  # first neighbour blocked (or off the map): no segment
            length = 0
            for _ in range(bound):
                if not _free(grid, x + dx, y + dy):
                    break
                x += dx
                y += dy
                length += 1
            # run from (bx + dx, by + dy) to (x, y): midpoint
            raw[m, 0] = 0.5 * (bx + dx + x)
            raw[m, 1] = 0.5 * (by + dy + y)
            origin[m] = i
            m += 1
    return raw[:m].copy(), origin[:m].copy()


@njit
def point_clearance_lb(clearance, x, y):
    """A lower bound on the distance from the point (x, y) to the nearest obstacle square.

    ``clearance[cy, cx] - |(x, y) - (cx, cy)|`` for the nearest cell centre (cx, cy) (the
    distance to an obstacle grows by at most the distance moved). Off the map the nearest
    cell is an obstacle (clearance 0), so the result is negative there.
    """
    h, w = clearance.shape
    cx = int(math.floor(x + 0.5))
    cy = int(math.floor(y + 0.5))
    ex = x - cx
    ey = y - cy
    d = math.sqrt(ex * ex + ey * ey)
    if 0 <= cx < w and 0 <= cy < h:
        return clearance[cy, cx] - d
    return -d


@njit
def point_distance_ub(grid, clearance, x, y):
    """An upper bound on the distance from (x, y) to the nearest obstacle square.

    With c the nearest cell centre: the distance is at most ``D(c) + |(x, y) - c|``
    (1-Lipschitz), and ``D(c) <= center_distance[c] - 1/2`` (the square of the nearest
    obstacle centre holds the disc of radius 1/2 about that centre; the map's outside is a
    ring of such squares), with ``center_distance <= clearance + sqrt(1/2)``
    (:func:`fuzzygk.clearance.clearance_map` subtracts sqrt(1/2) and clips at 0). On an
    obstacle cell ``D(c) = 0``; off the map (or on its edge) the distance is 0.
    """
    h, w = clearance.shape
    cx = int(math.floor(x + 0.5))
    cy = int(math.floor(y + 0.5))
    if not (0 <= cx < w and 0 <= cy < h):
        return 0.0
    ex = x - cx
    ey = y - cy
    d = math.sqrt(ex * ex + ey * ey)
    if grid[cy, cx] != 0:
        return d
    return clearance[cy, cx] + UB_SLACK + d


@njit
def point_fits(grid, clearance, x, y, r):
    """Exactly :func:`fuzzygk._disc_kernels.point_free_exact`: is the disc of radius ``r``
    about (x, y) farther than ``r`` from every obstacle square and the map's outside?

    The clearance lower bound decides when it exceeds ``r`` (by :data:`BOUND_EPS`), the
    upper bound :func:`point_distance_ub` when it is below ``r``; only the close calls are
    measured square by square.
    """
    if point_clearance_lb(clearance, x, y) - BOUND_EPS > r:
        return True
    if point_distance_ub(grid, clearance, x, y) + BOUND_EPS < r:
        return False
    return point_free_exact(grid, x, y, r)


@njit
def points_fit(grid, clearance, points, r):
    """(N,) bool :func:`point_fits` of each (x, y) row of ``points``."""
    n = points.shape[0]
    out = np.empty(n, dtype=np.bool_)
    for i in range(n):
        out[i] = point_fits(grid, clearance, points[i, 0], points[i, 1], r)
    return out


@njit
def points_clearance_lb(clearance, points):
    """(N,) float64 :func:`point_clearance_lb` of each (x, y) row of ``points``."""
    n = points.shape[0]
    out = np.empty(n, dtype=np.float64)
    for i in range(n):
        out[i] = point_clearance_lb(clearance, points[i, 0], points[i, 1])
    return out


@njit
def merge_kernel(points, order, radius, width, height):
    """Greedy merge of near-duplicate markers, in a fixed order.

    Visits ``points[order[k]]`` for k = 0, 1, ...; a point is kept unless an already kept
    point lies within ``radius`` (distance <= radius), in which case it is merged into it.
    A bucket grid of cell size ``radius`` makes each look-up O(1) on average.

    Returns
    -------
    (K,) int64 indices into ``points`` of the kept points, in visiting order.
    """
    n = order.shape[0]
    kept = np.empty(n, dtype=np.int64)
    nk = 0
    if n == 0:
        return kept[:0].copy()
    size = max(radius, 1.0)
    bw = int(math.ceil((width + 1.0) / size)) + 1
    bh = int(math.ceil((height + 1.0) / size)) + 1
    head = np.full(bw * bh, -1, dtype=np.int64)  # first kept point of each bucket
    nxt = np.full(points.shape[0], -1, dtype=np.int64)  # next kept point, same bucket
    r2 = radius * radius
    for k in range(n):
        i = order[k]
        x = points[i, 0]
        y = points[i, 1]
        gx = min(max(int((x + 0.5) // size), 0), bw - 1)
        gy = min(max(int((y + 0.5) // size), 0), bh - 1)
        close = False
        for yy in range(max(gy - 1, 0), min(gy + 2, bh)):
            for xx in range(max(gx - 1, 0), min(gx + 2, bw)):
                j = head[yy * bw + xx]
                for _ in range(n):  # bounded walk of one bucket's list
                    if j < 0 or close:
                        break
                    ddx = points[j, 0] - x
                    ddy = points[j, 1] - y
                    if ddx * ddx + ddy * ddy <= r2:
                        close = True
                    j = nxt[j]
        if not close:
            kept[nk] = i
            nk += 1
            b = gy * bw + gx
            nxt[i] = head[b]
            head[b] = i
    return kept[:nk].copy()
