"""Maps from ROS 2 recordings: one ``nav_msgs/msg/OccupancyGrid`` out of a rosbag2 bag.

A bag is a rosbag2 folder (``metadata.yaml`` beside its storage files, MCAP or sqlite3,
compressed with zstd or not, read with ``rosbags``), a ``.db3`` storage file in one (read as
that folder), or a single ``.mcap`` file (read with ``mcap``); either way the messages are
CDR and ``rosbags`` deserialises them (no CDR code here). :func:`read_occupancy_grid`
takes the last map on a topic (or the last one at or before a time), :func:`bag_scenario`
turns it into a :class:`~fuzzygk.scenario.Scenario` with the start and goal given in metres
in the map frame (or in cells). The conversions are :mod:`fuzzygk.frames`'.

The robot's limits (size, speeds, accelerations, goal radius) stay in cells and steps, as
everywhere in fuzzygk: one cell is ``resolution`` metres, one step 100 ms in recordings.

Needs ``rosbags`` (``pip install -e ".[ros2]"``), imported only when a bag is read.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzygk.checks import check_input_file, check_point, short_repr
from fuzzygk.errors import InputError, ScenarioError
from fuzzygk.frames import (
    MapFrame,
    occupancy_to_grid,
    quaternion_to_yaw,
)
from fuzzygk.maps import MAX_CELLS, GridMap, check_cells, make_gridmap, read_yaml_mapping
from fuzzygk.scenario import FRAMES, Scenario, map_scenario

__all__ = [
    "OCCUPANCY_GRID",
    "OccupancyMap",
    "is_rosbag",
    "read_occupancy_grid",
    "bag_scenario",
]

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
#: Seconds: longer than a bag's int64 nanosecond clock runs.
_LONGEST_BAG = 1e10


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """One OccupancyGrid message as read.

    Attributes
    ----------
    data : (H * W,) ndarray of int8
        As in the message: row-major, row 0 at the origin; -1 unknown, 0..100.
    width, height : int
    resolution : float
        Metres per cell (the message's float32).
    origin : (float, float, float)
        ``(x, y, yaw)`` of ``info.origin``.
    frame_id : str
    stamp_ns : int
        ``header.stamp`` in nanoseconds.
    log_time_ns : int
        When the bag recorded it.
    source, topic : str
    """

    data: np.ndarray
    width: int
    height: int
    resolution: float
    origin: tuple[float, float, float]
    frame_id: str
    stamp_ns: int
    log_time_ns: int
    source: str
    topic: str

    @property
    def frame(self) -> MapFrame:
        return MapFrame(self.resolution, self.origin, self.height)

    def grid_map(self) -> GridMap:
        """The map the planner uses (unknown cells are obstacles, :mod:`fuzzygk.frames`),
        with the origin's yaw and the occupancy values as read."""
        grid = occupancy_to_grid(self.data, self.width, self.height, source=self.source)
        return make_gridmap(
            grid,
            source=f"{self.source}:{self.topic}",
            resolution=self.resolution,
            origin=self.origin[:2],
            name=Path(self.source).stem,
            yaw=self.origin[2],
            occupancy=np.flipud(self.data.reshape(self.height, self.width)),
        )


#: Names of bags given as one file: an MCAP file, a sqlite3 storage file (its folder is the
#: bag), and the zstd-compressed storage files (refused: their folder says the compression).
BAG_FILE_SUFFIXES = (".mcap", ".db3", ".mcap.zstd", ".db3.zstd")


def is_rosbag(path: str | os.PathLike) -> bool:
    """Whether ``path`` names a bag: a folder (rosbag2, with ``metadata.yaml``), an
    ``.mcap`` file or a ``.db3`` file (the folder it is in). Checks names only; reading
    tells what is wrong."""
    p = Path(path)
    return p.is_dir() or p.name.lower().endswith(BAG_FILE_SUFFIXES)


def read_occupancy_grid(
    path: str | os.PathLike,
    topic: str = "/map",
    time: float | None = None,
    *,
    max_cells: int = MAX_CELLS,
) -> OccupancyMap:
    """The last ``nav_msgs/msg/OccupancyGrid`` on ``topic`` in a bag.

    Parameters
    ----------
    path : str or path-like
        A rosbag2 folder or an ``.mcap`` file.
    topic : str
    time : float, optional
        Seconds from the start of the recording: take the last map recorded at or before
        it (default: the last map).
    max_cells : int
        The largest map read (see :func:`fuzzygk.maps.load_map`).

    Raises
    ------
    InputError
        Naming the file and the topic: no such file, not a bag, no such topic (the message
        lists the topics there are), a topic of another type, no map (at or before
        ``time``), or a map that makes no sense.
    """
    p = _bag_path(Path(path))
    source = str(p)
    if time is not None and not _finite(time):
        raise InputError(
            f"the map time {short_repr(time)} must be a finite number of seconds",
            source=source,
            field="time",
        )
    _check_bag_path(p)
    if p.is_dir():
        raw, start_ns = _folder_messages(p, topic, source)
    else:
        raw, start_ns = _mcap_messages(p, topic, source)
    if not raw:
        raise InputError(f"topic '{topic}' holds no messages", source=source, field=topic)
    chosen = raw[-1]
    if time is not None:
        # a bag's clock is int64 nanoseconds (292 years): a time past that is past every map
        limit = start_ns + round(min(max(time, -_LONGEST_BAG), _LONGEST_BAG) * 1e9)
        before = [m for m in raw if m[0] <= limit]
        if not before:
            first = (raw[0][0] - start_ns) / 1e9
            raise InputError(
                f"no map at or before t = {time:g} s (the first is at t = {first:g} s)",
                source=source,
                field=topic,
            )
        chosen = before[-1]
    return _decode(chosen[1], chosen[0], source, topic, max_cells)


def _finite(value) -> bool:
    return (
        isinstance(value, (int, float, np.number))
        and not isinstance(value, bool)
        and (math.isfinite(value))
    )


def _no_topic(topic: str, topics: Mapping[str, str], source: str) -> InputError:
    listed = ", ".join(f"{t} ({k})" for t, k in sorted(topics.items())) or "none"
    return InputError(
        f"no topic '{topic}' in the bag; topics: {listed}", source=source, field=topic
    )


def _check_type(topic: str, msgtype: str, source: str) -> None:
    if msgtype != OCCUPANCY_GRID:
        raise InputError(
            f"topic '{topic}' has type {msgtype}, expected {OCCUPANCY_GRID}",
            source=source,
            field=topic,
        )


def _folder_messages(path: Path, topic: str, source: str):
    """([(log time ns, CDR bytes)], start ns) of a rosbag2 folder, through rosbags."""
    from rosbags.rosbag2 import Reader

    _check_bag_path(path)
    meta = path / "metadata.yaml"
    doc = read_yaml_mapping(meta, str(meta), error=InputError)  # cut short or empty, said plainly
    _check_storage_files(path, doc, str(meta))
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            if not conns:
                raise _no_topic(topic, {c.topic: c.msgtype for c in reader.connections}, source)
            for c in conns:
                _check_type(topic, c.msgtype, source)
            raw = [(t, bytes(d)) for _, t, d in reader.messages(connections=conns)]
            return sorted(raw, key=lambda m: m[0]), reader.start_time
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags' any failure on a corrupt storage file
        raise InputError(f"cannot read the bag: {_why(exc)}", source=source) from exc


def _check_storage_files(folder: Path, doc: Mapping[str, Any], meta: str) -> None:
    """Each storage file the bag's metadata names is a regular file, said before rosbags
    opens it (a FIFO there would block it, a device never end)."""
    info = doc.get("rosbag2_bagfile_information")
    names = info.get("relative_file_paths") if isinstance(info, Mapping) else None
    for name in names if isinstance(names, list) else []:
        if isinstance(name, str):
            f = folder / Path(name).name  # as rosbags finds it
            check_input_file(f, str(f), referenced_by=meta)


def _why(exc: Exception) -> str:
    """What a reader said, or the kind of error when it said nothing."""
    return str(exc) or type(exc).__name__


def _mcap_messages(path: Path, topic: str, source: str):
    """([(log time ns, CDR bytes)], start ns) of one MCAP file, through mcap."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                raise InputError("MCAP file has no summary (cut short?)", source=source)
            schemas = summary.schemas
            topics = {c.topic: schemas[c.schema_id].name for c in summary.channels.values()}
            if topic not in topics:
                raise _no_topic(topic, topics, source)
            for c in summary.channels.values():
                if c.topic == topic:
                    _check_type(topic, schemas[c.schema_id].name, source)
                    if c.message_encoding != "cdr":
                        raise InputError(
                            f"topic '{topic}' is encoded as {c.message_encoding}, not cdr",
                            source=source,
                            field=topic,
                        )
            raw = [(m.log_time, m.data) for _, _, m in reader.iter_messages(topics=[topic])]
            start = summary.statistics.message_start_time if summary.statistics else 0
            return sorted(raw, key=lambda m: m[0]), start
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - mcap's (and its decompressors') any failure
        raise InputError(f"cannot read as MCAP: {_why(exc)}", source=source) from exc


def _rotation(q, source: str) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the map's origin orientation, refused when it is no rotation (all
    zero, or not finite)."""
    xyzw = tuple(float(v) for v in (q.x, q.y, q.z, q.w))
    if not all(map(math.isfinite, xyzw)) or not any(xyzw):
        shown = ", ".join(f"{v:g}" for v in xyzw)
        raise InputError(
            f"origin orientation (x, y, z, w) = ({shown}) is not a rotation: a quaternion "
            "must be finite and not all zero (the identity is (0, 0, 0, 1))",
            source=source,
            field="info.origin.orientation",
        )
    return xyzw


def _check_size(width: int, height: int, max_cells: int, source: str) -> None:
    """An empty map (no cells) or one over ``max_cells`` is refused before it is built."""
    if width < 1 or height < 1:
        raise InputError(
            f"the map is empty: {width} x {height} cells (info.width and info.height must "
            "be at least 1)",
            source=source,
            field="info.width" if width < 1 else "info.height",
        )
    check_cells(height, width, max_cells, source)


def _decode(
    data: bytes, log_time: int, source: str, topic: str, max_cells: int = MAX_CELLS
) -> OccupancyMap:
    from rosbags.typesys import Stores, get_typestore

    try:
        msg = get_typestore(Stores.ROS2_HUMBLE).deserialize_cdr(data, OCCUPANCY_GRID)
    except Exception as exc:  # noqa: BLE001 - any decoding failure is a bad message
        raise InputError(f"cannot decode the map message: {exc}", source=source) from exc
    info = msg.info
    o = info.origin
    yaw = quaternion_to_yaw(*_rotation(o.orientation, source), source=source)
    if not (math.isfinite(info.resolution) and info.resolution > 0):
        raise InputError(
            f"resolution = {float(info.resolution):g} must be a finite number > 0",
            source=source,
            field="info.resolution",
        )
    position = (float(o.position.x), float(o.position.y))
    if not all(map(math.isfinite, position)):
        raise InputError(
            f"origin ({position[0]:g}, {position[1]:g}) must be finite",
            source=source,
            field="info.origin.position",
        )
    _check_size(int(info.width), int(info.height), max_cells, source)
    data8 = np.asarray(msg.data, dtype=np.int8)
    occupancy_to_grid(data8, info.width, info.height, source=source)  # checks size and values
    return OccupancyMap(
        data=data8,
        width=int(info.width),
        height=int(info.height),
        resolution=float(info.resolution),
        origin=(*position, yaw),
        frame_id=str(msg.header.frame_id),
        stamp_ns=int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec),
        log_time_ns=int(log_time),
        source=source,
        topic=topic,
    )


