"""Numba kernels: the oriented-rectangle footprint against the grid, and sensor rays.

Private: the public, checked wrappers are in :mod:`fuzzygk.footprint`; plain references
are in ``tests/naive_footprint.py``. Cells are unit squares centred on integer
coordinates; outside the map counts as obstacle. Heading ``a`` points along
``(sin a, cos a)``; the robot's left is ``(cos a, -sin a)``.
"""

from __future__ import annotations

import math

import numpy as np

from ._grid_kernels import BOUND_EPS, point_clearance_lb
from ._numba import njit
from .angles import difference

#: Half the largest extent of a unit square along any direction (sqrt(2) / 2, rounded up).
SQUARE_REACH = 0.7072
#: Sample spacing of the clearance pre-test of :func:`step_collides`.
PRETEST_SPACING = 0.5
#: What :func:`fuzzygk.clearance.clearance_map` takes off a free cell's centre distance
#: (half a cell's diagonal), and the margin :func:`rect_collides_skipping` leaves against
#: rounding when it turns the clearance back into a number of cells to skip.
CENTRE_BIAS = math.sqrt(0.5)
SKIP_EPS = 1e-9


@njit
def _leaves_map(h, w, x, y, fx, fy, hl, hw):
    """True when the rectangle (centre x, y; axis (fx, fy); half sizes hl, hw) is not
    inside the map's outer cell edges; also returns its half extents along x and y."""
    lx, ly = fy, -fx
    ex = hl * abs(fx) + hw * abs(lx)
    ey = hl * abs(fy) + hw * abs(ly)
    out = x - ex < -0.5 or x + ex > w - 0.5 or y - ey < -0.5 or y + ey > h - 0.5
    return out, ex, ey


@njit
def rect_collides(grid, x, y, a, length, width):
    """True when the rectangle (centre x, y; heading a) touches an obstacle square or
    leaves the map (touching counts: the test is <=)."""
    return rect_collides_skipping(grid, np.empty((0, 0)), x, y, a, length, width)


@njit
def rect_collides_skipping(grid, clearance, x, y, a, length, width):
    """:func:`rect_collides`, the same answer, with ``clearance`` (:func:`fuzzygk.clearance.
    clearance_map` of ``grid``; a (0, 0) array: every cell looked at) skipping free cells:
    the cells of a row nearer a free cell's centre than its nearest obstacle centre
    (``clearance + HALF_CELL_DIAGONAL``) are free, so the scan of the row jumps past them
    (at least one cell a step). A footprint of side s costs about s rows of a few
    look-ups each where it is clear, not s * s cells."""
    h, w = grid.shape
    fx, fy = math.sin(a), math.cos(a)
    lx, ly = fy, -fx
    hl, hw = 0.5 * length, 0.5 * width
    # the footprint must lie inside the map's outer cell edges
    out, ex, ey = _leaves_map(h, w, x, y, fx, fy, hl, hw)
    if out:
        return True
    skip = clearance.shape[0] > 0
    c0 = max(int(math.floor(x - ex - 0.5)), 0)
    c1 = min(int(math.ceil(x + ex + 0.5)), w - 1)
    r0 = max(int(math.floor(y - ey - 0.5)), 0)
    r1 = min(int(math.ceil(y + ey + 0.5)), h - 1)
    sq_f = 0.5 * (abs(fx) + abs(fy))  # half extent of a unit square along f
    sq_l = 0.5 * (abs(lx) + abs(ly))
    for r in range(r0, r1 + 1):
        dy = y - r
        if abs(dy) > ey + 0.5:
            continue
        c = c0
        for _ in range(c1 - c0 + 1):  # each pass moves c on by at least one
            if c > c1:
                break
            if grid[r, c] == 0:
                # to the first cell not nearer than the nearest obstacle centre (a free
                # cell's is at least 1 away, so this is at least the next cell)
                c += int(clearance[r, c] + CENTRE_BIAS - SKIP_EPS) + 1 if skip else 1
                continue
            dx = x - c
            c += 1
            if abs(dx) > ex + 0.5:
                continue
            if abs(dx * fx + dy * fy) > hl + sq_f:
                continue
            if abs(dx * lx + dy * ly) > hw + sq_l:
                continue
            return True
    return False


