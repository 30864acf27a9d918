"""The comparison of the paper's section 5 (Table 2): Fuzzy-GK against planners that drive
the same robot (Hybrid A*, OMPL's Dubins and control planners, Montana and Keshari's fuzzy
PRM) and planners that ignore its kinematics (A*, PRM, RRT, csgraph, OMPL's geometric
planners), on the same scenarios.

One row per scenario, planner and seed (:func:`compare`), aggregated per scenario and
planner like Table 2 (:func:`fuzzygk.comparison.tables.aggregate`). The planners are those of
:data:`fuzzygk.comparison.registry.PLANNERS`, and every one plans for the same robot: the
fuzzy planners, Hybrid A* and OMPL's control planners for its rectangle, the others for
the disc of radius ``robot.half_diagonal``, which holds the rectangle in every orientation.

The reference ``optimum_length`` of each scenario is the footprint-aware optimum
(:func:`fuzzygk.comparison.optimum.footprint_optimum`: A* for the disc, string-pulled with the exact
swept-disc test).

**One step table for every planner** (:func:`step_measures`): a planner that plans the
robot's steps (``Outcome.steps``) is measured on them; a planner's waypoints are first
driven at the robot's speeds (:func:`fuzzygk.comparison.baselines.drive.drive_path`: along the
polyline from the scenario's start pose, within the speed and acceleration limits, slowing
for folds, never re-planning). Over the steps (the first turn, from the start heading,
included): ``n_steps``; ``path_length``, the length driven; ``max`` and ``mean``
|turn| (degrees); ``share_over_turn_limit``, the share of steps whose turn exceeds
``robot.turn_limit(speed)`` (:data:`fuzzygk.comparison.baselines.drive.TURN_TOLERANCE` radians of
tolerance); ``min_clearance``, the least distance from the centre's polyline (sampled every
:data:`CLEARANCE_SPACING` cells) to an obstacle square (a lower bound,
:func:`fuzzygk.comparison.baselines.path_clearance`). ``drivable``: every step keeps every limit and
the swept footprint (:func:`fuzzygk.comparison.baselines.drive.check_steps`); ``drive_problem``: the
first break. A kinodynamic planner (one whose registry entry honours the turn limit) whose
steps break any check has failed the run, with that reason.

``planned_length`` is the planner's own path (waypoints: their polyline, the true start in
front and the goal behind unless it ends in the goal region); every plan may end on entering
the goal region, so the straight distance left to the goal (``end_gap``) is added before
dividing by the optimum: ``ratio = (path_length + end_gap) / optimum_length``.

Times (``seconds``) are wall times of one call of each planner with no recording, after one
untimed warm-up call of each planner (numba's compiled kernels load on first use); the
driving and the checks are not timed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from fuzzygk.checks import check_count
from fuzzygk.comparison.baselines import path_clearance, path_quality, polyline_length, resample
from fuzzygk.comparison.baselines.drive import Steps, check_steps, drive_path
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.robot import Robot
from fuzzygk.scenario import Scenario, make_scenario

from .optimum import Optimum, footprint_optimum
from .registry import Outcome, Planner, RunOptions, check_planners, default_names, get, runs_of

#: Tolerance on the turn limit, radians (the step checks').
TURN_TOLERANCE = 1e-9
#: Spacing of the points at which a path's clearance is measured, cells.
CLEARANCE_SPACING = 0.5
#: A path ending this close to the goal (a grid planner's goal cell) gets the goal attached.
SNAP = 1.0

#: Columns of :func:`compare`'s rows, in order.
ROW_COLUMNS = (
    "scenario",
    "planner",
    "kind",
    "seed",
    "success",
    "reason",
    "seconds",
    "path_length",
    "planned_length",
    "end_gap",
    "astar_length",
    "optimum_length",
    "ratio",
    "n_steps",
    "max_abs_dtheta_deg",
    "mean_abs_dtheta_deg",
    "share_over_turn_limit",
    "min_clearance",
    "drivable",
    "drive_problem",
    "turns_over_limit",
    "footprint_collisions",
)


def kinematic_quality(steps, grid, robot: Robot) -> dict:
    """The earlier path measures over a sequence of step points (the turns between steps,
    not the first from the start heading; no checks); :func:`step_measures` replaced them in
    the rows.

    Parameters
    ----------
    steps : (K, 2) array_like
        (x, y) after each step, the start first (a fuzzy plan's own steps, or a planner's
        waypoints resampled at ``robot.max_speed``).
    grid : (H, W) array_like
        Occupancy grid.
    robot : Robot

    Returns
    -------
    dict
        ``n_steps``, ``path_length``, ``max_abs_dtheta_deg``, ``mean_abs_dtheta_deg``,
        ``share_over_turn_limit``, ``min_clearance`` (see the module notes).
    """
    p = np.asarray(steps, dtype=np.float64).reshape(-1, 2)
    q = path_quality(
        p, grid, robot, turn_tolerance=TURN_TOLERANCE, clearance_spacing=CLEARANCE_SPACING
    )
    return {
        "n_steps": q["n_steps"],
        "path_length": q["length"],
        "max_abs_dtheta_deg": math.degrees(q["max_abs_dtheta"]),
        "mean_abs_dtheta_deg": math.degrees(q["mean_abs_dtheta"]),
        "share_over_turn_limit": q["share_over_turn_limit"],
        "min_clearance": q["min_clearance"],
    }


def step_measures(steps: Steps, grid, robot: Robot, footprint: FootprintOnGrid) -> dict:
    """The row's measures of one sequence of steps (see the module notes).

    Returns
    -------
    dict
        ``n_steps, path_length, max_abs_dtheta_deg, mean_abs_dtheta_deg,
        share_over_turn_limit, min_clearance, drivable, drive_problem, turns_over_limit,
        footprint_collisions``.
    """
    check = check_steps(steps, robot, footprint)
    turns = np.abs(steps.turn[1:])
    pts = steps.points
    at = resample(pts, CLEARANCE_SPACING) if len(pts) > 1 else pts
    n = check.n_steps
    return {
        "n_steps": n,
        "path_length": steps.length,
        "max_abs_dtheta_deg": math.degrees(float(turns.max())) if n else 0.0,
        "mean_abs_dtheta_deg": math.degrees(float(turns.mean())) if n else 0.0,
        "share_over_turn_limit": check.turn / n if n else 0.0,
        "min_clearance": float(path_clearance(at, grid).min()),
        "drivable": check.ok,
        "drive_problem": check.first or None,
        "turns_over_limit": check.turn,
        "footprint_collisions": check.footprint,
    }


def waypoints(path, scn: Scenario) -> np.ndarray:
    """(K, 2) a planner's waypoints with the true start in front and the goal behind,
    unless the path already starts there, or ends there or, by more than
    :data:`SNAP` cells from the goal, in the goal region (a planner that stops on entering
    it, like the Dubins planners)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    s, g = np.asarray(scn.start, dtype=np.float64), np.asarray(scn.goal, dtype=np.float64)
    parts = [] if np.allclose(p[0], s) else [s[None, :]]
    parts.append(p)
    gap = math.hypot(*(p[-1] - g))
    if gap > 1e-12 and (gap <= SNAP or gap > scn.robot.goal_region_radius):
        parts.append(g[None, :])
    return np.concatenate(parts)


