"""Fuzzy-GK: the fuzzy controller steps the robot along the guide sequence (paper section 4).

The stages of one plan, in order (the list a reader looks for)::

    clearance -> boundary_points -> markers -> graph -> guide     (fuzzygk.stages, sec. 3)
    follow: per step, temporary target -> obstacle distances -> fuzzy inference
            -> speed law and kinematic limits -> swept-footprint check   (sec. 4)

and the module that holds each piece of a step::

    parameters                 fuzzygk.params.PlannerParams -> ResolvedParams
    temporary target           fuzzygk.target.GuideFollower
    obstacle distances         fuzzygk.controller.measure (FootprintOnGrid.sense)
    fuzzy inference            fuzzygk.controller.TurnController (inputs filled by name;
                               its step() is measure then propose in one kernel call)
    speed law, step, governor  fuzzygk.motion.choose_step
    bookkeeping                fuzzygk.steplog.StepLog (StepTable, FuzzyTrace, StepRecord)

Each step (paper sec. 4 and Table 1): the heading turns by ``turn``, the speed changes by
at most ``max_acceleration``, the position moves ``speed`` cells along the new heading and
Price grows by that step's length. A step is taken only when the robot's footprint, swept
from the old pose to the new (turn in place, then straight), stays in the map and clear of
obstacles; the tests check every one of these limits on every step.

Nothing here is shared between plans but the read-only rule base: plans may run on
several threads at once.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from . import angles
from ._version import __version__
from .controller import StepContext, TurnController
from .errors import InputError
from .footprint import FootprintOnGrid
from .fuzzy import FuzzySystem
from .motion import ALIGN, Escape, StepOptions, StopCheck, align_step, choose_step
from .params import PlannerParams, ResolvedParams
from .recorder import Recorder, emitter
from .records import Event, GuideSequence, MapRecord, PlanSummary, RunConfig, StageTiming
from .scenario import Scenario, load_scenario, validate_scenario
from .stages import GuideTask, SearchSpace, _replan_guide, _search_space
from .steplog import FuzzyTrace, StepLog, StepRow, StepTable
from .target import GuideFollower, Target

__all__ = [
    "MODES",
    "REACHED",
    "FuzzyTrace",
    "PlanResult",
    "PlannerParams",
    "ResolvedParams",
    "StepTable",
    "default_fuzzy_system",
    "plan",
]

#: Planner modes, as recorded per step.
#: start: row 1, the start pose. blend: the temporary target slides from the next guide
#: point toward the one after it. fixed: a narrow, large-angle turn: the target is held on
#: the next guide point. goal: the goal is in line of sight and the target is locked on it.
#: reactive: no guide sequence (the traditional fuzzy planner): the target is the goal.
MODES = ("start", "blend", "fixed", "goal", "reactive")

REACHED = "reached goal region"
NO_GUIDE = "no footprint-feasible guide sequence from start to goal"

# angles.wrap as plain Python (the same code, py_func): once per step, no numba dispatch
_wrap = getattr(angles.wrap, "py_func", angles.wrap)


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan` returns."""

    scenario: Scenario
    success: bool
    reason: str
    table: StepTable
    fuzzy: FuzzyTrace
    search: SearchSpace | None
    summary: PlanSummary
    #: The parameters the plan ran with, every default filled in.
    params: ResolvedParams | None = None
    #: Where the scenario's clearance could not be kept ("" when it was, or none asked).
    clearance_note: str = ""

    @property
    def steps(self) -> int:
        return len(self.table)

    @property
    def path_length(self) -> float:
        return float(self.table.price[-1]) if len(self.table) else 0.0

    @property
    def path(self) -> np.ndarray:
        return np.column_stack([self.table.x, self.table.y])

    def summary_dict(self) -> dict:
        return asdict(self.summary)


