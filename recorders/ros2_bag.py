"""A plan as a ROS 2 recording: a rosbag2 folder (MCAP storage) that ``ros2 bag play`` plays
into RViz, nav2 tools and Foxglove.

:func:`write_plan_bag` writes one :class:`~fuzzygk.planner.PlanResult` with ROS 2 message
types (serialised by ``rosbags``, CDR), every position in metres in the ``map`` frame and
every angle in radians per REP 103 (:mod:`fuzzygk.frames` converts from cells):

=============  =================================  ======  ================================
topic          type                               count   what
=============  =================================  ======  ================================
/map           nav_msgs/msg/OccupancyGrid         1       the map as read (transient local)
/plan          nav_msgs/msg/Path                  1       every step's pose
/guide         nav_msgs/msg/Path                  1       the guide sequence
/markers       visualization_msgs/msg/MarkerArray 1       boundary points, markers, graph
                                                          edges, footprints, goal region
/robot_pose    geometry_msgs/msg/PoseStamped      steps   the pose after each step
/cmd_vel       geometry_msgs/msg/Twist            steps   each step's speed and turn rate
/tf            tf2_msgs/msg/TFMessage             steps   map -> base_link
=============  =================================  ======  ================================

Times are those of the MCAP log (:mod:`fuzzygk.recorders.mcap_recorder`): the one-off topics at 0,
step k at ``k * step_ns`` (100 ms), header stamps equal to log times, so the same plan
always gives the same messages. ``/cmd_vel`` at step k is the step that ends at the pose of
step k: ``linear.x = speed * resolution / dt`` (m/s), ``angular.z = turn / dt`` (rad/s).

The bag is written into a hidden folder beside the target and renamed when complete; an
existing target is never overwritten.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fuzzygk.errors import InputError, OutputError
from fuzzygk.frames import MapFrame, cells_to_metres, grid_to_occupancy, heading_to_yaw

from .codec import STEP_NS
from .footprint import footprint_corners
from .outputs import why

__all__ = [
    "CHILD_FRAME",
    "FILE_SUFFIXES",
    "FRAME",
    "TOPICS",
    "check_bag_name",
    "check_new_bag",
    "plan_messages",
    "write_plan_bag",
]

FRAME = "map"
CHILD_FRAME = "base_link"
#: Topic -> message type, in the order the bag lists them.
TOPICS = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/plan": "nav_msgs/msg/Path",
    "/guide": "nav_msgs/msg/Path",
    "/markers": "visualization_msgs/msg/MarkerArray",
    "/robot_pose": "geometry_msgs/msg/PoseStamped",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/tf": "tf2_msgs/msg/TFMessage",
}
#: RGBA of each marker namespace.
COLORS = {
    "boundary_points": (0.55, 0.55, 0.55, 1.0),
    "markers": (0.12, 0.47, 0.71, 1.0),
    "graph": (0.6, 0.6, 0.9, 0.35),
    "footprints": (0.84, 0.15, 0.16, 0.6),
    "goal_region": (0.17, 0.63, 0.17, 0.35),
}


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
    path, result, *, occupancy=None, step_ns: int = STEP_NS, option: str | None = None
) -> Path:
    """Write ``result`` as a rosbag2 folder (MCAP storage, ``metadata.yaml``) at ``path``.

    Parameters
    ----------
    path : str or path-like
        The folder to create; must not exist.
    result : fuzzygk.planner.PlanResult
    occupancy : fuzzygk.recorders.ros2_map.OccupancyMap, optional
        The map message the scenario came from: written to ``/map`` as read (unknown cells
        stay unknown) and its origin yaw used. Default: the scenario's grid as 0/100 with
        its resolution and origin.
    step_ns : int
        Nanoseconds per step.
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

    out = check_new_bag(path)
    ts = _typestore()
    messages = plan_messages(result, occupancy=occupancy, step_ns=step_ns, types=ts.types)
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
                    if topic == "/map"
                    else (),
                )
                for topic, msgtype in TOPICS.items()
            }
            for m in sorted(messages, key=lambda m: m.log_time):
                writer.write(conns[m.topic], m.log_time, ts.serialize_cdr(m.msg, TOPICS[m.topic]))
        check_new_bag(out)
        tmp.rename(out)
    except OSError as exc:  # a full disk: nothing is left, the work folder goes
        raise OutputError(out, why(exc), option=option) from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


def _typestore():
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


