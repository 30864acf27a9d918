"""Scenarios: a map, a start and a goal, the robot's start state and its limits (paper section 2).

A scenario file is a ROS ``map_server`` YAML file (``image``, ``resolution``, ``origin``,
``negate``, ``occupied_thresh``, ``free_thresh``, ``mode``) with these keys added::

    name: env1
    description: what the map recreates, and from which part of the paper
    start: [10, 10]            # (x, y) = (column, row), cells, origin top-left
    goal: [490, 490]
    start_heading_deg: 60      # paper convention: heading a points along (sin a, cos a)
    start_speed: 4             # cells per step
    robot: {length: 10, width: 10, max_speed: 10, max_acceleration: 3,
            max_rotation_deg: 60, turn_at_max_speed: 0.5, min_speed: 3, goal_radius: 20}

(the last three robot keys are optional; ``turn_in_place`` and ``period``, seconds a step,
may be added). Optional keys besides::

    frame: map                 # start, goal and headings in metres and map-frame yaw
                               # (REP 103); default image: cells and the paper's heading
    goal_heading_deg: 90       # the heading wanted at the goal (default: any)
    goal_heading_tolerance_deg: 14.3239   # default 0.25 rad, nav2's yaw_goal_tolerance
    clearance: 0.05m           # safety margin: 0.05m, 3cells, or a bare number (metres
                               # with an SI robot or frame: map, else cells)
    robot: {units: si, length: 0.138, width: 0.178, max_speed: 0.22,
            max_acceleration: 1.0, max_rotation_rate: 2.84}   # SI keys: fuzzygk.units

Without ``start_speed`` and ``start_heading_deg`` the robot starts at rest facing the goal,
on every kind of map. :func:`load_scenario` also takes a plain map file (image, ``.npy``,
MovingAI ``.map``) when the start and goal are given as arguments (such a map has no map
frame: no ``frame: map``, no SI robot). Every scenario is checked by
:func:`validate_scenario`: the start and goal must lie on the map with room for the
robot's footprint, the start speed within the robot's limits, the goal heading, its
tolerance and the clearance finite and in range.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .angles import bearing
from .checks import (
    MAX_TEXT_BYTES,
    check_grid,
    check_number,
    nearest_cell,
    read_input_text,
    short_repr,
)
from .clearance import clearance_map
from .errors import InputError, ScenarioError
from .frames import MapFrame, cells_to_metres, metres_to_cells, yaw_to_heading, yaw_to_heading_deg
from .maps import (
    MAPSERVER_KEYS,
    MAX_CELLS,
    YAML_SUFFIXES,
    GridMap,
    check_file,
    load_map,
    make_gridmap,
    mapserver_map,
    parse_yaml_mapping,
)
from .robot import SMALLEST as ROBOT_SMALLEST
from .robot import Robot

#: Keys a scenario file may hold besides the map_server ones.
SCENARIO_KEYS = (
    "name",
    "description",
    "start",
    "goal",
    "start_heading_deg",
    "start_speed",
    "robot",
    "frame",
    "goal_heading_deg",
    "goal_heading_tolerance_deg",
    "clearance",
)

#: Robot keys in a scenario file (angles in degrees) and the Robot fields they fill.
ROBOT_KEYS = {
    "length": "length",
    "width": "width",
    "max_speed": "max_speed",
    "max_acceleration": "max_acceleration",
    "max_rotation_deg": "max_rotation",
    "turn_at_max_speed": "turn_at_max_speed",
    "min_speed": "min_speed",
    "goal_radius": "goal_radius",
    "turn_in_place": "turn_in_place",
    "period": "period",
}
#: Robot keys whose values are true/false rather than numbers.
_ROBOT_FLAGS = ("turn_in_place",)


#: nav2's ``yaw_goal_tolerance`` default, radians: the goal heading tolerance by default.
GOAL_HEADING_TOLERANCE = 0.25
#: The frames start and goal may be given in (see :func:`load_scenario`).
FRAMES = ("image", "map")


@dataclass(frozen=True)
class Scenario:
    """A planning problem: map, start state, goal and robot.

    Attributes
    ----------
    name, description : str
    map : GridMap
    start, goal : (float, float)
        (x, y) in cells.
    start_heading : float
        Radians, paper convention (heading ``a`` points along ``(sin a, cos a)``).
    start_speed : float
        Cells per step.
    robot : Robot
    source : str or None
        The scenario file (or the plain map file), when there is one.
    text : str or None
        The scenario file's text, for attaching to a recording.
    goal_heading : float or None
        Radians, paper convention: the heading wanted at the goal; None, any heading.
    goal_heading_tolerance : float
        Radians in (0, pi]: how far the heading at the goal may be from ``goal_heading``
        (default 0.25, nav2's ``yaw_goal_tolerance``).
    clearance : float
        Cells >= 0: the safety margin the planner keeps between the footprint and the
        obstacles.
    units : str
        ``"si"`` when the robot or the start and goal came in metres (the outputs then
        carry metres and seconds too), else ``"cells"``.
    map_frame : MapFrame or None
        Where the grid lies in the ROS ``map`` frame (:mod:`fuzzygk.frames`), for a map
        with one (a map_server YAML, a rosbag2 map); None for a plain image, ``.npy`` or
        MovingAI map.
    """

    name: str
    map: GridMap
    start: tuple[float, float]
    goal: tuple[float, float]
    start_heading: float
    start_speed: float
    robot: Robot
    source: str | None = None
    text: str | None = None
    description: str = ""
    goal_heading: float | None = None
    goal_heading_tolerance: float = GOAL_HEADING_TOLERANCE
    clearance: float = 0.0
    units: str = "cells"
    map_frame: MapFrame | None = None


# -- building scenarios ------------------------------------------------------------------------
def load_scenario(
    path: str | os.PathLike,
    *,
    start: Sequence[float] | None = None,
    goal: Sequence[float] | None = None,
    robot_overrides: Mapping[str, Any] | None = None,
    max_cells: int = MAX_CELLS,
    robot: str | Mapping[str, Any] | None = None,
    frame: str = "image",
    start_heading_deg: float | None = None,
    start_speed: float | None = None,
    goal_heading_deg: float | None = None,
    goal_heading_tolerance_deg: float | None = None,
    clearance: float | str | None = None,
) -> Scenario:
    """Read a scenario file (or a plain map file plus ``start`` and ``goal``) and validate it.

    Parameters
    ----------
    path : str or path-like
        A ``.yaml``/``.yml`` scenario file, or any map :func:`fuzzygk.maps.load_map` reads.
    start, goal : (x, y), optional
        Override the file's start and goal, in ``frame``; required for a plain map file.
    robot_overrides : mapping, optional
        Robot keys as in the file's ``robot`` section, in cells and steps
        (``max_rotation_deg`` in degrees, or ``max_rotation`` in radians); ``None`` values
        are ignored. Applied over ``robot``.
    max_cells : int
        The largest map read (see :func:`fuzzygk.maps.load_map`).
    robot : str or mapping, optional
        Replaces the file's ``robot`` section: a preset name or a robot YAML file
        (:func:`fuzzygk.units.robot_spec`), or a mapping like the section (``units: si``
        for SI keys, :mod:`fuzzygk.units`).
    frame : "image" or "map"
        Of the arguments ``start``, ``goal`` and the headings: ``image``, cells (x column,
        y row from the top-left) and the paper's heading; ``map``, metres in the ROS map
        frame and the yaw (REP 103, counter-clockwise from +x). The file's own values are
        in the file's ``frame`` key (default ``image``).
    start_heading_deg, start_speed, goal_heading_deg, goal_heading_tolerance_deg, clearance
        Override the file's keys of those names (speed in cells per step; ``clearance`` as
        :func:`parse_clearance` reads it).

    Returns
    -------
    Scenario
        Defaults, for every kind of map: at rest (speed 0), heading straight at the goal,
        no goal heading, no clearance. A plain map file gets the default
        :class:`~fuzzygk.robot.Robot`.

    Raises
    ------
    InputError
        Unreadable file, unknown key, wrong type (the message names the key).
    MapError
        The map cannot be read.
    ScenarioError
        The start or goal does not fit the robot, or the start speed is out of range.
    """
    path = Path(path)
    source = str(path)
    given = {
        "start": start,
        "goal": goal,
        "start_heading_deg": start_heading_deg,
        "start_speed": start_speed,
        "goal_heading_deg": goal_heading_deg,
        "goal_heading_tolerance_deg": goal_heading_tolerance_deg,
        "clearance": clearance,
    }
    if path.suffix.lower() not in YAML_SUFFIXES:
        return _plain_map_scenario(path, given, frame, robot, robot_overrides, max_cells)
    text = read_input_text(path, source, max_bytes=MAX_TEXT_BYTES, what="scenario file")
    doc = _scenario_doc(text, source)
    gmap = mapserver_map(doc, path, source, max_cells=max_cells)
    name, description = (
        _string(doc.get(key, default), key, source)
        for key, default in (("name", path.stem), ("description", ""))
    )
    map_frame = MapFrame(gmap.resolution, (*gmap.origin, gmap.yaw), gmap.height)
    file_frame = _frame(doc.get("frame", "image"), "frame", source)
    block, block_source = _robot_block(robot, doc.get("robot", {}), source)
    for key in ("start", "goal"):
        if given[key] is None and key not in doc:
            raise InputError(
                f"no '{key}' given (in the file or as an argument)", source=source, field=key
            )
    values = {}
    for key, value in given.items():
        if value is not None:
            values[key] = (value, frame, "command line" if key != "clearance" else source)
        elif key in doc:
            values[key] = (doc[key], file_frame, source)
    s = _assemble(
        gmap,
        map_frame,
        values,
        block=block,
        block_source=block_source,
        overrides=robot_overrides,
        source=source,
        name=name,
        description=description,
        text=text,
    )
    return _validated(s)


def _validated(s: Scenario) -> Scenario:
    """``s`` once :func:`validate_scenario` passes it."""
    validate_scenario(s)
    return s


def _scenario_doc(text: str, source: str) -> dict[str, Any]:
    """The mapping of a scenario file's ``text``, every key known."""
    doc = parse_yaml_mapping(text, source, error=InputError)
    allowed = SCENARIO_KEYS + MAPSERVER_KEYS
    for key in doc:
        if key not in allowed:
            raise InputError(
                f"unknown key '{key}'{_did_you_mean(key, allowed)}; allowed keys: "
                f"{', '.join(allowed)}",
                source=source,
                field=str(key),
            )
    return doc


