"""The robustness benchmark: Fuzzy-GK on real maps from any start.

Every case is one scenario planned once (no seeds: Fuzzy-GK is deterministic) and measured
on its own steps (:mod:`fuzzygk.comparison.metrics`), checked step by step against the robot's
limits (:mod:`fuzzygk.comparison.checker`), and, when it fails, explained
(:mod:`fuzzygk.comparison.explain`). The tables and the targets are in
:mod:`fuzzygk.comparison.robust_report`; ``fuzzygk bench --robustness`` and
``python -m benchmarks.bench_robustness`` run it.

**Scenarios.** From a MovingAI ``.scen`` file (:func:`movingai_cases`): its entries in a
seeded random order (``rng([seed, crc32(map name)])``), each on the map upscaled by
``scale`` (``"auto"``: :func:`fuzzygk.comparison.scaling.auto_scale`), kept when it is
footprint-feasible: the start and the goal hold the robot
(:func:`fuzzygk.scenario.make_scenario` accepts them) and the footprint-aware optimum
exists (:func:`fuzzygk.comparison.optimum.footprint_optimum`), until ``count`` are kept. The
first ``n`` cases of a larger ``count`` are the cases of ``count = n``. The robot starts
at ``start_speed`` with a heading (:func:`start_heading`) drawn from
``rng([seed, crc32(map name), entry])`` (``"random"``: the same entry always gets the same
heading, whatever else is chosen), along the optimum's first segment (``"route"``), at the
goal (``"goal"``), or a fixed angle in degrees. Entries split into a training and a
validation part by a hash of the map's name and the entry (:func:`entry_split`), for
``fuzzygk tune``. The shipped scenarios (``maps/*.yaml``) run as they are
(:func:`shipped_cases`).

**Real robots on ROS maps** (:func:`ros_cases`): a robot family of :data:`ROBOT_FAMILIES`
(in SI units, :mod:`fuzzygk.units`) in cells of a map_server map at its resolution, one
control step every :data:`CONTROL_PERIOD` seconds (:func:`family_robot`); start and goal
drawn with ``rng([seed, crc32(map name), crc32(family)])`` among the cells whose
clearance holds the robot's disc, at least :data:`MIN_DISTANCE_M` metres and four robot
diagonals apart, kept when footprint-feasible (as above), until ``count`` are kept (the
first ``n`` of a larger ``count`` are those of ``count = n``). The robot starts at rest
facing a random heading at least :data:`AWAY_FROM_ROUTE_DEG` off the optimum's first
segment (it must turn before it drives).

**Times** are wall times of :func:`fuzzygk.planner.plan` alone, after one untimed plan.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fuzzygk.checks import nearest_cell
from fuzzygk.errors import InputError, ScenarioError
from fuzzygk.maps import load_map, load_movingai_scen
from fuzzygk.robot import Robot
from fuzzygk.scenario import Scenario, make_scenario
from fuzzygk.units import DEFAULT_PERIOD, GOAL_TOLERANCE, PRESETS, si_robot_fields

from .optimum import Optimum, footprint_optimum
from .scaling import scale_of, upscaled_point

#: The benchmark's robot: 4 x 4 cells, max speed 4, max acceleration 1.5, 60 deg per step.
ISSUE_ROBOT = {
    "length": 4.0,
    "width": 4.0,
    "max_speed": 4.0,
    "max_acceleration": 1.5,
    "max_rotation_deg": 60.0,
}
#: Start headings by name (any other value: degrees).
HEADINGS = ("random", "route", "goal")
#: Entries whose hash falls in this share go to the validation split.
VALIDATION_SHARE = 0.2
#: The planners the benchmark runs (the fuzzy planners: it reads their step tables).
PLANNERS = ("fuzzygk", "reactive")


#: One control step of the real-robot families, seconds.
CONTROL_PERIOD = DEFAULT_PERIOD
#: Robot families in SI units (the keys of :data:`fuzzygk.units.SI_KEYS`): the two
#: TurtleBot3 presets of :mod:`fuzzygk.units` as they are, and three more: a slow long
#: robot, a fast one and a small car-like one that cannot turn on the spot. At 5 cm a cell
#: and 0.1 s a step: waffle 5.6 x 6.1 cells, 0.52 cells a step, 0.2 cells a step per step,
#: 10.4 deg a step; burger 2.8 x 3.6, 0.44, 0.2, 16.3 deg; slow-long 12 x 6, 0.2, 0.1,
#: 5 deg; fast 6 x 6, 6, 1.5, 60 deg; car 9 x 6, 1.0 (never below 0.2), 0.2, 20 deg.
#: ``f1tenth`` (the :mod:`fuzzygk.units` preset: a turning radius of 0.74 m) is a family
#: too, left out of :data:`DEFAULT_FAMILIES`: most pairs on the 384 x 384 maps are out of
#: its reach.
ROBOT_FAMILIES = {
    "turtlebot3-waffle": PRESETS["turtlebot3-waffle"],
    "turtlebot3-burger": PRESETS["turtlebot3-burger"],
    "slow-long": {
        "length": 0.6,
        "width": 0.3,
        "max_speed": 0.1,
        "max_acceleration": 0.5,
        "max_rotation_rate_deg": 50.0,
        "goal_radius": GOAL_TOLERANCE,
    },
    "fast": {  # the goal region: its diagonal (0.42 m), more than one step at full speed
        "length": 0.3,
        "width": 0.3,
        "max_speed": 3.0,
        "max_acceleration": 7.5,
        "max_rotation_rate_deg": 600.0,
    },
    "car": {
        "length": 0.45,
        "width": 0.3,
        "max_speed": 0.5,
        "min_speed": 0.1,
        "max_acceleration": 1.0,
        "max_rotation_rate_deg": 200.0,
        "turn_in_place": False,
        "goal_radius": GOAL_TOLERANCE,
    },
    "f1tenth": PRESETS["f1tenth"],
}
#: The families the benchmark runs unless told otherwise.
DEFAULT_FAMILIES = ("turtlebot3-waffle", "turtlebot3-burger", "slow-long", "fast", "car")
#: The random start heading of a real-robot case is at least this far off the route.
AWAY_FROM_ROUTE_DEG = 45.0
#: Start and goal of a real-robot case lie at least this far apart (metres), and at least
#: four robot diagonals.
MIN_DISTANCE_M = 1.0


def family_robot(family: str, resolution: float, period: float = CONTROL_PERIOD) -> Robot:
    """The robot of :data:`ROBOT_FAMILIES` ``family`` in cells of ``resolution`` metres,
    one step every ``period`` seconds (:func:`fuzzygk.units.si_robot_fields`: sizes /
    resolution, speed * period / resolution, acceleration * period^2 / resolution, rotation
    rate * period)."""
    if family not in ROBOT_FAMILIES:
        raise InputError(
            f"robot family {family!r}: choose from {', '.join(ROBOT_FAMILIES)}", field="family"
        )
    spec = {**ROBOT_FAMILIES[family], "period": float(period)}
    return Robot(**si_robot_fields(spec, resolution, source=f"robot family {family}"))


def benchmark_robot() -> Robot:
    """:data:`ISSUE_ROBOT` as a Robot."""
    r = dict(ISSUE_ROBOT)
    return Robot(max_rotation=math.radians(r.pop("max_rotation_deg")), **r)


@dataclass(frozen=True)
class Case:
    """One scenario of the benchmark.

    Attributes
    ----------
    scenario : Scenario
    group : str
        The MovingAI map's name, or the shipped scenario's.
    suite : str
        ``"movingai"``, ``"shipped"`` or ``"ros"``.
    entry : int or None
        The entry's index in the ``.scen`` file (0-based).
    scale : int
        Upscale factor of the map.
    optimum : Optimum
        The footprint-aware optimum.
    family : str
        The robot family of a ``"ros"`` case (:data:`ROBOT_FAMILIES`), else ``""``.
    """

    scenario: Scenario
    group: str
    suite: str
    entry: int | None
    scale: int
    optimum: Optimum
    family: str = ""


@dataclass(frozen=True)
class Selection:
    """The cases chosen from one ``.scen`` file and what was skipped on the way.

    Attributes
    ----------
    cases : list of Case
    scale : int
    tried : int
        Entries looked at (of the split asked for).
    unfit : int
        Entries whose start or goal does not hold the robot.
    unreachable : int
        Entries with no footprint-aware optimum (start and goal not connected for it).
    """

    cases: list
    scale: int
    tried: int
    unfit: int
    unreachable: int

    def note(self, name: str, robot: Robot) -> str:
        """One line for the report."""
        return (
            f"{name}: {len(self.cases)} scenarios (scale {self.scale}, {robot.length:g} x "
            f"{robot.width:g} robot) from {self.tried} entries tried; {self.unfit} did not "
            f"hold the robot at start or goal, {self.unreachable} had no footprint-aware path"
        )


def _crc(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


def entry_split(map_name: str, entry: int) -> str:
    """``"validation"`` for a fixed :data:`VALIDATION_SHARE` of the entries of a map (by a
    hash of the map's name and the entry, not by the seed), else ``"train"``."""
    bucket = _crc(f"{map_name}:{int(entry)}") % 1000
    return "validation" if bucket < 1000 * VALIDATION_SHARE else "train"


def check_heading(heading) -> str | float:
    """A start heading: one of :data:`HEADINGS`, or a finite number of degrees."""
    if isinstance(heading, str) and heading.strip().lower() in HEADINGS:
        return heading.strip().lower()
    try:
        deg = float(heading)
    except (TypeError, ValueError):
        deg = math.nan
    if not math.isfinite(deg):
        raise InputError(
            f"start heading {heading!r} must be one of {', '.join(HEADINGS)} or degrees",
            field="start_heading",
        )
    return deg


def check_start_speed(speed, robot: Robot, field: str = "start_speed") -> float:
    """A start speed in ``[0, robot.max_speed]``, finite: what a scenario's
    ``start_speed`` must be (:func:`fuzzygk.scenario.validate_scenario`), checked once for
    every case (a speed out of range would make every entry unfit, and no case)."""
    try:
        v = float(speed)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and 0.0 <= v <= robot.max_speed):
        raise InputError(
            f"start speed {speed!r} must be a number in [0, max_speed = {robot.max_speed:g}]",
            source="command line" if field.startswith("--") else None,
            field=field,
        )
    return v


