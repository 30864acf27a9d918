"""Numba kernels: Dubins path lengths, pose to pose and pose to a point (any final heading).

A Dubins car drives forward only, along arcs of radius ``r`` (or larger) and straight lines
(Dubins 1957). Between two poses its shortest path is one of six words, LSL, RSR, LSR, RSL,
RLR, LRL (L/R an arc turning left/right, S a straight); to a point with the final heading
free it is of type CS or CC (Boissonnat and Bui 1994).

Headings follow the paper (:mod:`fuzzygk.angles`): ``a`` points along ``(sin a, cos a)``. The
formulas below use the textbook angle ``theta = pi/2 - a`` (direction ``(cos theta, sin
theta)``), a reflection: it swaps left and right but keeps every length.

Private: :func:`fuzzygk.comparison.baselines.hybrid_astar` uses them in its heuristic; the tests
check
:func:`dubins_length` against OMPL's ``DubinsStateSpace.distance`` and
:func:`dubins_point_length` against the least :func:`dubins_length` over final headings.
"""

from __future__ import annotations

import math

from fuzzygk._numba import njit

_TWO_PI = 2.0 * math.pi
_INF = math.inf


#: Angles this close below a full turn count as no turn (rounding of exact cases).
_ANGLE_EPS = 1e-10


@njit
def _mod2pi(a):
    """``a`` in [0, 2 pi), a hair below 2 pi taken as 0."""
    v = a - _TWO_PI * math.floor(a / _TWO_PI)
    return 0.0 if v > _TWO_PI - _ANGLE_EPS else v


