"""OMPL's kinodynamic peers (optional, the ``peers`` extra): Dubins-car planners and
control planners that drive the robot's own step model.

* :func:`ompl_dubins_plan`: RRT* or BIT* (OMPL's geometric planners) in OMPL's
  ``DubinsStateSpace`` (forward-only curves of arcs and straights, Dubins 1957) with the
  robot's minimum turning radius times :data:`DUBINS_MARGIN`, a state valid when the disc
  of the robot's half diagonal about it is clear
  (:class:`fuzzygk.comparison.baselines.DiscChecker`),
  motions checked every :data:`OMPL_MOTION_SPACING` cells. The start state is the
  scenario's start pose; the goal is the goal point with :data:`GOAL_HEADINGS` headings
  (``ob.GoalStates``; BIT* needs a goal it can sample), reached within the goal region's
  radius in the Dubins distance (which is at least the straight one, so the path ends in
  the goal region). The solution is interpolated every :data:`DUBINS_SAMPLE_SPACING`
  cells and re-checked with the exact swept-disc test; the harness then drives it.
  The margin on the radius keeps the driven steps on the turn limit's side: at the cruise
  floor speed, chords of a circle of exactly the minimum radius turn by exactly the limit.
* :func:`ompl_control_plan`: OMPL's control planners RRT, KPIECE1 and EST on the state
  (x, y, heading, speed) in R^4 (heading kept in [-pi, pi) by the propagator), controls
  (change of speed in [-max_acceleration, max_acceleration], turn as a share in [-1, 1]
  of the turn limit at the new speed), a Python state propagator applying the robot's
  step model once per propagation step of 1 (controls held 1 to
  :data:`CONTROL_MAX_STEPS` steps), speeds kept in ``[cruise_floor, max_speed]``. The
  propagator makes a state invalid when the footprint swept over its step collides, so
  every step of a solution keeps the swept footprint clear, as Fuzzy-GK's do; the goal is
  the goal region (a ``GoalRegion`` on the position). KPIECE1 projects onto (x, y) with
  cells of the robot's width. The solution's states, one per step, are the steps.

OMPL is not reproducible under a seed (see :mod:`fuzzygk.comparison.peers`); the budget is wall
time, and every callback is Python, which limits how many states OMPL checks per second.
"""

from __future__ import annotations

import math
import time
from types import MappingProxyType

import numpy as np

from fuzzygk.angles import wrap
from fuzzygk.checks import check_positive, check_seed
from fuzzygk.comparison.baselines import DiscChecker, failure, success
from fuzzygk.comparison.baselines.drive import Steps, StepsResult
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.scenario import Scenario

from .peers import OMPL_MOTION_SPACING, OMPL_TIME_LIMIT, PeerUnavailable

#: OMPL geometric planners in the Dubins space, by bench name.
DUBINS_PLANNERS = MappingProxyType(
    {"ompl-dubins-rrtstar": "RRTstar", "ompl-dubins-bitstar": "BITstar"}
)
#: OMPL control planners, by bench name (``oc.SST`` has no Python constructor in 2.0.1).
CONTROL_PLANNERS = MappingProxyType(
    {"ompl-control-rrt": "RRT", "ompl-control-kpiece": "KPIECE1", "ompl-control-est": "EST"}
)
#: The Dubins radius is the robot's minimum turning radius times this.
DUBINS_MARGIN = 1.02
#: Goal headings of the Dubins planners' goal states.
GOAL_HEADINGS = 16
#: Spacing of the interpolated Dubins path, cells.
DUBINS_SAMPLE_SPACING = 0.25
#: The longest a control is held, in steps.
CONTROL_MAX_STEPS = 5


def _import(what: str):
    try:
        from ompl import base, util

        mod = __import__(f"ompl.{what}", fromlist=[what])
    except ImportError as exc:
        raise PeerUnavailable(
            "OMPL's Python bindings are not installed (pip install ompl, or .[peers])",
            field="planner",
        ) from exc
    util.setLogLevel(util.LogLevel.LOG_NONE)
    return base, mod


