"""Numba kernels of the swept-disc visibility test between graph nodes (paper section 3).

The guide sequence "requires no obstacles between the two marker points before and
after": two nodes are joined when the disc of ``radius`` swept from one to the other stays
farther than ``radius`` from every obstacle square and the map's outside
(:func:`segment_clear_kernel`). Private: :func:`fuzzygk.search_space.segment_clear` and
:mod:`fuzzygk.guide` check the inputs; the tests compare with ``tests/naive.py``.

**The test** (:func:`segment_clear_kernel`), exact with the occupancy grid, conservative
(False where the lower bound cannot prove the segment clear) without it:

1. **Certificate.** Samples ``s`` along the segment each
   get the margin ``e(s) = point_clearance_lb(s) - radius - BOUND_EPS``: the disc at any
   point within ``e(s)`` of ``s`` is clear. A sample passes when ``e(s) >= spacing / 2`` and
   the next one is placed ``spacing / 2`` beyond the covered part (sphere tracing), so the
   covered intervals overlap and each step gains at least ``spacing``.
2. **Square by square** (:func:`_piece_clear`). Where a sample fails, the next piece of
   the segment (``PIECE_RADII * radius + PIECE_MIN`` cells from the last proven point) is a
   near miss: every obstacle square near the piece is measured against the whole segment
   (:func:`fuzzygk._disc_kernels.squares_clear_near`, the arithmetic of
   :func:`fuzzygk._disc_kernels.segment_free_exact`); one within ``radius`` blocks the
   segment, else the piece joins the proven part and the sweep goes on. (Upper bounds over
   the piece first would cost more than they save: a near miss of a pair that is blocked
   at all is rare, the bisection rejects below catch nearly all.) The map's outside is
   tested exactly once, before the sweep (its distance is least at an end point).

Before the sweep the points at 1/2, 1/4, 3/4, 1/8, ... of the segment (a bisection order,
while more than ``PRECHECK_GAP`` cells apart) are refuted cheaply: the point lies in an
obstacle square's cell (the upper bound is its distance to the cell's centre, one read of
the occupancy grid), or its lower bound fails and the clearance map's upper bound
(``clearance + UB_SLACK + distance to the cell's centre``, an upper bound on any cell) is
below ``radius``. The points of the finest level checked are kept: the sweep takes such a
point as its next sample whenever its margin reaches back to the proven part (its bounds
are then in the cache). End points are put in a canonical (lexicographic) order first. The
bounds only decide when they clear ``radius`` by ``BOUND_EPS``, so rounding never decides a
grazing case: with a grid the answer is that of
:func:`fuzzygk._disc_kernels.segment_free_exact` on the canonically ordered segment (every
square it measures is measured with the same arithmetic, every other is farther than
``radius + BOUND_EPS`` or nearer than ``radius - BOUND_EPS``), so it does not depend on the
direction, nor on where the samples are. Without a grid the lower bounds alone decide
(:func:`_segment_clear_lb`: the bisection points, then the sweep from the start).

The bounds are computed in line in :func:`segment_clear_kernel`: a helper that takes the
arrays costs reference counts on each call, and most tests end at the first or second
bisection point (85-95 % of the pairs a guide search tests are blocked).

A segment is passed between the helpers as the tuple ``(px, py, qx, qy, dx, dy, length)``.
"""

from __future__ import annotations

import math

import numpy as np

from ._disc_kernels import border_dist, squares_clear_near
from ._grid_kernels import (
    BOUND_EPS,
    UB_SLACK,
    point_clearance_lb,
    point_fits,
)
from ._numba import njit

#: Largest spacing between the points where :func:`segment_clear_kernel` may fail a sample.
SAMPLE_SPACING = 0.5
#: Cheap rejects of :func:`segment_clear_kernel`: up to this many bisection levels ...
PRECHECK_LEVELS = 4
#: ... while the checked points are at least this many cells apart.
PRECHECK_GAP = 4.0
#: Near misses of :func:`segment_clear_kernel` are decided exactly over pieces of
#: ``PIECE_RADII * radius + PIECE_MIN`` cells of the segment.
PIECE_RADII = 1.0
PIECE_MIN = 2.0
#: Above the distance of a point to its cell's centre (at most sqrt(1/2)) plus BOUND_EPS.
CELL_REACH = 0.7072
#: Pair states of a visibility cache (:func:`decide_pair`).
UNKNOWN = 0
VISIBLE = 1
BLOCKED = 2


