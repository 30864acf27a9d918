"""OccupancyGrid bags written by the second library (``mcap_ros2.writer``), not by ours.

The message definition is ROS 2's own ``.msg`` text (nav_msgs/msg/OccupancyGrid and what it
uses), in the ``ros2msg`` form ``ros2 bag record`` embeds in MCAP: the main type first,
then each dependency after a ``====`` line and ``MSG: package/Type``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def ros2msg(main: str, *dependencies: tuple[str, str]) -> str:
    """A ``ros2msg`` definition: ``main``'s fields, then each dependency ``(type, fields)``
    after a line of 80 ``=`` and ``MSG: type`` (each fields text one line per field)."""
    deps = "".join(f"{'=' * 80}\nMSG: {name}\n{text}" for name, text in dependencies)
    return main + deps


OCCUPANCY_GRID_MSGDEF = ros2msg(
    "std_msgs/Header header\nMapMetaData info\nint8[] data\n",
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"),
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    (
        "nav_msgs/MapMetaData",
        "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n"
        "uint32 height\ngeometry_msgs/Pose origin\n",
    ),
    ("geometry_msgs/Pose", "Point position\nQuaternion orientation\n"),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"),
)

STRING_MSGDEF = "string data\n"


def occupancy_message(data, width, height, resolution=1.0, origin=(0.0, 0.0, 0.0), stamp=0):
    """An OccupancyGrid as the plain dicts mcap_ros2's encoder takes."""
    yaw = origin[2]
    time = {"sec": stamp // 10**9, "nanosec": stamp % 10**9}
    return {
        "header": {"stamp": time, "frame_id": "map"},
        "info": {
            "map_load_time": time,
            "resolution": resolution,
            "width": width,
            "height": height,
            "origin": {
                "position": {"x": origin[0], "y": origin[1], "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)},
            },
        },
        "data": np.asarray(data, dtype=np.int8).tolist(),
    }


def write_map_mcap(path: Path, maps, *, topic="/map", extra_topics=()) -> Path:
    """An MCAP file of ``maps`` [(log time ns, occupancy_message dict)] on ``topic``, and a
    std_msgs/String message on each of ``extra_topics``, through mcap_ros2.writer."""
    from mcap_ros2.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        schema = w.register_msgdef("nav_msgs/msg/OccupancyGrid", OCCUPANCY_GRID_MSGDEF)
        for t, msg in maps:
            w.write_message(topic, schema, msg, log_time=t, publish_time=t)
        text = w.register_msgdef("std_msgs/msg/String", STRING_MSGDEF)
        for other in extra_topics:
            w.write_message(other, text, {"data": "hello"}, log_time=0, publish_time=0)
        w.finish()
    return path


#: env1's start and goal in the map frame of :func:`env1_bag` (1 m cells, origin 0, 500
#: rows), its start heading 60 deg (paper) as a map yaw: command-line flags.
ENV1_M = [
    "--frame",
    "map",
    "--start",
    "10.5",
    "489.5",
    "--goal",
    "490.5",
    "9.5",
    "--start-heading",
    "-30",
]


def env1_bag(path: Path) -> Path:
    """maps/env1.yaml's grid as one OccupancyGrid (1 m cells, origin 0) in an MCAP file."""
    from fuzzygk.frames import grid_to_occupancy
    from fuzzygk.maps import load_map
    from tests.conftest import MAPS

    gmap = load_map(MAPS / "env1.yaml")
    data = grid_to_occupancy(gmap.grid)
    msg = occupancy_message(data, gmap.width, gmap.height, gmap.resolution, (*gmap.origin, 0.0))
    return write_map_mcap(path, [(5 * 10**9, msg)])
