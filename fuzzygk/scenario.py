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

(the last three robot keys are optional). :func:`load_scenario` also takes a plain map
file (image, ``.npy``, MovingAI ``.map``) when the start and goal are given as arguments.
Every scenario is checked by :func:`validate_scenario`: the start and goal must lie on the
map with room for the robot's footprint, and the start speed within the robot's limits.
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
}
#: Robot keys whose values are true/false rather than numbers.
_ROBOT_FLAGS = ("turn_in_place",)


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


# -- building scenarios ------------------------------------------------------------------------
def load_scenario(
    path: str | os.PathLike,
    *,
    start: Sequence[float] | None = None,
    goal: Sequence[float] | None = None,
    robot_overrides: Mapping[str, Any] | None = None,
    max_cells: int = MAX_CELLS,
) -> Scenario:
    """Read a scenario file (or a plain map file plus ``start`` and ``goal``) and validate it.

    Parameters
    ----------
    path : str or path-like
        A ``.yaml``/``.yml`` scenario file, or any map :func:`fuzzygk.maps.load_map` reads.
    start, goal : (x, y), optional
        Override the file's start and goal; required for a plain map file.
    robot_overrides : mapping, optional
        Robot keys as in the file's ``robot`` section (``max_rotation_deg`` in degrees, or
        ``max_rotation`` in radians); ``None`` values are ignored.
    max_cells : int
        The largest map read (see :func:`fuzzygk.maps.load_map`).

    Returns
    -------
    Scenario
        For a plain map file: the default :class:`~fuzzygk.robot.Robot`, heading straight at
        the goal, speed ``robot.cruise_floor``.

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
    if path.suffix.lower() not in YAML_SUFFIXES:
        return _plain_map_scenario(path, start, goal, robot_overrides, max_cells)
    text = read_input_text(path, source, max_bytes=MAX_TEXT_BYTES, what="scenario file")
    doc = _scenario_doc(text, source)
    gmap = mapserver_map(doc, path, source, max_cells=max_cells)
    name, description = (
        _string(doc.get(key, default), key, source)
        for key, default in (("name", path.stem), ("description", ""))
    )
    p_start, p_goal = _start_and_goal(doc, start, goal, source)
    robot = _robot(doc.get("robot", {}), robot_overrides, source)
    heading, speed = _start_state(doc, robot, source)
    s = Scenario(name, gmap, p_start, p_goal, heading, speed, robot, source, text, description)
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


def _start_and_goal(doc, start, goal, source: str):
    """Start and goal: the arguments when given, else the file's."""
    given = {
        k: _point(v, k, source) for k, v in (("start", start), ("goal", goal)) if v is not None
    }
    for key in ("start", "goal"):
        if key not in given and key not in doc:
            raise InputError(
                f"no '{key}' given (in the file or as an argument)", source=source, field=key
            )
    return tuple(given.get(k) or _point(doc[k], k, source) for k in ("start", "goal"))


def _start_state(doc, robot: Robot, source: str) -> tuple[float, float]:
    """(start heading in radians, start speed) from the file; the speed defaults to the
    robot's cruise floor."""
    heading_deg = check_number(doc.get("start_heading_deg", 0.0), "start_heading_deg", source)
    speed = doc.get("start_speed")
    speed = robot.cruise_floor if speed is None else check_number(speed, "start_speed", source)
    return math.radians(heading_deg), speed


def make_scenario(
    grid: np.ndarray | GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    robot: Robot | None = None,
    start_heading: float = 0.0,
    start_speed: float | None = None,
    name: str = "custom",
    description: str = "",
) -> Scenario:
    """Build and validate a scenario in code.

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
        Default: ``robot.cruise_floor``.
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
def _plain_map_scenario(path, start, goal, robot_overrides, max_cells=MAX_CELLS) -> Scenario:
    source = str(path)
    if path.suffix.lower() == ".mcap" or (path / "metadata.yaml").exists():
        raise InputError(
            "a rosbag2 bag: load_scenario reads scenario YAML and map files; read a bag with "
            "fuzzygk.recorders.ros2_map.bag_scenario(path, start, goal), as fuzzygk plan does",
            source=source,
        )
    check_file(path, source)  # a missing file is that, before the missing start and goal
    for key, value in (("start", start), ("goal", goal)):
        if value is None:
            raise InputError(
                f"a plain map file needs '{key}' given as an argument (or use a .yaml "
                f"scenario file)",
                source=source,
                field=key,
            )
    return map_scenario(
        load_map(path, max_cells=max_cells),
        start,
        goal,
        robot_overrides=robot_overrides,
        source=source,
        description=f"{path.name} with start and goal from the command line",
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
) -> Scenario:
    """A validated scenario on a map read elsewhere (a plain map file, a rosbag2 map).

    Parameters
    ----------
    gmap : GridMap
    start, goal : (x, y)
        Cells.
    robot_overrides : mapping, optional
        As for :func:`load_scenario`, over the default :class:`~fuzzygk.robot.Robot`.
    start_heading : float, optional
        Radians, paper convention; default: straight at the goal.
    start_speed : float, optional
        Cells per step; default: ``robot.cruise_floor``.
    source : str, optional
        The file the map came from (named in errors).
    """
    robot = _robot({}, robot_overrides, source)
    p_start = _point(start, "start", source)
    p_goal = _point(goal, "goal", source)
    if start_heading is None:
        start_heading = bearing(p_start[0], p_start[1], p_goal[0], p_goal[1])
    return _validated(
        Scenario(
            name=gmap.name,
            map=gmap,
            start=p_start,
            goal=p_goal,
            start_heading=check_number(start_heading, "start_heading", source),
            start_speed=robot.cruise_floor
            if start_speed is None
            else check_number(start_speed, "start_speed", source),
            robot=robot,
            source=source,
            description=description,
        )
    )


def _robot(doc: Mapping[str, Any], overrides: Mapping[str, Any] | None, source: str) -> Robot:
    """The Robot of a scenario's ``robot`` section, with the overrides applied."""
    if not isinstance(doc, Mapping):
        raise InputError(
            f"robot must be a mapping of robot keys, got {short_repr(doc)}",
            source=source,
            field="robot",
        )
    kwargs: dict[str, Any] = {}
    for key, value in doc.items():
        if key not in ROBOT_KEYS:
            raise InputError(
                f"unknown robot key '{key}'{_did_you_mean(key, ROBOT_KEYS)}; allowed: "
                f"{', '.join(ROBOT_KEYS)}",
                source=source,
                field=f"robot.{key}",
            )
        kwargs[key] = value
    for key, value in (overrides or {}).items():
        if value is None:
            continue
        if key not in ROBOT_KEYS and key != "max_rotation":
            raise InputError(
                f"unknown robot override '{key}'{_did_you_mean(key, ROBOT_KEYS)}; allowed: "
                f"{', '.join(ROBOT_KEYS)}, max_rotation",
                field=f"robot.{key}",
            )
        if key in ("max_rotation", "max_rotation_deg"):  # one replaces the other
            kwargs.pop("max_rotation", None)
            kwargs.pop("max_rotation_deg", None)
        kwargs[key] = value
    fields: dict[str, Any] = {}
    for key, value in kwargs.items():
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
            _check_degrees(number, key in (overrides or {}), source)
        target = ROBOT_KEYS.get(key, key)
        fields[target] = math.radians(number) if key == "max_rotation_deg" else number
    try:
        return Robot(**fields)
    except InputError as exc:
        raise InputError(exc.problem, source=source, field=f"robot.{exc.field}") from exc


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
