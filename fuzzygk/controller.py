"""The fuzzy turn controller of one plan, its inputs measured by name (paper section 4).

"The forward distance (F) will be selected as the minimum value of the distance from the
left front end (FL) and the right front end (FR) of the mobile robot to the obstacles in
front. ... The mobile robot's left front end detects the distance to the left front 45°
direction of the obstacle (LFN) and detects the distance to the left front 45° after
traveling forward at the current speed (LFE). The right front obstacle measurement
method is the same (RFN, RFE). In addition, the deviation angle between the current
direction of the mobile robot and the direction of the target point, and the distance of
the current position from the target point (DG)." The previous turn is the eighth input.

:data:`CONTROLLER_INPUTS` says how each input is measured, keyed by the rule base's input
names; :func:`bind_inputs` checks a rule base against it (any order, no other names), and
:class:`TurnController` fills the inputs by name each step, in arrays of its own.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from . import angles
from ._controller_kernels import sense_and_evaluate as _sense_and_evaluate
from .errors import InputError
from .footprint import ObstacleDistances
from .fuzzy import STATUS_NO_RULE_FIRED, STATUS_OK, FuzzySystem
from .fuzzy._kernel import evaluate_flat as _evaluate_flat
from .motion import DIAGONAL_WEIGHT

# The angle functions are numba functions; run once per step from Python, their plain
# Python form (the same code, py_func) saves the dispatch (about 0.3 us a call).
_bearing = getattr(angles.bearing, "py_func", angles.bearing)
_difference = getattr(angles.difference, "py_func", angles.difference)

__all__ = [
    "CONTROLLER_INPUTS",
    "Measure",
    "Proposal",
    "Readings",
    "SENSORS",
    "StepContext",
    "TurnController",
    "bind_inputs",
    "measure",
]


#: The obstacle distances, in the order the sensors write them (F comes before them).
SENSORS = tuple(f.name for f in dataclasses.fields(ObstacleDistances))


class Readings(
    NamedTuple(
        "Readings",
        [
            ("F", float),
            *((name, float) for name in SENSORS),
            ("heading_deviation", float),
            ("target_distance", float),
            ("previous_turn", float),
            ("goal_distance", float),
            ("pace", float),
        ],
    )
):
    """What the robot measures at one step, in cells and radians (paper section 4).

    F is the forward distance, min(FL, FR); the fields after it are the obstacle distances
    of :class:`fuzzygk.footprint.ObstacleDistances` (:data:`SENSORS`): FL, FR from the left
    and right front corners straight ahead; LFN, RFN from the same corners 45 degrees to
    the left and right; LFE, RFE the same after one step forward at the current speed.
    Then ``heading_deviation``, ``wrap(bearing to the temporary target - heading)``
    (positive = target to the left); ``target_distance`` to the temporary target;
    ``previous_turn``, the previous step's turn; ``goal_distance`` along the guide sequence
    (straight, once the goal is in sight); ``pace``, ``max(speed, cruise_floor)``: the
    obstacle distances are divided by it (steps to reach the obstacle at the current pace).
    """

    __slots__ = ()

    @property
    def front(self) -> float:
        """min(F, w LFE, w RFE): the free distance ahead that the speed law brakes for
        (``w`` = :data:`fuzzygk.motion.DIAGONAL_WEIGHT`)."""
        return min(self.FL, self.FR, DIAGONAL_WEIGHT * self.LFE, DIAGONAL_WEIGHT * self.RFE)


@dataclass(frozen=True)
class Measure:
    """How one controller input is measured: a :class:`Readings` field divided by a
    :class:`~fuzzygk.robot.Robot` attribute (``per``), or by the current pace
    (``per="pace"``: :attr:`Readings.pace`), or taken as it is (None)."""

    what: str
    reading: str
    per: str | None = None

    def value(self, readings: Readings, robot) -> float:
        """The input's value at one step."""
        if self.per == "pace":
            return getattr(readings, self.reading) / readings.pace
        return getattr(readings, self.reading) / _divisor(self, robot)


def _divisor(m: Measure, robot) -> float:
    return 1.0 if m.per is None or m.per == "pace" else getattr(robot, m.per)


