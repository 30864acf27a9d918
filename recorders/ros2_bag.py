"""A plan as a ROS 2 recording: a rosbag2 folder (MCAP storage) that ``ros2 bag play``
plays into RViz, nav2 tools and Foxglove.

:func:`write_plan_bag` writes one :class:`~fuzzygk.planner.PlanResult` with ROS 2 message
types (serialised by ``rosbags``, CDR), every position in metres and every angle in radians
per REP 103 (:mod:`fuzzygk.frames` converts from cells), its frames the REP 105 tree
``map -> odom -> base_link`` (names set by :class:`Frames`):

============  ==================================  =====  ==================================
topic         type                                count  what
============  ==================================  =====  ==================================
/clock        rosgraph_msgs/msg/Clock             n + 1  each step, then the end
/tf_static    tf2_msgs/msg/TFMessage              1      map -> odom, the identity (latched)
/map          nav_msgs/msg/OccupancyGrid          1      the map as read (latched)
/plan         nav_msgs/msg/Path                   1      every step's pose
/guide        nav_msgs/msg/Path                   1      the guide sequence
/markers      visualization_msgs/msg/MarkerArray  1      boundary points, markers, graph
                                                         edges, footprints, goal region
/robot_pose   geometry_msgs/msg/PoseStamped       n      the pose after each step (map)
/odom         nav_msgs/msg/Odometry               n      that pose (odom) and its twist
/cmd_vel      geometry_msgs/msg/Twist             n + 1  each step's speed and turn rate,
                                                         then zero (the robot stops)
/tf           tf2_msgs/msg/TFMessage              n      odom -> base_link
/rosout       rcl_interfaces/msg/Log              1      the outcome: INFO, or ERROR and
                                                         the failure's reason
/diagnostics  diagnostic_msgs/msg/DiagnosticArray 1      the outcome: OK or ERROR
============  ==================================  =====  ==================================

Times start at ``start_ns`` (nanoseconds since the epoch): the one-off topics and step 1
(the start) then, step k at ``start_ns + (k - 1) * step_ns`` (``step_ns`` the robot's
``period``, 0.1 s by default), the outcome and the zero ``/cmd_vel`` one step after the
last; header stamps equal log times
(the map's keeps the input bag's), so the same plan and start time always give the same
bytes. ``/cmd_vel`` at step k is the step that ends at the pose of step k:
``linear.x = speed * resolution / period`` (m/s), ``angular.z = turn / period`` (rad/s).

The bag is written into a hidden folder beside the target and renamed when complete; an
existing target is never overwritten. Beside the storage file the folder holds an RViz
config sized for the map and the robot (:mod:`fuzzygk.recorders.ros2_rviz`).
"""

from __future__ import annotations

import functools
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fuzzygk.checks import short_repr
from fuzzygk.errors import InputError, OutputError
from fuzzygk.frames import MapFrame, cells_to_metres, grid_to_occupancy, heading_to_yaw

from .footprint import footprint_corners
from .outputs import why

__all__ = [
    "CHILD_FRAME",
    "FILE_SUFFIXES",
    "FRAME",
    "ODOM_FRAME",
    "TOPICS",
    "Frames",
    "bag_options",
    "check_bag_name",
    "check_frames",
    "check_new_bag",
    "check_start_time",
    "plan_messages",
    "step_ns_of",
    "write_plan_bag",
]

FRAME = "map"
ODOM_FRAME = "odom"
CHILD_FRAME = "base_link"
#: Topic -> message type, in the order the bag lists them.
TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/plan": "nav_msgs/msg/Path",
    "/guide": "nav_msgs/msg/Path",
    "/markers": "visualization_msgs/msg/MarkerArray",
    "/robot_pose": "geometry_msgs/msg/PoseStamped",
    "/odom": "nav_msgs/msg/Odometry",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/rosout": "rcl_interfaces/msg/Log",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}
#: Topics recorded as latched (transient local), as map_server and static_transform_publisher.
LATCHED = ("/map", "/tf_static")
#: The node name of /rosout and /diagnostics.
NODE = "fuzzygk"
#: The latest start time a bag takes: its clock is int64 nanoseconds (year 2262).
LATEST_START = 9.2e9
#: RGBA of each marker namespace.
COLORS = {
    "boundary_points": (0.55, 0.55, 0.55, 1.0),
    "markers": (0.12, 0.47, 0.71, 1.0),
    "graph": (0.6, 0.6, 0.9, 0.35),
    "footprints": (0.84, 0.15, 0.16, 0.6),
    "goal_region": (0.17, 0.63, 0.17, 0.35),
}