def make_scenario(
    grid: np.ndarray | GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    robot: Robot | None = None,
    start_heading: float = 0.0,
    start_speed: float | None = None,
    name: str = "custom",
    description: str = "",
    *,
    goal_heading: float | None = None,
    goal_heading_tolerance: float = GOAL_HEADING_TOLERANCE,
    clearance: float = 0.0,
) -> Scenario:
    """Build and validate a scenario in code (cells, steps, radians).

    Parameters
    ----------
    grid : (H, W) ndarray or GridMap
        Occupancy grid, 1 = obstacle.
    start, goal : (x, y)
    robot : Robot, optional
        Default: ``Robot()``.
    start_heading : float
        Radians, paper convention.
    start_speed : float, optional
        Default: ``robot.cruise_floor`` (the file and command-line default is 0, at rest).
    goal_heading : float, optional
        Radians, paper convention; None: any heading at the goal.
    goal_heading_tolerance : float
        Radians in (0, pi].
    clearance : float
        Cells >= 0.
    """
    gmap = grid if isinstance(grid, GridMap) else make_gridmap(np.asarray(grid), name=name)
    robot = Robot() if robot is None else robot
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a Robot, got {type(robot).__name__}", field="robot")
    heading = check_number(start_heading, "start_heading")
    speed = robot.cruise_floor if start_speed is None else check_number(start_speed, "start_speed")
    return _validated(
        Scenario(
            name=str(name),
            map=gmap,
            start=_point(start, "start", None),
            goal=_point(goal, "goal", None),
            start_heading=heading,
            start_speed=speed,
            robot=robot,
            description=str(description),
            goal_heading=None
            if goal_heading is None
            else check_number(goal_heading, "goal_heading"),
            goal_heading_tolerance=_tolerance(
                goal_heading_tolerance, "goal_heading_tolerance", None, degrees=False
            ),
            clearance=parse_clearance(clearance, gmap, None),
        )
    )


