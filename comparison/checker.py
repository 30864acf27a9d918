"""Every step of a fuzzy plan against the robot's limits: the checks of
``tests/fuzzygk/test_planner.py`` (``assert_every_step_within_limits``) as a function that
lists what it finds instead of stopping at the first, so the robustness benchmark can count
violations over hundreds of plans.

The rules are :func:`fuzzygk.comparison.baselines.drive.step_violations`' (the same for every
planner's steps), applied to a :class:`fuzzygk.planner.StepTable` with its own ``turn``
column: the heading must follow it, and the violations carry the table's step numbers.
A tolerance absorbs rounding on the limits (the planner's turns sit exactly on the limit
when clipped).
"""

from __future__ import annotations

from fuzzygk.comparison.baselines import drive
from fuzzygk.comparison.baselines.drive import LIMITS, MODEL_TOLERANCE, Steps, Violation
from fuzzygk.footprint import FootprintOnGrid

__all__ = ["LIMITS", "MODEL_TOLERANCE", "Violation", "step_violations", "violation_counts"]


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
    steps = Steps(t.x, t.y, t.angle, t.speed)
    return drive.step_violations(steps, robot, footprint, turn=t.turn, numbers=t.step)


def violation_counts(violations) -> dict[str, int]:
    """How many violations of each limit, every limit of :data:`LIMITS` listed."""
    names = [v.limit for v in violations]
    return {name: names.count(name) for name in LIMITS}
