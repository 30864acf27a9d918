"""Fuzzy-GK: the fuzzy controller steps the robot along the guide sequence (paper section 4).

The stages of one plan, in order (the list a reader looks for)::

    clearance -> boundary_points -> markers -> graph -> guide     (fuzzygk.stages, sec. 3)
    follow: per step, temporary target -> obstacle distances -> fuzzy inference
            -> speed law and kinematic limits -> swept-footprint check   (this module, sec. 4)

Each step (paper sec. 4 and Table 1): the heading turns by ``turn``, the speed changes by
at most ``max_acceleration``, the position moves ``speed`` cells along the new heading and
Price grows by that step's length. A step is taken only when the robot's footprint, swept
from the old pose to the new (turn in place, then straight), stays in the map and clear of
obstacles; the tests check every one of these limits on every step.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from . import _footprint_kernels as _fk
from .clearance import clearance_map
from .footprint import CLEARANCE_SPACING, SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION
from .fuzzy import FuzzySystem
from .recorder import Recorder, emitter
from .records import (
    Event,
    GuideSequence,
    MapRecord,
    PlanSummary,
    RunConfig,
    StageTiming,
    StepRecord,
)
from .scenario import Scenario, load_scenario
from .search_space import segment_clear
from .stages import SearchSpace, build_search_space

#: Planner modes, as recorded per step.
#: start: row 1, the start pose. blend: the temporary target slides from the next guide
#: point toward the one after it. fixed: a narrow, large-angle turn: the target is held on
#: the next guide point. goal: the goal is in line of sight and the target is locked on it.
#: reactive: no guide sequence (the traditional fuzzy planner): the target is the goal.
MODES = ("start", "blend", "fixed", "goal", "reactive")

REACHED = "reached goal region"


@dataclass(frozen=True)
class PlannerParams:
    """Parameters of the guide following; defaults are derived from the robot.

    Parameters
    ----------
    max_steps : int, optional
        Step budget. Default: ``100 + 4 * guide length / cruise floor speed``.
    stall_steps : int
        A plan fails when the remaining guide distance has not shrunk by ``stall_progress``
        cells within this many steps.
    sensor_range : float
        Obstacle distances are capped at this many steps at full speed (the fuzzy
        universes end there).
    blend_distance : float, optional
        Within this distance of the next guide point the temporary target starts to slide
        toward the one after it. Default: 3 x max speed.
    switch_radius : float, optional
        A guide point counts as reached within this distance. Default:
        ``max(max_speed, diagonal)``.
    fixed_corner_deg, narrow_clearance : float
        A guide point where the sequence turns by more than ``fixed_corner_deg`` and whose
        clearance is under ``narrow_clearance`` (default 2 diagonals) is a narrow,
        large-angle turn: the temporary target is held on it (mode "fixed").
    use_guide : bool
        False: the traditional reactive fuzzy planner, steering at the goal alone.
    governor_turns : int
        When the fuzzy step would touch an obstacle, this many alternative turns per side
        are tried (nearest to the fuzzy turn first) at up to three speeds.
    """

    max_steps: int | None = None
    stall_steps: int = 80
    stall_progress: float = 1.0
    sensor_range: float = 6.0
    blend_distance: float | None = None
    switch_radius: float | None = None
    fixed_corner_deg: float = 75.0
    narrow_clearance: float | None = None
    use_guide: bool = True
    governor_turns: int = 12

    def resolved(self, robot, guide_length: float, map_extent: float) -> dict:
        d = asdict(self)
        if d["max_steps"] is None:
            length = guide_length if math.isfinite(guide_length) else 2.0 * map_extent
            d["max_steps"] = int(100 + math.ceil(4.0 * length / robot.cruise_floor))
        if d["blend_distance"] is None:
            d["blend_distance"] = 3.0 * robot.max_speed
        if d["switch_radius"] is None:
            d["switch_radius"] = max(robot.max_speed, robot.diagonal)
        if d["narrow_clearance"] is None:
            d["narrow_clearance"] = 2.0 * robot.diagonal
        return d


@dataclass(frozen=True)
class StepTable:
    """The paper's Table 1 and more, one entry per step, as numpy columns."""

    step: np.ndarray
    x: np.ndarray
    y: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    price: np.ndarray
    turn: np.ndarray
    target_x: np.ndarray
    target_y: np.ndarray
    mode: np.ndarray  # str
    guide_index: np.ndarray
    clearance: np.ndarray
    fallback: np.ndarray  # str

    def __len__(self) -> int:
        return len(self.step)

    def columns(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    def to_polars(self):
        import polars as pl

        cols = self.columns()
        df = pl.DataFrame({k: (v.tolist() if v.dtype.kind == "U" else v) for k, v in cols.items()})
        return df.rename(
            {
                "step": "Step",
                "x": "X",
                "y": "Y",
                "angle": "Angle",
                "speed": "Speed",
                "price": "Price",
            }
        )


@dataclass(frozen=True)
class FuzzyTrace:
    """The fuzzy internals of every step (row 0, the start pose, is all zeros)."""

    inputs: np.ndarray  # (S, n_inputs)
    memberships: np.ndarray  # (S, n_terms)
    strengths: np.ndarray  # (S, n_rules)
    aggregated: np.ndarray  # (S, n_out)
    crisp: np.ndarray  # (S,)
    fired: np.ndarray  # (S,) bool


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
    params: dict = field(default_factory=dict)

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


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _bearing(x, y, tx, ty) -> float:
    return math.atan2(tx - x, ty - y)


class _GuideFollower:
    """Chooses the temporary target from the guide sequence Goal[] (paper sec. 4)."""

    def __init__(self, guide: np.ndarray, clearance, robot, p: dict, use_guide: bool, grid):
        self.g = guide
        self.n = len(guide)
        self.i = 1
        self.clearance = clearance
        self.grid = grid  # line of sight is exact with the grid (search_space.segment_clear)
        self.half_width = 0.5 * robot.width
        self.p = p
        self.use_guide = use_guide
        self.locked = False
        seg = np.hypot(*np.diff(guide, axis=0).T) if self.n > 1 else np.zeros(0)
        # remaining guide length after point i (progress measure for the stall detector)
        self.suffix = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        self.fixed = np.zeros(self.n, bool)
        lim = math.radians(p["fixed_corner_deg"])
        h, w = clearance.shape
        for i in range(1, self.n - 1):
            a0 = _bearing(*guide[i - 1], *guide[i])
            a1 = _bearing(*guide[i], *guide[i + 1])
            c = int(round(guide[i][0])), int(round(guide[i][1]))
            clr = clearance[min(max(c[1], 0), h - 1), min(max(c[0], 0), w - 1)]
            self.fixed[i] = abs(_wrap(a1 - a0)) > lim and clr < p["narrow_clearance"]

    def remaining(self, x, y) -> float:
        gx, gy = self.g[self.i]
        return math.hypot(gx - x, gy - y) + float(self.suffix[self.i])

    def target(self, x, y):
        """(tx, ty, mode, events) for the robot at (x, y)."""
        events = []
        goal = self.g[-1]
        if not self.use_guide:
            return goal[0], goal[1], "reactive", events
        if not self.locked and segment_clear(
            self.clearance, (x, y), goal, self.half_width, grid=self.grid
        ):
            self.locked = True
            self.i = self.n - 1
            events.append("goal in line of sight: target locked on the goal")
        if self.locked:
            return goal[0], goal[1], "goal", events
        # advance past guide points that are reached, or passed with the next one in sight
        for _ in range(self.n):
            if self.i >= self.n - 1:
                break
            g1, g2 = self.g[self.i], self.g[self.i + 1]
            d1 = math.hypot(g1[0] - x, g1[1] - y)
            passed = (x - g1[0]) * (g2[0] - g1[0]) + (y - g1[1]) * (g2[1] - g1[1]) > 0
            if d1 < self.p["switch_radius"] or (
                passed
                and segment_clear(self.clearance, (x, y), g2, self.half_width, grid=self.grid)
            ):
                self.i += 1
                events.append(f"guide point {self.i - 1} reached; next is {self.i}")
            else:
                break
        g1 = self.g[self.i]
        if self.i >= self.n - 1:
            return g1[0], g1[1], "blend", events
        if self.fixed[self.i]:
            return g1[0], g1[1], "fixed", events
        g2 = self.g[self.i + 1]
        d1 = math.hypot(g1[0] - x, g1[1] - y)
        w = min(max(1.0 - d1 / self.p["blend_distance"], 0.0), 1.0)
        return g1[0] + w * (g2[0] - g1[0]), g1[1] + w * (g2[1] - g1[1]), "blend", events


def _speed_law(robot, v, turn_prop, front, goal_dist):
    """The next speed, from the current speed, the size of the turn and the free distance
    ahead (paper sec. 4: "calculated from the current speed, the size of the turn angle,
    and the distance to the left and right front obstacles after traveling forward").

    Three ceilings, then the acceleration limit:

    * turn: the speed at which ``|turn_prop|`` is still within the turn limit
      (inverting :meth:`Robot.turn_limit`), so large turns happen only at reduced speed;
    * braking: ``sqrt(2 a d)`` with ``d`` = min(F, LFE, RFE) less one cell, the speed from
      which the robot can still stop before the obstacle;
    * goal: ``sqrt(v_floor^2 + 2 a d_goal)`` with ``d_goal`` the distance to the goal
      region's edge, so it arrives there at the cruise floor speed.

    The result is clipped to ``v +- max_acceleration`` and ``[cruise_floor, max_speed]``.
    """
    a = robot.max_acceleration
    k = 1.0 - robot.turn_at_max_speed
    share = abs(turn_prop) / robot.max_rotation
    v_turn = robot.max_speed * (1.0 - share) / k if k > 0 else robot.max_speed
    v_brake = math.sqrt(2.0 * a * max(front - 1.0, 0.0))
    floor = robot.cruise_floor
    v_goal = math.sqrt(floor * floor + 2.0 * a * max(goal_dist, 0.0))
    v_target = min(robot.max_speed, max(v_turn, 0.0), v_brake, v_goal)
    v_next = min(max(v_target, v - a), v + a)
    return min(max(v_next, floor), robot.max_speed), v_target


def _clear(grid, robot, x, y, a, turn, speed) -> bool:
    """True when the step (turn, then drive ``speed``) keeps the swept footprint clear."""
    a1 = a + turn
    x1, y1 = x + speed * math.sin(a1), y + speed * math.cos(a1)
    return not _fk.step_collides(
        grid, x, y, a, x1, y1, a1, robot.length, robot.width, SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION
    )


#: Turns (as shares of the limit) tried by the one-step look-ahead of :func:`_viable`.
_LOOKAHEAD_SHARES = (0.0, 0.5, -0.5, 1.0, -1.0, 0.25, -0.25, 0.75, -0.75)


def _viable(grid, robot, x, y, a, v) -> bool:
    """One step of look-ahead: from pose (x, y, a) at speed ``v`` some next step at the
    slowest reachable speed is clear, i.e. the pose is not a dead end."""
    s = max(v - robot.max_acceleration, robot.cruise_floor)
    lim = robot.turn_limit(s)
    return any(_clear(grid, robot, x, y, a, k * lim, s) for k in _LOOKAHEAD_SHARES)


def _governor(grid, robot, x, y, a, v, v_next, turn_prop, n_turns):
    """A collision-free (turn, speed) within the limits, nearest the fuzzy proposal, or None.

    Tried in order: speeds v_next, then slower ones down to ``v - max_acceleration``; at
    each, turns from the fuzzy turn outward over the allowed range. A step after which the
    robot still has a clear step (see :func:`_viable`) is preferred; only when there is
    none is a merely clear step taken.
    """
    floor = robot.cruise_floor
    v_lo = max(v - robot.max_acceleration, floor)
    speeds = [v_next] + [s for s in np.linspace(v_next, v_lo, 3)[1:] if s < v_next - 1e-9]
    first_clear = None
    for s in speeds:
        lim = robot.turn_limit(s)
        t0 = min(max(turn_prop, -lim), lim)
        turns = np.linspace(-lim, lim, 2 * n_turns + 1).tolist()
        for t in sorted(turns, key=lambda t: (abs(t - t0), t)):
            if not _clear(grid, robot, x, y, a, t, s):
                continue
            a1 = a + t
            if _viable(grid, robot, x + s * math.sin(a1), y + s * math.cos(a1), a1, s):
                return t, float(s)
            if first_clear is None:
                first_clear = (t, float(s))
    return first_clear


@functools.lru_cache(maxsize=1)
def default_fuzzy_system() -> FuzzySystem:
    """The packaged rule base, parsed and compiled once per process (about 50 ms)."""
    return FuzzySystem.from_toml()


def _run_config(scn: Scenario, params: dict, fis: FuzzySystem) -> RunConfig:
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
        planner=params,
        rule_base=fis.as_dict(),
        software_version=__version__,
        scenario_text=scn.text,
        rule_base_text=fis.toml_text,
    )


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
        Default: the packaged rule base.

    Returns
    -------
    PlanResult
        Success or a failure reason; never raises for a plan that merely fails.
    """
    scn = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    params = params or PlannerParams()
    fis = fuzzy or default_fuzzy_system()
    emit = emitter(recorder)
    robot = scn.robot
    grid = np.ascontiguousarray(scn.map.grid, dtype=np.uint8)
    h, w = grid.shape
    timings: dict[str, float] = {}

    search = None
    if emit:
        # the step budget depends on the guide length, not known yet: the config keeps
        # max_steps as given (None = derived) and an event states the budget once known
        known = {**params.resolved(robot, 0.0, float(h + w)), "max_steps": params.max_steps}
        emit(_run_config(scn, known, fis))
        emit(MapRecord(grid=grid, resolution=scn.map.resolution, origin=scn.map.origin))
    if params.use_guide:
        search = build_search_space(grid, robot, scn.start, scn.goal, scn.start_heading, emit=emit)
        timings.update(search.timings)
        clr = search.clearance
        guide = search.guide
        guide_len = guide.length if guide.found else float("nan")
    else:
        t0 = time.perf_counter()
        clr = clearance_map(grid)
        timings["clearance"] = time.perf_counter() - t0
        if emit:
            emit(StageTiming("clearance", timings["clearance"]))
        guide_pts = np.array([scn.start, scn.goal], dtype=np.float64)
        guide = GuideSequence(
            points=guide_pts,
            node_indices=np.array([0, 1]),
            cost=float("nan"),
            length=float(np.hypot(*(guide_pts[1] - guide_pts[0]))),
            turning_cost=0.0,
            found=True,
        )
        guide_len = 2.0 * (h + w)
    p = params.resolved(robot, guide_len, float(h + w))
    if emit:
        emit(Event(step=1, level="info", message=f"step budget: {p['max_steps']} steps"))

    t0 = time.perf_counter()
    out = _follow(grid, clr, scn, fis, p, guide, params.use_guide, emit)
    timings["follow"] = time.perf_counter() - t0
    if emit:
        emit(StageTiming("follow", timings["follow"]))
    table, trace, success, reason = out
    timings["total"] = sum(v for k, v in timings.items() if k != "total")
    dv = np.abs(np.diff(table.speed)) if len(table) > 1 else np.zeros(1)
    summary = PlanSummary(
        success=success,
        reason=reason,
        steps=len(table),
        path_length=float(table.price[-1]),
        stage_seconds=dict(timings),
        min_clearance=float(np.min(table.clearance)),
        max_abs_turn=float(np.max(np.abs(table.turn))),
        max_abs_speed_change=float(np.max(dv)),
        guide_cost=float(guide.cost),
    )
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


def _follow(grid, clr, scn, fis, p, guide: GuideSequence, use_guide, emit):
    """The step loop (paper sec. 4). Returns (StepTable, FuzzyTrace, success, reason)."""
    robot = scn.robot
    L, W = robot.length, robot.width
    vmax, rot = robot.max_speed, robot.max_rotation
    rng_cells = p["sensor_range"] * vmax
    goal = np.asarray(scn.goal, dtype=np.float64)
    goal_r = robot.goal_region_radius
    n_in = len(fis.input_names)
    mu = np.zeros(len(fis.term_names))
    st = np.zeros(len(fis.rule_names))
    agg = np.zeros(len(fis.output_universe))
    inputs = np.zeros(n_in)
    dist6 = np.zeros(6)

    rows = {k: [] for k in StepTable.__dataclass_fields__}
    tr = {k: [] for k in FuzzyTrace.__dataclass_fields__}

    x, y = float(scn.start[0]), float(scn.start[1])
    a, v = float(scn.start_heading), float(scn.start_speed)
    price, prev_turn = 0.0, 0.0

    def push(step, x, y, a, v, price, turn, tx, ty, mode, gi, fallback, crisp, fired, vt):
        c = _fk.footprint_clearance(clr, x, y, a, L, W, CLEARANCE_SPACING, rng_cells)
        for k, val in (
            ("step", step),
            ("x", x),
            ("y", y),
            ("angle", a),
            ("speed", v),
            ("price", price),
            ("turn", turn),
            ("target_x", tx),
            ("target_y", ty),
            ("mode", mode),
            ("guide_index", gi),
            ("clearance", c),
            ("fallback", fallback),
        ):
            rows[k].append(val)
        # one copy of each array serves the trace and the record (neither is written to)
        ins, mus, sts, ags = inputs.copy(), mu.copy(), st.copy(), agg.copy()
        tr["inputs"].append(ins)
        tr["memberships"].append(mus)
        tr["strengths"].append(sts)
        tr["aggregated"].append(ags)
        tr["crisp"].append(crisp)
        tr["fired"].append(fired)
        if emit:
            emit(
                StepRecord(
                    step=step,
                    x=x,
                    y=y,
                    angle=a,
                    speed=v,
                    price=price,
                    turn=turn,
                    target=(tx, ty),
                    mode=mode,
                    guide_index=gi,
                    clearance=c,
                    inputs=ins,
                    memberships=mus,
                    strengths=sts,
                    aggregated=ags,
                    crisp=crisp,
                    fired=fired,
                    fallback=fallback,
                    speed_target=vt,
                )
            )

    def finish(success, reason):
        table = StepTable(**{k: np.asarray(v) for k, v in rows.items()})
        trace = FuzzyTrace(**{k: np.asarray(v) for k, v in tr.items()})
        if emit:
            emit(
                Event(
                    step=len(table),
                    level="info" if success else "error",
                    message=("success: " if success else "failure: ") + reason,
                )
            )
        return table, trace, success, reason

    push(1, x, y, a, v, 0.0, 0.0, x, y, "start", 1, "", 0.0, False, v)
    if not guide.found or len(guide.points) < 2:
        return finish(False, "no footprint-feasible guide sequence from start to goal")
    if math.hypot(goal[0] - x, goal[1] - y) <= goal_r:
        return finish(True, REACHED)

    follower = _GuideFollower(
        np.asarray(guide.points, dtype=np.float64), clr, robot, p, use_guide, grid
    )
    best_remaining, best_step = follower.remaining(x, y), 1
    for step in range(2, p["max_steps"] + 1):
        tx, ty, mode, events = follower.target(x, y)
        if emit:
            for m in events:
                emit(Event(step=step, level="info", message=m))
        _fk.sensors(grid, x, y, a, v, L, W, rng_cells, dist6)
        inputs[0] = min(dist6[0], dist6[1]) / vmax
        inputs[1:5] = dist6[2:6] / vmax
        inputs[5] = _wrap(_bearing(x, y, tx, ty) - a)
        inputs[6] = math.hypot(tx - x, ty - y) / vmax
        inputs[7] = prev_turn / rot
        crisp, status = fis.evaluate_into(inputs, mu, st, agg)
        fired = status == 0
        fallback = ""
        if fired:
            turn_prop = float(crisp) * rot
        else:
            # no rule fired (or a NaN input): steer straight at the temporary target
            turn_prop = min(max(inputs[5], -rot), rot)
            fallback = "no rule fired: steer at target" if status == 1 else "nan input"
        front = min(dist6[0], dist6[1], dist6[4], dist6[5])
        goal_dist = math.hypot(goal[0] - x, goal[1] - y) - goal_r
        v_next, v_target = _speed_law(robot, v, turn_prop, front, goal_dist)
        lim = robot.turn_limit(v_next)
        turn = min(max(turn_prop, -lim), lim)
        a1 = a + turn
        x1, y1 = x + v_next * math.sin(a1), y + v_next * math.cos(a1)
        ok = _clear(grid, robot, x, y, a, turn, v_next)
        if not ok or not _viable(grid, robot, x1, y1, a1, v_next):
            alt = _governor(grid, robot, x, y, a, v, v_next, turn_prop, p["governor_turns"])
            if alt is None:
                return finish(
                    False,
                    f"boxed in at step {step}: no collision-free step "
                    "within the speed, acceleration and turn limits",
                )
            why = "fuzzy step collided" if not ok else "fuzzy step led to a dead end"
            turn, v_next = alt
            fallback = (fallback + "; " if fallback else "") + "governor: " + why
            a1 = a + turn
            x1, y1 = x + v_next * math.sin(a1), y + v_next * math.cos(a1)
        x, y, a, v = x1, y1, _wrap(a1), v_next  # headings in (-pi, pi], as atan2 gives
        price += v_next
        prev_turn = turn
        push(
            step,
            x,
            y,
            a,
            v,
            price,
            turn,
            tx,
            ty,
            mode,
            follower.i,
            fallback,
            float(crisp),
            fired,
            v_target,
        )
        if math.hypot(goal[0] - x, goal[1] - y) <= goal_r:
            return finish(True, REACHED)
        rem = follower.remaining(x, y)
        if rem < best_remaining - p["stall_progress"]:
            best_remaining, best_step = rem, step
        elif step - best_step >= p["stall_steps"]:
            return finish(
                False,
                f"stalled: no progress along the guide sequence for "
                f"{p['stall_steps']} steps (guide point {follower.i})",
            )
    return finish(False, f"step budget of {p['max_steps']} steps exhausted")