def validate_scenario(s: Scenario) -> None:
    """Check that the robot can stand at the start and the goal, and the start speed.

    The disc of radius ``robot.half_diagonal`` (which holds the footprint in every
    orientation) around the start and around the goal must be clear of obstacles and lie
    on the map. The clearance of a point is taken as :func:`fuzzygk.clearance.clearance_map`
    at its nearest cell minus the distance from the point to that cell's centre (a lower
    bound on the distance to the nearest obstacle square).

    Raises
    ------
    ScenarioError
        Naming the scenario's file and the field (``start``, ``goal``, ``start_speed``,
        ``start_heading``) with the numbers that are wrong.
    """
    gmap, robot = s.map, s.robot
    clear = gmap.clearance  # computed once per map (GridMap.clearance)
    need = robot.half_diagonal
    for field, point in (("start", s.start), ("goal", s.goal)):
        x, y = point
        shown = f"{field} ({_fmt(x)}, {_fmt(y)})"
        if not (math.isfinite(x) and math.isfinite(y)) or not gmap.in_bounds(x, y):
            raise ScenarioError(
                f"{shown} lies outside the {gmap.width} x {gmap.height} map "
                f"(x in [0, {gmap.width - 1}], y in [0, {gmap.height - 1}])",
                source=s.source,
                field=field,
            )
        cx, cy = nearest_cell(x, y, gmap.shape)
        if gmap.grid[cy, cx]:
            raise ScenarioError(
                f"{shown} is inside an obstacle (cell ({cx}, {cy}))", source=s.source, field=field
            )
        c = float(clear[cy, cx]) - math.hypot(x - cx, y - cy)
        if c < need:
            raise ScenarioError(
                f"{shown} is {max(c, 0.0):.1f} cells from an obstacle; the robot needs "
                f"{need:.2f} (half its diagonal, {robot.length:g} x {robot.width:g} robot)",
                source=s.source,
                field=field,
            )
    if not math.isfinite(s.start_heading):
        raise ScenarioError(
            f"start_heading = {short_repr(s.start_heading)} must be finite",
            source=s.source,
            field="start_heading",
        )
    if not (math.isfinite(s.start_speed) and 0.0 <= s.start_speed <= robot.max_speed):
        raise ScenarioError(
            f"start_speed = {_fmt(s.start_speed)} must be in [0, max_speed = "
            f"{_fmt(robot.max_speed)}]",
            source=s.source,
            field="start_speed",
        )
    if s.goal_heading is not None and not _finite(s.goal_heading):
        raise ScenarioError(
            f"goal_heading = {short_repr(s.goal_heading)} must be finite or None",
            source=s.source,
            field="goal_heading",
        )
    tol = s.goal_heading_tolerance
    if not (_finite(tol) and 0.0 < tol <= math.pi):
        raise ScenarioError(
            f"goal_heading_tolerance = {short_repr(tol)} must be in (0, pi] radians",
            source=s.source,
            field="goal_heading_tolerance",
        )
    if not (_finite(s.clearance) and 0.0 <= s.clearance <= max(gmap.shape)):
        raise ScenarioError(
            f"clearance = {short_repr(s.clearance)} must be in [0, {max(gmap.shape)}] cells",
            source=s.source,
            field="clearance",
        )
    if s.clearance > 0.0:
        _check_margin_fits(s)
    if s.units not in ("cells", "si"):
        raise ScenarioError(
            f"units = {short_repr(s.units)} must be cells or si", source=s.source, field="units"
        )


