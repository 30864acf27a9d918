"""Measures of one fuzzy plan for the robustness benchmark: loops, turn and speed
chatter, and the length against the footprint-aware optimum.

All of them read a plan's own steps (:class:`fuzzygk.planner.StepTable`: row 1 is the start
pose, each further row one step):

* **loops** (:func:`self_crossings`): pairs of non-adjacent step segments that cross each
  other properly, each at one point inside both; a path that only touches itself (a
  vertex on another segment) or runs along itself does not count;
* **turn chatter** (:func:`turn_chatter`): over the turns of the steps (rows 2..), the mean
  |change of turn| from one step to the next, in degrees, and the share of those changes
  where the turn changes sign (left, then right, or the other way round);
* **speed chatter** (:func:`speed_chatter`): the mean |change of speed| per step (the start
  row included, so accelerating from a standing start counts too), and the share of steps
  where the change of speed changes sign (faster, then slower, or the other way round);
* **longest stop** (:func:`longest_stop`): the most consecutive steps at speed 0, the
  turn on the spot that starts a plan from rest left out;
* **ratio** (:func:`plan_measures`): (path length + the straight rest from the last step
  to the goal) / the footprint-aware string-pulled optimum
  (:func:`fuzzygk.comparison.optimum.footprint_optimum`), for a successful plan; a **detour** is a
  ratio over :data:`DETOUR_RATIO`.
"""

from __future__ import annotations

import math

import numpy as np

#: A successful plan longer than this times the optimum is a detour.
DETOUR_RATIO = 1.3
#: Turns and changes of speed smaller than this (radians, cells per step) have no sign.
SIGN_DEADBAND = 1e-9
#: Rows of segments tested at once by :func:`self_crossings` (bounds its memory).
_BLOCK = 256