@njit
def _at(px, py, dx, dy, length, s):
    """The point at arc length ``s`` of the segment p -> p + (dx, dy); that end from its
    length on."""
    if s >= length:
        return px + dx, py + dy
    t = s / length
    return px + t * dx, py + t * dy


@njit
def _piece_clear(grid, clearance, seg, proven, end, radius, half):
    """The near miss [proven, end], decided square by square against the whole segment.
    True when the piece is clear."""
    px, py, qx, qy, dx, dy, length = seg
    ux, uy = _at(px, py, dx, dy, length, proven)
    vx, vy = _at(px, py, dx, dy, length, end)
    return squares_clear_near(grid, px, py, qx, qy, radius, ux, uy, vx, vy)


@njit
def segment_clear_kernel(grid, clearance, px, py, qx, qy, radius, spacing):
    """Is the disc of ``radius`` swept from p to q farther than ``radius`` from every
    obstacle square and the map's outside? Exact with a grid (``grid`` the (H, W)
    occupancy grid of ``clearance``), conservative with a (0, 0) array (see the module
    docstring). The bounds of the precheck and the sweep are computed in line: each call of
    a helper that takes the arrays costs reference counts."""
    if grid.shape[0] == 0:
        return _segment_clear_lb(clearance, px, py, qx, qy, radius, spacing)
    if (px > qx) or (px == qx and py > qy):
        px, qx, py, qy = qx, px, qy, py
    dx = qx - px
    dy = qy - py
    length = math.sqrt(dx * dx + dy * dy)  # not hypot: a tenth of a blocked pair's test
    if length == 0.0:
        return point_fits(grid, clearance, px, py, radius)
    h, w = clearance.shape
    half = 0.5 * spacing
    reach = radius + BOUND_EPS  # a margin e = lower bound - reach >= 0 proves clear
    # The bisection rejects: 1/2, 1/4, 3/4, 1/8, ... while PRECHECK_GAP apart. Point k of
    # the finest level probed (of `parts` - 1) is kept for the sweep (its bounds cached).
    parts = 1
    while parts < 1 << PRECHECK_LEVELS and length >= 2 * parts * PRECHECK_GAP:
        parts *= 2
        for k in range(1, parts, 2):
            t = k / parts
            x = px + t * dx
            y = py + t * dy
            cx = int(math.floor(x + 0.5))
            cy = int(math.floor(y + 0.5))
            if not (0 <= cx < w and 0 <= cy < h):
                if BOUND_EPS <= radius:  # off the map: the upper bound is 0
                    return False
                continue
            ex = x - cx
            ey = y - cy
            if grid[cy, cx] != 0:  # in an obstacle square: the upper bound is d
                if radius >= CELL_REACH or math.sqrt(ex * ex + ey * ey) + BOUND_EPS <= radius:
                    return False
            c = clearance[cy, cx]
            if c - reach - half < CELL_REACH:  # else it passes, whatever d (< CELL_REACH)
                d = math.sqrt(ex * ex + ey * ey)
                if c - d - reach < half and c + UB_SLACK + d + BOUND_EPS <= radius:
                    return False
    if border_dist(px, py, qx, qy, h, w) <= radius:
        return False  # the map's outside is within reach (exactly: least at an end point)
    piece = PIECE_RADII * radius + PIECE_MIN
    seg = (px, py, qx, qy, dx, dy, length)
    gap = length / parts  # the kept points are at arc lengths j * gap, 0 < j < parts
    j = 1
    tried = 0  # the kept point whose margin `ej` is known
    ej = 0.0
    proven = 0.0  # the sweep: [0, proven] is known to be clear
    for _ in range(int(length / spacing) + parts + 3):
        while j < parts and j * gap <= proven:
            j += 1
        if j < parts:  # a kept point ahead: its margin may reach back to `proven`
            sj = j * gap
            if tried != j:
                tried = j
                t = j / parts
                x = px + t * dx
                y = py + t * dy
                cx = int(math.floor(x + 0.5))
                cy = int(math.floor(y + 0.5))
                ex = x - cx
                ey = y - cy
                d = math.sqrt(ex * ex + ey * ey)
                ej = (clearance[cy, cx] - d if 0 <= cx < w and 0 <= cy < h else -d) - reach
            if ej >= sj - proven:  # covers [sj - ej, sj + ej], which holds [proven, sj]
                proven = sj + ej
                j += 1
                if proven >= length:
                    return True
                continue
        s = min(proven + half, length)
        if s >= length:
            x, y = qx, qy
        else:
            t = s / length
            x = px + t * dx
            y = py + t * dy
        cx = int(math.floor(x + 0.5))
        cy = int(math.floor(y + 0.5))
        ex = x - cx
        ey = y - cy
        d = math.sqrt(ex * ex + ey * ey)
        e = (clearance[cy, cx] - d if 0 <= cx < w and 0 <= cy < h else -d) - reach
        if e >= half:  # covers [s - e, s + e], which holds [proven, s] (s - proven <= half)
            proven = s + e
            if proven >= length:
                return True
            continue
        end = min(proven + piece, length)  # a near miss: decided over [proven, end]
        if not _piece_clear(grid, clearance, seg, proven, end, radius, half):
            return False
        if end >= length:
            return True
        proven = end
    return False  # not reached: each step proves at least `spacing` more