def bag_scenario(
    path: str | os.PathLike,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    topic: str = "/map",
    time: float | None = None,
    frame: str = "map",
    start_heading_deg: float | None = None,
    start_speed: float | None = None,
    robot_overrides: Mapping[str, Any] | None = None,
    max_cells: int = MAX_CELLS,
    robot: str | Mapping[str, Any] | None = None,
    goal_heading_deg: float | None = None,
    goal_heading_tolerance_deg: float | None = None,
    clearance: float | str | None = None,
) -> tuple[Scenario, OccupancyMap]:
    """A scenario on the map of a bag, and the map message it came from.

    Parameters
    ----------
    path, topic, time
        As for :func:`read_occupancy_grid`.
    start, goal : (x, y)
        Metres in the map frame (``frame="map"``) or cells (``frame="image"``: x = column,
        y = row from the top, as everywhere in fuzzygk).
    start_heading_deg, goal_heading_deg : float, optional
        Degrees: the map-frame yaw (counter-clockwise from x) in the map frame, the paper's
        heading in cells. Default start heading: straight at the goal; goal heading: any.
    start_speed : float, optional
        Cells per step (default 0, at rest).
    robot_overrides, robot, goal_heading_tolerance_deg, clearance
        As for :func:`fuzzygk.scenario.map_scenario` (an SI ``robot`` converts with the
        map's resolution).
    max_cells : int
        The largest map read (see :func:`fuzzygk.maps.load_map`).
    """
    if frame not in FRAMES:
        raise InputError(f"frame must be one of {', '.join(FRAMES)}, got {frame!r}", field="frame")
    _check_bag_path(Path(path))
    _need_start_and_goal(start, goal, str(path))
    occ = read_occupancy_grid(path, topic, time, max_cells=max_cells)
    where = f"{occ.source}:{topic}"
    start, goal = (
        tuple(check_point(p, k, source=where)) for k, p in (("start", start), ("goal", goal))
    )
    given = {"start": start, "goal": goal}
    try:
        scn = map_scenario(
            occ.grid_map(),
            start,
            goal,
            robot_overrides=robot_overrides,
            start_heading_deg=start_heading_deg,
            start_speed=start_speed,
            source=where,
            description=f"the {occ.width} x {occ.height} map on {topic} of {Path(occ.source).name}",
            robot=robot,
            map_frame=occ.frame,
            frame=frame,
            goal_heading_deg=goal_heading_deg,
            goal_heading_tolerance_deg=goal_heading_tolerance_deg,
            clearance=clearance,
        )
    except ScenarioError as exc:
        if frame != "map" or exc.field not in given or "map frame" in exc.problem:
            raise
        x, y = given[exc.field]
        raise ScenarioError(
            f"{exc.problem}; in cells, given as ({x:g}, {y:g}) m in the map frame",
            source=exc.source,
            field=exc.field,
        ) from None
    return scn, occ