def _finite(v) -> bool:
    return isinstance(v, (int, float, np.floating)) and not isinstance(v, bool) and math.isfinite(v)


def _check_margin_fits(s: Scenario) -> None:
    """A clearance no path can keep: the start or the goal cannot hold the robot grown by
    it on every side (the footprint the planner keeps clear, :func:`fuzzygk.planner.plan`)."""
    gmap, robot, c = s.map, s.robot, float(s.clearance)
    need = 0.5 * math.hypot(robot.length + 2.0 * c, robot.width + 2.0 * c)
    for field, (x, y) in (("start", s.start), ("goal", s.goal)):
        cx, cy = nearest_cell(x, y, gmap.shape)
        room = float(gmap.clearance[cy, cx]) - math.hypot(x - cx, y - cy)
        if room < need:
            raise ScenarioError(
                f"clearance {_fmt(c)} cells cannot be kept by any path: the {field} "
                f"({_fmt(x)}, {_fmt(y)}) is {max(room, 0.0):.1f} cells from an obstacle and "
                f"the robot with that margin needs {need:.2f} (half the diagonal of "
                f"{robot.length + 2 * c:g} x {robot.width + 2 * c:g} cells)",
                source=s.source,
                field="clearance",
            )


def footprint_path_exists(
    grid: np.ndarray | GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    radius: float,
    goal_radius: float,
) -> bool:
    """Whether a disc of ``radius`` can slide from ``start`` into the goal region.

    A breadth-first flood fill (4-connected, :func:`scipy.ndimage.label`) over the cells
    whose clearance (:func:`fuzzygk.clearance.clearance_map`) is at least ``radius``;
    True when the start's nearest cell is such a cell and its component holds a cell
    within ``goal_radius`` of ``goal``.

    Parameters
    ----------
    grid : (H, W) ndarray or GridMap
        Occupancy grid, 1 = obstacle.
    start, goal : (x, y)
    radius, goal_radius : float
        Cells.
    """
    g = check_grid(grid.grid if isinstance(grid, GridMap) else grid)
    sx, sy = _point(start, "start", None)
    gx, gy = _point(goal, "goal", None)
    radius = check_number(radius, "radius")
    goal_radius = check_number(goal_radius, "goal_radius")
    h, w = g.shape
    if not (-0.5 <= sx <= w - 0.5 and -0.5 <= sy <= h - 0.5):
        return False
    fits = clearance_map(g) >= radius
    cx, cy = nearest_cell(sx, sy, (h, w))
    if not fits[cy, cx]:
        return False
    from scipy import ndimage  # imported here: scipy.ndimage costs ~0.5 s to import

    labels, _ = ndimage.label(fits)
    component = labels == labels[cy, cx]
    ys, xs = np.nonzero(component)
    return bool(np.any((xs - gx) ** 2 + (ys - gy) ** 2 <= goal_radius**2))