@njit
def _segment_clear_lb(clearance, px, py, qx, qy, radius, spacing):
    """:func:`segment_clear_kernel` without a grid: the lower bounds alone."""
    if (px > qx) or (px == qx and py > qy):
        px, qx, py, qy = qx, px, qy, py
    dx = qx - px
    dy = qy - py
    length = math.hypot(dx, dy)
    if length == 0.0:
        return point_clearance_lb(clearance, px, py) - radius - BOUND_EPS >= 0.0
    half = 0.5 * spacing
    parts = 2
    for _ in range(PRECHECK_LEVELS):
        if length < parts * PRECHECK_GAP:
            break
        for k in range(1, parts, 2):
            x = px + k / parts * dx
            y = py + k / parts * dy
            if point_clearance_lb(clearance, x, y) - radius - BOUND_EPS < half:
                return False
        parts *= 2
    proven = 0.0
    s = 0.0
    for _ in range(int(length / spacing) + 3):
        x, y = _at(px, py, dx, dy, length, s)
        e = point_clearance_lb(clearance, x, y) - radius - BOUND_EPS
        if e >= half:
            proven = s + e
            if proven >= length:
                return True
            s = min(proven + half, length)
            continue
        return False
    return False


@njit
def decide_pair(grid, clearance, nodes, vis, radius, spacing, a, b):
    """Decide the pair (a, b) with :func:`segment_clear_kernel`, cached both ways in
    ``vis`` (n, n) uint8 of :data:`UNKNOWN` / :data:`VISIBLE` / :data:`BLOCKED`; returns
    the state."""
    if segment_clear_kernel(
        grid, clearance, nodes[a, 0], nodes[a, 1], nodes[b, 0], nodes[b, 1], radius, spacing
    ):
        s = VISIBLE
    else:
        s = BLOCKED
    vis[a, b] = s
    vis[b, a] = s
    return s


@njit
def visible_pairs_kernel(grid, clearance, nodes, radius, spacing):
    """All pairs i < j of distinct nodes whose segment passes :func:`segment_clear_kernel`.

    Returns
    -------
    (E, 2) int64 pairs, row-major in (i, j)
    """
    n = nodes.shape[0]
    vis = np.zeros((n, n), dtype=np.uint8)
    for i in range(n):
        for j in range(i + 1, n):
            if nodes[i, 0] == nodes[j, 0] and nodes[i, 1] == nodes[j, 1]:
                continue  # zero-length: no heading
            if segment_clear_kernel(
                grid, clearance, nodes[i, 0], nodes[i, 1], nodes[j, 0], nodes[j, 1], radius, spacing
            ):
                vis[i, j] = VISIBLE
    return visible_pairs_of(vis)


@njit
def visible_pairs_of(vis):
    """(E, 2) int64 pairs i < j with ``vis[i, j] == VISIBLE``, row-major."""
    n = vis.shape[0]
    m = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j] == VISIBLE:
                m += 1
    out = np.empty((m, 2), dtype=np.int64)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j] == VISIBLE:
                out[k, 0] = i
                out[k, 1] = j
                k += 1
    return out
