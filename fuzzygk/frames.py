"""Cells and the ROS map frame, written once (REP 103, ``nav_msgs/OccupancyGrid``).

fuzzygk works in the paper's cell convention: a point is ``(x, y) = (column, row)`` of the
occupancy grid, origin top-left, cell ``(c, r)`` the unit square centred on ``(c, r)``; a
heading ``a`` points along ``(sin a, cos a)`` and a positive turn turns left (on the map as
drawn, row 0 at the top). ROS works in metres in the ``map`` frame (REP 103: x forward,
y left, z up, yaw counter-clockwise from x), and an ``OccupancyGrid`` stores row 0 at its
origin, the cell ``(i, j)`` (column, row) covering ``origin + R(yaw) [i, i+1) x [j, j+1)``
times the resolution, its rows going up (``+y``).

So grid row ``r`` of ours is OccupancyGrid row ``H - 1 - r``, and with ``R`` the rotation
by the origin's yaw::

    (mx, my) = (ox, oy) + R(yaw) @ (res * (x + 0.5), res * (H - 0.5 - y))
    map yaw  = a - pi / 2 + yaw            (a = 0, "down the rows", is -y in the map)

A turn keeps its sign (both frames turn left for a positive turn, as drawn). Speeds are
cells per step here and ``res / step_seconds`` metres per second there.

Occupancy values (-1 unknown, 0..100 per cent) become our 0/1 grid with map_server's rule
(:func:`fuzzygk.maps.mapserver_grid`): free when ``p < free_thresh`` (0.196), anything else
is an obstacle, *unknown cells included* (the planner never drives into the unmapped).
``occupied_thresh`` only tells occupied from unknown, which the planner does not need.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .angles import wrap, wrap_array
from .checks import check_grid, check_number, check_positive
from .errors import InputError
from .maps import MAPSERVER_DEFAULTS

__all__ = [
    "MapFrame",
    "cells_to_metres",
    "metres_to_cells",
    "heading_to_yaw",
    "yaw_to_heading",
    "yaw_to_heading_deg",
    "yaw_to_quaternion",
    "quaternion_to_yaw",
    "occupancy_to_grid",
    "grid_to_occupancy",
]


@dataclass(frozen=True)
class MapFrame:
    """Where a grid of ``height`` rows lies in the ROS ``map`` frame.

    Parameters
    ----------
    resolution : float
        Metres per cell, > 0.
    origin : (float, float, float)
        ``(x, y, yaw)`` of the OccupancyGrid's origin (the outer corner of its row 0,
        column 0, which is our bottom-left corner): metres and radians.
    height : int
        Rows of the grid (``H``).
    """

    resolution: float
    origin: tuple[float, float, float]
    height: int

    def __post_init__(self):
        res = check_positive(self.resolution, "resolution")
        if len(self.origin) != 3:
            raise InputError(f"origin must be (x, y, yaw), got {self.origin!r}", field="origin")
        origin = tuple(check_number(v, "origin") for v in self.origin)
        if isinstance(self.height, bool) or not isinstance(self.height, (int, np.integer)):
            raise InputError(f"height must be an integer, got {self.height!r}", field="height")
        if self.height < 1:
            raise InputError(f"height = {self.height} must be >= 1", field="height")
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "height", int(self.height))

    @property
    def yaw(self) -> float:
        return self.origin[2]


def _points(points, name: str) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.shape[-1:] != (2,):
        raise InputError(f"{name} must be (..., 2) of (x, y), got shape {p.shape}", field=name)
    return p


def cells_to_metres(frame: MapFrame, points) -> np.ndarray:
    """``(..., 2)`` map-frame metres of ``(..., 2)`` cell points ``(x, y)`` (column, row)."""
    p = _points(points, "points")
    u = frame.resolution * (p[..., 0] + 0.5)
    v = frame.resolution * (frame.height - 0.5 - p[..., 1])
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    return np.stack([frame.origin[0] + c * u - s * v, frame.origin[1] + s * u + c * v], axis=-1)


def metres_to_cells(frame: MapFrame, points) -> np.ndarray:
    """``(..., 2)`` cell points ``(x, y)`` of ``(..., 2)`` map-frame metres; the inverse of
    :func:`cells_to_metres`."""
    p = _points(points, "points")
    dx, dy = p[..., 0] - frame.origin[0], p[..., 1] - frame.origin[1]
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    u, v = c * dx + s * dy, -s * dx + c * dy
    return np.stack([u / frame.resolution - 0.5, frame.height - 0.5 - v / frame.resolution], -1)


def heading_to_yaw(frame: MapFrame, heading):
    """Map-frame yaw (radians, counter-clockwise from x, in ``[-pi, pi)``) of paper
    headings; a float for a float, else an ndarray."""
    if np.ndim(heading) == 0:
        return float(wrap(float(heading) - 0.5 * math.pi + frame.yaw))
    return wrap_array(np.asarray(heading, dtype=np.float64) - 0.5 * math.pi + frame.yaw)


def yaw_to_heading(frame: MapFrame, yaw):
    """Paper headings (in ``[-pi, pi)``) of map-frame yaws; the inverse of
    :func:`heading_to_yaw`."""
    if np.ndim(yaw) == 0:
        return float(wrap(float(yaw) + 0.5 * math.pi - frame.yaw))
    return wrap_array(np.asarray(yaw, dtype=np.float64) + 0.5 * math.pi - frame.yaw)


def yaw_to_heading_deg(frame: MapFrame, yaw_deg: float) -> float:
    """Paper heading in degrees (in ``[-180, 180)``) of a map-frame yaw in degrees.

    :func:`yaw_to_heading` in degrees: a heading typed in whole degrees on an unrotated map
    converts exactly (``-30`` is ``60``), so it plans as the same heading in a scenario file
    (whose ``start_heading_deg`` goes through one ``math.radians``).
    """
    h = float(yaw_deg) + 90.0 - math.degrees(frame.yaw)
    return (h + 180.0) % 360.0 - 180.0


def yaw_to_quaternion(yaw) -> np.ndarray:
    """``(..., 4)`` quaternions ``(x, y, z, w)`` of rotations by ``yaw`` about z."""
    h = 0.5 * np.asarray(yaw, dtype=np.float64)
    z = np.zeros_like(h)
    return np.stack([z, z, np.sin(h), np.cos(h)], axis=-1)


def quaternion_to_yaw(x: float, y: float, z: float, w: float, *, source=None) -> float:
    """Yaw of a rotation about z given as a quaternion (normalised here).

    Raises
    ------
    InputError
        Zero quaternion, or one that tilts the map (roll or pitch above 1e-6 rad): a map
        must lie in the x-y plane.
    """
    q = np.array([x, y, z, w], dtype=np.float64)
    n = float(np.linalg.norm(q))
    if not (math.isfinite(n) and n > 0):
        raise InputError(f"origin orientation {tuple(q)} is no rotation", source=source)
    x, y, z, w = q / n
    tilt = 2.0 * math.asin(min(1.0, math.hypot(x, y)))
    if tilt > 1e-6:
        raise InputError(
            f"origin orientation tilts the map by {tilt:.3g} rad out of the x-y plane; only a "
            "rotation about z (yaw) is supported",
            source=source,
            field="info.origin.orientation",
        )
    return float(wrap(2.0 * math.atan2(z, w)))


def occupancy_to_grid(
    data,
    width: int,
    height: int,
    *,
    free_thresh: float = MAPSERVER_DEFAULTS["free_thresh"],
    source=None,
):
    """Our ``(H, W) uint8`` grid (1 = obstacle, row 0 at the top) of OccupancyGrid data.

    Parameters
    ----------
    data : (H * W,) array_like of int
        Row-major, row 0 at the origin (the bottom of our grid); -1 unknown, 0..100 per cent.
    width, height : int
    free_thresh : float
        A cell is free when ``value / 100 < free_thresh``; unknown and everything else is
        an obstacle.

    Raises
    ------
    InputError
        ``data`` does not hold ``width * height`` values, or a value outside -1..100.
    """
    a = np.asarray(data).astype(np.int16, copy=False).ravel()
    if width < 1 or height < 1 or a.size != width * height:
        raise InputError(
            f"data holds {a.size} values, but the map is {width} x {height}",
            source=source,
            field="data",
        )
    bad = (a < -1) | (a > 100)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(
            f"occupancy {int(a[i])} at index {i} is outside -1 (unknown) .. 100",
            source=source,
            field="data",
        )
    free = (a >= 0) & (a < 100.0 * free_thresh)
    return np.ascontiguousarray(np.flipud((~free).reshape(height, width)).astype(np.uint8))


def grid_to_occupancy(grid) -> np.ndarray:
    """``(H * W,) int8`` OccupancyGrid data of our grid: 100 for an obstacle, 0 for free,
    row 0 at the origin (our bottom row)."""
    g = check_grid(grid)
    return np.ascontiguousarray(np.flipud(g).astype(np.int8) * np.int8(100)).ravel()
