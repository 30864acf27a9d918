"""Builders of Foxglove well-known messages (as JSON-ready dicts) from stage records.

Frames: every message is in frame ``"map"`` whose axes are the planner's own: x = column,
y = row, in cells, y pointing *down* the image (so every coordinate in the log equals the
one in the records). One ``foxglove.FrameTransform`` on ``/tf`` (:func:`frame_transform`)
places ``map`` in a y-up frame ``"world"``: a half turn about x, so that world = (x, -y).
A 3-D panel that displays ``world`` shows the map as the PNG shows it (row 0 at the top),
as the Rerun view does. Cells are unit squares centred on integer coordinates, so the
grid's corner sits at (-0.5, -0.5).

Headings: the paper's heading ``a`` points along ``(sin a, cos a)``; in the map frame that
is a rotation about z by ``yaw = pi/2 - a`` (see :func:`yaw_quaternion`).
"""

from __future__ import annotations

import base64
import math

import numpy as np

from fuzzygk.errors import InputError

FRAME = "map"
#: The y-up frame the map is shown in (:func:`frame_transform`).
WORLD = "world"
_ZERO_DURATION = {"sec": 0, "nsec": 0}
_IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}
#: A colour: red, green, blue, alpha in [0, 1].
RGBA = tuple[float, float, float, float]