@njit
def _far_along(clearance, x0, y0, x1, y1, reach, spacing):
    """True when the clearance bound proves every obstacle square farther than ``reach``
    from every point of the segment (sphere tracing, as the certificate of
    :func:`fuzzygk._visibility_kernels.segment_clear_kernel`: a sample with margin
    ``e >= spacing / 2`` covers ``[s - e, s + e]``, the next is ``spacing / 2`` beyond)."""
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    half = 0.5 * spacing
    s = 0.0
    for _ in range(int(length / spacing) + 3):
        t = s / length if length > 0.0 else 0.0
        e = point_clearance_lb(clearance, x0 + t * dx, y0 + t * dy) - reach - BOUND_EPS
        if e < half:
            return False
        if s + e >= length:
            return True
        s = min(s + e + half, length)
    return False


@njit
def _pose_collides(grid, clearance, x, y, a, length, width, far):
    """:func:`rect_collides_skipping`; only the map's edges when ``far`` (no obstacle
    square can count: the caller proved them all beyond the reach of the test)."""
    if not far:
        return rect_collides_skipping(grid, clearance, x, y, a, length, width)
    h, w = grid.shape
    return _leaves_map(h, w, x, y, math.sin(a), math.cos(a), 0.5 * length, 0.5 * width)[0]


@njit
def step_collides(grid, clearance, x0, y0, a0, x1, y1, a1, length, width, max_move, max_rot):
    """The swept check of one step of the kinematic model: turn in place from ``a0`` to
    ``a1`` at (x0, y0), then drive straight to (x1, y1) at heading ``a1``.

    Sub-poses are at most ``max_move`` cells and ``max_rot`` radians apart. Translation
    along the heading is covered exactly when ``max_move`` < length (consecutive
    rectangles overlap); a rotation's arcs bulge past the sampled rectangles by at most
    ``half_diagonal * (1 - cos(max_rot / 2))`` (0.001 cells for a 10 x 10 robot at 2 deg).

    ``clearance`` ((H, W) :func:`fuzzygk.clearance.clearance_map` of ``grid``, or a (0, 0)
    array) only makes it faster, never changes the answer: :func:`rect_collides` counts an
    obstacle square only when its centre lies within ``hypot(hl + SQUARE_REACH, hw +
    SQUARE_REACH)`` of the pose's centre, so when the clearance bound proves every square
    farther than that from the whole segment, only the map's edges are checked.
    """
    reach = math.hypot(0.5 * length + SQUARE_REACH, 0.5 * width + SQUARE_REACH)
    far = clearance.shape[0] > 0 and _far_along(clearance, x0, y0, x1, y1, reach, PRETEST_SPACING)
    da = difference(a1, a0)
    n_rot = int(math.ceil(abs(da) / max_rot))
    for k in range(n_rot + 1):
        t = k / n_rot if n_rot > 0 else 0.0
        if _pose_collides(grid, clearance, x0, y0, a0 + t * da, length, width, far):
            return True
    dist = math.hypot(x1 - x0, y1 - y0)
    n_mov = int(math.ceil(dist / max_move))
    for k in range(1, n_mov + 1):
        t = k / n_mov
        x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        if _pose_collides(grid, clearance, x, y, a1, length, width, far):
            return True
    return False


@njit(inline="always")
def _axis_start(cell, v, d):
    """One axis of :func:`ray_distance`'s traversal from coordinate ``v`` in ``cell`` along
    the direction component ``d``: the cell step (1, -1 or 0), the ray parameter at the
    first cell border crossed and the parameter between borders (1e300: never)."""
    if d > 0:
        return 1, (cell + 0.5 - v) / d, 1.0 / d
    if d < 0:
        return -1, (cell - 0.5 - v) / d, -1.0 / d
    return 0, 1e300, 1e300