@njit
def _words(d, al, be):
    """Least normalised length (radius 1) of the six words for distance ``d`` and the
    start and end angles ``al``, ``be`` measured from the line joining the poses."""
    sa, sb, ca, cb = math.sin(al), math.sin(be), math.cos(al), math.cos(be)
    cab = math.cos(al - be)
    best = _INF
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)  # LSL
    if p2 >= -_ANGLE_EPS:
        tmp = math.atan2(cb - ca, d + sa - sb)
        best = min(best, _mod2pi(-al + tmp) + math.sqrt(max(p2, 0.0)) + _mod2pi(be - tmp))
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)  # RSR
    if p2 >= -_ANGLE_EPS:
        tmp = math.atan2(ca - cb, d - sa + sb)
        best = min(best, _mod2pi(al - tmp) + math.sqrt(max(p2, 0.0)) + _mod2pi(-be + tmp))
    p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)  # LSR
    if p2 >= -_ANGLE_EPS:
        p = math.sqrt(max(p2, 0.0))
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        best = min(best, _mod2pi(-al + tmp) + p + _mod2pi(-_mod2pi(be) + tmp))
    p2 = d * d - 2.0 + 2.0 * cab - 2.0 * d * (sa + sb)  # RSL
    if p2 >= -_ANGLE_EPS:
        p = math.sqrt(max(p2, 0.0))
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        best = min(best, _mod2pi(al - tmp) + p + _mod2pi(be - tmp))
    c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0  # RLR
    if abs(c) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(c))
        t = _mod2pi(al - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        best = min(best, t + p + _mod2pi(al - be - t + p))
    c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0  # LRL
    if abs(c) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(c))
        t = _mod2pi(-al - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        best = min(best, t + p + _mod2pi(_mod2pi(be) - al - t + p))
    return best


@njit
def dubins_length(x0, y0, a0, x1, y1, a1, r):
    """Length of the shortest Dubins path of radius ``r`` > 0 from pose (x0, y0, a0) to
    pose (x1, y1, a1) (headings in the paper's convention)."""
    dx, dy = (x1 - x0) / r, (y1 - y0) / r
    d = math.hypot(dx, dy)
    phi = math.atan2(dy, dx) if d > 0.0 else 0.0
    t0, t1 = 0.5 * math.pi - a0, 0.5 * math.pi - a1
    return r * _words(d, _mod2pi(t0 - phi), _mod2pi(t1 - phi))


@njit
def _cs_to_point(px, py, t, gx, gy, r, side):
    """Length of the path that turns on the circle of radius ``r`` on ``side`` (+1 left,
    -1 right, textbook frame) from (px, py) at angle ``t`` until it faces (gx, gy), then
    drives straight to it; inf when the point lies inside that circle."""
    cx = px - side * r * math.sin(t)
    cy = py + side * r * math.cos(t)
    dc = math.hypot(gx - cx, gy - cy)
    if dc < r:
        return _INF
    psi = math.atan2(gy - cy, gx - cx)
    beta = math.acos(r / dc)
    s0 = t - side * 0.5 * math.pi  # the start's angle on the circle
    st = psi - side * beta  # the tangent point's
    arc = _mod2pi(side * (st - s0))
    return r * arc + math.sqrt(max(dc * dc - r * r, 0.0))


@njit
def _cc_to_point(px, py, t, gx, gy, r, side):
    """Least length of an arc on ``side`` followed by an arc the other way that ends on
    (gx, gy) (inf when there is none): the second circle's centre is 2r from the first's
    and r from the point."""
    cx = px - side * r * math.sin(t)
    cy = py + side * r * math.cos(t)
    dx, dy = gx - cx, gy - cy
    e = math.hypot(dx, dy)
    if e < r or e > 3.0 * r or e == 0.0:
        return _INF
    # circle |C2 - C1| = 2r meets circle |C2 - g| = r
    along = (4.0 * r * r - r * r + e * e) / (2.0 * e)
    h2 = 4.0 * r * r - along * along
    if h2 < 0.0:
        return _INF
    h = math.sqrt(h2)
    ux, uy = dx / e, dy / e
    s0 = t - side * 0.5 * math.pi
    best = _INF
    for k in (-1.0, 1.0):
        c2x = cx + along * ux - k * h * uy
        c2y = cy + along * uy + k * h * ux
        ss = math.atan2(c2y - cy, c2x - cx)  # the switch point's angle on circle 1
        arc1 = _mod2pi(side * (ss - s0))
        on2 = ss + math.pi  # the switch point's angle on circle 2
        ge = math.atan2(gy - c2y, gx - c2x)
        arc2 = _mod2pi(-side * (ge - on2))
        best = min(best, r * (arc1 + arc2))
    return best


@njit
def dubins_point_length(x0, y0, a0, gx, gy, r):
    """Length of the shortest Dubins path of radius ``r`` from pose (x0, y0, a0) to the
    point (gx, gy), any final heading: the least CS or CC path."""
    t = 0.5 * math.pi - a0
    best = _INF
    for side in (1.0, -1.0):
        best = min(best, _cs_to_point(x0, y0, t, gx, gy, r, side))
        best = min(best, _cc_to_point(x0, y0, t, gx, gy, r, side))
    return best


#: Turning angles at which :func:`dubins_disc_lower_bound` tests the tangent rays.
DISC_SAMPLES = 64


@njit
def _ray_meets_disc(px, py, tx, ty, gx, gy, rad):
    """True when the ray from (px, py) along the unit vector (tx, ty) comes within ``rad``
    of (gx, gy)."""
    wx, wy = gx - px, gy - py
    along = wx * tx + wy * ty
    if along >= 0.0:
        return abs(wx * ty - wy * tx) <= rad
    return wx * wx + wy * wy <= rad * rad


@njit
def _cs_disc_bound(px, py, t, gx, gy, rad, r, side):
    """A lower bound on the length of every path that turns on the circle on ``side`` and
    then drives straight into the disc: the turn to the first sampled tangent ray that may
    meet the disc, less one sample, plus the least distance from the circle to the disc.

    Between two samples a ray turns by ``step`` and its point at distance ``l`` moves by at
    most ``(l + r) step``; a sample "may meet" the disc when it meets the disc grown by that
    much, so no true first meeting is skipped."""
    cx = px - side * r * math.sin(t)
    cy = py + side * r * math.cos(t)
    dc = math.hypot(gx - cx, gy - cy)
    step = _TWO_PI / DISC_SAMPLES
    for k in range(DISC_SAMPLES):
        h = t + side * k * step  # heading after turning k steps
        qx = cx + side * r * math.sin(h)
        qy = cy - side * r * math.cos(h)
        grow = (math.hypot(gx - qx, gy - qy) + r) * step
        if _ray_meets_disc(qx, qy, math.cos(h), math.sin(h), gx, gy, rad + grow):
            return r * max(k - 1, 0) * step + max(dc - r - rad, 0.0)
    return _INF


@njit
def dubins_disc_lower_bound(x0, y0, a0, gx, gy, rad, r):
    """A lower bound on the length of the shortest Dubins path of radius ``r`` from pose
    (x0, y0, a0) into the disc of radius ``rad`` about (gx, gy).

    The shortest path into the disc is the shortest to a point of it, so of type CS or CC.
    CS paths on either side are bounded by :func:`_cs_disc_bound`; CC paths, possible only
    when the disc lies within ``3 r + rad`` of a turning circle's centre, only by the
    straight distance. The result is at least the straight distance to the disc.
    """
    straight = max(math.hypot(gx - x0, gy - y0) - rad, 0.0)
    if straight == 0.0:
        return 0.0
    t = 0.5 * math.pi - a0
    best = _INF
    for side in (1.0, -1.0):
        cx = x0 - side * r * math.sin(t)
        cy = y0 + side * r * math.cos(t)
        if math.hypot(gx - cx, gy - cy) <= 3.0 * r + rad:
            return straight  # a CC path may reach the disc: no better bound here
        best = min(best, _cs_disc_bound(x0, y0, t, gx, gy, rad, r, side))
    return max(best, straight)