def start_heading(heading, scn: Scenario, optimum: Optimum, seed: int, name: str, entry) -> float:
    """The start heading of one case, radians (see the module notes)."""
    heading = check_heading(heading)
    (sx, sy), (gx, gy) = scn.start, scn.goal
    if heading == "random":
        rng = np.random.default_rng([int(seed), _crc(name), int(entry or 0)])
        return float(rng.uniform(-math.pi, math.pi))
    if heading == "route" and optimum.found and len(optimum.path) >= 2:
        (x0, y0), (x1, y1) = optimum.path[0], optimum.path[1]
        return math.atan2(x1 - x0, y1 - y0)
    if heading in ("route", "goal"):
        return math.atan2(gx - sx, gy - sy)
    return math.radians(heading)


class _Prefilter:
    """Cheap answers, from maps computed once, to what :func:`make_scenario` and the
    optimum would say of most entries: does a point hold the robot (the same test as
    :func:`fuzzygk.scenario.validate_scenario`), are two points in one piece of the map
    inflated by the robot's half diagonal (A*'s grid). Only a yes costs the real calls."""

    def __init__(self, gmap, robot: Robot):
        from scipy import ndimage

        from fuzzygk.comparison.baselines.astar import inflate

        self.shape = gmap.shape
        self.need = robot.half_diagonal
        self.clear = gmap.clearance  # the map's: its scenarios and plans take the same
        self.labels, _ = ndimage.label(inflate(gmap.grid, robot.half_diagonal) == 0)

    def fits(self, p) -> bool:
        cx, cy = nearest_cell(p[0], p[1], self.shape)
        return float(self.clear[cy, cx]) - math.hypot(p[0] - cx, p[1] - cy) >= self.need

    def connected(self, a, b) -> bool:
        (ax, ay), (bx, by) = nearest_cell(*a, self.shape), nearest_cell(*b, self.shape)
        la = self.labels[ay, ax]
        return bool(la) and la == self.labels[by, bx]