@functools.lru_cache(maxsize=1)
def default_fuzzy_system() -> FuzzySystem:
    """The packaged rule base, parsed and compiled once per process (about 50 ms).

    Shared by every plan that is given no other: a FuzzySystem is read-only (each plan
    evaluates it in buffers of its own), so sharing is safe across threads.
    """
    return FuzzySystem.from_toml()


def plan(
    scenario: Scenario | str | Path,
    *,
    params: PlannerParams | None = None,
    recorder: Recorder | None = None,
    fuzzy: FuzzySystem | None = None,
) -> PlanResult:
    """Plan with Fuzzy-GK: search space, guide sequence, then the fuzzy controller.

    Parameters
    ----------
    scenario : Scenario or path
        A scenario, or a scenario YAML file to load.
    params : PlannerParams, optional
    recorder : Recorder, optional
        Receives every stage record (see :mod:`fuzzygk.records`). None records nothing.
    fuzzy : FuzzySystem, optional
        Default: the packaged rule base. Its inputs must be the planner's measurements,
        in any order (:data:`fuzzygk.controller.CONTROLLER_INPUTS`).

    Returns
    -------
    PlanResult
        Success or a failure reason; never raises for a plan that merely fails.

    Raises
    ------
    InputError
        A bad scenario file, ``params`` or ``fuzzy`` (a rule base with other inputs).
    """
    scn = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    params, controller = _check_plan_args(params, fuzzy, scn.robot)
    emit = emitter(recorder)
    # the map's grid, checked when the map was built (GridMap), in a writable copy (see
    # FootprintOnGrid): the stages below take it as it is
    grid = np.array(scn.map.grid, dtype=np.uint8, order="C")
    if emit:
        _emit_config(emit, scn, params, controller.fis, grid)
    if scn.clearance <= 0.0:
        return _plan_stages(grid, scn, scn, params, controller, emit)
    first = ""
    for share in MARGIN_SHARES:  # the whole margin, else as much of it as the space allows
        margin = share * scn.clearance
        kept = _with_margin(scn, margin)
        if kept is None:
            why = "the start or the goal cannot hold the robot with it"
        else:  # the robot grown by the margin on every side
            held: list = []
            res = _plan_stages(
                grid, kept, scn, params, TurnController(controller.fis, kept.robot),
                held.append if emit else None,
            )  # fmt: skip
            if res.success:
                for record in held:
                    emit(record)
                note = "" if share == 1.0 else _margin_note(
                    res, scn.clearance, f"{first}; {margin:g} cells of it kept"
                )  # fmt: skip
                if emit and note:
                    emit(Event(step=len(res.table), level="warning", message=note))
                return replace(res, scenario=scn, clearance_note=note)
            why = f"with it the plan failed: {res.reason}"
        first = first or why
    res = _plan_stages(grid, scn, scn, params, controller, emit)
    note = _margin_note(res, scn.clearance, f"{first}; planned without it")
    if emit:
        emit(Event(step=len(res.table), level="warning", message=note))
    return replace(res, clearance_note=note)


#: The shares of a scenario's clearance tried in turn, before none: the whole margin
#: where the space allows it, else half, then a quarter of it, kept along the whole plan.
MARGIN_SHARES = (1.0, 0.5, 0.25)


def _approach_point(scn: Scenario) -> tuple[float, float] | None:
    """For a goal heading and a robot that cannot turn in place: the point the guide
    passes before the goal, behind it along the heading, so the robot arrives along it:
    ``goal - d (sin h, cos h)`` with ``d`` four minimum turning radii plus the goal
    radius, halved until the point holds the robot's disc and the straight run from it to
    the goal is clear for its width; None when no ``d`` down to the goal radius does, or
    when none is needed."""
    rb = scn.robot
    if scn.goal_heading is None or rb.turn_in_place:
        return None
    from .search_space import LineOfSight

    gmap = scn.map
    sight = LineOfSight(gmap.clearance, gmap.grid, 0.5 * rb.width)
    gx, gy = float(scn.goal[0]), float(scn.goal[1])
    ux, uy = math.sin(scn.goal_heading), math.cos(scn.goal_heading)
    d = 4.0 * rb.min_turning_radius + rb.goal_region_radius
    while d >= rb.goal_region_radius:
        px, py = gx - d * ux, gy - d * uy
        if gmap.in_bounds(px, py):
            cx, cy = int(round(px)), int(round(py))
            room = gmap.clearance[cy, cx] - math.hypot(px - cx, py - cy)
            if not gmap.grid[cy, cx] and room >= rb.half_diagonal and sight.clear(px, py, gx, gy):
                return (px, py)
        d *= 0.5
    return None


