"""A robot in SI units, and the presets, turned into the paper's cells and steps.

The planner works in cells (one cell is ``resolution`` metres, the map's) and steps (one
step is ``period`` seconds, 0.1 s by default, the recordings' step). A robot given in SI
units is converted with the map's resolution ``res`` and the period ``T``:

=====================  ==============  ==============================================
SI key                 unit            cells and steps
=====================  ==============  ==============================================
``length``, ``width``  m               ``m / res`` cells (``length`` along the heading)
``max_speed``          m/s             ``v * T / res`` cells per step
``min_speed``          m/s             ``v * T / res`` cells per step (cruise floor)
``max_acceleration``   m/s^2           ``a * T**2 / res`` cells per step, per step
``max_rotation_rate``  rad/s           ``w * T`` radians per step (at most pi)
``max_rotation_rate_deg``  deg/s       the same in degrees per second
``min_turning_radius`` m               the per-step turn at the cruise floor ``v``:
                                       ``2 asin(v T / (2 R))`` (see below)
``turn_at_max_speed``  ratio (0, 1]    unchanged (:class:`fuzzygk.robot.Robot`)
``goal_radius``        m               ``m / res`` cells
``turn_in_place``      true/false      unchanged
``period``             s               ``Robot.period`` (default 0.1)
=====================  ==============  ==============================================

One of ``max_rotation_rate``, ``max_rotation_rate_deg`` and ``min_turning_radius`` is
needed. A car (``turn_in_place: false``) is better given by its turning radius ``R``: a
robot moving ``v`` cells a step and turning ``phi`` a step drives a polygon inscribed in a
circle of radius ``v / (2 sin(phi / 2))`` (:attr:`fuzzygk.robot.Robot.min_turning_radius`),
so ``phi = 2 asin(v T / (2 R))`` at the cruise floor ``v`` gives the robot the radius ``R``
there; ``max_rotation`` is that turn divided by the share :meth:`~fuzzygk.robot.Robot.turn_limit`
keeps at ``v``.

Presets (:data:`PRESETS`), each with the nav2 ``xy_goal_tolerance`` default of 0.25 m as
its goal radius:

``turtlebot3-burger``
    ROBOTIS e-Manual, TurtleBot3 specifications: 138 mm long, 178 mm wide, maximum
    translational velocity 0.22 m/s, maximum rotational velocity 2.84 rad/s.
``turtlebot3-waffle``
    ROBOTIS e-Manual: 281 mm long, 306 mm wide, 0.26 m/s, 1.82 rad/s.
``f1tenth``
    A 1:10 Ackermann car of the F1TENTH class (0.58 m long, 0.30 m wide, wheelbase
    0.33 m, steering up to 0.4189 rad = 24 degrees), driven at indoor speeds: 1.5 m/s
    at most, never slower than 0.5 m/s once moving (it cannot turn in place), its
    minimum turning radius ``R = wheelbase / tan(steering) = 0.741 m``; at 0.5 m/s and
    0.1 s a step that is a turn of ``2 asin(0.05 / (2 * 0.741)) = 0.0675`` rad (3.87
    degrees) a step, the same at every speed (``turn_at_max_speed`` 1: the radius grows
    with the speed, a lateral acceleration of ``1.5 * 0.675 = 1.0`` m/s^2 at 1.5 m/s).

The TurtleBot3 acceleration is not among ROBOTIS' specifications: 1.0 m/s^2 is taken for
all three presets.

A robot file (``--robot robot.yaml``) is a YAML mapping with ``units: si`` and the SI
keys, or ``units: cells`` and the cell keys of a scenario file's ``robot`` section
(:data:`fuzzygk.scenario.ROBOT_KEYS`); a scenario file's ``robot`` section may say
``units: si`` the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .checks import MAX_TEXT_BYTES, read_input_text, short_repr
from .errors import InputError

__all__ = [
    "SI_KEYS",
    "PRESETS",
    "DEFAULT_PERIOD",
    "GOAL_TOLERANCE",
    "preset",
    "robot_spec",
    "si_robot_fields",
]

#: Seconds per step when a robot gives no ``period``.
DEFAULT_PERIOD = 0.1
#: nav2's ``xy_goal_tolerance`` default, metres: the presets' goal radius.
GOAL_TOLERANCE = 0.25

#: The SI keys of a robot and their units.
SI_KEYS = {
    "length": "m",
    "width": "m",
    "max_speed": "m/s",
    "max_acceleration": "m/s^2",
    "max_rotation_rate": "rad/s",
    "max_rotation_rate_deg": "deg/s",
    "min_turning_radius": "m",
    "turn_at_max_speed": "ratio in (0, 1]",
    "min_speed": "m/s",
    "goal_radius": "m",
    "turn_in_place": "true/false",
    "period": "s",
}
#: The SI keys every SI robot gives.
_REQUIRED = ("length", "width", "max_speed", "max_acceleration")
_ROTATIONS = ("max_rotation_rate", "max_rotation_rate_deg", "min_turning_radius")

#: The presets, in SI units (sources in the module docstring).
PRESETS: dict[str, dict[str, Any]] = {
    "turtlebot3-burger": {
        "length": 0.138,
        "width": 0.178,
        "max_speed": 0.22,
        "max_acceleration": 1.0,
        "max_rotation_rate": 2.84,
        "goal_radius": GOAL_TOLERANCE,
    },
    "turtlebot3-waffle": {
        "length": 0.281,
        "width": 0.306,
        "max_speed": 0.26,
        "max_acceleration": 1.0,
        "max_rotation_rate": 1.82,
        "goal_radius": GOAL_TOLERANCE,
    },
    "f1tenth": {
        "length": 0.58,
        "width": 0.30,
        "max_speed": 1.5,
        "min_speed": 0.5,
        "max_acceleration": 1.0,
        "min_turning_radius": 0.33 / math.tan(0.4189),
        "turn_at_max_speed": 1.0,
        "turn_in_place": False,
        "goal_radius": GOAL_TOLERANCE,
    },
}


def preset(name: str) -> dict[str, Any]:
    """The robot block (``units: si`` and the SI keys) of preset ``name``.

    Raises
    ------
    InputError
        An unknown name, the message listing the presets.
    """
    if name not in PRESETS:
        raise InputError(
            f"unknown robot preset {name!r}; presets: {', '.join(PRESETS)} (or a robot YAML "
            "file with units: si)",
            field="--robot",
        )
    return {"units": "si", **PRESETS[name]}


def robot_spec(text: str) -> tuple[dict[str, Any], str]:
    """(robot block, where it came from) of ``--robot``: a preset name or a robot YAML file.

    The block holds ``units`` (``si`` or ``cells``) and that unit's keys; it is checked
    when the map it is converted with is known (:func:`si_robot_fields`).
    """
    if text in PRESETS:
        return preset(text), f"preset {text}"
    path = Path(text)
    if path.suffix.lower() not in (".yaml", ".yml"):
        preset(text)  # raises: neither a preset nor a YAML file
    from .maps import parse_yaml_mapping

    source = str(path)
    doc = parse_yaml_mapping(
        read_input_text(path, source, max_bytes=MAX_TEXT_BYTES, what="robot file"),
        source,
        error=InputError,
    )
    if doc.get("units") not in ("si", "cells"):
        raise InputError(
            f"units = {short_repr(doc.get('units'))}: a robot file says units: si (metres, "
            "seconds) or units: cells (cells, steps)",
            source=source,
            field="units",
        )
    return dict(doc), source


def _positive(spec: Mapping[str, Any], key: str, source, prefix: str) -> float:
    value = spec[key]
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and value > 0):
        raise InputError(
            f"{key} = {short_repr(value)} must be a finite number > 0 ({SI_KEYS[key]})",
            source=source,
            field=f"{prefix}{key}",
        )
    return float(value)


def si_robot_fields(
    spec: Mapping[str, Any], resolution: float, *, source: str | None = None, prefix: str = ""
) -> dict[str, Any]:
    """The :class:`~fuzzygk.robot.Robot` fields (cells, steps, radians) of an SI robot.

    Parameters
    ----------
    spec : mapping
        SI keys (:data:`SI_KEYS`); a ``units`` key, if there, must be ``si``.
    resolution : float
        Metres per cell of the map the robot plans on.
    source, prefix : str
        Named in errors: the file, and the field's prefix (``robot.``).

    Raises
    ------
    InputError
        Naming the key: an unknown key, a missing one, a value that is not a finite number
        > 0 (``turn_in_place`` not true/false), a turn of more than pi a step.
    """
    import difflib

    for key in spec:
        if key != "units" and key not in SI_KEYS:
            close = difflib.get_close_matches(str(key), list(SI_KEYS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise InputError(
                f"unknown SI robot key '{key}'{hint}; allowed: {', '.join(SI_KEYS)}",
                source=source,
                field=f"{prefix}{key}",
            )
    if spec.get("units", "si") != "si":
        raise InputError(
            f"units = {short_repr(spec['units'])}, expected si", source=source, field="units"
        )
    for key in _REQUIRED:
        if key not in spec:
            raise InputError(
                f"an SI robot needs {key} ({SI_KEYS[key]})", source=source, field=f"{prefix}{key}"
            )
    rotations = [k for k in _ROTATIONS if k in spec]
    if len(rotations) != 1:
        raise InputError(
            f"an SI robot needs one of {', '.join(_ROTATIONS)}, got "
            f"{', '.join(rotations) or 'none'}",
            source=source,
            field=f"{prefix}{(rotations or _ROTATIONS)[-1]}",
        )
    num = {
        k: _positive(spec, k, source, prefix) for k in spec if k in SI_KEYS and k != "turn_in_place"
    }
    if "turn_in_place" in spec and not isinstance(spec["turn_in_place"], bool):
        raise InputError(
            f"turn_in_place = {short_repr(spec['turn_in_place'])} must be true or false",
            source=source,
            field=f"{prefix}turn_in_place",
        )
    res, period = float(resolution), num.get("period", DEFAULT_PERIOD)
    fields: dict[str, Any] = {"period": period}
    for key in ("length", "width", "goal_radius"):
        if key in num:
            fields[key] = num[key] / res
    for key in ("max_speed", "min_speed"):
        if key in num:
            fields[key] = num[key] * period / res
    fields["max_acceleration"] = num["max_acceleration"] * period**2 / res
    if "turn_at_max_speed" in num:
        fields["turn_at_max_speed"] = num["turn_at_max_speed"]
    if "turn_in_place" in spec:
        fields["turn_in_place"] = spec["turn_in_place"]
    key = rotations[0]
    if key == "min_turning_radius":
        fields["max_rotation"] = _rotation_of_radius(fields, num[key] / res)
    else:
        rate = num[key] if key == "max_rotation_rate" else math.radians(num[key])
        fields["max_rotation"] = rate * period
    if fields["max_rotation"] > math.pi:
        raise InputError(
            f"{key} = {num[key]:g} {SI_KEYS[key]} turns {fields['max_rotation']:.3g} rad in one "
            f"step of {period:g} s; at most pi: give a shorter period or a slower turn",
            source=source,
            field=f"{prefix}{key}",
        )
    return fields


def _rotation_of_radius(fields: Mapping[str, Any], radius: float) -> float:
    """``max_rotation`` (radians a step at speed 0) that gives a Robot of ``fields`` the
    turning radius ``radius`` cells at its cruise floor."""
    v_max = fields["max_speed"]
    v = fields.get("min_speed", min(fields["max_acceleration"], v_max))
    chord = min(v / (2.0 * radius), 1.0)
    turn = 2.0 * math.asin(chord)
    share = 1.0 - (1.0 - fields.get("turn_at_max_speed", 0.5)) * min(v / v_max, 1.0)
    return turn / share