def movingai_cases(
    map_path: str | Path,
    *,
    robot: Robot,
    count: int,
    scale: int | str = "auto",
    heading="random",
    start_speed: float = 0.0,
    seed: int = 0,
    split: str | None = None,
    scen_path: str | Path | None = None,
) -> Selection:
    """``count`` footprint-feasible cases of a MovingAI map (see the module notes).

    Parameters
    ----------
    map_path : path
        The ``.map`` file; its ``.scen`` is ``scen_path`` or the same name with ``.scen``.
    robot : Robot
    count : int
        Cases wanted (fewer when the file runs out).
    scale : int or "auto"
    heading : "random", "route", "goal" or degrees
    start_speed : float
    seed : int
        Seeds the order of the entries and the random headings.
    split : "train", "validation" or None
        Only the entries of that split (:func:`entry_split`); None: all.

    Returns
    -------
    Selection
    """
    name = Path(map_path).stem
    heading = check_heading(heading)
    start_speed = check_start_speed(start_speed, robot)
    if split not in (None, "train", "validation"):
        raise InputError(f"split {split!r} must be train, validation or None", field="split")
    entries = load_movingai_scen(scen_path or Path(map_path).with_suffix(".scen"))
    k = scale_of(scale, load_map(map_path).grid, robot)
    gmap = load_map(map_path, upscale=k)
    pre = _Prefilter(gmap, robot)
    order = np.random.default_rng([int(seed), _crc(name)]).permutation(len(entries))
    cases, tried, unfit, unreachable = [], 0, 0, 0
    for i in order.tolist():
        if len(cases) >= count:
            break
        if split is not None and entry_split(name, i) != split:
            continue
        tried += 1
        start, goal = upscaled_point(entries[i].start, k), upscaled_point(entries[i].goal, k)
        if not (pre.fits(start) and pre.fits(goal)):
            unfit += 1
            continue
        if not pre.connected(start, goal):
            unreachable += 1
            continue
        case = _case(gmap, name, i, k, start, goal, robot, heading, start_speed, seed)
        if case is None:
            unreachable += 1
        elif isinstance(case, str):
            unfit += 1
        else:
            cases.append(case)
    return Selection(cases, k, tried, unfit, unreachable)


