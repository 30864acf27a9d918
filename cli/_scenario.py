"""The scenario and the outputs of ``fuzzygk guide`` and ``fuzzygk plan``: the scenario
file (or a map with ``--start``/``--goal``, or a rosbag2 map) with the robot overrides, the
outputs checked before any work, a figure saved aside and renamed."""

from __future__ import annotations

from pathlib import Path

from fuzzygk.errors import InputError
from fuzzygk.viewer.formats import FIGURE_FORMATS, TABLE_FORMATS, suffix_format

#: Why the guide cost is null in JSON when there is no guide sequence.
NO_GUIDE = "no guide sequence: the goal cannot be reached with this footprint"
#: ... and when the reactive planner ran.
REACTIVE = "the reactive planner (--reactive) has no guide sequence"


def scenario_of(args):
    """The scenario of a guide or plan command line."""
    return scenario_and_map(args)[0]


#: The robot override flags: the key of :func:`fuzzygk.scenario.load_scenario`'s
#: ``robot_overrides`` -> the option.
ROBOT_OPTIONS = {
    "length": "--length",
    "width": "--width",
    "max_speed": "--max-speed",
    "max_acceleration": "--max-acceleration",
    "max_rotation_deg": "--max-rotation",
    "turn_at_max_speed": "--turn-at-max-speed",
    "min_speed": "--min-speed",
    "goal_radius": "--goal-radius",
}


def scenario_and_map(args):
    """(scenario, the OccupancyMap it came from, or None when not from a rosbag2 bag)."""
    overrides = {k: getattr(args, k) for k in ROBOT_OPTIONS if getattr(args, k, None) is not None}
    try:
        return _scenario_and_map(args, overrides)
    except InputError as exc:
        option = _option_of(exc.field, overrides, args)
        if option is None:
            raise
        raise InputError(exc.problem, source="command line", field=option) from None


#: Fields of a scenario's errors -> (the argument, the flag that gives it).
_FLAG_FIELDS = {
    "time": ("map_time", "--map-time"),  # fuzzygk.recorders.ros2_map.read_occupancy_grid's
    "start": ("start", "--start"),
    "goal": ("goal", "--goal"),
    "start_heading": ("start_heading", "--start-heading"),
    "start_heading_deg": ("start_heading", "--start-heading"),
    "start_speed": ("start_speed", "--start-speed"),
    "goal_heading_deg": ("goal_heading", "--goal-heading"),
    "goal_heading_tolerance_deg": ("goal_heading_tolerance", "--goal-heading-tolerance"),
    "clearance": ("clearance", "--clearance"),
}


def _option_of(field: str | None, overrides, args) -> str | None:
    """The flag an error's ``field`` (``robot.max_speed``) names, when the value came from
    it: a robot override, or a flag of :data:`_FLAG_FIELDS`. A field of the same name in a
    file (a MovingAI header's ``width``) is the file's."""
    if field in _FLAG_FIELDS:
        name, option = _FLAG_FIELDS[field]
        return option if getattr(args, name, None) is not None else None
    if not (field or "").startswith("robot."):
        return None
    key = field.removeprefix("robot.")
    key = "max_rotation_deg" if key == "max_rotation" else key
    return ROBOT_OPTIONS[key] if key in overrides else None


def _scenario_and_map(args, overrides):
    from fuzzygk.scenario import load_scenario

    frame = getattr(args, "frame", None) or "image"
    pose = {
        "start_heading_deg": args.start_heading,
        "start_speed": args.start_speed,
        "goal_heading_deg": args.goal_heading,
        "goal_heading_tolerance_deg": args.goal_heading_tolerance,
        "clearance": args.clearance,
        "robot": args.robot,
    }
    max_cells = {} if args.max_cells is None else {"max_cells": args.max_cells}
    if is_rosbag(args.scenario):
        from fuzzygk.recorders.ros2_map import bag_scenario

        return bag_scenario(
            args.scenario,
            args.start,
            args.goal,
            topic=args.map_topic or "/map",
            time=args.map_time,
            frame=frame,
            robot_overrides=overrides or None,
            **pose,
            **max_cells,
        )
    refuse_ros2_flags(args)
    scn = load_scenario(
        args.scenario,
        start=args.start,
        goal=args.goal,
        robot_overrides=overrides or None,
        frame=frame,
        **pose,
        **max_cells,
    )
    return scn, None


def refuse_ros2_flags(args) -> None:
    """The ROS 2 map flags name nothing on a map that is not a bag: say so."""
    given = [f for f in ("map_topic", "map_time") if getattr(args, f, None) is not None]
    if given:
        raise InputError(
            f"--{given[0].replace('_', '-')} applies to a rosbag2 map only (a folder with "
            "metadata.yaml, or an .mcap file)",
            source=args.scenario,
        )


def is_rosbag(path: str) -> bool:
    """A rosbag2 recording as the scenario: a folder, an .mcap file, or a .db3 file (its
    folder's bag), as :func:`fuzzygk.recorders.ros2_map.is_rosbag` says (not imported: a
    plan on a map loads no recorder)."""
    p = Path(path)
    return p.is_dir() or p.name.lower().endswith((".mcap", ".db3", ".mcap.zstd", ".db3.zstd"))


def save_figure(fig, path: Path):
    """Write ``fig`` to ``path`` (aside, then renamed) and close it, an error or not: pyplot
    keeps every figure it made open until it is closed."""
    import matplotlib.pyplot as plt

    from fuzzygk.recorders.outputs import atomic

    try:
        with atomic(path, option="--plot") as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight", format=figure_format(path))
    finally:
        plt.close(fig)


def figure_format(path: Path) -> str:
    return suffix_format(path, FIGURE_FORMATS, "--plot")


def inputs_of(scn, args) -> dict:
    """What a guide or plan run reads, for :func:`fuzzygk.recorders.outputs.check_outputs`."""
    return {
        "the scenario": scn.source,
        "the scenario's map": scn.map.source,
        "the bag": args.scenario if is_rosbag(args.scenario) else None,
        "the rule base": getattr(args, "rule_base", None),
    }


def check_scenario_outputs(scn, args, options) -> None:
    """Every output of ``options`` (``--plot`` ...) checked before any work (see
    :func:`fuzzygk.recorders.outputs.check_outputs`); formats checked by suffix first."""
    outputs = {f"--{o.replace('_', '-')}": getattr(args, o, None) for o in options}
    if not any(p is not None for p in outputs.values()):
        return
    if args.plot is not None:
        figure_format(args.plot)
    suffix_format(getattr(args, "table", None), TABLE_FORMATS, "--table")
    from fuzzygk.recorders.outputs import check_outputs

    check_outputs(outputs, inputs_of(scn, args), folders={"--ros2-bag"})