#: Rule-base input name -> how the planner measures it. The obstacle distances are in
#: steps at the current pace (cells / max(speed, cruise floor)): an obstacle is near when
#: the robot would reach it in a step or two, whatever its top speed; the distance to the
#: goal in steps at full speed, the heading deviation in radians, the previous turn as a
#: share of max_rotation (the universes of ``fuzzygk/fuzzy/rulebase.toml``). Read-only.
CONTROLLER_INPUTS = MappingProxyType(
    {
        "F": Measure("front distance min(FL, FR), steps at the current pace", "F", "pace"),
        "LFN": Measure("left-front 45 deg distance, steps at the current pace", "LFN", "pace"),
        "RFN": Measure("right-front 45 deg distance, steps at the current pace", "RFN", "pace"),
        "LFE": Measure("LFN one step ahead, steps at the current pace", "LFE", "pace"),
        "RFE": Measure("RFN one step ahead, steps at the current pace", "RFE", "pace"),
        "HE": Measure("heading deviation to the temporary target, radians", "heading_deviation"),
        "DG": Measure("distance to the goal along the guide, steps", "goal_distance", "max_speed"),
        "PT": Measure("previous turn / max_rotation", "previous_turn", "max_rotation"),
    }
)


def bind_inputs(fis: FuzzySystem) -> tuple[Measure, ...]:
    """The measure of each of ``fis``'s inputs, in its input order.

    Raises
    ------
    InputError
        The rule base's inputs are not exactly the names of :data:`CONTROLLER_INPUTS`
        (in any order); the message names the unknown and the missing ones.
    """
    names = fis.input_names
    unknown = [n for n in names if n not in CONTROLLER_INPUTS]
    missing = [n for n in CONTROLLER_INPUTS if n not in names]
    if unknown or missing:
        raise InputError(
            f"the rule base's inputs must be the planner's measurements "
            f"{', '.join(CONTROLLER_INPUTS)} (in any order)"
            + (f"; unknown: {', '.join(unknown)}" if unknown else "")
            + (f"; missing: {', '.join(missing)}" if missing else ""),
            source=fis.source,
            field="inputs",
        )
    return tuple(CONTROLLER_INPUTS[n] for n in names)


class StepContext(NamedTuple):
    """What :func:`measure` takes from the step loop rather than from the map."""

    #: The turn of the step before (the rule base's PT), radians.
    previous_turn: float
    #: The distance to the goal along the guide (DG), cells.
    goal_distance: float
    #: The robot's cruise floor speed (:attr:`fuzzygk.robot.Robot.cruise_floor`).
    cruise_floor: float


def measure(footprint, pose, target, context: StepContext, max_range: float, out) -> Readings:
    """One step's :class:`Readings` at ``pose`` = (x, y, heading, speed).

    ``footprint`` is a :class:`~fuzzygk.footprint.FootprintOnGrid`; ``target`` the
    temporary target (x, y); obstacle distances are capped at ``max_range`` cells; ``out``
    is a (6,) float64 array the sensors write.
    """
    x, y, a, v = pose
    tx, ty = target
    previous_turn, goal_distance, floor = context
    footprint.sense(x, y, a, v, max_range, out)
    sensed = out.tolist()  # in SENSORS order, FL and FR first
    deviation = _difference(_bearing(x, y, tx, ty), a)
    distance = math.hypot(tx - x, ty - y)
    forward = min(sensed[0], sensed[1])
    return Readings(
        forward, *sensed, deviation, distance, previous_turn, goal_distance, max(v, floor)
    )


class Proposal(NamedTuple):
    """The controller's turn for one step, before the kinematic limits."""

    #: Radians; positive turns left.
    turn: float
    #: The defuzzified output (turn / max_rotation); 0.0 when no rule fired.
    crisp: float
    fired: bool
    #: Why the turn is not the fuzzy one ("" when it is).
    fallback: str