def _case(gmap, name, i, k, start, goal, robot, heading, speed, seed):
    """The case of entry ``i``; "unfit" when make_scenario refuses it, None when the
    optimum does not exist."""
    try:
        scn = make_scenario(gmap, start, goal, robot, start_speed=speed, name=f"{name}-x{k}-{i}")
    except ScenarioError:
        return "unfit"
    opt = footprint_optimum(scn)
    if not opt.found:
        return None
    scn = replace(scn, start_heading=start_heading(heading, scn, opt, seed, name, i))
    return Case(scn, name, "movingai", i, k, opt)


def shipped_cases(scenarios: Sequence[str | Path | Scenario]) -> list[Case]:
    """Scenarios (files or Scenario objects) as they are, suite ``"shipped"``, each its own
    group, with its optimum."""
    from fuzzygk.scenario import load_scenario

    out = []
    for s in scenarios:
        scn = s if isinstance(s, Scenario) else load_scenario(s)
        out.append(Case(scn, scn.name, "shipped", None, 1, footprint_optimum(scn)))
    return out


def ros_map_name(map_path: str | Path) -> str:
    """The name of a map_server map: its folder's (``data/ros-maps/NAME/map.yaml``) when
    the file is a generic ``map.yaml``, else its stem."""
    p = Path(map_path)
    return p.parent.name if p.stem == "map" and p.parent.name else p.stem