def _head(scn: Scenario, planner: Planner, seed, out: Outcome, optimum: Optimum) -> dict:
    """A row with the outcome filled in and no measures."""
    row = dict.fromkeys(ROW_COLUMNS)
    row.update(
        scenario=scn.name,
        planner=planner.name,
        kind=planner.kind,
        seed=seed,
        success=bool(out.success),
        reason=out.reason,
        seconds=float(out.seconds),
        astar_length=optimum.astar_length if optimum.found else None,
        optimum_length=optimum.length if optimum.found else None,
    )
    return row


def measure(scn: Scenario, planner: Planner, seed, out: Outcome, optimum: Optimum) -> dict:
    """The comparison row of one run: the outcome, and the measures of its steps when it
    succeeded (None otherwise; a kinodynamic planner's steps that break a check make the
    run a failure, with the checks' counts kept). Keys :data:`ROW_COLUMNS`."""
    row = _head(scn, planner, seed, out, optimum)
    if not out.success:
        return row
    robot, grid = scn.robot, scn.map.grid
    if out.steps is not None:
        steps, planned = out.steps, out.steps.length
    else:
        full = waypoints(out.path, scn)
        steps = drive_path(full, robot, scn.start_heading, scn.start_speed)
        planned = polyline_length(full)
    m = step_measures(steps, grid, robot, FootprintOnGrid(grid, robot.length, robot.width))
    if planner.kinodynamic and not m["drivable"]:
        row.update({k: m[k] for k in _CHECK_COLUMNS}, success=False)
        row["reason"] = f"its steps break the exact checks: {m['drive_problem']}"
        return row
    row.update(m)
    row["planned_length"] = float(planned)
    row["end_gap"] = float(np.hypot(*(np.asarray(scn.goal) - steps.points[-1])))
    if optimum.found and optimum.length > 0:
        row["ratio"] = (row["path_length"] + row["end_gap"]) / optimum.length
    return row


#: The checks' columns, kept in a kinodynamic planner's failed row.
_CHECK_COLUMNS = ("drivable", "drive_problem", "turns_over_limit", "footprint_collisions")