# -- helpers -------------------------------------------------------------------------------------
def _plain_map_scenario(path, given, frame, robot, robot_overrides, max_cells) -> Scenario:
    source = str(path)
    if path.suffix.lower() == ".mcap" or (path / "metadata.yaml").exists():
        raise InputError(
            "a rosbag2 bag: load_scenario reads scenario YAML and map files; read a bag with "
            "fuzzygk.recorders.ros2_map.bag_scenario(path, start, goal), as fuzzygk plan does",
            source=source,
        )
    check_file(path, source)  # a missing file is that, before the missing start and goal
    for key in ("start", "goal"):
        if given[key] is None:
            raise InputError(
                f"a plain map file needs '{key}' given as an argument (or use a .yaml "
                f"scenario file)",
                source=source,
                field=key,
            )
    gmap = load_map(path, max_cells=max_cells)
    block, block_source = _robot_block(robot, {}, source)
    values = {k: (v, frame, "command line") for k, v in given.items() if v is not None}
    return _validated(
        _assemble(
            gmap,
            None,
            values,
            block=block,
            block_source=block_source,
            overrides=robot_overrides,
            source=source,
            name=gmap.name,
            description=f"{path.name} with start and goal from the command line",
        )
    )


def map_scenario(
    gmap: GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    robot_overrides: Mapping[str, Any] | None = None,
    start_heading: float | None = None,
    start_speed: float | None = None,
    source: str | None = None,
    description: str = "",
    start_heading_deg: float | None = None,
    goal_heading_deg: float | None = None,
    goal_heading_tolerance_deg: float | None = None,
    robot: str | Mapping[str, Any] | None = None,
    map_frame: MapFrame | None = None,
    frame: str = "image",
    goal_heading: float | None = None,
    goal_heading_tolerance: float | None = None,
    clearance: float | str | None = None,
) -> Scenario:
    """A validated scenario on a map read elsewhere (a plain map file, a rosbag2 map).

    Parameters
    ----------
    gmap : GridMap
    start, goal : (x, y)
        In ``frame``: cells (``image``) or map-frame metres (``map``, needs ``map_frame``).
    robot_overrides : mapping, optional
        As for :func:`load_scenario`, over ``robot`` (default: :class:`~fuzzygk.robot.Robot`).
    start_heading : float, optional
        Radians: the paper's heading (``image``) or the map-frame yaw (``map``); default:
        straight at the goal.
    start_speed : float, optional
        Cells per step; default 0 (at rest).
    source : str, optional
        The file the map came from (named in errors).
    robot : str or mapping, optional
        As for :func:`load_scenario` (an SI robot needs ``map_frame``).
    map_frame : MapFrame, optional
        Where ``gmap`` lies in the ROS map frame; None: it has no map frame.
    frame : "image" or "map"
    goal_heading, goal_heading_tolerance : float, optional
        Radians (the goal heading in ``frame`` as ``start_heading``); tolerance default 0.25.
    start_heading_deg, goal_heading_deg, goal_heading_tolerance_deg : float, optional
        The same in degrees, instead (a whole-degree yaw converts exactly, as
        :func:`fuzzygk.frames.yaw_to_heading_deg` says).
    clearance : float or str, optional
        As :func:`parse_clearance` reads it; default 0.
    """
    block, block_source = _robot_block(robot, {}, source)
    given = {
        "start": start,
        "goal": goal,
        "start_heading": start_heading,
        "start_heading_deg": start_heading_deg,
        "start_speed": start_speed,
        "goal_heading": goal_heading,
        "goal_heading_deg": goal_heading_deg,
        "goal_heading_tolerance": goal_heading_tolerance,
        "goal_heading_tolerance_deg": goal_heading_tolerance_deg,
        "clearance": clearance,
    }
    for key in ("start_heading", "goal_heading", "goal_heading_tolerance"):
        if given[key] is not None and given[f"{key}_deg"] is not None:
            raise InputError(f"give {key} or {key}_deg, not both", source=source, field=key)
    values = {k: (v, frame, source) for k, v in given.items() if v is not None}
    return _validated(
        _assemble(
            gmap,
            map_frame,
            values,
            block=block,
            block_source=block_source,
            overrides=robot_overrides,
            source=source,
            name=gmap.name,
            description=description,
        )
    )


