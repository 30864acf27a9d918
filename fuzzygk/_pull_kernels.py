"""Numba kernel of the string-pull of the guide sequence (:func:`fuzzygk.guide.pull_guide`).

Private: :func:`fuzzygk.guide.pull_guide` checks the inputs and assembles the record. The
plain reference the tests compare against is ``tests/naive_guide.py``.

Each pass visits the inner guide points in order. A point ``p`` between ``a`` and ``b``
(the neighbours as they are by then) is kept when ``|ap| + |pb| - |ab|`` is under
``spacing`` (less than a sample to gain). Each leg has a *floor*: the
:func:`leg_clearance` (the least clearance lower bound at points ``spacing`` apart) of
the search's leg it stands for, the lesser of two when a point between them was dropped;
each point the clearance it had (its lower bound) up to ``room``. Floors are set once,
before the first pass, so no pass can narrow what an earlier one left. A leg is
*allowed* when its :func:`leg_clearance` is at least its floor and it is clear for the
disc of ``small_r`` (:func:`~fuzzygk._visibility_kernels.segment_clear_kernel`, exact).
The point is

* dropped, when the leg ``ab`` is allowed (for the lesser of the two floors);
* else moved toward its nearest point on ``ab``, by the largest share found by
  ``halvings`` halvings for which both new legs are allowed (they run no nearer the
  obstacles than the search's) and the point's own disc of the larger of ``big_r`` and
  its floor is clear: it keeps room to turn on the spot, and a point that had ``room``
  keeps it.
"""

from __future__ import annotations

import math

import numpy as np

from ._grid_kernels import point_clearance_lb
from ._numba import njit
from ._visibility_kernels import segment_clear_kernel

#: What :func:`pull_point` did with a point.
KEPT, MOVED, DROPPED = 0, 1, 2


@njit
def leg_clearance(clearance, ax, ay, bx, by, spacing):
    """The least :func:`~fuzzygk._grid_kernels.point_clearance_lb` at the points
    ``a + (k / n) (b - a)``, k = 0 .. n, n = max(ceil(|ab| / spacing), 1)."""
    n = max(int(math.ceil(math.hypot(bx - ax, by - ay) / spacing)), 1)
    low = math.inf
    for k in range(n + 1):
        t = k / n
        c = point_clearance_lb(clearance, ax + t * (bx - ax), ay + t * (by - ay))
        if c < low:
            low = c
    return low


@njit
def _leg_ok(grid, clearance, ax, ay, bx, by, need, small_r, spacing):
    """The leg a -> b is as far from the obstacles as ``need`` (``leg_clearance >= need``,
    stopping at the first sample below it) and clear for the disc of ``small_r``."""
    n = max(int(math.ceil(math.hypot(bx - ax, by - ay) / spacing)), 1)
    for k in range(n + 1):
        t = k / n
        if point_clearance_lb(clearance, ax + t * (bx - ax), ay + t * (by - ay)) < need:
            return False
    return segment_clear_kernel(grid, clearance, ax, ay, bx, by, small_r, spacing)


@njit
def pull_point(grid, clearance, a, p, b, floors, radii, spacing, halvings):
    """(what, x, y): :data:`DROPPED`, :data:`MOVED` to (x, y) or :data:`KEPT` for the
    point ``p`` between ``a`` and ``b`` ((2,) arrays); ``floors`` = (the floor of the leg
    a -> p, of the leg p -> b, the clearance p keeps), ``radii`` = (small_r, big_r); see
    the module docstring."""
    small_r, big_r = radii
    need_in, need_out, keep = floors
    ap = math.hypot(p[0] - a[0], p[1] - a[1])
    pb = math.hypot(b[0] - p[0], b[1] - p[1])
    if ap + pb - math.hypot(b[0] - a[0], b[1] - a[1]) < spacing:
        return KEPT, p[0], p[1]  # already as good as straight: less than a sample to gain
    need = min(need_in, need_out)
    if _leg_ok(grid, clearance, a[0], a[1], b[0], b[1], need, small_r, spacing):
        return DROPPED, p[0], p[1]
    fit = max(big_r, keep)
    dx, dy = b[0] - a[0], b[1] - a[1]
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = min(max(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2, 0.0), 1.0)
    mx, my = a[0] + t * dx - p[0], a[1] + t * dy - p[1]
    lo, hi = 0.0, 1.0
    for _ in range(halvings):
        m = 0.5 * (lo + hi)
        qx, qy = p[0] + m * mx, p[1] + m * my
        if (
            segment_clear_kernel(grid, clearance, qx, qy, qx, qy, fit, spacing)
            and _leg_ok(grid, clearance, a[0], a[1], qx, qy, need_in, small_r, spacing)
            and _leg_ok(grid, clearance, qx, qy, b[0], b[1], need_out, small_r, spacing)
        ):
            lo = m
        else:
            hi = m
    if lo == 0.0:
        return KEPT, p[0], p[1]
    return MOVED, p[0] + lo * mx, p[1] + lo * my


@njit
def pull_kernel(grid, clearance, points, nodes, radii, spacing, passes, halvings):
    """The pulled guide: ((M, 2) float64 points, (M,) int64 node indices, -1 where a point
    moved), from ``points`` (K, 2) and their ``nodes`` (K,); start and goal stay.
    ``radii`` = (small_r, big_r, room), see the module docstring."""
    small_r, big_r, room = radii
    pts = points.copy()
    idx = nodes.copy()
    m = pts.shape[0]
    # each leg's floor: the clearance of the search's leg (merged legs: the lesser);
    # each point's: the clearance it had, up to room
    floor = np.empty(max(m - 1, 0), dtype=np.float64)
    for k in range(m - 1):
        floor[k] = leg_clearance(
            clearance, pts[k, 0], pts[k, 1], pts[k + 1, 0], pts[k + 1, 1], spacing
        )
    keep = np.empty(m, dtype=np.float64)
    for k in range(m):
        keep[k] = min(point_clearance_lb(clearance, pts[k, 0], pts[k, 1]), room)
    # a point kept while it and its neighbours stay where they are is kept again: only
    # points next to a change (or moved themselves) are visited in the next pass
    dirty = np.ones(m, dtype=np.bool_)
    for _ in range(passes):
        moved = False
        i = 1
        while i < m - 1:
            if not dirty[i]:
                i += 1
                continue
            what, x, y = pull_point(
                grid, clearance, pts[i - 1], pts[i], pts[i + 1],
                (floor[i - 1], floor[i], keep[i]), (small_r, big_r), spacing, halvings,
            )  # fmt: skip
            dirty[i] = what == MOVED
            if what == DROPPED:
                floor[i - 1] = min(floor[i - 1], floor[i])
                floor[i : m - 2] = floor[i + 1 : m - 1].copy()
                pts[i : m - 1] = pts[i + 1 : m].copy()
                idx[i : m - 1] = idx[i + 1 : m].copy()
                keep[i : m - 1] = keep[i + 1 : m].copy()
                dirty[i : m - 1] = dirty[i + 1 : m].copy()
                m -= 1
                dirty[i - 1] = dirty[i] = True
                moved = True
                continue
            if what == MOVED:
                pts[i, 0], pts[i, 1], idx[i] = x, y, -1
                dirty[i - 1] = dirty[i + 1] = True
                moved = True
            i += 1
        if not moved:
            break
    return np.ascontiguousarray(pts[:m]), np.ascontiguousarray(idx[:m])