def _orient(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangles (a, b, c), elementwise (> 0: c left of a -> b)."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def self_crossings(points) -> np.ndarray:
    """Pairs of non-adjacent segments of a polyline that cross properly.

    Parameters
    ----------
    points : (K, 2) array_like
        (x, y) vertices in order. Repeated consecutive vertices (a turn on the spot) are
        merged first, so that the segments on either side of them count as adjacent.

    Returns
    -------
    (M, 2) ndarray of int64
        ``(i, j)``, ``i + 2 <= j``, for every segment ``i`` (from vertex ``i`` to ``i + 1``
        of the merged polyline) that segment ``j`` crosses at a single point inside both;
        sorted. Orientation tests within a relative ``1e-12`` of zero count as collinear,
        so touching and collinear overlaps are not crossings.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) > 1:
        keep = np.concatenate([[True], np.any(np.diff(p, axis=0) != 0.0, axis=1)])
        p = p[keep]
    n = len(p) - 1  # segments
    if n < 3:
        return np.empty((0, 2), dtype=np.int64)
    a, b = p[:-1], p[1:]
    eps = 1e-12 * max(float(np.ptp(p, axis=0).max()), 1.0) ** 2
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    found = []
    for s in range(0, n, _BLOCK):
        i = np.arange(s, min(s + _BLOCK, n))[:, None]
        j = np.arange(n)[None, :]
        cand = (j >= i + 2) & np.all(lo[i] <= hi[j], axis=2) & np.all(lo[j] <= hi[i], axis=2)
        ii, jj = np.nonzero(cand)
        ii = ii + s
        if ii.size == 0:
            continue
        (ax, ay), (bx, by) = a[ii].T, b[ii].T
        (cx, cy), (dx, dy) = a[jj].T, b[jj].T
        o1, o2 = _orient(ax, ay, bx, by, cx, cy), _orient(ax, ay, bx, by, dx, dy)
        o3, o4 = _orient(cx, cy, dx, dy, ax, ay), _orient(cx, cy, dx, dy, bx, by)
        proper = (
            (np.abs(o1) > eps)
            & (np.abs(o2) > eps)
            & (np.abs(o3) > eps)
            & (np.abs(o4) > eps)
            & (np.sign(o1) != np.sign(o2))
            & (np.sign(o3) != np.sign(o4))
        )
        found.append(np.column_stack([ii[proper], jj[proper]]))
    if not found:
        return np.empty((0, 2), dtype=np.int64)
    return np.concatenate(found).astype(np.int64)


def _sign_change_share(values) -> float:
    """Share of consecutive pairs of ``values`` of opposite signs (0 when fewer than 2)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size < 2:
        return 0.0
    s = np.where(np.abs(v) > SIGN_DEADBAND, np.sign(v), 0.0)
    return float(np.mean(s[1:] * s[:-1] < 0))


def turn_chatter(turns) -> dict:
    """Turn chatter over the turns of a plan's steps.

    Parameters
    ----------
    turns : (S,) array_like
        The turn of each step, radians, the start row left out (``table.turn[1:]``).

    Returns
    -------
    dict
        ``mean_abs_dturn_deg``: mean |turn[k] - turn[k - 1]| in degrees (0 for fewer than
        two steps); ``max_abs_dturn_deg``; ``turn_sign_change_share``: share of those pairs
        whose turns have opposite signs.
    """
    t = np.asarray(turns, dtype=np.float64)
    d = np.abs(np.diff(t)) if t.size >= 2 else np.zeros(0)
    return {
        "mean_abs_dturn_deg": math.degrees(float(d.mean())) if d.size else 0.0,
        "max_abs_dturn_deg": math.degrees(float(d.max())) if d.size else 0.0,
        "turn_sign_change_share": _sign_change_share(t),
    }


def speed_chatter(speeds) -> dict:
    """Speed chatter over a plan's speeds.

    Parameters
    ----------
    speeds : (K,) array_like
        The speed of every row, the start row first (``table.speed``).

    Returns
    -------
    dict
        ``mean_abs_dspeed``: mean |speed[k] - speed[k - 1]| (0 for a single row);
        ``speed_sign_change_share``: share of consecutive changes of speed of opposite
        signs.
    """
    dv = np.diff(np.asarray(speeds, dtype=np.float64))
    return {
        "mean_abs_dspeed": float(np.abs(dv).mean()) if dv.size else 0.0,
        "speed_sign_change_share": _sign_change_share(dv),
    }


def longest_stop(speeds, turns) -> int:
    """The most consecutive steps at speed 0, the start's turn on the spot left out.

    Parameters
    ----------
    speeds, turns : (K,) array_like
        The speed and the turn of every row of a step table, the start row first
        (``table.speed``, ``table.turn``).

    Returns
    -------
    int
        The longest run of steps (rows 2..) whose speed is 0 (within
        :data:`SIGN_DEADBAND`). The steps at speed 0 that follow a start row at rest and
        each turn (the robot turning toward its route before it drives off) are the start's
        spot turn and do not count; a step at speed 0 that does not turn ends it, and
        counts, with the rest of its run. 0 for a plan that never stops.
    """
    v = np.asarray(speeds, dtype=np.float64)
    t = np.asarray(turns, dtype=np.float64)[1:]
    still = np.abs(v[1:]) <= SIGN_DEADBAND
    k = 0
    at_rest = v.size > 0 and abs(v[0]) <= SIGN_DEADBAND
    while at_rest and k < still.size and still[k] and abs(t[k]) > SIGN_DEADBAND:
        k += 1  # the start's spot turn
    best = run = 0
    for s in still[k:]:
        run = run + 1 if s else 0
        best = max(best, run)
    return int(best)


def plan_measures(result, optimum_length: float) -> dict:
    """Every measure of one plan (:class:`fuzzygk.planner.PlanResult`).

    Returns
    -------
    dict
        ``steps``, ``path_length``, ``end_gap`` (straight distance from the last step to
        the goal), ``ratio`` ((path_length + end_gap) / ``optimum_length``; None unless the
        plan succeeded and the optimum is known), ``detour`` (ratio over
        :data:`DETOUR_RATIO`), ``loops`` (:func:`self_crossings` count),
        ``longest_stop`` (:func:`longest_stop`), and those of
        :func:`turn_chatter` and :func:`speed_chatter`.
    """
    t = result.table
    goal = result.scenario.goal
    gap = math.hypot(goal[0] - float(t.x[-1]), goal[1] - float(t.y[-1]))
    ratio = None
    ok = optimum_length is not None and math.isfinite(optimum_length) and optimum_length > 0
    if result.success and ok:
        ratio = (result.path_length + gap) / optimum_length
    out = {
        "steps": int(len(t)),
        "path_length": float(result.path_length),
        "end_gap": gap,
        "ratio": ratio,
        "detour": ratio is not None and ratio > DETOUR_RATIO,
        "loops": int(len(self_crossings(np.column_stack([t.x, t.y])))),
        "longest_stop": longest_stop(t.speed, t.turn),
    }
    out.update(turn_chatter(t.turn[1:]))
    out.update(speed_chatter(t.speed))
    return out