def _bounds(ob, dims, lows, highs):
    b = ob.RealVectorBounds(dims)
    for i, (lo, hi) in enumerate(zip(lows, highs)):
        b.setLow(i, float(lo))
        b.setHigh(i, float(hi))
    return b


def _yaw(a: float) -> float:
    """OMPL's yaw (direction (cos, sin), in [-pi, pi): OMPL rejects a start outside) of the
    paper's heading (direction (sin, cos))."""
    return wrap(0.5 * math.pi - a)


def ompl_dubins_plan(
    scn: Scenario, planner: str, seed: int = 0, time_limit: float = OMPL_TIME_LIMIT
):
    """Plan with OMPL's RRT* or BIT* for a Dubins car of the robot's turning radius.

    Returns
    -------
    fuzzygk.comparison.baselines.BaselineResult
        ``path`` the Dubins curve sampled every :data:`DUBINS_SAMPLE_SPACING` cells; a path
        that fails the exact swept-disc check is a failure saying so.
    """
    if planner not in DUBINS_PLANNERS:
        raise InputError(f"unknown OMPL Dubins planner {planner!r}", field="planner")
    ob, og = _import("geometric")
    t0 = time.perf_counter()
    seed, time_limit = check_seed(seed), check_positive(time_limit, "time_limit")
    robot, grid = scn.robot, scn.map.grid
    disc = DiscChecker(grid, robot.half_diagonal)
    blocked = disc.blocked_ends(scn.start, scn.goal)
    if blocked:
        return failure(planner, blocked, time.perf_counter() - t0, 0, seed)
    space = ob.DubinsStateSpace(robot.min_turning_radius * DUBINS_MARGIN)
    h, w = grid.shape
    space.setBounds(_bounds(ob, 2, (-0.5, -0.5), (w - 0.5, h - 0.5)))
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: bool(disc.point_free(s.getX(), s.getY())))
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(OMPL_MOTION_SPACING / space.getMaximumExtent())
    start = space.allocState()
    start.setX(float(scn.start[0]))
    start.setY(float(scn.start[1]))
    start.setYaw(_yaw(scn.start_heading))
    ss.setStartState(start)
    goal = ob.GoalStates(si)
    for k in range(GOAL_HEADINGS):
        g = space.allocState()
        g.setX(float(scn.goal[0]))
        g.setY(float(scn.goal[1]))
        g.setYaw(2.0 * math.pi * k / GOAL_HEADINGS)
        goal.addState(g)
    goal.setThreshold(robot.goal_region_radius)
    ss.setGoal(goal)
    ss.setPlanner(getattr(og, DUBINS_PLANNERS[planner])(si))
    status = ss.solve(time_limit)
    seconds = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        return failure(
            planner, f"no exact solution within {time_limit:g} s ({status})", seconds, 0, seed
        )
    p = ss.getSolutionPath()
    p.interpolate(max(int(math.ceil(p.length() / DUBINS_SAMPLE_SPACING)), 2))
    path = np.array(
        [[p.getState(i).getX(), p.getState(i).getY()] for i in range(p.getStateCount())]
    )
    bad = disc.first_collision(path)
    if bad is not None:
        why = f"OMPL's path segment {bad} collides under the exact swept-disc check"
        return failure(planner, why, seconds, len(path), seed)
    return success(planner, path, seconds, len(path), seed)


class _StepModel:
    """The robot's step model as OMPL callbacks on R^4 states (x, y, heading, speed)."""

    def __init__(self, scn: Scenario):
        self.robot = scn.robot
        self.fp = FootprintOnGrid(scn.map.grid, scn.robot.length, scn.robot.width)
        h, w = scn.map.grid.shape
        self.box = (-0.5, -0.5, w - 0.5, h - 0.5)
        self.floor = min(scn.robot.cruise_floor, scn.robot.max_speed)

    def propagate(self, start, control, duration, result) -> None:
        """One step: speed += control[0] (clipped to the speed range), turn = control[1] *
        turn_limit(new speed), then drive; a colliding step gives an invalid state."""
        r = self.robot
        x, y, a, v = start[0], start[1], start[2], start[3]
        v1 = min(max(v + control[0], self.floor), r.max_speed)
        a1 = a + min(max(control[1], -1.0), 1.0) * r.turn_limit(v1)
        x1, y1 = x + v1 * math.sin(a1), y + v1 * math.cos(a1)
        if self.fp.step_collides(x, y, a, x1, y1, a1):
            x1 = math.nan  # invalid: the swept footprint collides
        result[0], result[1], result[2], result[3] = x1, y1, wrap(a1), v1

    def valid(self, state) -> bool:
        x, y = state[0], state[1]
        x0, y0, x1, y1 = self.box
        if not (x0 <= x <= x1 and y0 <= y <= y1):  # NaN fails too
            return False
        return not self.fp.collides(x, y, state[2])