def run_planner(
    scn: Scenario,
    planner: str,
    seed: int | None = None,
    *,
    optimum: Optimum | None = None,
    options: RunOptions | None = None,
    time_repeats: int = 1,
) -> dict:
    """One comparison row: plan ``scn`` with ``planner`` and measure the path.

    Parameters
    ----------
    scn : Scenario
    planner : str
        A name in :data:`fuzzygk.comparison.registry.PLANNERS`.
    seed : int, optional
        For a seeded planner (default 0); ignored (recorded as None) for the others.
    optimum : Optimum, optional
        Default: computed with :func:`fuzzygk.comparison.optimum.footprint_optimum`.
    options : RunOptions, optional
        The fuzzy rule base, OMPL's budget and simplification.
    time_repeats : int
        A planner that is not seeded (deterministic) plans this many times and the row
        keeps the least time (one run is at the mercy of the machine's other jobs; a
        seeded planner's rows already repeat over seeds).

    Returns
    -------
    dict
        Keys :data:`ROW_COLUMNS`. The path measures are None for a failed plan.

    Raises
    ------
    InputError
        Unknown planner.
    PeerUnavailable
        The planner's package is not installed.
    """
    spec = get(planner)
    optimum = optimum or footprint_optimum(scn)
    seed = (0 if seed is None else int(seed)) if spec.seeded else None
    out = spec.run(scn, seed, options or RunOptions())
    for _ in range(time_repeats - 1 if not spec.seeded else 0):  # the same plan, timed again
        again = spec.run(scn, seed, options or RunOptions())
        out = replace(out, seconds=min(out.seconds, again.seconds))
    return measure(scn, spec, seed, out, optimum)


def _warm_up(planners: Sequence[str], options: RunOptions) -> None:
    """One untimed call of each planner on a small open map (loads the numba kernels)."""
    g = np.zeros((40, 40), np.uint8)
    g[15:25, 18:22] = 1
    robot = Robot(length=4, width=4, max_speed=3, max_acceleration=1.5)
    scn = make_scenario(g, (5, 20), (34, 20), robot, start_heading=math.pi / 2, name="warm-up")
    opt = footprint_optimum(scn)
    quick = replace(options, ompl_time=0.05, ompl_simplify=False)  # failures warm up too
    for p in planners:
        run_planner(scn, p, 0, optimum=opt, options=quick)


def compare(
    scenarios: Sequence[Scenario],
    planners: Sequence[str] | None = None,
    seeds: int = 5,
    *,
    options: RunOptions | None = None,
    warm_up: bool = True,
    progress: Callable[[str, str], None] | None = None,
    time_repeats: int = 1,
):
    """Run every planner on every scenario.

    Parameters
    ----------
    scenarios : sequence of Scenario
    planners : sequence of str, optional
        Names from :data:`fuzzygk.comparison.registry.PLANNERS`, all available (default: the
        registry's default planners).
    seeds : int
        Runs (seeds ``0 .. seeds - 1``) of each seeded planner; >= 1.
    options : RunOptions, optional
        OMPL's budget and simplification; the fuzzy rule base (default: the packaged one,
        loaded once for all runs).
    warm_up : bool
        Call each planner once, untimed, before the runs.
    progress : callable(scenario_name, planner), optional
        Called after each run.
    time_repeats : int
        Timed plans of each deterministic planner (:func:`run_planner`).

    Returns
    -------
    polars.DataFrame
        One row per run, columns :data:`ROW_COLUMNS`.
    """
    import polars as pl

    from fuzzygk.comparison.baselines.mk_fuzzy_prm import smoother
    from fuzzygk.fuzzy import FuzzySystem

    planners = check_planners(default_names() if planners is None else planners)
    seeds = check_count(seeds, "seeds")
    time_repeats = check_count(time_repeats, "time_repeats")
    for p in planners:
        if not get(p).available():
            raise get(p).unavailable()
    options = options or RunOptions()
    if options.fuzzy is None:
        options = replace(options, fuzzy=FuzzySystem.from_toml())
    if options.mk_fuzzy is None:
        options = replace(options, mk_fuzzy=smoother())
    if warm_up:
        _warm_up(planners, options)
    rows = []
    for scn in scenarios:
        opt = footprint_optimum(scn)
        for p, seed in runs_of(planners, seeds):
            rows.append(
                run_planner(scn, p, seed, optimum=opt, options=options, time_repeats=time_repeats)
            )
            if progress is not None:
                progress(scn.name, p)
    return pl.DataFrame(rows, schema=row_schema(), orient="row")


def row_schema() -> dict:
    """The polars dtypes of :data:`ROW_COLUMNS`."""
    import polars as pl

    types = {
        "scenario": pl.String,
        "planner": pl.String,
        "kind": pl.String,
        "seed": pl.Int64,
        "success": pl.Boolean,
        "reason": pl.String,
        "n_steps": pl.Int64,
        "drivable": pl.Boolean,
        "drive_problem": pl.String,
        "turns_over_limit": pl.Int64,
        "footprint_collisions": pl.Int64,
    }
    return {c: types.get(c, pl.Float64) for c in ROW_COLUMNS}