@dataclass(frozen=True)
class Frames:
    """The REP 105 frame names of a bag: ``map -> odom -> base_link``.

    ``map`` None: the input bag's map frame (its OccupancyGrid's ``frame_id``), else ``map``.
    """

    map: str | None = None
    odom: str = ODOM_FRAME
    base: str = CHILD_FRAME

    def resolved(self, occupancy=None) -> Frames:
        """These frames with ``map`` filled in from ``occupancy`` (or ``map``)."""
        if self.map is not None:
            return self
        given = getattr(occupancy, "frame_id", "") or FRAME
        return Frames(given, self.odom, self.base)


def check_frames(
    map_frame: str | None = None,
    odom_frame: str | None = None,
    base_frame: str | None = None,
    *,
    options: tuple[str, str, str] = ("map_frame", "odom_frame", "base_frame"),
) -> Frames:
    """:class:`Frames` of the given names (None: the default), each a tf2 frame id: not
    empty, no white space, no leading ``/``, and the three different.

    Raises
    ------
    InputError
        Naming the option (``options``) of the bad name.
    """
    names = (map_frame, odom_frame or ODOM_FRAME, base_frame or CHILD_FRAME)
    for name, option in zip(names, options, strict=True):
        if name is None:
            continue
        if not isinstance(name, str) or not name or name != "".join(name.split()):
            raise InputError(
                f"frame {short_repr(name)} must be a name without white space", field=option
            )
        if name.startswith("/"):
            raise InputError(
                f"frame {short_repr(name)} starts with '/', which tf2 refuses in a frame id",
                field=option,
            )
    raw = (map_frame, odom_frame, base_frame)
    named = [
        (n, o, r is not None) for n, o, r in zip(names, options, raw, strict=True) if n is not None
    ]
    for i, (name, option, given) in enumerate(named):
        for other, other_option, _ in named[:i]:
            if name == other:  # blame the name given, not the default it clashes with
                blame, clash = (option, other_option) if given else (other_option, option)
                raise InputError(
                    f"frame {short_repr(name)} is also {clash}'s: the tree map -> odom -> "
                    "base_link needs three different frames",
                    field=blame,
                )
    return Frames(*names)


def check_start_time(seconds, option: str | None = None) -> int:
    """Nanoseconds since the epoch of a bag's start time given in seconds (None: now).

    Raises
    ------
    InputError
        Not a finite number in ``[0, 9.2e9]`` seconds (a bag's clock is int64 nanoseconds).
    """
    if seconds is None:
        return time.time_ns()
    ok = isinstance(seconds, (int, float, np.number)) and not isinstance(seconds, bool)
    if not (ok and math.isfinite(seconds) and 0 <= seconds <= LATEST_START):
        raise InputError(
            f"start time {short_repr(seconds)} must be seconds since the epoch in "
            f"[0, {LATEST_START:g}] (a bag's clock is int64 nanoseconds)",
            field=option,
        )
    return round(float(seconds) * 1e9)


#: The command-line options of :func:`bag_options`: argument name -> flag.
BAG_FLAGS = {
    "map_frame": "--map-frame",
    "odom_frame": "--odom-frame",
    "base_frame": "--base-frame",
    "bag_start_time": "--bag-start-time",
}


def bag_options(args) -> dict:
    """The keyword arguments of :func:`write_plan_bag` from ``fuzzygk plan``'s parsed
    arguments (``--map-frame``, ``--odom-frame``, ``--base-frame``, ``--bag-start-time``),
    checked before planning.

    Raises
    ------
    InputError
        A bad frame name or start time, naming its flag; one of these flags without
        ``--ros2-bag``.
    """
    given = [flag for name, flag in BAG_FLAGS.items() if getattr(args, name, None) is not None]
    if given and getattr(args, "ros2_bag", None) is None:
        raise InputError(f"{given[0]} applies to --ros2-bag only", field=given[0])
    frames = check_frames(
        getattr(args, "map_frame", None),
        getattr(args, "odom_frame", None),
        getattr(args, "base_frame", None),
        options=("--map-frame", "--odom-frame", "--base-frame"),
    )
    start = getattr(args, "bag_start_time", None)
    start_ns = None if start is None else check_start_time(start, "--bag-start-time")
    return {"frames": frames, "start_ns": start_ns}


