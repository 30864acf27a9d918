"""Hybrid A* (Dolgov, Thrun, Montemerlo and Diebel, "Path planning for autonomous vehicles
in unknown semi-structured environments", IJRR 2010; nav2's Smac planner) for the robot of
Fuzzy-GK, in its own step model.

"Hybrid A* ... associates with each grid cell a continuous 3D state of the vehicle"; here
the state is (x, y, heading) and the speed of the last step, binned by cells of
``resolution``, ``heading_bins`` headings and the speed levels. Its motion primitives are
the robot's steps (:mod:`fuzzygk.motion`): the next speed is a speed level within
``max_acceleration`` of the current one, the turn ``share * robot.turn_limit(next speed)``
for each of ``turn_shares``, and a step is kept only when the robot's rectangle swept over
it (turn in place, then straight) is clear, the check Fuzzy-GK makes. Every step of a plan
therefore keeps the speed, acceleration and turn limits and the swept footprint.

Heuristic: the larger of

* the footprint-aware 2-D distance: 8-connected Dijkstra distances to the goal region over
  the cells where the robot's inscribed disc (radius ``min(length, width) / 2``, less half
  a cell diagonal for the snapping) fits, computed once per plan, scaled by
  1 / 1.0824 (the worst 8-connected overestimate) less 1.5 cells;
* a Dubins bound: any sequence of such steps, its corners rounded by circular fillets of
  radius ``rho`` (the largest that fits every step: ``rho = min over consecutive speed
  levels u0, u1 of min(u0, u1) / (2 tan(turn_limit(u1) / 2))``), is a curve of curvature
  at most 1 / rho no longer than the steps plus one fillet's tangent length ``t`` at the
  start; so the length to the goal region is at least
  :func:`~fuzzygk.comparison.baselines._dubins.dubins_disc_lower_bound` from the pose moved back by
  ``t`` minus ``t``.

The Dubins part is a proved lower bound; the 2-D part overestimates by up to 2.7 % (1.0275)
and, divided by that, is a lower bound up to the grid's discretisation (not proved). The
search is weighted A* (``heuristic_weight``, default 1.1).

Analytic expansion: every ``shot_every`` expansions, from a node whose 2-D distance is
about the straight one, the discrete CS Dubins path into the goal region (turn at the limit
until the goal is ahead, then straight, speeding up where the limit allows) is tried and,
when all its steps are clear, ends the search. A plan ends
on entering the goal region (radius ``robot.goal_region_radius``), as Fuzzy-GK's does, or
fails after ``max_expansions`` expansions.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from fuzzygk.checks import (
    check_count,
    check_grid,
    check_number,
    check_point,
    check_positive,
    nearest_cell,
)
from fuzzygk.clearance import HALF_CELL_DIAGONAL, center_distance_map
from fuzzygk.docstrings import shared_parameters
from fuzzygk.errors import InputError
from fuzzygk.footprint import SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION, footprint_collides

from . import _field_kernels as _f
from . import _hybrid_kernels as _k
from .drive import Steps, StepsResult

PLANNER = "hybrid-astar"


@dataclass(frozen=True)
class HybridParams:
    """Settings of :func:`hybrid_astar`.

    Attributes
    ----------
    resolution : float, optional
        Bin size in cells (default: the cruise floor speed, at least 0.5; half of it used
        up the budget on two of the Berlin_1_256 x2 scenarios).
    heading_bins : int
        Heading bins over the full turn (72: 5 degrees).
    turn_shares : tuple of float
        The turns of the primitives as shares of the turn limit, each in [-1, 1].
    speed_levels : int, optional
        Speeds from the cruise floor to ``max_speed``, evenly spaced (default: the fewest
        whose spacing is at most ``max_acceleration``).
    step_cost : float
        Added to each step's length in the cost (prefers fewer, faster steps).
    heuristic_weight : float
        The heuristic is multiplied by this (weighted A*; 1: plain A*, which on the shipped
        maps uses up a budget of 100,000 expansions where 1.1 needs 50-200).
    max_expansions : int
        The node budget.
    shot_every : int
        Expansions between analytic shots (0: none).
    admissible : bool
        Divide the 2-D field by its worst overestimate (a lower bound, slower) and test
        for the goal when a node is expanded rather than generated: then, without shots
        and with bins so fine that no two states share one, the search returns the
        cheapest sequence of primitives (the tests check it against an exhaustive search).
    """

    resolution: float | None = None
    heading_bins: int = 72
    turn_shares: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    speed_levels: int | None = None
    step_cost: float = 0.05
    heuristic_weight: float = 1.1
    max_expansions: int = 100_000
    shot_every: int = 10
    admissible: bool = False

    def __post_init__(self):
        if self.resolution is not None:
            check_positive(self.resolution, "resolution")
        check_count(self.heading_bins, "heading_bins")
        shares = tuple(float(check_number(s, "turn_shares")) for s in self.turn_shares)
        if not shares or any(abs(s) > 1.0 for s in shares):
            raise InputError(f"turn_shares {shares} must be in [-1, 1]", field="turn_shares")
        object.__setattr__(self, "turn_shares", shares)
        if self.speed_levels is not None:
            check_count(self.speed_levels, "speed_levels")
        check_positive(self.step_cost, "step_cost", allow_zero=True)
        check_positive(self.heuristic_weight, "heuristic_weight", allow_zero=True)
        check_count(self.max_expansions, "max_expansions")
        check_count(self.shot_every, "shot_every", minimum=0)


def speed_levels(robot, params: HybridParams) -> np.ndarray:
    """(L,) the speed levels: ``cruise_floor .. max_speed`` evenly spaced."""
    lo, hi = min(robot.cruise_floor, robot.max_speed), robot.max_speed
    n = params.speed_levels
    if n is None:
        n = int(math.ceil((hi - lo) / robot.max_acceleration - 1e-9)) + 1
    return np.linspace(lo, hi, n) if n > 1 and hi > lo else np.array([hi], dtype=np.float64)


def dubins_radius(robot, levels, shares) -> tuple[float, float]:
    """(rho, t): the fillet radius that fits every pair of consecutive steps and the
    tangent length of the largest turn (see the module notes)."""
    top = max(abs(s) for s in shares)
    lims = [top * robot.turn_limit(float(u)) for u in levels]
    rho = math.inf
    for j, u1 in enumerate(levels):
        if lims[j] <= 0:
            continue
        for u0 in levels:
            if abs(u0 - u1) <= robot.max_acceleration + 1e-9:
                rho = min(rho, min(u0, u1) / (2.0 * math.tan(0.5 * lims[j])))
    if not math.isfinite(rho):  # no turning at all: a huge radius, no shift
        return 1e9, 0.0
    return rho, rho * math.tan(0.5 * max(lims))


def search_config(grid_shape, robot, goal, params: HybridParams, levels) -> _k.SearchConfig:
    """The kernel's scalars for one plan."""
    rho, shift = dubins_radius(robot, levels, params.turn_shares)
    res = params.resolution or max(0.5, robot.cruise_floor)
    return _k.SearchConfig(
        float(robot.length), float(robot.width), float(robot.half_diagonal),
        SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION,
        float(goal[0]), float(goal[1]), float(robot.goal_region_radius),
        float(robot.max_speed), float(robot.max_acceleration), float(robot.max_rotation),
        float(robot.turn_at_max_speed), float(levels[0]),
        float(res), int(params.heading_bins), float(params.step_cost),
        float(params.heuristic_weight), float(rho), float(shift),
        int(params.max_expansions), int(params.shot_every), bool(params.admissible),
    )  # fmt: skip


