"""Argument helpers shared by the subcommands of :mod:`fuzzygk.cli` (a module of its own:
a subcommand module never imports the package that loads it)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def add_json_and_plot_args(p, figure: str) -> None:
    """``--json`` (JSON instead of text) and ``--plot FILE`` (``figure``, in one of
    :data:`fuzzygk.viewer.formats.FIGURE_FORMATS` by the file's
    suffix): the options of every command that prints
    a result and may draw it."""
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE",
        help=f"write {figure}: .png (150 dpi), .pdf or .svg, by the file's suffix",
    )


def add_failure_args(p, outputs: str) -> None:
    """``--overwrite-on-failure``: a failed run (exit 1) replaces the existing ``outputs``
    (a sentence's list of options); without it they are written beside them (see
    :func:`fuzzygk.recorders.outputs.failed_output`)."""
    p.add_argument(
        "--overwrite-on-failure",
        action="store_true",
        help=f"when the plan fails (exit 1), replace existing {outputs} files; by default "
        "they are left as they were and this run's go beside them as NAME.failed.SUFFIX",
    )


def add_scenario_args(p):
    p.add_argument(
        "scenario", help="scenario YAML (maps/env1.yaml), or a map file with --start/--goal"
    )
    p.add_argument(
        "--start", nargs=2, type=float, metavar=("X", "Y"), help="in --frame (default: cells)"
    )
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"), help="in --frame")
    g = p.add_argument_group("frames, start state and goal pose")
    g.add_argument(
        "--frame",
        choices=("image", "map"),
        help="of --start, --goal, --start-heading, --goal-heading: image (default, every map "
        "kind): cells, x column, y row from the top-left, the paper's heading (0 down the "
        "rows, 90 along +x); map: metres in the ROS map frame and the yaw (REP 103, "
        "counter-clockwise from +x), for a map_server YAML or a rosbag2 map",
    )
    g.add_argument(
        "--start-heading",
        type=float,
        metavar="DEG",
        help="default: the file's, else straight at the goal",
    )
    g.add_argument(
        "--start-speed",
        type=float,
        metavar="CELLS",
        help="cells per step (default: the file's, else 0, at rest)",
    )
    g.add_argument(
        "--goal-heading",
        type=float,
        metavar="DEG",
        help="heading wanted at the goal (default: any)",
    )
    g.add_argument(
        "--goal-heading-tolerance",
        type=float,
        metavar="DEG",
        help="in (0, 180] (default 14.32, i.e. 0.25 rad, nav2's yaw_goal_tolerance)",
    )
    g.add_argument(
        "--clearance",
        metavar="VALUE",
        help="safety margin kept off obstacles: 0.05m or 3cells; a bare number is metres with "
        "an SI robot or --frame map, else cells (default 0)",
    )
    add_json_and_plot_args(p, "a figure")
    p.add_argument("--zoom", action="store_true", help="zoom the --plot map to the path")
    p.add_argument(
        "--max-cells",
        type=cells_arg,
        metavar="N",
        help="refuse maps of more than N cells (default fuzzygk.maps.MAX_CELLS: "
        "64,000,000, an 8000 x 8000 map)",
    )


def cells_arg(text: str) -> int:
    """argparse type of ``--max-cells``: a whole number >= 1 (``1e8`` and ``100_000_000``
    allowed)."""
    try:
        v = float(text.replace("_", ""))
    except ValueError:
        v = 0.0
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number of cells >= 1")
    return int(v)


def check_threshold(value, option: str = "--threshold") -> float:
    """A rule-firing threshold of ``explain``, ``analyze`` and ``report``: a number in
    [0, 1], the range of a firing strength (above 1 no rule can fire, below 0 every rule
    fires; nan compares false with every strength).

    Raises
    ------
    InputError
        Naming ``option`` (exit 2).
    """
    from fuzzygk.errors import InputError

    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (ok and 0.0 <= value <= 1.0):  # nan fails both comparisons
        raise InputError(
            f"{option} = {value} must be a number in [0, 1], the range of a firing strength",
            field=option,
        )
    return float(value)


def add_robot_args(p):
    g = p.add_argument_group("robot (the cell flags are cells and steps and override --robot)")
    g.add_argument(
        "--robot",
        metavar="PRESET|FILE",
        help="a robot in SI units converted with the map's resolution: turtlebot3-burger, "
        "turtlebot3-waffle, f1tenth, or a robot YAML file (units: si or units: cells); "
        "see docs/robots.md",
    )
    g.add_argument("--length", type=float)
    g.add_argument("--width", type=float)
    g.add_argument("--max-speed", dest="max_speed", type=float)
    g.add_argument("--max-acceleration", dest="max_acceleration", type=float)
    g.add_argument("--max-rotation", dest="max_rotation_deg", type=float, metavar="DEG")
    g.add_argument("--turn-at-max-speed", dest="turn_at_max_speed", type=float)
    g.add_argument("--min-speed", dest="min_speed", type=float)
    g.add_argument("--goal-radius", dest="goal_radius", type=float)


def add_ros2_args(p, output: bool = False):
    g = p.add_argument_group("ROS 2 (when the scenario is a rosbag2 folder or an .mcap file)")
    g.add_argument(
        "--map-topic", metavar="TOPIC", help="its nav_msgs/msg/OccupancyGrid topic (default /map)"
    )
    g.add_argument(
        "--map-time",
        type=float,
        metavar="SECONDS",
        help="the last map at or before this time from the bag's start (default: the last)",
    )
    if output:
        g.add_argument(
            "--ros2-bag",
            type=Path,
            metavar="DIR",
            help="write the plan as a new rosbag2 folder (MCAP) for ros2 bag play, RViz, Foxglove",
        )
        g.add_argument(
            "--map-frame",
            metavar="FRAME",
            help="--ros2-bag's map frame (default: the input bag map's frame_id, else map)",
        )
        g.add_argument(
            "--odom-frame", metavar="FRAME", help="--ros2-bag's odometry frame (default odom)"
        )
        g.add_argument(
            "--base-frame", metavar="FRAME", help="--ros2-bag's robot frame (default base_link)"
        )
        g.add_argument(
            "--bag-start-time",
            type=float,
            metavar="SECONDS",
            help="--ros2-bag's first stamp, seconds since the epoch (default: now; give one "
            "for a bag that is the same byte for byte each run)",
        )