def _assemble(
    gmap: GridMap,
    map_frame: MapFrame | None,
    values: Mapping[str, tuple[Any, str, str | None]],
    *,
    block: Mapping[str, Any],
    block_source: str | None,
    overrides: Mapping[str, Any] | None,
    source: str | None,
    name: str,
    description: str,
    text: str | None = None,
) -> Scenario:
    """The Scenario of ``values``: key -> (value, its frame, where it came from); headings
    as ``*_deg`` keys in degrees or as plain keys in radians."""
    for _, fr, where in values.values():
        _frame(fr, "frame", where)
    robot, si_robot = _robot(block, overrides, block_source, map_frame)
    points = {}
    for key in ("start", "goal"):
        value, fr, where = values[key]
        points[key] = _to_cells(_point(value, key, where), key, fr, gmap, map_frame, where)
    headings: dict[str, float | None] = {}
    for key in ("start_heading", "goal_heading"):
        headings[key] = _heading(values, key, map_frame)
    if headings["start_heading"] is None:  # straight at the goal
        (sx, sy), (gx, gy) = points["start"], points["goal"]
        headings["start_heading"] = bearing(sx, sy, gx, gy)
    speed = 0.0
    if "start_speed" in values:
        value, _, where = values["start_speed"]
        speed = check_number(value, "start_speed", where)
    tolerance = GOAL_HEADING_TOLERANCE
    if "goal_heading_tolerance_deg" in values:
        value, _, where = values["goal_heading_tolerance_deg"]
        tolerance = _tolerance(value, "goal_heading_tolerance_deg", where, degrees=True)
    elif "goal_heading_tolerance" in values:
        value, _, where = values["goal_heading_tolerance"]
        tolerance = _tolerance(value, "goal_heading_tolerance", where, degrees=False)
    in_map = any(values[k][1] == "map" for k in _POSE_KEYS if k in values)
    clearance = 0.0
    if "clearance" in values:
        value, fr, where = values["clearance"]
        metres = si_robot or fr == "map"
        clearance = parse_clearance(value, gmap, map_frame, metres=metres, source=where)
    return Scenario(
        name=str(name),
        map=gmap,
        start=points["start"],
        goal=points["goal"],
        start_heading=headings["start_heading"],
        start_speed=speed,
        robot=robot,
        source=source,
        text=text,
        description=str(description),
        goal_heading=headings["goal_heading"],
        goal_heading_tolerance=tolerance,
        clearance=clearance,
        units="si" if (si_robot or in_map) else "cells",
        map_frame=map_frame,
    )


#: The values whose frame decides the outputs' units (see :func:`_assemble`).
_POSE_KEYS = (
    "start",
    "goal",
    "start_heading",
    "start_heading_deg",
    "goal_heading",
    "goal_heading_deg",
)


def _frame(value: Any, field: str, source: str | None) -> str:
    if value not in FRAMES:
        raise InputError(
            f"{field} = {short_repr(value)} must be image (cells, the paper's) or map "
            "(metres in the ROS map frame)",
            source=source,
            field=field,
        )
    return value


def _robot_block(robot, file_block, source) -> tuple[Mapping[str, Any], str | None]:
    """(the robot section in use, the file it came from): ``robot`` (a preset name, a
    robot YAML file or a mapping) when given, else the scenario file's section."""
    if robot is None:
        return file_block, source
    if isinstance(robot, str):
        from .units import robot_spec

        return robot_spec(robot)
    return robot, source


def _heading(values, key: str, map_frame: MapFrame | None) -> float | None:
    """The paper heading (radians) of ``key`` in ``values`` (``key_deg`` in degrees, or
    ``key`` in radians), from the map-frame yaw when its frame is ``map``."""
    if f"{key}_deg" in values:
        value, fr, where = values[f"{key}_deg"]
        deg = check_number(value, f"{key}_deg", where)
        if fr == "map":
            _need_frame(map_frame, f"{key}_deg", where)
            deg = yaw_to_heading_deg(map_frame, deg)
        return math.radians(deg)
    if key in values:
        value, fr, where = values[key]
        rad = check_number(value, key, where)
        if fr == "map":
            _need_frame(map_frame, key, where)
            rad = yaw_to_heading(map_frame, rad)
        return rad
    return None


def _need_frame(map_frame: MapFrame | None, field: str, source: str | None) -> None:
    if map_frame is None:
        raise InputError(
            f"{field} is given in the map frame (metres, yaw), but this map has no map frame "
            "(no resolution and origin: a plain image, .npy or MovingAI map): give cells and "
            "the paper's heading (--frame image), or a map_server YAML",
            source=source,
            field=field,
        )


