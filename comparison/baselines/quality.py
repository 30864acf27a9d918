"""Kinematic quality of a path, for the comparison of section 5 (Figures 9, 11 and 12).

The paper compares planners by the "folding angles" of their paths and how near they pass
obstacles. To compare any path fairly, it is first resampled at the robot's speed
(:func:`resample`: points ``step`` apart along the polyline, as the robot would drive it at
``max_speed``), then :func:`path_quality` measures the change of heading per step, the
share of steps whose turn exceeds the robot's turn limit, and the least clearance.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzygk.angles import headings, wrap_array
from fuzzygk.checks import check_grid, check_positive
from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError


def _check_path(path, name="path") -> np.ndarray:
    try:
        p = np.asarray(path, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a (K, 2) array of (x, y): {exc}", field=name) from exc
    if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
        raise InputError(
            f"{name} must be a finite (K, 2) array of (x, y), got shape {p.shape}", field=name
        )
    return p


def resample(path, step: float) -> np.ndarray:
    """Points ``step`` apart along the polyline ``path``.

    Parameters
    ----------
    path : (K, 2) array_like
        (x, y) waypoints.
    step : float
        Spacing along the polyline (the distance the robot covers in one step at its
        speed), > 0.

    Returns
    -------
    (M, 2) ndarray of float64
        The points at arc length ``0, step, 2 step, ...`` and the path's last point (the last
        spacing is then ``<= step``; it is dropped when shorter than ``1e-9 * step``).
        Repeated waypoints are skipped. An empty path gives ``(0, 2)``.
    """
    p = _check_path(path)
    step = check_positive(step, "step")
    if p.shape[0] == 0:
        return np.empty((0, 2))
    seg = np.hypot(*np.diff(p, axis=0).T)
    keep = np.concatenate([[True], seg > 0])
    p = p[keep]
    seg = seg[seg > 0]
    if p.shape[0] == 1:
        return p.copy()
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = cum[-1]
    s = step * np.arange(int(math.floor(total / step)) + 1)
    if total - s[-1] > 1e-9 * step:
        s = np.append(s, total)
    else:
        s[-1] = total
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, seg.size - 1)
    t = (s - cum[i]) / seg[i]
    out = p[i] + t[:, None] * (p[i + 1] - p[i])
    # land exactly on waypoints when the arc length hits one (t = 0 or 1 up to rounding)
    on_vertex = np.isclose(s, cum[i], rtol=0, atol=1e-12 * max(total, 1.0))
    out[on_vertex] = p[i[on_vertex]]
    out[-1] = p[-1]
    return out


def path_clearance(path, grid) -> np.ndarray:
    """(K,) lower bound on each point's distance to the nearest obstacle square.

    ``clearance_map(grid)`` at the point's nearest cell (``floor(v + 0.5)``, the rule of
    :func:`fuzzygk.checks.nearest_cell`, clipped onto the map), minus the distance from the point
    to that cell's centre (the distance to obstacles is 1-Lipschitz, and ``clearance_map``
    is itself a lower bound at cell centres, low by at most ``sqrt(0.5) - 0.5`` cells), so
    the true distance is never smaller. A point in an obstacle gets a value <= 0.
    """
    p = _check_path(path)
    grid = check_grid(grid)
    clear = clearance_map(grid)
    h, w = grid.shape
    c = np.floor(p + 0.5).astype(np.int64)
    c[:, 0] = np.clip(c[:, 0], 0, w - 1)
    c[:, 1] = np.clip(c[:, 1], 0, h - 1)
    return clear[c[:, 1], c[:, 0]] - np.hypot(*(p - c).T)


def path_quality(
    path_resampled,
    grid,
    robot,
    *,
    turn_tolerance: float = 0.0,
    clearance_spacing: float | None = None,
) -> dict:
    """Kinematic measures of a path already resampled at the robot's speed.

    Parameters
    ----------
    path_resampled : (K, 2) array_like
        (x, y) points, e.g. ``resample(path, robot.max_speed)``, or a planner's own steps.
    grid : (H, W) array_like
        Occupancy grid, nonzero = obstacle.
    robot : fuzzygk.robot.Robot
        Supplies ``turn_limit(speed)``.
    turn_tolerance : float
        A turn counts as over the limit when it exceeds ``turn_limit(v) + turn_tolerance``
        (radians, >= 0).
    clearance_spacing : float, optional
        Measure the clearance at points this far apart along the polyline
        (:func:`resample`) rather than at its points.

    Returns
    -------
    dict
        ``n_points``; ``n_steps``: the steps of nonzero length; ``length``: the sum of the
        step lengths; ``max_abs_dtheta`` and ``mean_abs_dtheta``: the largest and mean
        |change of heading| between consecutive steps, radians, wrapped to [-pi, pi] (0 when
        there are fewer than two steps); ``share_over_turn_limit``: share of those turns
        with |dtheta| greater than ``robot.turn_limit(v)`` (plus ``turn_tolerance``), ``v``
        the length of the step taken after the turn (the speed the robot turns into);
        ``min_clearance``: least :func:`path_clearance` over the points (``nan`` for an
        empty path).
    """
    p = _check_path(path_resampled, "path_resampled")
    tol = check_positive(turn_tolerance, "turn_tolerance", allow_zero=True)
    seg = np.hypot(*np.diff(p, axis=0).T) if p.shape[0] > 1 else np.empty(0)
    moving = seg > 0
    speeds = seg[moving]
    if speeds.shape[0] >= 2:
        dtheta = np.abs(wrap_array(np.diff(headings(p[np.concatenate([[True], moving])]))))
        limits = np.array([robot.turn_limit(float(v)) for v in speeds[1:]])
        max_d, mean_d = float(dtheta.max()), float(dtheta.mean())
        share = float(np.mean(dtheta > limits + tol))
    else:
        max_d = mean_d = share = 0.0
    at = p if clearance_spacing is None else resample(p, clearance_spacing)
    clear = path_clearance(at, grid) if at.shape[0] else np.empty(0)
    return {
        "n_points": int(p.shape[0]),
        "n_steps": int(speeds.shape[0]),
        "length": float(speeds.sum()),
        "max_abs_dtheta": max_d,
        "mean_abs_dtheta": mean_d,
        "share_over_turn_limit": share,
        "min_clearance": float(clear.min()) if clear.size else math.nan,
    }