def _through_goal(guide: GuideSequence, goal) -> GuideSequence:
    """``guide`` (ending at an approach point) on to ``goal``."""
    end = np.asarray(goal, dtype=np.float64)
    last = float(np.hypot(*(end - guide.points[-1])))
    return replace(
        guide,
        points=np.vstack([guide.points, end]),
        node_indices=np.append(guide.node_indices, -1),
        cost=guide.cost + last,
        length=guide.length + last,
    )


def _approach_words(point, scn: Scenario) -> str:
    return (
        f"goal heading {math.degrees(scn.goal_heading):.1f} deg for a robot that cannot turn "
        f"in place: the guide runs through ({point[0]:.1f}, {point[1]:.1f}) to arrive along it"
    )


def _with_margin(scn: Scenario, margin: float) -> Scenario | None:
    """``scn`` with its robot grown by ``margin`` cells on every side (the same limits and
    goal region): a footprint clear of the obstacles keeps the real one that far from
    them. None when the start or the goal cannot hold it."""
    c = float(margin)
    rb = scn.robot
    grown = replace(
        rb, length=rb.length + 2.0 * c, width=rb.width + 2.0 * c, goal_radius=rb.goal_region_radius
    )
    kept = replace(scn, robot=grown, clearance=0.0)
    try:
        validate_scenario(kept)
    except (InputError, ValueError):
        return None
    return kept


def _margin_note(res: PlanResult, clearance: float, why: str) -> str:
    """Where a plan without the margin came closer than ``clearance`` cells."""
    gap = np.asarray(res.table.clearance, dtype=np.float64)
    close = np.flatnonzero(gap < clearance - 1e-9)
    head = f"clearance {clearance:g} cells not kept everywhere ({why})"
    if len(close) == 0:
        return f"{head}: no step came closer"
    k = int(close[np.argmin(gap[close])])
    t = res.table
    return (
        f"{head}: {len(close)} of {len(gap)} steps closer, the closest "
        f"{gap[k]:.2f} cells at step {int(t.step[k])} ({t.x[k]:.1f}, {t.y[k]:.1f})"
    )


def _plan_stages(grid, scn: Scenario, logged: Scenario, params, controller, emit) -> PlanResult:
    """The stages of one plan of ``scn`` (its robot perhaps grown by a margin); the step
    log measures the gap of ``logged``'s robot, the real one."""
    extent = float(grid.shape[0] + grid.shape[1])
    timings: dict[str, float] = {}
    room = params.resolved(scn.robot, 0.0, extent).narrow_clearance
    task = _guide_task(scn, room) if params.use_guide else None
    approach = _approach_point(scn) if task is not None else None
    if approach is not None:  # the guide ends at the approach point, then the goal
        task = task._replace(goal=np.array(approach, dtype=np.float64))
    search, clr, guide = _guide_stages(grid, scn, task, emit, timings)
    if approach is not None and guide.found:
        guide = _through_goal(guide, scn.goal)
        search = replace(search, guide=guide)
        if emit:
            emit(Event(step=1, level="info", message=_approach_words(approach, scn)))
    p = params.resolved(scn.robot, _budget_length(guide, params.use_guide, extent), extent)
    if emit:
        emit(Event(step=1, level="info", message=f"step budget: {p.max_steps} steps"))
    fp = FootprintOnGrid(grid, scn.robot.length, scn.robot.width, clearance=clr, checked=True)
    rb = logged.robot
    log_fp = fp if rb is scn.robot else FootprintOnGrid(
        grid, rb.length, rb.width, clearance=clr, checked=True
    )  # fmt: skip
    t0 = time.perf_counter()
    lock_from = len(guide.points) - 1 if approach is not None and guide.found else 1
    table, trace, success, reason = _follow(
        fp, scn, controller, p, guide, search, emit, log_fp, lock_from
    )
    _stage_done("follow", t0, timings, emit)
    summary = _summary(table, success, reason, timings, guide)
    if emit:
        emit(summary)
    return PlanResult(
        scenario=scn,
        success=success,
        reason=reason,
        table=table,
        fuzzy=trace,
        search=search,
        summary=summary,
        params=p,
    )