def _to_cells(point, key, fr, gmap: GridMap, map_frame, source) -> tuple[float, float]:
    """``point`` in ``fr`` as cells, refused with a hint when it lies off the map but would
    lie on it in the other frame."""
    x, y = point
    shown = f"{key} ({_fmt(x)}, {_fmt(y)})"
    if fr == "map":
        _need_frame(map_frame, key, source)
        cx, cy = (float(v) for v in metres_to_cells(map_frame, [x, y]))
        if gmap.in_bounds(cx, cy):
            return (cx, cy)
        hint = (
            "; it looks like cells: give --frame image (frame: image in a scenario file)"
            if gmap.in_bounds(x, y)
            else ""
        )
        raise ScenarioError(
            f"{shown} m in the map frame lies outside the map ({_extent(gmap, map_frame)}){hint}",
            source=source,
            field=key,
        )
    if gmap.in_bounds(x, y):
        return (x, y)
    hint = ""
    if map_frame is not None:
        cx, cy = (float(v) for v in metres_to_cells(map_frame, [x, y]))
        if gmap.in_bounds(cx, cy):
            hint = (
                "; it looks like metres in the map frame: give --frame map (frame: map in a "
                "scenario file)"
            )
    elif x < -0.5 or y < -0.5:
        hint = "; cells count from 0 at the top-left corner"
    raise ScenarioError(
        f"{shown} lies outside the {gmap.width} x {gmap.height} map (cells: x in "
        f"[0, {gmap.width - 1}], y in [0, {gmap.height - 1}]){hint}",
        source=source,
        field=key,
    )


def _extent(gmap: GridMap, map_frame: MapFrame) -> str:
    """The map's extent in the map frame, for a message."""
    w, h = gmap.width - 0.5, gmap.height - 0.5
    c = cells_to_metres(map_frame, [[-0.5, -0.5], [w, -0.5], [-0.5, h], [w, h]])
    return (
        f"x in [{c[:, 0].min():.3f}, {c[:, 0].max():.3f}] m, y in "
        f"[{c[:, 1].min():.3f}, {c[:, 1].max():.3f}] m"
    )


def _tolerance(value, field: str, source, *, degrees: bool) -> float:
    """A goal heading tolerance: radians in (0, pi], given in degrees (0, 180] or radians."""
    v = check_number(value, field, source)
    top = 180.0 if degrees else math.pi
    if not 0.0 < v <= top:
        raise InputError(
            f"{field} = {_fmt(v)} must be in (0, {'180] degrees' if degrees else 'pi] radians'}",
            source=source,
            field=field,
        )
    return math.radians(v) if degrees else v


_UNIT_SUFFIXES = (("cells", False), ("cell", False), ("m", True))


def parse_clearance(
    value: Any,
    gmap: GridMap,
    map_frame: MapFrame | None,
    *,
    metres: bool = False,
    source: str | None = None,
    field: str = "clearance",
) -> float:
    """A clearance in cells: the safety margin the planner keeps off the obstacles.

    ``value`` is a number, or a string with a unit: ``"0.05m"``, ``"0.05 m"``, ``"3cells"``,
    ``"3 cells"``. A bare number is metres when ``metres`` (an SI robot, or the start and
    goal in the map frame), else cells. Metres need ``map_frame`` (the resolution).

    Raises
    ------
    InputError
        Naming ``field``: not a number, not finite, negative, metres on a map with no
        resolution, or more than the map's larger side (no point of the map keeps it).
    """
    shown = short_repr(value)
    if isinstance(value, str):
        text = value.strip().lower()
        for suffix, is_metres in _UNIT_SUFFIXES:
            if text.endswith(suffix):
                text, metres = text[: -len(suffix)].strip(), is_metres
                break
        try:
            number = float(text)
        except ValueError:
            raise InputError(
                f"{field} = {shown} must be a number, optionally with a unit: 0.05m, 3cells",
                source=source,
                field=field,
            ) from None
    else:
        number = check_number(value, field, source)
    if not (math.isfinite(number) and number >= 0):
        raise InputError(
            f"{field} = {shown} must be a finite number >= 0", source=source, field=field
        )
    if metres:
        if map_frame is None:
            raise InputError(
                f"{field} = {shown} is in metres, but this map has no resolution (a plain "
                "image, .npy or MovingAI map): give it in cells (3cells)",
                source=source,
                field=field,
            )
        number = number / map_frame.resolution
    largest = max(gmap.width, gmap.height)
    if number > largest:
        raise InputError(
            f"{field} = {shown} is {number:g} cells, more than the {gmap.width} x "
            f"{gmap.height} map holds",
            source=source,
            field=field,
        )
    return float(number)