def step_ns_of(robot) -> int:
    """Nanoseconds per step: the robot's ``period`` (seconds per step, 0.1 by default)."""
    return max(1, round(float(robot.period) * 1e9))


@dataclass(frozen=True)
class BagMessage:
    """One message to write: topic, log time (ns) and the rosbags message object."""

    topic: str
    log_time: int
    msg: object


#: Suffixes of files (this project's outputs and inputs, rosbag2's storage): a bag folder
#: named with one of them is a mistake (``--ros2-bag run.mcap`` for ``--mcap run.mcap``).
FILE_SUFFIXES = (
    ".mcap", ".db3", ".rrd", ".csv", ".parquet", ".png", ".pdf", ".svg", ".toml", ".json",
    ".yaml", ".yml", ".txt", ".md", ".html",
)  # fmt: skip


def check_bag_name(path: str | os.PathLike, option: str | None = None) -> Path:
    """``path`` as a Path, when its name is a folder's: not ending in one of
    :data:`FILE_SUFFIXES` (any case).

    Raises
    ------
    InputError
        The name ends in a file's suffix (exit 2), naming ``option``, the suffix and what
        a bag folder is named.
    """
    p = Path(path)
    if p.suffix.lower() in FILE_SUFFIXES:
        raise InputError(
            f"{p}: {p.suffix!r} is a file's suffix, and a rosbag2 bag is a folder (its "
            "MCAP file is made inside it); give a folder name without a file's suffix",
            field=option,
        )
    return p


def check_new_bag(path: str | os.PathLike) -> Path:
    """``path`` as a Path, when nothing is there yet.

    Raises
    ------
    InputError
        Something exists at ``path`` (bags are never overwritten).
    """
    p = Path(path)
    if p.exists() or p.is_symlink():
        raise InputError(
            "already exists; a rosbag2 bag is written to a new folder (remove it or choose "
            "another name)",
            source=str(p),
        )
    return p


