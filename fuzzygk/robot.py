"""The mobile robot and its kinematic limits (paper section 2).

Angles follow the paper's Table 1: a heading ``a`` points along the unit vector
``(sin a, cos a)`` in map coordinates (x = column, y = row, origin top-left), so a
step from ``(x, y)`` to ``(x + dx, y + dy)`` has heading ``atan2(dx, dy)``. In that
frame ``a + pi/2`` is the robot's left, and a positive turn turns left.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .checks import short_repr
from .errors import InputError


@dataclass(frozen=True)
class Robot:
    """A rectangular robot of ``length`` x ``width`` cells with speed and turn limits.

    Parameters
    ----------
    length, width : float
        Footprint in cells; ``length`` lies along the heading.
    max_speed : float
        Cells per step.
    max_acceleration : float
        Largest change of speed between two steps, in cells per step.
    max_rotation : float
        Largest turn in one step, in radians, allowed at the lowest speed.
    turn_at_max_speed : float
        The share of ``max_rotation`` still allowed at ``max_speed``. The paper says
        "large corners only occur when the speed is reduced" but gives no formula; we
        take the turn limit linear in speed (:meth:`turn_limit`). 0.5 fits Table 1,
        whose largest turn at speed 10 is 25 degrees with a 60 degree maximum.
    min_speed : float, optional
        The cruise floor: the robot drives no slower than this except to brake to a stop
        (``turn_in_place``); a robot that cannot turn in place never slows below it.
        Default: ``min(max_acceleration, max_speed)``.
    goal_radius : float, optional
        Radius of the goal region. Default: the robot's diagonal (paper section 2).
    turn_in_place : bool
        True (default): the robot may brake to a stop and turn on the spot at speed 0, by
        up to ``turn_limit(0) = max_rotation`` a step, as a differential-drive robot (the
        paper's robot: its turn limit grows as the speed drops, "large corners only occur
        when the speed is reduced"). The planner then starts a robot at rest by turning it
        toward its route, stops before a narrow sharp corner and turns there, and keeps a
        way to stop clear at every step. False: a car-like robot that never drives slower
        than ``min_speed`` once moving and turns only on arcs.
    period : float
        Seconds per step (default 0.1, the recordings' step): what turns cells per step
        into metres per second (with the map's resolution, :mod:`fuzzygk.units`) in the
        outputs. The planner itself works in steps and never reads it.

    Raises
    ------
    InputError
        Naming the field: a number that is not finite or out of its range; the sizes,
        speeds, acceleration and goal radius lie in [:data:`SMALLEST`, :data:`LARGEST`]
        = [1e-6, 1e6] cells, ``max_rotation`` in [1e-6, pi] radians, ``period`` in
        (0, 1e6] seconds.
    """

    length: float = 10.0
    width: float = 10.0
    max_speed: float = 10.0
    max_acceleration: float = 3.0
    max_rotation: float = math.radians(60.0)
    turn_at_max_speed: float = 0.5
    min_speed: float | None = None
    goal_radius: float | None = None
    turn_in_place: bool = True
    period: float = 0.1

    def __post_init__(self):
        for name in self.__dataclass_fields__:  # numpy scalars are stored as Python numbers
            value = getattr(self, name)
            if isinstance(value, np.generic):
                object.__setattr__(self, name, value.item())
        self.validate()

    def validate(self, source: str | None = None) -> None:
        """Raise :class:`InputError` naming the field when a parameter is impossible: each
        number finite and in its range (:data:`SMALLEST` to :data:`LARGEST` cells for the
        sizes, speeds, acceleration and goal radius)."""
        for name, (low, high, words) in _RANGES.items():
            value = getattr(self, name)
            if value is None and name in _OPTIONAL:
                continue
            problem = _range_problem(value, low, high, words)
            if problem is None and name == "min_speed" and value > self.max_speed:
                problem = f"must be in (0, max_speed = {self.max_speed:g}]"
            if problem is not None:
                raise InputError(
                    f"robot {name} = {short_repr(value)} {problem}", source=source, field=name
                )
        problem = _range_problem(self.period, 0.0, LARGEST, f"(0, {LARGEST:g}] seconds")
        if problem is not None:
            raise InputError(
                f"robot period = {short_repr(self.period)} {problem}", source=source, field="period"
            )
        if not isinstance(self.turn_in_place, (bool, np.bool_)):
            raise InputError(
                f"robot turn_in_place = {short_repr(self.turn_in_place)} must be true or false",
                source=source,
                field="turn_in_place",
            )

    # -- derived quantities -------------------------------------------------------------
    @property
    def diagonal(self) -> float:
        return math.hypot(self.length, self.width)

    @property
    def half_diagonal(self) -> float:
        """Radius of the disc that holds the footprint in every orientation."""
        return 0.5 * self.diagonal

    @property
    def cruise_floor(self) -> float:
        """The lowest speed the planner cruises at (``min_speed`` or its default); a robot
        that turns in place goes slower only to stop."""
        if self.min_speed is not None:
            return float(self.min_speed)
        return float(min(self.max_acceleration, self.max_speed))

    @property
    def goal_region_radius(self) -> float:
        return float(self.goal_radius) if self.goal_radius is not None else self.diagonal

    def turn_limit(self, speed: float) -> float:
        """Largest |turn| in one step at ``speed``: linear from ``max_rotation`` at speed 0
        down to ``turn_at_max_speed * max_rotation`` at ``max_speed``."""
        s = min(max(speed / self.max_speed, 0.0), 1.0)
        return self.max_rotation * (1.0 - (1.0 - self.turn_at_max_speed) * s)

    @property
    def min_turning_radius(self) -> float:
        """r of the turning price (paper eq. 3).

        A robot moving ``v`` cells per step and turning ``phi`` per step drives a regular
        polygon inscribed in a circle of radius ``v / (2 sin(phi / 2))``. With the turn
        limit of :meth:`turn_limit` this radius grows with ``v``, so its minimum is at the
        lowest speed the planner uses, ``cruise_floor``:
        ``r = v_min / (2 sin(turn_limit(v_min) / 2))``.
        """
        v = self.cruise_floor
        return v / (2.0 * math.sin(0.5 * self.turn_limit(v)))

    def as_dict(self) -> dict:
        d = asdict(self)
        d["max_rotation_deg"] = math.degrees(self.max_rotation)
        d["goal_region_radius"] = self.goal_region_radius
        d["min_turning_radius"] = self.min_turning_radius
        d["cruise_floor"] = self.cruise_floor
        return d


def _finite_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _range_problem(value, low: float, high: float, words: str) -> str | None:
    """What is wrong with ``value`` for a range from ``low`` to ``high`` (``words``, the
    range as the message gives it); None when nothing is."""
    if not _finite_number(value):
        return "must be a finite number"
    if value <= 0:
        return "must be > 0"
    if not low <= value <= high:
        return f"must be in {words}"
    return None


#: The smallest and largest size, speed, acceleration and goal radius of a robot, in cells
#: (cells per step for the speeds): far beyond any map in both directions, and close enough
#: to 1 that the squares and quotients the planner takes of them stay finite.
SMALLEST, LARGEST = 1e-6, 1e6
_CELLS = f"[{SMALLEST:g}, {LARGEST:g}] cells"

#: Robot number fields: (smallest, largest, the range in words); every one must also be
#: > 0, and min_speed at most max_speed.
_RANGES = {
    "length": (SMALLEST, LARGEST, _CELLS),
    "width": (SMALLEST, LARGEST, _CELLS),
    "max_speed": (SMALLEST, LARGEST, f"{_CELLS} per step"),
    "max_acceleration": (SMALLEST, LARGEST, f"{_CELLS} per step"),
    "max_rotation": (SMALLEST, math.pi, f"[{SMALLEST:g}, pi] radians"),
    "turn_at_max_speed": (0.0, 1.0, "(0, 1]"),
    "min_speed": (SMALLEST, LARGEST, f"{_CELLS} per step (and at most max_speed)"),
    "goal_radius": (SMALLEST, LARGEST, _CELLS),
}
#: The fields that may be None (derived).
_OPTIONAL = ("min_speed", "goal_radius")
