"""An RViz 2 config for a plan's rosbag2 bag, sized for its map and its robot.

:func:`rviz_config` gives the text of a ``.rviz`` file: fixed frame the bag's map frame,
the map (latched), the search-space markers, the guide and the plan as paths, the robot's
pose as an arrow, and the TF tree; the view top-down over the whole map. Every size is in
metres, from the map's resolution (line widths: 1.5 and 1 cells) and the robot's footprint
(the pose arrow as long as 0.8 of the robot, the TF axes twice the robot), so a 0.05 m map
shows as env1 (1 m cells) does. :func:`fuzzygk.recorders.ros2_bag.write_plan_bag` writes
one into every bag folder; ``docs/fuzzygk.rviz`` is the one of ``maps/env1.yaml``.
"""

from __future__ import annotations

import numpy as np
import yaml

from fuzzygk.frames import MapFrame, cells_to_metres

__all__ = ["VIEW_PIXELS", "rviz_config"]

#: Pixels the view's scale fits the map's longer side into.
VIEW_PIXELS = 800

_HEADER = """\
# RViz 2 config for a plan written by `fuzzygk plan ... --ros2-bag out/`, sized for
# {what}:
#   ros2 bag play out/         (in one shell)
#   rviz2 -d out/out.rviz      (in another; every bag folder holds one for its own map)
# Fixed frame `{frame}`; sizes in metres from the map's resolution ({res:g} m) and the
# robot's footprint ({length:g} x {width:g} m).
"""


def _round(x: float) -> float:
    """``x`` to 6 significant digits (a config a person reads)."""
    return float(f"{float(x):.6g}")


def _topic(value: str, *, latched: bool = False, depth: int = 5) -> dict:
    return {
        "Depth": 1 if latched else depth,
        "Durability Policy": "Transient Local" if latched else "Volatile",
        "Filter size": 10,
        "History Policy": "Keep Last",
        "Reliability Policy": "Reliable",
        "Value": value,
    }


def _path(name: str, topic: str, color: str, width: float, z: float) -> dict:
    return {
        "Alpha": 1,
        "Buffer Length": 1,
        "Class": "rviz_default_plugins/Path",
        "Color": color,
        "Enabled": True,
        "Line Style": "Billboards",
        "Line Width": _round(width),
        "Name": name,
        "Offset": {"X": 0, "Y": 0, "Z": _round(z)},
        "Pose Color": color,
        "Pose Style": "None",
        "Topic": _topic(topic),
        "Value": True,
    }


def rviz_config(scenario, *, map_frame: str | None = None, occupancy=None) -> str:
    """The ``.rviz`` text for a bag of ``scenario`` (its map, robot and name).

    Parameters
    ----------
    scenario : fuzzygk.scenario.Scenario
    map_frame : str, optional
        The bag's map frame, the fixed frame (default: the input bag map's frame, else
        ``map``).
    occupancy : fuzzygk.recorders.ros2_map.OccupancyMap, optional
        The input bag's map: its frame places the view.
    """
    if map_frame is None:
        map_frame = getattr(occupancy, "frame_id", "") or "map"
    gmap, robot = scenario.map, scenario.robot
    if occupancy is not None:
        frame = occupancy.frame
    else:
        frame = MapFrame(gmap.resolution, (*gmap.origin, float(gmap.yaw)), gmap.height)
    res = frame.resolution
    length, width = robot.length * res, robot.width * res
    size = max(length, width)
    centre = cells_to_metres(frame, np.array([(gmap.width - 1) / 2, (gmap.height - 1) / 2]))
    doc = {
        "Panels": [
            {
                "Class": "rviz_common/Displays",
                "Name": "Displays",
                "Property Tree Widget": {"Splitter Ratio": 0.5},
                "Tree Height": 500,
            },
            {"Class": "rviz_common/Views", "Name": "Views", "Splitter Ratio": 0.5},
            {"Class": "rviz_common/Time", "Name": "Time", "SyncMode": 0, "SyncSource": ""},
        ],
        "Visualization Manager": {
            "Class": "",
            "Displays": [
                {
                    "Alpha": 0.7,
                    "Class": "rviz_default_plugins/Map",
                    "Color Scheme": "map",
                    "Draw Behind": True,
                    "Enabled": True,
                    "Name": "Map",
                    "Topic": _topic("/map", latched=True),
                    "Update Topic": {
                        "Depth": 5,
                        "Durability Policy": "Volatile",
                        "History Policy": "Keep Last",
                        "Reliability Policy": "Reliable",
                        "Value": "/map_updates",
                    },
                    "Use Timestamp": False,
                    "Value": True,
                },
                {
                    "Class": "rviz_default_plugins/MarkerArray",
                    "Enabled": True,
                    "Name": "Search space",
                    "Namespaces": {
                        "boundary_points": True,
                        "footprints": True,
                        "goal_region": True,
                        "graph": False,
                        "markers": True,
                    },
                    "Topic": _topic("/markers"),
                    "Value": True,
                },
                _path("Guide sequence", "/guide", "255; 127; 14", 1.5 * res, 0.1 * res),
                _path("Plan", "/plan", "44; 160; 44", 1.0 * res, 0.2 * res),
                {
                    "Alpha": 1,
                    "Axes Length": _round(0.8 * size),
                    "Axes Radius": _round(0.08 * size),
                    "Class": "rviz_default_plugins/Pose",
                    "Color": "214; 39; 40",
                    "Enabled": True,
                    "Head Length": _round(0.4 * size),
                    "Head Radius": _round(0.3 * size),
                    "Name": "Robot pose",
                    "Shaft Length": _round(0.8 * size),
                    "Shaft Radius": _round(0.1 * size),
                    "Shape": "Arrow",
                    "Topic": _topic("/robot_pose"),
                    "Value": True,
                },
                {
                    "Class": "rviz_default_plugins/TF",
                    "Enabled": True,
                    "Frame Timeout": 15,
                    "Frames": {"All Enabled": True},
                    "Marker Scale": _round(2.0 * size),
                    "Name": "TF",
                    "Show Arrows": True,
                    "Show Axes": True,
                    "Show Names": True,
                    "Update Interval": 0,
                    "Value": True,
                },
            ],
            "Enabled": True,
            "Global Options": {
                "Background Color": "48; 48; 48",
                "Fixed Frame": map_frame,
                "Frame Rate": 30,
            },
            "Name": "root",
            "Tools": [
                {"Class": "rviz_default_plugins/Interact", "Hide Inactive Objects": True},
                {"Class": "rviz_default_plugins/MoveCamera"},
                {"Class": "rviz_default_plugins/Measure", "Line color": "128; 128; 0"},
            ],
            "Value": True,
            "Views": {
                "Current": {
                    "Angle": 0,
                    "Class": "rviz_default_plugins/TopDownOrtho",
                    "Enable Stereo Rendering": {"Value": False},
                    "Invert Z Axis": False,
                    "Name": "Current View",
                    "Near Clip Distance": 0.01,
                    "Scale": _round(VIEW_PIXELS / (max(gmap.width, gmap.height) * res)),
                    "Target Frame": "<Fixed Frame>",
                    "Value": "TopDownOrtho (rviz_default_plugins)",
                    "X": _round(centre[0]),
                    "Y": _round(centre[1]),
                },
                "Saved": None,
            },
        },
        "Window Geometry": {"Displays": {"collapsed": False}, "Height": 900, "Width": 1400},
    }
    what = f"{scenario.name} ({gmap.width} x {gmap.height} cells)"
    header = _HEADER.format(
        what=what, frame=map_frame, res=res, length=_round(length), width=_round(width)
    )
    return header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=False, width=100)