def _robot(
    doc: Mapping[str, Any],
    overrides: Mapping[str, Any] | None,
    source: str | None,
    map_frame: MapFrame | None = None,
) -> tuple[Robot, bool]:
    """(the Robot of a scenario's ``robot`` section with the overrides applied, whether
    the section is in SI units)."""
    if not isinstance(doc, Mapping):
        raise InputError(
            f"robot must be a mapping of robot keys, got {short_repr(doc)}",
            source=source,
            field="robot",
        )
    units = doc.get("units", "cells")
    if units not in ("si", "cells"):
        raise InputError(
            f"robot units = {short_repr(units)} must be si (metres, seconds) or cells",
            source=source,
            field="robot.units",
        )
    body = {k: v for k, v in doc.items() if k != "units"}
    if units == "si":
        if map_frame is None:
            raise InputError(
                "an SI robot (units: si) needs the map's resolution: plan on a map_server "
                "YAML or a rosbag2 map, or give the robot in cells",
                source=source,
                field="robot.units",
            )
        from .units import si_robot_fields

        fields = si_robot_fields(body, map_frame.resolution, source=source, prefix="robot.")
    else:
        for key in body:
            if key not in ROBOT_KEYS:
                raise InputError(
                    f"unknown robot key '{key}'{_did_you_mean(key, ROBOT_KEYS)}; allowed: "
                    f"units, {', '.join(ROBOT_KEYS)}",
                    source=source,
                    field=f"robot.{key}",
                )
        fields = _cell_fields(body, source, from_flags=False)
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    for key in given:
        if key not in ROBOT_KEYS and key != "max_rotation":
            raise InputError(
                f"unknown robot override '{key}'{_did_you_mean(key, ROBOT_KEYS)}; allowed: "
                f"{', '.join(ROBOT_KEYS)}, max_rotation",
                field=f"robot.{key}",
            )
    fields.update(_cell_fields(given, source, from_flags=True))
    try:
        return Robot(**fields), units == "si"
    except InputError as exc:
        raise InputError(exc.problem, source=source, field=f"robot.{exc.field}") from exc


def _cell_fields(keys: Mapping[str, Any], source, *, from_flags: bool) -> dict[str, Any]:
    """Robot fields of robot keys in cells and steps (``max_rotation_deg`` in degrees,
    ``max_rotation`` in radians)."""
    fields: dict[str, Any] = {}
    for key, value in keys.items():
        if key in _ROBOT_FLAGS:
            if not isinstance(value, bool):
                raise InputError(
                    f"robot.{key} = {short_repr(value)} must be true or false",
                    source=source,
                    field=f"robot.{key}",
                )
            fields[key] = value
            continue
        number = check_number(value, f"robot.{key}", source)
        if key == "max_rotation_deg":
            _check_degrees(number, from_flags, source)
            number = math.radians(number)
        fields[ROBOT_KEYS.get(key, key)] = number
    return fields


def _check_degrees(deg: float, from_flag: bool, source: str) -> None:
    """``max_rotation_deg`` in (0, 180] and not under Robot's smallest max_rotation, refused
    in the user's unit (degrees), naming the flag when it came from ``--max-rotation``."""
    if not 0.0 < deg <= 180.0 or deg < _SMALLEST_DEG:
        bounds = "(0, 180]" if not 0.0 < deg <= 180.0 else f"[{_SMALLEST_DEG:.3g}, 180]"
        raise InputError(
            f"max rotation {deg:g} degrees must be in {bounds} degrees per step",
            source="command line" if from_flag else source,
            field="--max-rotation" if from_flag else "robot.max_rotation_deg",
        )


#: The smallest max_rotation_deg: Robot's smallest max_rotation, in degrees.
_SMALLEST_DEG = math.degrees(ROBOT_SMALLEST)


def _did_you_mean(key: Any, allowed) -> str:
    close = difflib.get_close_matches(str(key), list(allowed), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _string(value: Any, name: str, source: str | None) -> str:
    if not isinstance(value, str):
        raise InputError(
            f"{name} must be a string, got {short_repr(value)}", source=source, field=name
        )
    return value


def _point(value: Any, name: str, source: str | None) -> tuple[float, float]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (Sequence, np.ndarray)):
        raise InputError(
            f"{name} must be [x, y], got {short_repr(value)}", source=source, field=name
        )
    if len(value) != 2:
        raise InputError(
            f"{name} must be [x, y] (2 numbers), got {len(value)} values",
            source=source,
            field=name,
        )
    x = check_number(value[0], name, source)
    y = check_number(value[1], name, source)
    return (x, y)


def _fmt(v: float) -> str:
    """``v`` for a message: a whole number as one (``10``), else ``%g`` (``1e+300``)."""
    if math.isfinite(v) and v == round(v) and abs(v) < 1e15:
        return str(int(v))
    return f"{v:g}"