def write_plan_bag(
    path,
    result,
    *,
    occupancy=None,
    frames: Frames | None = None,
    start_ns: int | None = None,
    step_ns: int | None = None,
    option: str | None = None,
) -> Path:
    """Write ``result`` as a rosbag2 folder (MCAP storage, ``metadata.yaml``) at ``path``.

    Parameters
    ----------
    path : str or path-like
        The folder to create; must not exist.
    result : fuzzygk.planner.PlanResult
    occupancy : fuzzygk.recorders.ros2_map.OccupancyMap, optional
        The map message the scenario came from: written to ``/map`` as read (unknown cells
        stay unknown, its frame id and stamp kept) and its origin yaw used. Default: the
        scenario's map, its map_server occupancy values when it has them (else its grid
        as 0/100), resolution, origin and yaw.
    frames : Frames, optional
        The frame names (default: ``map`` or the input bag's, ``odom``, ``base_link``).
    start_ns : int, optional
        The bag's start in nanoseconds since the epoch (:func:`check_start_time`; default:
        now).
    step_ns : int, optional
        Nanoseconds per step (default: the robot's ``period``, :func:`step_ns_of`).
    option : str, optional
        The command-line option that named ``path`` (``--ros2-bag``), for error messages.

    Returns
    -------
    Path
        The bag folder.

    Raises
    ------
    InputError
        Something exists at ``path``.
    OutputError
        The bag could not be written (a full disk); nothing is left at ``path``.
    """
    from rosbags.interfaces import QosDurability
    from rosbags.rosbag2 import StoragePlugin, Writer

    from .ros2_rviz import rviz_config

    out = check_new_bag(path)
    ts = _typestore()
    frames = (frames or Frames()).resolved(occupancy)
    start_ns = check_start_time(None) if start_ns is None else int(start_ns)
    messages = plan_messages(
        result,
        occupancy=occupancy,
        frames=frames,
        start_ns=start_ns,
        step_ns=step_ns,
        types=ts.types,
    )
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise OutputError(out, why(exc, out.parent), option=option) from None
    try:
        tmp = work / out.name  # the storage file is named after the folder
        # metadata version 8: its QoS profiles are the YAML string Humble's rosbag2 reads
        with Writer(tmp, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
            conns = {
                topic: writer.add_connection(
                    topic,
                    msgtype,
                    typestore=ts,
                    offered_qos_profiles=_qos(QosDurability.TRANSIENT_LOCAL)
                    if topic in LATCHED
                    else (),
                )
                for topic, msgtype in TOPICS.items()
            }
            for m in sorted(messages, key=lambda m: m.log_time):  # stable: /clock first
                writer.write(conns[m.topic], m.log_time, ts.serialize_cdr(m.msg, TOPICS[m.topic]))
        (tmp / f"{out.name}.rviz").write_text(
            rviz_config(result.scenario, map_frame=frames.map, occupancy=occupancy),
            encoding="utf-8",
        )
        check_new_bag(out)
        tmp.rename(out)
    except OSError as exc:  # a full disk: nothing is left, the work folder goes
        raise OutputError(out, why(exc), option=option) from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


@functools.lru_cache(maxsize=1)
def _typestore():
    """The ROS 2 Humble typestore, made once: its serialisers are compiled on first use."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _qos(durability):
    """A reliable keep-last-1 profile with ``durability`` (a latched map, as map_server's)."""
    from rosbags.interfaces import Qos, QosHistory, QosLiveliness, QosReliability, QosTime

    never = QosTime(sec=0, nsec=0)
    return (
        Qos(
            history=QosHistory.KEEP_LAST,
            depth=1,
            reliability=QosReliability.RELIABLE,
            durability=durability,
            deadline=never,
            lifespan=never,
            liveliness=QosLiveliness.AUTOMATIC,
            liveliness_lease_duration=never,
            avoid_ros_namespace_conventions=False,
        ),
    )


def plan_messages(
    result,
    *,
    occupancy=None,
    frames: Frames | None = None,
    start_ns: int = 0,
    step_ns: int | None = None,
    types=None,
) -> list:
    """The :class:`BagMessage` list of :func:`write_plan_bag` (``types``: a rosbags
    typestore's ``types``): ``/clock`` first, then the rest; sorted by log time, a
    clock tick comes before the messages of its time."""
    frames = (frames or Frames()).resolved(occupancy)
    step_ns = step_ns_of(result.scenario.robot) if step_ns is None else int(step_ns)
    m = _Messages(types if types is not None else _typestore().types, result, occupancy, frames)
    t = result.table
    t0 = int(start_ns)
    times = [t0 + (int(k) - 1) * step_ns for k in t.step]  # step 1, the start, at t0
    end = (times[-1] if times else t0) + step_ns
    guide = result.search.guide.points if result.search is not None else np.zeros((0, 2))
    out = [BagMessage("/clock", c, m.clock(c)) for c in sorted({t0, *times, end})]
    out += [
        BagMessage("/tf_static", t0, m.static_tf(t0)),
        BagMessage("/map", t0, m.occupancy_grid(t0)),
        BagMessage("/plan", t0, m.path(np.column_stack([t.x, t.y]), t.angle, t0)),
        BagMessage("/guide", t0, m.path(guide, _guide_headings(guide), t0)),
        BagMessage("/markers", t0, m.marker_array(t0)),
    ]
    poses = m.poses(np.column_stack([t.x, t.y]), t.angle, times)
    dt = step_ns / 1e9
    for k, stamp in enumerate(times):
        v, w = float(t.speed[k]) * m.res / dt, float(t.turn[k]) / dt
        out.append(BagMessage("/robot_pose", stamp, poses[k]))
        out.append(BagMessage("/odom", stamp, m.odometry(poses[k], v, w)))
        out.append(BagMessage("/cmd_vel", stamp, m.twist(v, w)))
        out.append(BagMessage("/tf", stamp, m.tf(poses[k])))
    out += [
        BagMessage("/cmd_vel", end, m.twist(0.0, 0.0)),
        BagMessage("/rosout", end, m.log(end)),
        BagMessage("/diagnostics", end, m.diagnostics(end)),
    ]
    return out


def _guide_headings(points: np.ndarray) -> np.ndarray:
    """(G,) paper heading of each guide point toward the next (the last keeps the one before)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros(len(p))
    d = np.diff(p, axis=0)
    a = np.arctan2(d[:, 0], d[:, 1])
    return np.append(a, a[-1])


class _Messages:
    """Builds rosbags message objects for one plan in its map frame."""

    def __init__(self, types, result, occupancy, frames: Frames) -> None:
        self.T = types
        self.result = result
        self.occupancy = occupancy
        self.frames = frames
        gmap = result.scenario.map
        if occupancy is not None:
            self.frame = occupancy.frame
        else:
            yaw = float(getattr(gmap, "yaw", 0.0))
            self.frame = MapFrame(gmap.resolution, (*gmap.origin, yaw), gmap.height)
        self.res = self.frame.resolution

    # -- small pieces ------------------------------------------------------------------------
    def time(self, t_ns: int):
        return self.T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)

    def header(self, t_ns: int, frame: str | None = None):
        frame = self.frames.map if frame is None else frame
        return self.T["std_msgs/msg/Header"](stamp=self.time(t_ns), frame_id=frame)

    def vector(self, x: float = 0.0, y: float = 0.0, z: float = 0.0):
        return self.T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def point(self, x: float, y: float, z: float = 0.0):
        return self.T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z))

    def pose(self, xy, yaw: float):
        q = self.T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw)
        )
        return self.T["geometry_msgs/msg/Pose"](position=self.point(*xy), orientation=q)

    def poses(self, cells, headings, times) -> list:
        """PoseStamped of each cell point with its paper heading, stamped ``times``."""
        xy = cells_to_metres(self.frame, np.asarray(cells, dtype=np.float64).reshape(-1, 2))
        yaw = heading_to_yaw(self.frame, np.asarray(headings, dtype=np.float64))
        PS = self.T["geometry_msgs/msg/PoseStamped"]
        return [PS(header=self.header(t), pose=self.pose(p, a)) for p, a, t in zip(xy, yaw, times)]

    # -- messages ----------------------------------------------------------------------------
    def clock(self, t_ns: int):
        return self.T["rosgraph_msgs/msg/Clock"](clock=self.time(t_ns))

    def transform(self, header, child: str, xyz, q):
        T = self.T
        tr = T["geometry_msgs/msg/Transform"](translation=self.vector(*xyz), rotation=q)
        return T["geometry_msgs/msg/TransformStamped"](
            header=header, child_frame_id=child, transform=tr
        )

    def static_tf(self, t_ns: int):
        """map -> odom, the identity: the plan is odometry without drift."""
        q = self.T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
        tr = self.transform(self.header(t_ns), self.frames.odom, (0.0, 0.0, 0.0), q)
        return self.T["tf2_msgs/msg/TFMessage"](transforms=[tr])

    def occupancy_grid(self, t_ns: int):
        T, f, occ = self.T, self.frame, self.occupancy
        gmap = self.result.scenario.map
        if occ is not None:
            data, stamp = occ.data, self.header(occ.stamp_ns)
        else:
            values = getattr(gmap, "occupancy", None)
            data = grid_to_occupancy(gmap.grid) if values is None else np.flipud(values).ravel()
            stamp = self.header(t_ns)
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp.stamp,
            resolution=f.resolution,
            width=gmap.width,
            height=gmap.height,
            origin=self.pose(f.origin[:2], f.yaw),
        )
        return T["nav_msgs/msg/OccupancyGrid"](
            header=stamp, info=info, data=np.asarray(data, dtype=np.int8)
        )

    def path(self, cells, headings, t_ns: int):
        poses = self.poses(cells, headings, [t_ns] * len(cells))
        return self.T["nav_msgs/msg/Path"](header=self.header(t_ns), poses=poses)

    def twist(self, v: float, w: float):
        return self.T["geometry_msgs/msg/Twist"](linear=self.vector(x=v), angular=self.vector(z=w))

    def odometry(self, pose_stamped, v: float, w: float):
        """The pose in the odom frame (which is the map frame, map -> odom being the
        identity) and the twist in base_link's, as a drive's odometry."""
        T = self.T
        stamp = pose_stamped.header.stamp
        header = T["std_msgs/msg/Header"](stamp=stamp, frame_id=self.frames.odom)
        cov = np.zeros(36, dtype=np.float64)
        return T["nav_msgs/msg/Odometry"](
            header=header,
            child_frame_id=self.frames.base,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose_stamped.pose, covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=self.twist(v, w), covariance=cov.copy()
            ),
        )

    def tf(self, pose_stamped):
        """odom -> base_link at the pose."""
        p, q = pose_stamped.pose.position, pose_stamped.pose.orientation
        header = self.T["std_msgs/msg/Header"](
            stamp=pose_stamped.header.stamp, frame_id=self.frames.odom
        )
        tr = self.transform(header, self.frames.base, (p.x, p.y, p.z), q)
        return self.T["tf2_msgs/msg/TFMessage"](transforms=[tr])

    def marker_array(self, t_ns: int):
        return self.T["visualization_msgs/msg/MarkerArray"](markers=_scene_markers(self, t_ns))

    def outcome(self) -> tuple[bool, str, list[tuple[str, str]]]:
        """(success, the sentence of /rosout, the key-value pairs of /diagnostics)."""
        r = self.result
        length_m = float(r.path_length) * self.res
        said = (
            f"plan succeeded: {r.reason}" if r.success else f"plan failed: {r.reason}"
        ) + f" ({r.steps} steps, {length_m:.3f} m)"
        values = [
            ("success", str(bool(r.success)).lower()),
            ("reason", str(r.reason)),
            ("steps", str(r.steps)),
            ("path_length_m", f"{length_m:.6g}"),
            ("scenario", str(r.scenario.name)),
        ]
        return bool(r.success), said, values

    def log(self, t_ns: int):
        """/rosout: INFO on success, ERROR with the reason on failure."""
        Log = self.T["rcl_interfaces/msg/Log"]
        ok, said, _ = self.outcome()
        return Log(
            stamp=self.time(t_ns),
            level=Log.INFO if ok else Log.ERROR,
            name=NODE,
            msg=said,
            file="fuzzygk/planner.py",
            function="plan",
            line=0,
        )

    def diagnostics(self, t_ns: int):
        """/diagnostics: one status, OK on success, ERROR with the reason on failure."""
        T = self.T
        Status = T["diagnostic_msgs/msg/DiagnosticStatus"]
        ok, said, values = self.outcome()
        status = Status(
            level=Status.OK if ok else Status.ERROR,
            name=f"{NODE}: plan",
            message=said,
            hardware_id=NODE,
            values=[T["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in values],
        )
        return T["diagnostic_msgs/msg/DiagnosticArray"](
            header=self.header(t_ns, ""), status=[status]
        )


def _scene_markers(m: _Messages, t_ns: int = 0) -> list:
    """The /markers of a plan: one Marker per namespace of :data:`COLORS`."""
    res, search, t = m.res, m.result.search, m.result.table
    robot = m.result.scenario.robot
    out = []
    if search is not None:
        out.append(_marker(m, "boundary_points", "POINTS", search.boundary.points, res, t_ns))
        out.append(_marker(m, "markers", "SPHERE_LIST", search.markers.points, 3 * res, t_ns))
        nodes, edges = search.graph.nodes, np.asarray(search.graph.edges, dtype=np.int64)
        ends = nodes[edges.reshape(-1)] if len(edges) else np.zeros((0, 2))
        out.append(_marker(m, "graph", "LINE_LIST", ends, 0.3 * res, t_ns))
    corners = footprint_corners(np.column_stack([t.x, t.y]), t.angle, robot.length, robot.width)
    sides = np.stack([corners[:, :-1], corners[:, 1:]], axis=2).reshape(-1, 2)
    out.append(_marker(m, "footprints", "LINE_LIST", sides, 0.3 * res, t_ns))
    goal = _marker(
        m, "goal_region", "CYLINDER", np.zeros((0, 2)), 2 * robot.goal_region_radius * res, t_ns
    )
    goal.pose = m.pose(cells_to_metres(m.frame, m.result.scenario.goal), 0.0)
    goal.scale.z = 0.05
    out.append(goal)
    for i, marker in enumerate(out):
        marker.id = i
    return out


def _marker(m: _Messages, ns: str, kind: str, cells, scale: float, t_ns: int = 0):
    """A Marker of ``kind`` (the name of a visualization_msgs Marker type) in namespace
    ``ns`` through the ``(N, 2)`` cell points ``cells``, lines and points ``scale`` metres
    wide."""
    T = m.T
    marker = T["visualization_msgs/msg/Marker"]
    xy = cells_to_metres(m.frame, np.asarray(cells, dtype=np.float64).reshape(-1, 2))
    r, g, b, a = COLORS[ns]
    return marker(
        header=m.header(t_ns),
        ns=ns,
        id=0,
        type=getattr(marker, kind),
        action=0,
        pose=m.pose((0.0, 0.0), 0.0),
        scale=T["geometry_msgs/msg/Vector3"](x=scale, y=scale, z=scale),
        color=T["std_msgs/msg/ColorRGBA"](r=r, g=g, b=b, a=a),
        lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        frame_locked=False,
        points=[m.point(x, y) for x, y in xy],
        colors=[],
        texture_resource="",
        texture=T["sensor_msgs/msg/CompressedImage"](
            header=m.header(t_ns), format="", data=np.zeros(0, dtype=np.uint8)
        ),
        uv_coordinates=[],
        text="",
        mesh_resource="",
        mesh_file=T["visualization_msgs/msg/MeshFile"](
            filename="", data=np.zeros(0, dtype=np.uint8)
        ),
        mesh_use_embedded_materials=False,
    )