def _bag_path(p: Path) -> Path:
    """``p``, or the bag folder of a ``.db3`` file (:func:`fuzzygk.recorders.ros2_info.bag_folder`);
    a compressed storage file alone is refused in one line."""
    from .ros2_info import bag_folder

    if p.name.lower().endswith((".mcap.zstd", ".db3.zstd")) and not p.is_dir():
        if not p.exists():
            raise InputError("no such file or folder", source=str(p))
        raise InputError(
            "a zstd-compressed storage file: give the rosbag2 bag folder it is in (its "
            "metadata.yaml says how it was compressed)",
            source=str(p),
        )
    return bag_folder(p)


def _check_bag_path(p: Path) -> None:
    """A bag that is not there, or a folder that is no rosbag2 bag, said before anything
    else (the start and goal it would need)."""
    p = _bag_path(p)
    if not p.exists():
        raise InputError("no such file or folder", source=str(p))
    if not p.is_dir():
        check_input_file(p, str(p))  # a FIFO or a device is not opened
    elif not os.path.lexists(p / "metadata.yaml"):
        raise InputError(
            "a folder, but not a rosbag2 bag (no metadata.yaml): give a scenario YAML, a map "
            "file, a rosbag2 folder or an .mcap file",
            source=str(p),
        )


def _need_start_and_goal(start, goal, source: str) -> None:
    for key, value in (("start", start), ("goal", goal)):
        if value is None:
            raise InputError(
                f"a rosbag2 map needs --{key} (cells, or metres with --frame map)",
                source=source,
                field=key,
            )