def _check_plan_args(params, fuzzy, robot) -> tuple[PlannerParams, TurnController]:
    """The parameters (default: PlannerParams()) and this plan's controller."""
    params = PlannerParams() if params is None else params
    if not isinstance(params, PlannerParams):
        raise InputError(
            f"params must be a PlannerParams, got {type(params).__name__}", field="params"
        )
    fis = default_fuzzy_system() if fuzzy is None else fuzzy
    if not isinstance(fis, FuzzySystem):
        raise InputError(f"fuzzy must be a FuzzySystem, got {type(fis).__name__}", field="fuzzy")
    return params, TurnController(fis, robot)


def _guide_task(scn: Scenario, room: float) -> GuideTask:
    """The guide stages' task: the scenario's start and goal, the guide search's start
    heading, and ``room``, the clearance a pulled guide point keeps."""
    start, goal = (np.array(p, dtype=np.float64) for p in (scn.start, scn.goal))
    return GuideTask(start, goal, _guide_start_heading(scn), room)


def _guide_stages(grid, scn: Scenario, task: GuideTask | None, emit, timings: dict):
    """(SearchSpace or None, clearance map, guide sequence) of the plan's checked grid.
    Without a task (the reactive planner) only the clearance is computed and the guide is
    start -> goal."""
    if task is not None:
        search = _search_space(
            grid, scn.robot, task, lambda: scn.map.clearance, emit, memo=scn.map.search_memo
        )
        timings.update(search.timings)
        return search, search.clearance, search.guide
    t0 = time.perf_counter()
    clr = scn.map.clearance
    _stage_done("clearance", t0, timings, emit)
    points = np.array([scn.start, scn.goal], dtype=np.float64)
    guide = GuideSequence(
        points=points,
        node_indices=np.array([0, 1]),
        cost=float("nan"),
        length=float(np.hypot(*(points[1] - points[0]))),
        turning_cost=0.0,
        found=True,
    )
    return None, clr, guide


def _guide_start_heading(scn: Scenario) -> float | None:
    """The start heading of the guide search: None (free) for a robot at rest that turns
    on the spot, which it does toward the guide's first point before driving off, so the
    first move pays no turning price; else the scenario's heading (eq. 4)."""
    if scn.robot.turn_in_place and scn.start_speed <= 0.0:
        return None
    return float(scn.start_heading)


def _stage_done(stage: str, t0: float, timings: dict, emit) -> None:
    timings[stage] = time.perf_counter() - t0
    if emit:
        emit(StageTiming(stage, timings[stage]))


def _budget_length(guide: GuideSequence, use_guide: bool, extent: float) -> float:
    """The length the step budget is derived from: the guide's (NaN when there is none);
    for the reactive planner twice the map's height + width."""
    if not use_guide:
        return 2.0 * extent
    return guide.length if guide.found else math.nan


