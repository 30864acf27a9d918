"""Every step of a fuzzy plan against the robot's limits: the checks of
``tests/fuzzygk/test_planner.py`` (``assert_every_step_within_limits``) as a function that
lists what it finds instead of stopping at the first, so the robustness benchmark can count
violations over hundreds of plans.

For each step ``k`` (rows 2..) of a :class:`fuzzygk.planner.StepTable`, with ``v`` its speed
and ``v0`` the speed before it:

* ``speed``: ``0 <= v <= max_speed``;
* ``acceleration``: ``|v - v0| <= max_acceleration``;
* ``turn``: ``|turn| <= robot.turn_limit(v)``, the limit at the new speed;
* ``kinematics``: the pose follows the model of Table 1: heading ``+= turn``, then position
  ``+= v (sin, cos)(heading)``;
* ``footprint``: the swept footprint of the step (turn in place, then straight:
  :meth:`fuzzygk.footprint.FootprintOnGrid.step_collides`) is clear and on the map.

A tolerance of :data:`TOLERANCE` absorbs rounding on the limits (the planner's turns sit
exactly on the limit when clipped).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fuzzygk.footprint import FootprintOnGrid

#: Slack on the limits (speed, acceleration: cells per step; turn: radians).
TOLERANCE = 1e-9
#: Slack on the kinematic model's position (cells) and heading (radians).
MODEL_TOLERANCE = 1e-6
#: The limits, in the order they are checked.
LIMITS = ("speed", "acceleration", "turn", "kinematics", "footprint")


@dataclass(frozen=True)
class Violation:
    """One step outside one limit.

    Attributes
    ----------
    step : int
        The step's number (``table.step``).
    limit : str
        One of :data:`LIMITS`.
    value, bound : float
        What the step did and what the limit allows (for ``kinematics``: the position or
        heading error and its tolerance; for ``footprint``: 1 and 0).
    """

    step: int
    limit: str
    value: float
    bound: float

    def __str__(self) -> str:
        return f"step {self.step}: {self.limit} {self.value:.6g} > {self.bound:.6g}"


def _model_error(t, k: int) -> tuple[float, float]:
    """(position error, heading error) of step ``k`` against the kinematic model."""
    a = float(t.angle[k - 1] + t.turn[k])
    v = float(t.speed[k])
    ex = float(t.x[k]) - (float(t.x[k - 1]) + v * math.sin(a))
    ey = float(t.y[k]) - (float(t.y[k - 1]) + v * math.cos(a))
    return math.hypot(ex, ey), abs(math.remainder(a - float(t.angle[k]), 2.0 * math.pi))


def step_violations(result, footprint: FootprintOnGrid | None = None) -> list[Violation]:
    """Every step of ``result`` (a :class:`fuzzygk.planner.PlanResult`) outside a limit.

    Parameters
    ----------
    result : PlanResult
    footprint : FootprintOnGrid, optional
        The robot on the scenario's grid (built when not given; pass one to check many
        plans of one map without re-checking the grid each time).

    Returns
    -------
    list of Violation
        In step order, then :data:`LIMITS` order; empty when every step is within limits.
    """
    t, robot = result.table, result.scenario.robot
    if footprint is None:
        footprint = FootprintOnGrid(result.scenario.map.grid, robot.length, robot.width)
    out = []
    for k in range(1, len(t)):
        step, v, v0 = int(t.step[k]), float(t.speed[k]), float(t.speed[k - 1])
        if not -TOLERANCE <= v <= robot.max_speed + TOLERANCE:
            out.append(Violation(step, "speed", v, robot.max_speed))
        if abs(v - v0) > robot.max_acceleration + TOLERANCE:
            out.append(Violation(step, "acceleration", abs(v - v0), robot.max_acceleration))
        limit = robot.turn_limit(v)
        if abs(float(t.turn[k])) > limit + TOLERANCE:
            out.append(Violation(step, "turn", abs(float(t.turn[k])), limit))
        pos, head = _model_error(t, k)
        if pos > MODEL_TOLERANCE or head > MODEL_TOLERANCE:
            out.append(Violation(step, "kinematics", max(pos, head), MODEL_TOLERANCE))
        pose0 = (float(t.x[k - 1]), float(t.y[k - 1]), float(t.angle[k - 1]))
        pose1 = (float(t.x[k]), float(t.y[k]), float(t.angle[k]))
        if footprint.step_collides(*pose0, *pose1):
            out.append(Violation(step, "footprint", 1.0, 0.0))
    return out


def violation_counts(violations) -> dict[str, int]:
    """How many violations of each limit, every limit of :data:`LIMITS` listed."""
    names = [v.limit for v in violations]
    return {name: names.count(name) for name in LIMITS}