def goal_field_state(grid, robot, goal, start, centre_distance=None):
    """The lazy 2-D field of the heuristic (see the module notes and
    :func:`~fuzzygk.comparison.baselines._field_kernels.field_start`): distances to the goal region
    over the cells where the robot's inscribed disc may stand, settled from the goal toward
    the start cell as the search asks for them.

    A cell is usable when the upper bound ``centre_distance - 0.5`` of its centre's distance
    to the obstacle squares reaches half the robot's smaller side less half a cell diagonal:
    every position the rectangle can take then has a usable nearest cell.
    ``centre_distance``: :func:`fuzzygk.clearance.center_distance_map` of the grid.
    """
    if centre_distance is None:
        centre_distance = center_distance_map(grid)
    relax = 0.5 * min(robot.length, robot.width) - HALF_CELL_DIAGONAL
    usable = (centre_distance - 0.5 >= relax).astype(np.uint8)
    ys, xs = np.mgrid[0 : grid.shape[0], 0 : grid.shape[1]]
    near = np.hypot(xs - goal[0], ys - goal[1]) <= robot.goal_region_radius + math.sqrt(0.5)
    c, r = nearest_cell(start[0], start[1], grid.shape)
    return _f.field_start(usable, near.astype(np.uint8), int(c), int(r))