def _follow(fp: FootprintOnGrid, scn, controller, p, guide, search, emit, log_fp=None, lock_from=1):
    """The step loop (paper sec. 4). Returns (StepTable, FuzzyTrace, success, reason).
    ``log_fp``: the footprint whose gap the log records (default ``fp``); ``lock_from``:
    the guide point from which the target may lock on the goal (the goal's own index
    after an approach point, :class:`fuzzygk.target.GuideFollower`)."""
    robot = scn.robot
    sensor_cells = p.sensor_range * robot.max_speed
    goal = (float(scn.goal[0]), float(scn.goal[1]))
    goal_r = robot.goal_region_radius
    log = StepLog(fp if log_fp is None else log_fp, sensor_cells, controller, emit)
    x, y = float(scn.start[0]), float(scn.start[1])
    a, v = float(scn.start_heading), float(scn.start_speed)
    log.add(_start_row(x, y, a, v))
    if not guide.found or len(guide.points) < 2:
        return log.finish(False, (search.unreachable if search else "") or NO_GUIDE)
    arrived = _Arrival(scn)
    if arrived(x, y, a):
        return log.finish(True, REACHED)
    points = np.asarray(guide.points, dtype=np.float64)
    follower = GuideFollower(
        points, fp.clearance_map, fp.grid, robot, p, checked=True, lock_from=lock_from
    )
    guard = _Progress(follower.remaining(x, y), p, search, fp)
    stop = StopCheck(fp, robot)
    spot_rate = p.spot_turn_share * robot.max_rotation
    escape = Escape(stop, robot, spot_rate) if robot.turn_in_place else None
    price, prev_turn = 0.0, 0.0
    floor = robot.cruise_floor  # a property: read once
    for step in range(2, p.max_steps + 1):
        target = follower.target(x, y, v, a)
        follower, target = guard.replanned(step, (x, y, a, v), follower, target, goal)
        for message in target.events if emit else ():
            emit(Event(step=step, level="info", message=message))
        pose = (x, y, a, v)
        context = StepContext(prev_turn, follower.remaining(x, y), floor)
        # measure() then propose(), in one kernel call
        proposal, deviation, front = controller.step(
            fp, pose, (target.x, target.y), context, sensor_cells
        )
        goal_dist = math.hypot(goal[0] - x, goal[1] - y) - goal_r
        options = StepOptions(
            p.governor_turns,
            spot_rate,
            follower.speed_cap(x, y),
            follower.settling(x, y),
            escape,
        )
        keep = follower.sees_guide if follower.sees_guide(x, y) else None
        choice = None
        if arrived.aligning:  # in the goal region, off the goal heading: turn to it
            choice = align_step(stop, robot, pose, scn.goal_heading, spot_rate)
        if choice is None:
            choice = choose_step(
                stop, robot, pose, proposal.turn, deviation, front, goal_dist, options, keep,
            )  # fmt: skip
        if choice is None:
            return log.finish(False, _boxed_in(step))
        x, y, a, v = choice.x, choice.y, _wrap(choice.heading), choice.speed  # a in [-pi, pi)
        price += v
        prev_turn = choice.turn
        log.add(_step_row(step, choice, a, price, target, proposal, follower.i))
        if arrived(x, y, a):
            return log.finish(True, REACHED)
        if emit and arrived.started:
            emit(Event(step=step, level="info", message=arrived.started))
        turning = choice.speed <= 0.0 and choice.speed_bound in ("spot", "escape", ALIGN)
        if guard.stalled(step, follower.remaining(x, y), turning):
            return log.finish(False, _stalled(p.stall_steps, follower))
    return log.finish(False, f"step budget of {p.max_steps} steps exhausted")