def away_heading(route: float, rng) -> float:
    """A heading drawn uniformly among those at least :data:`AWAY_FROM_ROUTE_DEG` off
    ``route`` (radians), in [-pi, pi)."""
    away = math.radians(AWAY_FROM_ROUTE_DEG)
    off = float(rng.uniform(away, 2.0 * math.pi - away))
    return (route + off + math.pi) % (2.0 * math.pi) - math.pi


def route_heading(optimum: Optimum) -> float:
    """The heading along the optimum's first segment (radians)."""
    (x0, y0), (x1, y1) = optimum.path[0], optimum.path[1]
    return math.atan2(x1 - x0, y1 - y0)


def ros_cases(
    map_path: str | Path,
    *,
    family: str,
    count: int,
    seed: int = 0,
    period: float = CONTROL_PERIOD,
    max_tries: int | None = None,
    gmap=None,
    name: str | None = None,
) -> Selection:
    """``count`` footprint-feasible cases of robot ``family`` on a map_server map (see the
    module notes).

    Parameters
    ----------
    map_path : path
        The map_server ``.yaml``; its resolution sizes the robot (:func:`family_robot`).
    family : str
        A key of :data:`ROBOT_FAMILIES`.
    count : int
        Cases wanted (fewer when ``max_tries`` draws find no more).
    seed : int
        Seeds the draws of the starts, the goals and the headings.
    period : float
        Seconds per control step.
    max_tries : int, optional
        Draws of a start and a goal at most (default ``50 * count + 100``).
    gmap : GridMap, optional
        The map already loaded from ``map_path``.
    name : str, optional
        The map's name in the cases and the seed (default :func:`ros_map_name`).

    Returns
    -------
    Selection
        Its ``scale`` is 1; ``unfit`` counts the draws :func:`make_scenario` refused,
        ``unreachable`` those with no footprint-aware path.
    """
    name = ros_map_name(map_path) if name is None else str(name)
    gmap = load_map(map_path) if gmap is None else gmap
    robot = family_robot(family, gmap.resolution, period)
    pre = _Prefilter(gmap, robot)
    ys, xs = np.nonzero(pre.clear >= robot.half_diagonal)
    tries = 50 * int(count) + 100 if max_tries is None else int(max_tries)
    rng = np.random.default_rng([int(seed), _crc(name), _crc(family)])
    apart = max(MIN_DISTANCE_M / gmap.resolution, 4.0 * robot.diagonal)
    cases, tried, unfit, unreachable = [], 0, 0, 0
    while len(cases) < count and tried < tries and xs.size:
        tried += 1
        i, j = rng.integers(xs.size, size=2)
        start, goal = (float(xs[i]), float(ys[i])), (float(xs[j]), float(ys[j]))
        if math.dist(start, goal) < apart or not pre.connected(start, goal):
            unreachable += 1
            continue
        try:
            scn = make_scenario(
                gmap, start, goal, robot, start_speed=0.0, name=f"{name}-{family}-{len(cases)}"
            )
        except ScenarioError:
            unfit += 1
            continue
        opt = footprint_optimum(scn)
        if not opt.found or len(opt.path) < 2:
            unreachable += 1
            continue
        scn = replace(scn, start_heading=away_heading(route_heading(opt), rng))
        cases.append(Case(scn, name, "ros", len(cases), 1, opt, family))
    return Selection(cases, 1, tried, unfit, unreachable)


