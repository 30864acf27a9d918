"""Every step of a fuzzy plan against the robot's limits: the checks of
``tests/fuzzygk/test_planner.py`` (``assert_every_step_within_limits``) as a function that
lists what it finds instead of stopping at the first, so the robustness benchmark can count
violations over hundreds of plans.

The rules are :func:`fuzzygk.comparison.baselines.drive.step_violations`' (the same for every
planner's steps), applied to a :class:`fuzzygk.planner.StepTable` with its own ``turn``
column: the heading must follow it, and the violations carry the table's step numbers.
A tolerance absorbs rounding on the limits (the planner's turns sit exactly on the limit
when clipped).

:func:`scenario_findings` checks what the scenario asks for beyond the robot's limits, each
step on its own and apart from the collisions: the safety margin (``Scenario.clearance``:
every step's gap, :func:`fuzzygk.gap.footprint_gap` measured again from the step's pose,
is at least the margin) and, for a plan that succeeded, the goal pose (the last position in
the goal region; with ``Scenario.goal_heading`` the last heading within
``goal_heading_tolerance`` of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzygk import _gap_kernels
from fuzzygk.comparison.baselines import drive
from fuzzygk.comparison.baselines.drive import LIMITS, MODEL_TOLERANCE, Steps, Violation
from fuzzygk.footprint import FootprintOnGrid

__all__ = [
    "CHECKS",
    "LIMITS",
    "MODEL_TOLERANCE",
    "SCENARIO_TOLERANCE",
    "Finding",
    "Violation",
    "finding_counts",
    "scenario_findings",
    "step_violations",
    "violation_counts",
]

#: What :func:`scenario_findings` checks, in the order it lists a step's findings.
CHECKS = ("clearance", "goal_region", "goal_heading")
#: Rounding allowed on the margin, the goal radius (cells) and the heading (radians).
SCENARIO_TOLERANCE = 1e-9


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


@dataclass(frozen=True)
class Finding:
    """One step short of what the scenario asks for.

    Attributes
    ----------
    step : int
        The step's number (the table's ``step`` column).
    check : str
        One of :data:`CHECKS`.
    value, bound : float
        What the step has and what the scenario asks: for ``clearance`` the gap and the
        margin (cells; the gap is below it); for ``goal_region`` the distance from the goal
        and the goal region's radius (cells); for ``goal_heading`` the heading's wrapped
        difference from the goal heading and the tolerance (radians; both above it).
    """

    step: int
    check: str
    value: float
    bound: float

    def __str__(self) -> str:
        op = "<" if self.check == "clearance" else ">"
        return f"step {self.step}: {self.check} {self.value:.6g} {op} {self.bound:.6g}"


def scenario_findings(result, footprint: FootprintOnGrid | None = None) -> list[Finding]:
    """Every step of ``result`` (a :class:`fuzzygk.planner.PlanResult`) short of its
    scenario's margin or goal pose.

    * ``clearance``: for every step after the start, the gap between the footprint at the
      step's pose and the nearest obstacle square or the map's outside
      (:func:`fuzzygk.gap.footprint_gap`, measured here, not read from the table) is at
      least ``Scenario.clearance`` (cells; 0, the default, asks nothing: a collision is the
      ``footprint`` limit of :func:`step_violations`);
    * ``goal_region``: a plan that succeeded ends within the robot's goal region radius of
      the goal;
    * ``goal_heading``: a plan that succeeded, of a scenario with ``goal_heading``, ends
      with a heading whose wrapped difference from it is at most
      ``goal_heading_tolerance``.

    Parameters
    ----------
    result : PlanResult
    footprint : FootprintOnGrid, optional
        As for :func:`step_violations` (built when not given).

    Returns
    -------
    list of Finding
        In step order, then :data:`CHECKS` order; empty when the plan keeps them all.
    """
    t, scn = result.table, result.scenario
    robot = scn.robot
    out = []
    margin = float(scn.clearance)
    if margin > 0.0 and len(t) > 1:
        if footprint is None:
            footprint = FootprintOnGrid(scn.map.grid, robot.length, robot.width)
        clr = np.ascontiguousarray(scn.map.clearance, dtype=np.float64)
        # beyond the margin the exact gap is not needed: the search stops there
        cap = margin + 1.0
        for k in range(1, len(t)):
            gap = _gap_kernels.footprint_gap(
                footprint.grid,
                clr,
                float(t.x[k]),
                float(t.y[k]),
                float(t.angle[k]),
                float(robot.length),
                float(robot.width),
                cap,
            )
            if gap < margin - SCENARIO_TOLERANCE:
                out.append(Finding(int(t.step[k]), "clearance", gap, margin))
    if result.success and len(t) > 0:
        out += _goal_pose_findings(t, scn)
    return out


def _goal_pose_findings(t, scn) -> list[Finding]:
    last = int(t.step[-1])
    out = []
    radius = float(scn.robot.goal_region_radius)
    dist = math.hypot(float(t.x[-1]) - float(scn.goal[0]), float(t.y[-1]) - float(scn.goal[1]))
    if dist > radius + SCENARIO_TOLERANCE:
        out.append(Finding(last, "goal_region", dist, radius))
    heading = scn.goal_heading
    if heading is not None:
        tol = float(scn.goal_heading_tolerance)
        off = abs(math.remainder(float(t.angle[-1]) - float(heading), 2.0 * math.pi))
        if off > tol + SCENARIO_TOLERANCE:
            out.append(Finding(last, "goal_heading", off, tol))
    return out


def finding_counts(findings) -> dict[str, int]:
    """How many findings of each check, every check of :data:`CHECKS` listed."""
    names = [f.check for f in findings]
    return {name: names.count(name) for name in CHECKS}