def plan_messages(result, *, occupancy=None, step_ns: int = STEP_NS, types=None) -> list:
    """The :class:`BagMessage` list of :func:`write_plan_bag` (``types``: a rosbags
    typestore's ``types``), unsorted."""
    m = _Messages(types if types is not None else _typestore().types, result, occupancy)
    t = result.table
    times = [int(k) * int(step_ns) for k in t.step]
    guide = result.search.guide.points if result.search is not None else np.zeros((0, 2))
    out = [
        BagMessage("/map", 0, m.occupancy_grid()),
        BagMessage("/plan", 0, m.path(np.column_stack([t.x, t.y]), t.angle)),
        BagMessage("/guide", 0, m.path(guide, _guide_headings(guide))),
        BagMessage("/markers", 0, m.marker_array()),
    ]
    poses = m.poses(np.column_stack([t.x, t.y]), t.angle, times)
    dt = step_ns / 1e9
    for k, stamp in enumerate(times):
        out.append(BagMessage("/robot_pose", stamp, poses[k]))
        out.append(BagMessage("/cmd_vel", stamp, m.twist(t.speed[k] * m.res / dt, t.turn[k] / dt)))
        out.append(BagMessage("/tf", stamp, m.tf(poses[k])))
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

    def __init__(self, types, result, occupancy) -> None:
        self.T = types
        self.result = result
        self.occupancy = occupancy
        gmap = result.scenario.map
        if occupancy is not None:
            self.frame = occupancy.frame
        else:
            self.frame = MapFrame(gmap.resolution, (*gmap.origin, 0.0), gmap.height)
        self.res = self.frame.resolution

    # -- small pieces ------------------------------------------------------------------------
    def header(self, t_ns: int, frame: str = FRAME):
        T = self.T
        stamp = T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        return T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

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
    def occupancy_grid(self):
        T, f, occ = self.T, self.frame, self.occupancy
        gmap = self.result.scenario.map
        data = occ.data if occ is not None else grid_to_occupancy(gmap.grid)
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=self.header(0).stamp,
            resolution=f.resolution,
            width=gmap.width,
            height=gmap.height,
            origin=self.pose(f.origin[:2], f.yaw),
        )
        return T["nav_msgs/msg/OccupancyGrid"](
            header=self.header(0), info=info, data=np.asarray(data, dtype=np.int8)
        )

    def path(self, cells, headings):
        poses = self.poses(cells, headings, [0] * len(cells))
        return self.T["nav_msgs/msg/Path"](header=self.header(0), poses=poses)

    def twist(self, v: float, w: float):
        V = self.T["geometry_msgs/msg/Vector3"]
        return self.T["geometry_msgs/msg/Twist"](
            linear=V(x=float(v), y=0.0, z=0.0), angular=V(x=0.0, y=0.0, z=float(w))
        )

    def tf(self, pose_stamped):
        T = self.T
        p, q = pose_stamped.pose.position, pose_stamped.pose.orientation
        tr = T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=p.x, y=p.y, z=p.z), rotation=q
        )
        stamped = T["geometry_msgs/msg/TransformStamped"](
            header=pose_stamped.header, child_frame_id=CHILD_FRAME, transform=tr
        )
        return T["tf2_msgs/msg/TFMessage"](transforms=[stamped])

    def marker_array(self):
        return self.T["visualization_msgs/msg/MarkerArray"](markers=_scene_markers(self))


def _scene_markers(m: _Messages) -> list:
    """The /markers of a plan: one Marker per namespace of :data:`COLORS`."""
    res, search, t = m.res, m.result.search, m.result.table
    robot = m.result.scenario.robot
    out = []
    if search is not None:
        out.append(_marker(m, "boundary_points", "POINTS", search.boundary.points, res))
        out.append(_marker(m, "markers", "SPHERE_LIST", search.markers.points, 3 * res))
        nodes, edges = search.graph.nodes, np.asarray(search.graph.edges, dtype=np.int64)
        ends = nodes[edges.reshape(-1)] if len(edges) else np.zeros((0, 2))
        out.append(_marker(m, "graph", "LINE_LIST", ends, 0.3 * res))
    corners = footprint_corners(np.column_stack([t.x, t.y]), t.angle, robot.length, robot.width)
    sides = np.stack([corners[:, :-1], corners[:, 1:]], axis=2).reshape(-1, 2)
    out.append(_marker(m, "footprints", "LINE_LIST", sides, 0.3 * res))
    goal = _marker(
        m, "goal_region", "CYLINDER", np.zeros((0, 2)), 2 * robot.goal_region_radius * res
    )
    goal.pose = m.pose(cells_to_metres(m.frame, m.result.scenario.goal), 0.0)
    goal.scale.z = 0.05
    out.append(goal)
    for i, marker in enumerate(out):
        marker.id = i
    return out


def _marker(m: _Messages, ns: str, kind: str, cells, scale: float):
    """A Marker of ``kind`` (the name of a visualization_msgs Marker type) in namespace
    ``ns`` through the ``(N, 2)`` cell points ``cells``, lines and points ``scale`` metres
    wide."""
    T = m.T
    marker = T["visualization_msgs/msg/Marker"]
    xy = cells_to_metres(m.frame, np.asarray(cells, dtype=np.float64).reshape(-1, 2))
    r, g, b, a = COLORS[ns]
    return marker(
        header=m.header(0),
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
            header=m.header(0), format="", data=np.zeros(0, dtype=np.uint8)
        ),
        uv_coordinates=[],
        text="",
        mesh_resource="",
        mesh_file=T["visualization_msgs/msg/MeshFile"](
            filename="", data=np.zeros(0, dtype=np.uint8)
        ),
        mesh_use_embedded_materials=False,
    )