# -- running ------------------------------------------------------------------------------------
#: Columns of :func:`run_cases`'s rows, in order.
ROW_COLUMNS = (
    "group",
    "family",
    "suite",
    "scenario",
    "entry",
    "scale",
    "start_x",
    "start_y",
    "goal_x",
    "goal_y",
    "planner",
    "start_heading_deg",
    "start_speed",
    "success",
    "reason",
    "kind",
    "fail_step",
    "seconds",
    "steps",
    "path_length",
    "end_gap",
    "optimum_length",
    "ratio",
    "detour",
    "loops",
    "longest_stop",
    "mean_abs_dturn_deg",
    "max_abs_dturn_deg",
    "turn_sign_change_share",
    "mean_abs_dspeed",
    "speed_sign_change_share",
    "violations",
    "first_violation",
    "limit",
    "rules",
    "explanation",
    "plot",
)


def run_case(case: Case, fis, planner: str = "fuzzygk", plot_dir: Path | None = None, fp=None):
    """(row, PlanResult): plan one case, measure, check and (on failure) explain it.

    ``fp`` is a :class:`fuzzygk.footprint.FootprintOnGrid` of the case's map for the
    checker (built when not given). With ``plot_dir`` a failed case's figure
    (:func:`fuzzygk.viewer.plotting.plan_figure`) is written there as ``<scenario>.png``.
    """
    from fuzzygk.planner import PlannerParams, plan

    from .checker import step_violations
    from .explain import explain_failure
    from .metrics import plan_measures

    if planner not in PLANNERS:
        raise InputError(f"planner {planner!r}: choose from {', '.join(PLANNERS)}", field="planner")
    scn = case.scenario
    params = PlannerParams(use_guide=planner == "fuzzygk")
    t0 = time.perf_counter()
    res = plan(scn, params=params, fuzzy=fis)
    seconds = time.perf_counter() - t0
    bad = step_violations(res, fp)
    row = dict.fromkeys(ROW_COLUMNS)
    row.update(
        group=case.group,
        family=case.family,
        suite=case.suite,
        start_x=float(scn.start[0]),
        start_y=float(scn.start[1]),
        goal_x=float(scn.goal[0]),
        goal_y=float(scn.goal[1]),
        scenario=scn.name,
        entry=case.entry,
        scale=case.scale,
        planner=planner,
        start_heading_deg=math.degrees(scn.start_heading),
        start_speed=float(scn.start_speed),
        success=bool(res.success),
        reason=res.reason,
        seconds=seconds,
        optimum_length=case.optimum.length if case.optimum.found else None,
        violations=len(bad),
        first_violation=str(bad[0]) if bad else "",
        kind="",
        fail_step=None,
        plot="",
    )
    row.update(plan_measures(res, row["optimum_length"]))
    if not res.success:
        why = explain_failure(res, fis)
        row.update(kind=why["kind"], fail_step=why["fail_step"], limit=why["limit"])
        row.update(rules=why["rules"], explanation=why["text"])
        if plot_dir is not None:
            row["plot"] = str(_plot(res, Path(plot_dir), why["text"]))
    return row, res


def _plot(res, folder: Path, explanation: str = "") -> Path:
    """:func:`fuzzygk.viewer.plotting.plan_figure` of a failed plan, its map zoomed onto the path
    and the guide points around the failure (:func:`failure_view`), the explanation
    below; written as ``folder/<scenario>.png``."""
    import textwrap

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from fuzzygk.viewer.plotting import plan_figure

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{res.scenario.name}.png"
    fig = plan_figure(res)
    try:
        ax = fig.axes[0]
        (x0, x1), (y0, y1) = failure_view(res)
        ax.set_xlim(x0, x1)
        ax.set_ylim((y1, y0) if ax.yaxis_inverted() else (y0, y1))
        if explanation:
            fig.text(
                0.01, 0.005, "\n".join(textwrap.wrap(explanation, 170)), fontsize=7, va="bottom"
            )
            fig.subplots_adjust(bottom=0.14)
        from fuzzygk.recorders.outputs import atomic

        with atomic(path, option="--failures") as tmp:
            fig.savefig(tmp, dpi=90, format="png")
    finally:
        plt.close(fig)
    return path