def stamp(ns: int) -> dict:
    """A Foxglove time ``{"sec", "nsec"}`` from integer nanoseconds."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def yaw_quaternion(angle: float) -> dict:
    """Quaternion of the paper heading ``angle`` (yaw = pi/2 - angle about z)."""
    if not math.isfinite(angle):
        return dict(_IDENTITY)
    half = 0.5 * (0.5 * math.pi - angle)
    return {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}


def _pose(x: float, y: float, orientation: dict | None = None) -> dict:
    return {
        "position": {"x": _f(x), "y": _f(y), "z": 0.0},
        "orientation": orientation or _IDENTITY,
    }


def _f(v: float) -> float:
    v = float(v)
    return v if math.isfinite(v) else 0.0


def _finite_xy(pts) -> list[list[float]]:
    """(N, 2) points as lists, non-finite values replaced by 0 (vectorised: a graph has
    tens of thousands of edge end points)."""
    p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    return np.where(np.isfinite(p), p, 0.0).tolist()


def _color(rgba: RGBA) -> dict:
    r, g, b, a = rgba
    return {"r": r, "g": g, "b": b, "a": a}


def _entity(entity_id: str, ns: int, **primitives) -> dict:
    ent = {
        "timestamp": stamp(ns),
        "frame_id": FRAME,
        "id": entity_id,
        "lifetime": _ZERO_DURATION,
        "frame_locked": False,
        "metadata": [],
        "arrows": [],
        "cubes": [],
        "spheres": [],
        "cylinders": [],
        "lines": [],
        "triangles": [],
        "texts": [],
        "models": [],
    }
    ent.update(primitives)
    return ent


def scene(*entities: dict) -> dict:
    """A foxglove.SceneUpdate adding or replacing ``entities``."""
    return {"deletions": [], "entities": list(entities)}


def grid(grid: np.ndarray, ns: int) -> dict:
    """foxglove.Grid of an (H, W) uint8 occupancy grid, one uint8 field ``occupancy``."""
    g = np.ascontiguousarray(grid, dtype=np.uint8)
    h, w = g.shape
    return {
        "timestamp": stamp(ns),
        "frame_id": FRAME,
        "pose": _pose(-0.5, -0.5),
        "column_count": int(w),
        "cell_size": {"x": 1.0, "y": 1.0},
        "row_stride": int(w),
        "cell_stride": 1,
        "fields": [{"name": "occupancy", "offset": 0, "type": 1}],
        "data": base64.b64encode(g.tobytes()).decode("ascii"),
    }


def grid_cells(msg: dict, source: str | None = None) -> np.ndarray:
    """The (H, W) uint8 grid of a foxglove.Grid message written by :func:`grid`.

    Raises
    ------
    InputError
        When the data is not a whole number of ``column_count``-cell rows.
    """
    w = int(msg["column_count"])
    data = np.frombuffer(base64.b64decode(msg["data"]), dtype=np.uint8)
    if w <= 0 or data.size % w:
        raise InputError(
            f"map data of {data.size} bytes is not a whole number of {w}-cell rows",
            source=source,
            field="/map",
        )
    return data.reshape(-1, w).copy()


def points(entity_id: str, pts, ns: int, rgba: RGBA, size=0.6, cubes=False) -> dict:
    """One entity of spheres (or unit cubes, ``cubes=True``) at the points ``pts``.

    Parameters
    ----------
    entity_id : str
    pts : (N, 2) array_like of (x, y)
        Non-finite coordinates are drawn at 0.
    ns : int
        The entity's timestamp, nanoseconds.
    rgba : RGBA
    size : float
        Edge length (diameter) of each primitive, cells.
    """
    col = _color(rgba)
    dims = {"x": size, "y": size, "z": size}
    prims = [
        {
            "pose": {"position": {"x": x, "y": y, "z": 0.0}, "orientation": _IDENTITY},
            "size": dims,
            "color": col,
        }
        for x, y in _finite_xy(pts)
    ]
    return _entity(entity_id, ns, **{"cubes" if cubes else "spheres": prims})


def lines(entity_id: str, pts, ns: int, rgba: RGBA, *, line_type=0, thickness=0.2, indices=None):
    """One entity with one LinePrimitive through the points ``pts``.

    Parameters
    ----------
    entity_id : str
    pts : (N, 2) array_like of (x, y)
    ns : int
        The entity's timestamp, nanoseconds.
    rgba : RGBA
    line_type : {0, 1, 2}
        LINE_STRIP, LINE_LOOP or LINE_LIST.
    thickness : float
        Cells.
    indices : (K,) array_like of int, optional
        Draw ``pts[indices]`` without repeating coordinates: each point as often as it is
        listed (a graph's edges as a LINE_LIST over its nodes).
    """
    prim = {
        "type": line_type,
        "pose": _pose(0.0, 0.0),
        "thickness": thickness,
        "scale_invariant": False,
        "points": [{"x": x, "y": y, "z": 0.0} for x, y in _finite_xy(pts)],
        "color": _color(rgba),
        "colors": [],
        "indices": [] if indices is None else np.asarray(indices, dtype=np.int64).tolist(),
    }
    return _entity(entity_id, ns, lines=[prim])


def robot(
    x: float, y: float, angle: float, length: float, width: float, ns: int, step: int
) -> dict:
    """The robot's footprint (a cube ``length`` along the heading) and a heading arrow."""
    q = yaw_quaternion(angle)
    cube = {
        "pose": _pose(x, y, q),
        "size": {"x": float(length), "y": float(width), "z": 0.2},
        "color": _color((0.1, 0.45, 0.9, 0.5)),
    }
    arrow = {
        "pose": _pose(x, y, q),
        "shaft_length": 0.5 * float(length),
        "shaft_diameter": 0.15,
        "head_length": 0.3 * float(length),
        "head_diameter": 0.5,
        "color": _color((0.95, 0.3, 0.1, 1.0)),
    }
    ent = _entity("robot", ns, cubes=[cube], arrows=[arrow])
    ent["metadata"] = [{"key": "step", "value": str(int(step))}]
    return scene(ent)


def pose(x: float, y: float, angle: float, ns: int) -> dict:
    """foxglove.PoseInFrame of the robot."""
    return {"timestamp": stamp(ns), "frame_id": FRAME, "pose": _pose(x, y, yaw_quaternion(angle))}


def log(ns: int, level: str, message: str, name: str) -> dict:
    """foxglove.Log; ``level`` is "debug", "info", "warning", "error" or "fatal"."""
    return {
        "timestamp": stamp(ns),
        "level": LOG_LEVELS.get(str(level).lower(), 0),
        "message": str(message),
        "name": name,
        "file": "",
        "line": 0,
    }


def frame_transform(ns: int) -> dict:
    """foxglove.FrameTransform placing ``map`` (y down) in ``world`` (y up): a half turn
    about the x axis, quaternion (1, 0, 0, 0), so a map point (x, y) is world (x, -y)."""
    return {
        "timestamp": stamp(ns),
        "parent_frame_id": WORLD,
        "child_frame_id": FRAME,
        "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
        "rotation": {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0},
    }


def text(x: float, y: float, label: str, rgba: RGBA, size: float = 14.0) -> dict:
    """A TextPrimitive at (x, y), facing the camera, ``size`` screen pixels high."""
    return {
        "pose": _pose(x, y),
        "billboard": True,
        "font_size": float(size),
        "scale_invariant": True,
        "color": _color(rgba),
        "text": str(label),
    }


#: Colours of the scene's parts (those of the Rerun recording, as RGBA in [0, 1]).
START = (0.0, 0.59, 0.53, 1.0)
GOAL = (0.58, 0.40, 0.74, 1.0)
PATH = (0.84, 0.15, 0.16, 1.0)
TARGET = (0.89, 0.47, 0.76, 1.0)
NEXT_GUIDE = (0.55, 0.34, 0.29, 1.0)


def start_goal(start, goal, radius: float, ns: int) -> dict:
    """SceneUpdate of the start, the goal and the goal region (a circle of ``radius``)."""
    t = np.linspace(0.0, 2.0 * math.pi, 73)
    ring = np.column_stack([goal[0] + radius * np.cos(t), goal[1] + radius * np.sin(t)])
    size = max(1.0, 0.15 * float(radius))
    s = points("start", [start], ns, START, size)
    s["texts"] = [text(start[0], start[1], "start", START)]
    g = points("goal", [goal], ns, GOAL, size)
    g["texts"] = [text(goal[0], goal[1], "goal", GOAL)]
    region = lines("goal_region", ring if radius > 0 else ring[:0], ns, GOAL, thickness=2.0)
    region["lines"][0]["scale_invariant"] = True
    return scene(s, g, region)


def path(pts, ns: int) -> dict:
    """SceneUpdate replacing ``path``: the path so far as a line, 3 px wide, its points
    rounded to 1/100 cell (a picture: the exact path is on /planner/steps)."""
    p = np.asarray(pts, dtype=np.float64)
    small = np.abs(p) < 1e12  # rounding larger (or non-finite) values gains nothing
    p = np.where(small, np.round(np.where(small, p, 0.0), 2), p)
    ent = lines("path", p, ns, PATH, thickness=3.0)
    ent["lines"][0]["scale_invariant"] = True
    return scene(ent)


def target(x: float, y: float, mode: str, guide_point, guide_index: int, ns: int) -> dict:
    """SceneUpdate of the temporary target (labelled with the mode) and the guide point
    being followed (``guide_point`` (x, y), or None)."""
    t = points("target", [(x, y)], ns, TARGET, 4.0)
    t["texts"] = [text(x, y, f"target ({mode})", TARGET)]
    if guide_point is None:
        out = scene(t)
        out["deletions"] = [{"timestamp": stamp(ns), "type": 0, "id": "next_guide_point"}]
        return out
    gx, gy = guide_point
    g = points("next_guide_point", [(gx, gy)], ns, NEXT_GUIDE, 6.0)
    g["texts"] = [text(gx, gy, f"next guide point {guide_index}", NEXT_GUIDE)]
    return scene(t, g)