class _Progress:
    """Progress along the guide, and the re-plan when it fails.

    Stalled: the remaining guide distance has not shrunk by ``stall_progress`` cells for
    ``stall_steps`` steps, not counting the steps turning on the spot toward the target.
    Before that, when the next guide point has been out of the robot's sight for
    ``blind_steps`` steps in a row, the follower skips to a later guide point in sight
    (:meth:`GuideFollower.rejoin`: the robot passed the next one round a corner); when
    there is none (it left the guide's corridor), or when there has been no progress for
    half of ``stall_steps``, the guide sequence is searched again from the robot's pose
    (:func:`fuzzygk.stages.replan_guide`, at most ``max_replans`` times).
    """

    def __init__(self, remaining: float, p: ResolvedParams, search, fp: FootprintOnGrid):
        self.best, self.best_step = remaining, 1
        self.p, self.search, self.fp = p, search, fp
        self.blind, self.replans = 0, 0

    def stalled(self, step: int, remaining: float, turning: bool = False) -> bool:
        """Whether the plan has stalled at ``step``; ``turning``: the step turned the robot
        on the spot toward its target or an escape's heading (:class:`fuzzygk.motion.
        Escape`), which does not count toward the window (a robot turning 5 degrees a
        step takes 72 steps to face the other way)."""
        if turning:
            self.best_step += 1
        if remaining < self.best - self.p.stall_progress:
            self.best, self.best_step = remaining, step
            return False
        return step - self.best_step >= self.p.stall_steps

    def replanned(self, step, pose, follower: GuideFollower, target, goal):
        """(follower, target): a new follower and its target after a re-plan, else the
        ones given."""
        if self.search is None or follower.locked:
            return follower, target
        x, y, a, v = pose
        seen = not follower.lost(x, y)
        self.blind = 0 if seen else self.blind + 1
        slow = step - self.best_step >= self.p.stall_steps // 2
        if self.blind < self.p.blind_steps and not slow:
            return follower, target
        if not slow and follower.rejoin(x, y):  # a later guide point is in sight: go on
            self.blind = 0
            new = follower.target(x, y, v, a)
            again = f"guide point {follower.i} in sight: the next ones skipped"
            return follower, Target(new.x, new.y, new.mode, [*target.events, again, *new.events])
        if self.replans >= self.p.max_replans:
            return follower, target
        self.replans += 1
        self.blind = 0
        robot = follower.robot
        heading = None if robot.turn_in_place and v <= 0.0 else a
        guide = _replan_guide(
            self.fp.grid, self.fp.clearance_map, robot, self.search.markers.points,
            GuideTask((x, y), goal, heading, self.p.narrow_clearance),
        )  # fmt: skip
        if not guide.found or len(guide.points) < 2:
            return follower, target
        follower = GuideFollower(
            np.asarray(guide.points, dtype=np.float64), self.fp.clearance_map, self.fp.grid,
            robot, self.p, checked=True,
        )  # fmt: skip
        self.best, self.best_step = follower.remaining(x, y), step
        new = follower.target(x, y, v, a)
        why = "the next guide point was out of sight" if not seen else "no progress"
        events = [
            *target.events,
            f"guide sequence searched again ({why}): {len(guide.points)} points",
            *new.events,
        ]
        return follower, Target(new.x, new.y, new.mode, events)


class _Arrival:
    """The end of a plan: the robot in the goal region and, when the scenario asks for a
    goal heading, its heading within the tolerance of it. A robot that turns in place and
    arrives off the heading turns to it there (:attr:`aligning`,
    :func:`fuzzygk.motion.align_step`); one that cannot drives on until it arrives along
    it."""

    def __init__(self, scn: Scenario):
        self.goal = (float(scn.goal[0]), float(scn.goal[1]))
        self.radius = scn.robot.goal_region_radius
        self.heading = scn.goal_heading
        self.tolerance = scn.goal_heading_tolerance
        self.turns = scn.robot.turn_in_place
        self.aligning = False
        self.started = ""  # the event of the step that began aligning

    def __call__(self, x: float, y: float, a: float) -> bool:
        self.started = ""
        if not _in_goal_region(self.goal, x, y, self.radius):
            self.aligning = False
            return False
        if self.heading is None:
            return True
        off = _wrap(self.heading - a)
        if abs(off) <= self.tolerance:
            return True
        if self.turns and not self.aligning:
            self.aligning = True
            self.started = (
                f"goal region reached {math.degrees(abs(off)):.1f} deg off the goal heading: "
                "turning to it"
            )
        return False


def _in_goal_region(goal, x, y, radius: float) -> bool:
    return math.hypot(goal[0] - x, goal[1] - y) <= radius