def failure_view(res, margin_lengths: float = 8.0) -> tuple[tuple[float, float], ...]:
    """((x0, x1), (y0, y1)): the box around a plan's steps and the guide points before
    and after the last one it headed for, grown by ``margin_lengths`` robot lengths (at
    least a tenth of the map), inside the map."""
    t = res.table
    pts = [np.column_stack([t.x, t.y])]
    if res.search is not None and res.search.guide.found:
        g = np.asarray(res.search.guide.points, dtype=np.float64)
        i = int(t.guide_index[-1])
        pts.append(g[max(i - 1, 0) : i + 2])
    p = np.concatenate(pts)
    h, w = res.scenario.map.grid.shape
    m = max(margin_lengths * res.scenario.robot.length, 0.1 * max(h, w))
    x0, x1 = max(p[:, 0].min() - m, -0.5), min(p[:, 0].max() + m, w - 0.5)
    y0, y1 = max(p[:, 1].min() - m, -0.5), min(p[:, 1].max() + m, h - 0.5)
    return (float(x0), float(x1)), (float(y0), float(y1))


def run_cases(
    cases: Sequence[Case],
    *,
    fuzzy=None,
    planner: str = "fuzzygk",
    plot_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
    warm_up: bool = True,
):
    """Plan every case once (:func:`run_case`).

    Parameters
    ----------
    cases : sequence of Case
    fuzzy : FuzzySystem, optional
        The rule base (default: the packaged one).
    planner : "fuzzygk" or "reactive"
    plot_dir : path, optional
        Where the figures of the failed cases go (none when not given).
    progress : callable(scenario name), optional
        Called after each case.
    warm_up : bool
        Plan the first case once, untimed, before the runs (numba's kernels load).

    Returns
    -------
    polars.DataFrame
        One row per case, columns :data:`ROW_COLUMNS`.
    """
    import polars as pl

    from fuzzygk.footprint import FootprintOnGrid
    from fuzzygk.fuzzy import FuzzySystem

    fis = fuzzy if fuzzy is not None else FuzzySystem.from_toml()
    if warm_up and cases:
        run_case(cases[0], fis, planner)
    # one per map and footprint: the grid check runs once
    footprints: dict[tuple, FootprintOnGrid] = {}
    rows = []
    for case in cases:
        scn = case.scenario
        key = (id(scn.map), scn.robot.length, scn.robot.width)
        fp = footprints.get(key)
        if fp is None:
            fp = FootprintOnGrid(scn.map.grid, scn.robot.length, scn.robot.width)
            footprints[key] = fp
        rows.append(run_case(case, fis, planner, plot_dir, fp)[0])
        if progress is not None:
            progress(scn.name)
    return pl.DataFrame(rows, schema=row_schema(), orient="row")


def row_schema() -> dict:
    """The polars dtypes of :data:`ROW_COLUMNS`."""
    import polars as pl

    ints = ("entry", "scale", "fail_step", "steps", "loops", "longest_stop", "violations")
    strings = (
        "group",
        "family",
        "suite",
        "scenario",
        "planner",
        "reason",
        "kind",
        "first_violation",
    )
    strings += ("limit", "rules", "explanation", "plot")
    out = {}
    for c in ROW_COLUMNS:
        if c in ints:
            out[c] = pl.Int64
        elif c in strings:
            out[c] = pl.String
        elif c in ("success", "detour"):
            out[c] = pl.Boolean
        else:
            out[c] = pl.Float64
    return out


def write_parquet_atomically(df, path: str | Path) -> Path:
    """Write ``df`` beside ``path`` and rename it into place (no half-written file)."""
    from fuzzygk.recorders.outputs import atomic

    path = Path(path)
    with atomic(path, option="--out") as tmp:
        df.write_parquet(tmp)
    return path