class TurnController:
    """The fuzzy turn controller of one plan.

    The :class:`~fuzzygk.fuzzy.FuzzySystem` is shared, read-only; the buffers it evaluates
    in are this controller's own (:meth:`FuzzySystem.buffers`), so plans on different
    threads never share one.

    Parameters
    ----------
    fis : FuzzySystem
    robot : Robot

    Raises
    ------
    InputError
        From :func:`bind_inputs`.
    """

    def __init__(self, fis: FuzzySystem, robot):
        self.fis = fis
        self.robot = robot
        self.measures = bind_inputs(fis)
        self.buffers = b = fis.buffers()
        # FuzzySystem.evaluate_buffers(b)'s kernel and arguments, taken once
        self._packed = fis.flat_arguments(b)
        self._rot = robot.max_rotation
        # the traced arrays lie end to end at the start of the flat buffer (Buffers.flat)
        sizes = [b.inputs.size, b.memberships.size, b.strengths.size, b.aggregated.size]
        ends = np.cumsum(sizes).tolist()
        self._spans = tuple(zip([0, *ends[:-1]], ends))
        self._traced = b.flat[: ends[-1]]
        # each input as (Readings field index, divisor or None for the pace):
        # Measure.value without lookups
        self._fill = tuple(
            (Readings._fields.index(m.reading), None if m.per == "pace" else _divisor(m, robot))
            for m in self.measures
        )
        # step()'s kernel arguments: the readings row, each input's field and divisor (NaN:
        # the pace), and the fuzzy kernel's arrays (the inputs lie first in the flat one)
        self._row = np.zeros(len(Readings._fields))
        self._step_arrays = (
            self._row,
            np.array([field for field, _ in self._fill], dtype=np.int64),
            np.array([math.nan if d is None else float(d) for _, d in self._fill]),
            *self._packed,
        )

    def propose(self, readings: Readings) -> Proposal:
        """Fill the inputs by name, evaluate, and turn: the fuzzy turn scaled by
        max_rotation, or, when no rule fired (or an input was NaN), straight at the
        temporary target within max_rotation."""
        inputs = self.buffers.inputs
        pace = readings.pace
        for i, (field, divisor) in enumerate(self._fill):
            inputs[i] = readings[field] / (pace if divisor is None else divisor)
        crisp, status = _evaluate_flat(*self._packed)  # Python float and int
        rot = self._rot
        if status == STATUS_OK:
            return Proposal(crisp * rot, crisp, True, "")
        why = "no rule fired: steer at target" if status == STATUS_NO_RULE_FIRED else "nan input"
        turn = min(max(readings.heading_deviation, -rot), rot)
        return Proposal(turn, crisp, False, why)

    def step(self, footprint, pose, target, context: StepContext, max_range: float):
        """:func:`measure` then :meth:`propose`, the same numbers, in one kernel call
        (:func:`fuzzygk._controller_kernels.sense_and_evaluate`); ``footprint`` is a
        :class:`~fuzzygk.footprint.FootprintOnGrid`.

        Returns
        -------
        proposal : Proposal
        deviation : float
            :attr:`Readings.heading_deviation`.
        front : float
            :attr:`Readings.front`.
        """
        x, y, a, v = pose
        tx, ty = target
        previous_turn, goal_distance, floor = context
        deviation = _difference(_bearing(x, y, tx, ty), a)
        distance = math.hypot(tx - x, ty - y)
        pace = floor if floor > v else v  # max(v, floor)
        crisp, status = _sense_and_evaluate(
            footprint.grid, x, y, a, v, footprint.length, footprint.width, max_range,
            deviation, distance, previous_turn, goal_distance, pace, *self._step_arrays,
        )  # fmt: skip
        fl, fr, _, _, lfe, rfe = self._row[1:7].tolist()
        front = min(fl, fr, DIAGONAL_WEIGHT * lfe, DIAGONAL_WEIGHT * rfe)
        rot = self._rot
        if status == STATUS_OK:
            return Proposal(crisp * rot, crisp, True, ""), deviation, front
        why = "no rule fired: steer at target" if status == STATUS_NO_RULE_FIRED else "nan input"
        turn = min(max(deviation, -rot), rot)
        return Proposal(turn, crisp, False, why), deviation, front

    def snapshot(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Copies of the last evaluation's inputs, memberships, strengths and aggregated set."""
        b = self.buffers
        return b.inputs.copy(), b.memberships.copy(), b.strengths.copy(), b.aggregated.copy()

    def traced(self) -> np.ndarray:
        """One copy of the last evaluation's inputs, memberships, strengths and aggregated
        set, end to end (:meth:`trace_spans` cuts it): the step log's copy per step."""
        return self._traced.copy()

    def trace_spans(self) -> tuple[tuple[int, int], ...]:
        """The (start, stop) of the inputs, memberships, strengths and aggregated set in
        :meth:`traced`'s array."""
        return self._spans