def _control_setup(ob, oc, scn: Scenario, model: _StepModel, planner_class):
    """OMPL's control SimpleSetup for the scenario (see the module notes)."""
    r, (x0, y0, x1, y1) = scn.robot, model.box
    space = ob.RealVectorStateSpace(4)
    space.setBounds(_bounds(ob, 4, (x0, y0, -math.pi, model.floor), (x1, y1, math.pi, r.max_speed)))
    cell = max(float(r.width), 1.0)
    space.registerDefaultProjection(
        ob.RealVectorOrthogonalProjectionEvaluator(space, [cell, cell], [0, 1])
    )
    cs = oc.RealVectorControlSpace(space, 2)
    cs.setBounds(_bounds(ob, 2, (-r.max_acceleration, -1.0), (r.max_acceleration, 1.0)))
    ss = oc.SimpleSetup(cs)
    ss.setStatePropagator(model.propagate)
    ss.setStateValidityChecker(model.valid)
    si = ss.getSpaceInformation()
    si.setPropagationStepSize(1.0)
    si.setMinMaxControlDuration(1, CONTROL_MAX_STEPS)
    start = space.allocState()
    start[0], start[1] = float(scn.start[0]), float(scn.start[1])
    start[2], start[3] = wrap(float(scn.start_heading)), float(scn.start_speed)
    ss.setStartState(start)
    ss.setGoal(_goal_region(ob, si, scn))
    ss.setPlanner(planner_class(si))
    return ss


def _goal_region(ob, si, scn: Scenario):
    gx, gy, radius = float(scn.goal[0]), float(scn.goal[1]), scn.robot.goal_region_radius

    class GoalRegion(ob.GoalRegion):
        def __init__(self):
            super().__init__(si)
            self.setThreshold(radius)

        def distanceGoal(self, state):  # noqa: N802 (OMPL's name)
            return math.hypot(state[0] - gx, state[1] - gy)

    return GoalRegion()


def ompl_control_plan(
    scn: Scenario, planner: str, seed: int = 0, time_limit: float = OMPL_TIME_LIMIT
) -> StepsResult:
    """Plan the robot's steps with one of OMPL's control planners (see the module notes).

    Returns
    -------
    StepsResult
        The solution's states, one per step, start first (its start speed as given).
    """
    if planner not in CONTROL_PLANNERS:
        raise InputError(f"unknown OMPL control planner {planner!r}", field="planner")
    ob, oc = _import("control")
    t0 = time.perf_counter()
    seed, time_limit = check_seed(seed), check_positive(time_limit, "time_limit")
    model = _StepModel(scn)
    start_row = Steps.from_array([[*scn.start, scn.start_heading, scn.start_speed]])
    start_pose = (float(scn.start[0]), float(scn.start[1]), float(scn.start_heading))
    if model.fp.collides(*start_pose):
        return StepsResult(
            planner, False, "start pose collides", start_row, time.perf_counter() - t0, 0, seed
        )
    ss = _control_setup(ob, oc, scn, model, getattr(oc, CONTROL_PLANNERS[planner]))
    status = ss.solve(time_limit)
    seconds = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        why = f"no exact solution within {time_limit:g} s ({status})"
        return StepsResult(planner, False, why, start_row, seconds, 0, seed)
    p = ss.getSolutionPath()
    p.interpolate()
    rows = np.array([[p.getState(i)[k] for k in range(4)] for i in range(p.getStateCount())])
    rows[0, 3] = float(scn.start_speed)
    return StepsResult(planner, True, "found", Steps.from_array(rows), seconds, len(rows), seed)