def goal_field(grid, robot, goal) -> np.ndarray:
    """(H, W) the whole 2-D field of :func:`goal_field_state`: inf where the robot's
    inscribed disc cannot reach the goal region."""
    return _f.field_all(goal_field_state(grid, robot, goal, goal))


@shared_parameters("grid", "start, goal")
def hybrid_astar(
    grid,
    start,
    goal,
    robot,
    start_heading: float = 0.0,
    start_speed: float | None = None,
    params: HybridParams | None = None,
) -> StepsResult:
    """Plan the robot's steps from a start pose into the goal region with Hybrid A*.

    Parameters
    ----------
    robot : fuzzygk.robot.Robot
    start_heading : float
        Radians, the paper's convention.
    start_speed : float, optional
        Default: the cruise floor.
    params : HybridParams, optional

    Returns
    -------
    StepsResult
        ``steps`` (K, 4) from the start pose; ``expanded`` the nodes expanded; a failure
        says why (start pose collides, goal region unreachable, budget used up, no path).
    """
    t0 = time.perf_counter()
    grid = check_grid(grid)
    sx, sy = check_point(start, "start", grid.shape)
    gx, gy = check_point(goal, "goal", grid.shape)
    a0 = check_number(start_heading, "start_heading")
    v0 = robot.cruise_floor if start_speed is None else check_positive(start_speed, "start_speed")
    params = params or HybridParams()
    start_row = Steps.from_array([[sx, sy, a0, v0]])
    if footprint_collides(grid, sx, sy, a0, robot.length, robot.width):
        return _failure(f"start pose ({sx:g}, {sy:g}) collides", start_row, t0)
    levels = speed_levels(robot, params)
    cfg = search_config(grid.shape, robot, (gx, gy), params, levels)
    centre = center_distance_map(grid)
    clear = np.maximum(centre - HALF_CELL_DIAGONAL, 0.0)  # fuzzygk.clearance.clearance_map
    field = goal_field_state(grid, robot, (gx, gy), (sx, sy), centre)
    c, r = nearest_cell(sx, sy, grid.shape)
    if not math.isfinite(_f.field_value(field, int(c), int(r))):
        why = "goal region unreachable: no way there for the robot's inscribed disc"
        return _failure(why, start_row, t0)
    lims = np.array([robot.turn_limit(float(u)) for u in levels])
    shares = np.array(params.turn_shares)
    status, rows, expanded, _nodes, _shots = _k.search(
        grid, clear, field, levels, lims, shares, cfg, sx, sy, a0, v0
    )
    if status == _k.FOUND:
        rows[0, 3] = v0
        return StepsResult(PLANNER, True, "found", Steps.from_array(rows), _since(t0), expanded)
    if status == _k.BUDGET:
        why = f"node budget of {params.max_expansions} expansions used up"
    else:
        why = f"no path: every reachable bin expanded ({expanded} nodes)"
    return _failure(why, start_row, t0, expanded)


def _since(t0: float) -> float:
    return time.perf_counter() - t0


def _failure(reason: str, start_row: Steps, t0: float, expanded: int = 0) -> StepsResult:
    return StepsResult(PLANNER, False, reason, start_row, _since(t0), expanded)