@njit
def ray_distance(grid, x, y, dx, dy, max_range):
    """Distance from (x, y) along the unit vector (dx, dy) to the first obstacle square or
    the map's edge, at most ``max_range`` (an exact grid traversal, Amanatides-Woo)."""
    h, w = grid.shape
    c = int(math.floor(x + 0.5))  # the nearest cell (fuzzygk.checks.nearest_cell's rule)
    r = int(math.floor(y + 0.5))
    if c < 0 or r < 0 or c >= w or r >= h or grid[r, c] != 0:
        return 0.0
    step_c, t_max_c, t_delta_c = _axis_start(c, x, dx)
    step_r, t_max_r, t_delta_r = _axis_start(r, y, dy)
    # bounded: each iteration enters a new cell; at most h + w + 2 cells lie on a ray
    for _ in range(h + w + 2):
        if t_max_c < t_max_r:
            t = t_max_c
            c += step_c
            t_max_c += t_delta_c
        else:
            t = t_max_r
            r += step_r
            t_max_r += t_delta_r
        if t >= max_range:
            return max_range
        if c < 0 or r < 0 or c >= w or r >= h or grid[r, c] != 0:
            return t
    return max_range


@njit
def footprint_clearance(clearance, x, y, a, length, width, spacing, cap):
    """A lower bound on the distance from the rectangle to the nearest obstacle square,
    at most ``cap``: the minimum over perimeter samples (``spacing`` apart) of the cell
    clearance minus the sample's offset from the cell centre, minus ``spacing / 2``."""
    h, w = clearance.shape
    fx, fy = math.sin(a), math.cos(a)
    lx, ly = fy, -fx
    hl, hw = 0.5 * length, 0.5 * width
    # corners in order: front-left, front-right, rear-right, rear-left
    cx = np.empty(5)
    cy = np.empty(5)
    sgn_f = (1.0, 1.0, -1.0, -1.0)
    sgn_l = (1.0, -1.0, -1.0, 1.0)
    for i in range(4):
        cx[i] = x + sgn_f[i] * hl * fx + sgn_l[i] * hw * lx
        cy[i] = y + sgn_f[i] * hl * fy + sgn_l[i] * hw * ly
    cx[4] = cx[0]
    cy[4] = cy[0]
    best = cap
    for i in range(4):
        seg = math.hypot(cx[i + 1] - cx[i], cy[i + 1] - cy[i])
        n = max(int(math.ceil(seg / spacing)), 1)
        for k in range(n):
            t = k / n
            px = cx[i] + t * (cx[i + 1] - cx[i])
            py = cy[i] + t * (cy[i + 1] - cy[i])
            c = int(math.floor(px + 0.5))
            r = int(math.floor(py + 0.5))
            if c < 0 or r < 0 or c >= w or r >= h:
                return 0.0
            d = clearance[r, c] - math.hypot(px - c, py - r) - 0.5 * spacing
            if d < best:
                best = d
    return max(best, 0.0)


@njit
def sensors(grid, x, y, a, v, length, width, max_range, out):
    """Fill ``out[0:6]`` with FL, FR, LFN, RFN, LFE, RFE (see footprint.obstacle_distances)."""
    fx, fy = math.sin(a), math.cos(a)
    lx, ly = fy, -fx
    hl, hw = 0.5 * length, 0.5 * width
    xl, yl = x + hl * fx + hw * lx, y + hl * fy + hw * ly
    xr, yr = x + hl * fx - hw * lx, y + hl * fy - hw * ly
    q = math.pi / 4.0
    dlx, dly = math.sin(a + q), math.cos(a + q)
    drx, dry = math.sin(a - q), math.cos(a - q)
    out[0] = ray_distance(grid, xl, yl, fx, fy, max_range)
    out[1] = ray_distance(grid, xr, yr, fx, fy, max_range)
    out[2] = ray_distance(grid, xl, yl, dlx, dly, max_range)
    out[3] = ray_distance(grid, xr, yr, drx, dry, max_range)
    # after one step forward at the current speed
    sx, sy = v * fx, v * fy
    out[4] = ray_distance(grid, xl + sx, yl + sy, dlx, dly, max_range)
    out[5] = ray_distance(grid, xr + sx, yr + sy, drx, dry, max_range)