def _start_row(x, y, a, v) -> StepRow:
    """Row 1: the start pose; no inference, the target is the start itself."""
    return StepRow(
        step=1,
        x=x,
        y=y,
        angle=a,
        speed=v,
        price=0.0,
        turn=0.0,
        target_x=x,
        target_y=y,
        mode="start",
        guide_index=1,
        fallback="",
        crisp=0.0,
        fired=False,
        speed_target=v,
    )


def _step_row(step, choice, heading, price, target, proposal, guide_index) -> StepRow:
    """The row of a step taken: ``choice`` (fuzzygk.motion.StepChoice) toward ``target``
    after ``proposal`` (fuzzygk.controller.Proposal); ``heading`` wrapped."""
    # positional, in StepRow's field order (a NamedTuple builds faster so than by keyword):
    # step, x, y, angle, speed, price, turn, target_x, target_y, mode, guide_index,
    # fallback, crisp, fired, speed_target, speed_bound
    return StepRow(
        step, choice.x, choice.y, heading, choice.speed, price, choice.turn, target.x,
        target.y, target.mode, guide_index, _joined(proposal.fallback, choice.governor),
        proposal.crisp, proposal.fired, choice.speed_target, choice.speed_bound,
    )  # fmt: skip


def _joined(a: str, b: str) -> str:
    """``"; ".join`` of the non-empty ones of ``a`` and ``b``."""
    return f"{a}; {b}" if a and b else a or b


def _boxed_in(step: int) -> str:
    return (
        f"boxed in at step {step}: no collision-free step "
        "within the speed, acceleration and turn limits"
    )


def _stalled(steps: int, follower: GuideFollower) -> str:
    if not follower.use_guide:  # the reactive planner: its progress is the goal's distance
        return f"stalled: no progress toward the goal for {steps} steps (reactive planner)"
    return (
        f"stalled: no progress along the guide sequence for "
        f"{steps} steps (guide point {follower.i})"
    )


def _summary(table: StepTable, success, reason, timings, guide) -> PlanSummary:
    """The outcome; ``stage_seconds`` is ``timings`` and their total."""
    dv = np.abs(np.diff(table.speed)) if len(table) > 1 else np.zeros(1)
    return PlanSummary(
        success=success,
        reason=reason,
        steps=len(table),
        path_length=float(table.price[-1]),
        stage_seconds={**timings, "total": sum(timings.values())},
        min_clearance=float(np.min(table.clearance)),
        max_abs_turn=float(np.max(np.abs(table.turn))),
        max_abs_speed_change=float(np.max(dv)),
        guide_cost=float(guide.cost),
    )


def _emit_config(emit, scn: Scenario, params: PlannerParams, fis: FuzzySystem, grid) -> None:
    """The run configuration and the map, the first records of a plan."""
    # the step budget depends on the guide length, not known yet: the config keeps
    # max_steps as given (None = derived) and an event states the budget once known
    extent = float(grid.shape[0] + grid.shape[1])
    known = {**params.resolved(scn.robot, 0.0, extent).as_dict(), "max_steps": params.max_steps}
    emit(_run_config(scn, known, fis))
    emit(MapRecord(grid=grid, resolution=scn.map.resolution, origin=scn.map.origin))


def _run_config(scn: Scenario, planner: dict, fis: FuzzySystem) -> RunConfig:
    return RunConfig(
        scenario_name=scn.name,
        scenario_path=scn.source,
        map_path=scn.map.source,
        map_sha256=scn.map.sha256,
        map_shape=tuple(int(s) for s in scn.map.grid.shape),
        start=tuple(float(v) for v in scn.start),
        goal=tuple(float(v) for v in scn.goal),
        start_heading=float(scn.start_heading),
        start_speed=float(scn.start_speed),
        robot=scn.robot.as_dict(),
        planner=planner,
        rule_base=fis.as_dict(),
        software_version=__version__,
        scenario_text=scn.text,
        rule_base_text=fis.toml_text,
    )
