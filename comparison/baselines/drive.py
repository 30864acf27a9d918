"""Every planner's path as the robot's steps (the paper's Table 1), and the exact checks of
those steps: the one yardstick of the comparison (paper sec. 5, Table 2).

The kinematic model is Fuzzy-GK's (:mod:`fuzzygk.motion`): a step turns the heading by
``turn``, then drives ``speed`` cells along the new heading. :func:`step_violations` holds
the one set of rules a step must keep (speed, acceleration, the turn limit at the new speed,
the model, the swept footprint), for every planner's steps: :func:`check_steps` counts its
findings for Table 2, ``fuzzygk.comparison.checker`` lists them for a fuzzy plan's step table.

Planners that return waypoints are driven by :func:`drive_path`: the robot follows the
polyline at the robot's speeds, every step ending on the polyline (its chord is the step),
as fast as the acceleration limit and the speed-dependent turn limit allow, slowing before
folds in time (a braking profile computed backwards along the path). It never re-plans or
leaves the polyline, so a fold too sharp for the turn limit at the lowest speed is taken as
it is and shows up as a turn over the limit, and a chord that cuts a corner too close shows
up as a swept-footprint collision: that is what "the path cannot be driven within the
limits" means here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzygk.angles import wrap, wrap_array
from fuzzygk.errors import InputError

#: Tolerance of the checks on the turn limit (radians), the speed and acceleration limits
#: (cells per step) and the step model (cells).
TURN_TOLERANCE = 1e-9
SPEED_TOLERANCE = 1e-9
MODEL_TOLERANCE = 1e-6
#: Speeds tried per step by :func:`drive_path`, evenly spaced over the reachable range.
DRIVE_SPEED_LEVELS = 9
#: Steps :func:`drive_path` takes again when no next step keeps the limits, and the speeds
#: it tries for each.
BACK_UP = 3
BACK_UP_LEVELS = 5
#: Arc-length spacing of :func:`drive_path`'s braking profile, cells.
PROFILE_SPACING = 0.5


@dataclass(frozen=True)
class Steps:
    """The robot's steps, one row per pose, row 0 the start (its heading and speed).

    Attributes
    ----------
    x, y, angle, speed : (K,) ndarray of float64, read-only
        Pose after each step: position, heading (paper convention, wrapped to [-pi, pi))
        and the step's speed (its length; row 0: the start speed).
    """

    x: np.ndarray
    y: np.ndarray
    angle: np.ndarray
    speed: np.ndarray

    def __post_init__(self):
        n = None
        for name in ("x", "y", "angle", "speed"):
            a = np.array(getattr(self, name), dtype=np.float64).reshape(-1)
            if n is not None and a.size != n:
                raise InputError(f"steps column {name} has {a.size} rows, not {n}", field=name)
            n = a.size
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @classmethod
    def from_array(cls, poses) -> Steps:
        """From a (K, 4) array of (x, y, heading, speed) rows."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 4)
        return cls(p[:, 0], p[:, 1], wrap_array(p[:, 2]), p[:, 3])

    def __len__(self) -> int:
        return int(self.x.size)

    @property
    def points(self) -> np.ndarray:
        """(K, 2) positions."""
        return np.column_stack([self.x, self.y])

    @property
    def turn(self) -> np.ndarray:
        """(K,) the turn of each step (0 in row 0)."""
        t = np.zeros(len(self))
        t[1:] = wrap_array(np.diff(self.angle))
        return t

    @property
    def price(self) -> np.ndarray:
        """(K,) Table 1's Price: the length driven so far (0 in row 0)."""
        p = np.zeros(len(self))
        p[1:] = np.cumsum(self.speed[1:])
        return p

    @property
    def length(self) -> float:
        return float(self.speed[1:].sum())

    def as_array(self) -> np.ndarray:
        """(K, 4) rows of (x, y, heading, speed)."""
        return np.column_stack([self.x, self.y, self.angle, self.speed])


#: The limits a step may break, in the order :func:`step_violations` checks them.
LIMITS = ("speed", "acceleration", "turn", "model", "footprint")


@dataclass(frozen=True)
class Violation:
    """One step outside one limit.

    Attributes
    ----------
    step : int
        The step's number (its row, or the number the caller gives the row).
    limit : str
        One of :data:`LIMITS`.
    value, bound : float
        What the step did and what the limit allows (for ``model``: the larger of the
        position and heading errors and their tolerance; for ``footprint``: 1 and 0).
    """

    step: int
    limit: str
    value: float
    bound: float

    def __str__(self) -> str:
        return f"step {self.step}: {self.limit} {self.value:.6g} > {self.bound:.6g}"


def step_violations(steps: Steps, robot, footprint, turn=None, numbers=None) -> list[Violation]:
    """Every step outside a limit: the one set of rules for every planner's steps.

    For each row ``k >= 1``, with ``v`` its speed and ``v0`` the speed before it:

    * ``speed``: ``0 <= v <= max_speed`` for a robot that turns in place (it may stop and
      turn on the spot, ``robot.turn_in_place``), ``0 < v <= max_speed`` for one that
      cannot (a car that stops cannot turn, so a stop would leave it stuck);
    * ``acceleration``: ``|v - v0| <= max_acceleration``;
    * ``turn``: ``|turn| <= robot.turn_limit(v)``, the limit at the new speed;
    * ``model``: heading ``+= turn``, then position ``+= v (sin, cos)(heading)``;
    * ``footprint``: the swept footprint (turn in place, then straight:
      :meth:`fuzzygk.footprint.FootprintOnGrid.step_collides`) is clear and on the map.

    Parameters
    ----------
    steps : Steps
    robot : fuzzygk.robot.Robot
    footprint : fuzzygk.footprint.FootprintOnGrid
        The robot's rectangle on the map.
    turn : (K,) array_like of float, optional
        Each step's turn, where the steps carry their own (a step table's column); the
        heading must then follow it. Default: the wrapped change of heading.
    numbers : (K,) array_like of int, optional
        The steps' numbers in the violations (default: the row).

    Returns
    -------
    list of Violation
        In step order, then :data:`LIMITS` order; empty when every step keeps every limit.
    """
    turn = steps.turn if turn is None else np.asarray(turn, dtype=np.float64)
    out = []
    for k in range(1, len(steps)):
        n = k if numbers is None else int(numbers[k])
        out += [Violation(n, *p) for p in _step_problems(robot, footprint, steps, turn, k)]
    return out


def _step_problems(robot, footprint, steps, turn, k) -> list[tuple[str, float, float]]:
    x, y, a, v = steps.x, steps.y, steps.angle, float(steps.speed[k])
    out = []
    low_ok = v >= 0.0 if robot.turn_in_place else v > 0.0
    if not (low_ok and v <= robot.max_speed + SPEED_TOLERANCE):
        out.append(("speed", v, robot.max_speed))
    dv = abs(v - float(steps.speed[k - 1]))
    if dv > robot.max_acceleration + SPEED_TOLERANCE:
        out.append(("acceleration", dv, robot.max_acceleration))
    limit = robot.turn_limit(v)
    if abs(float(turn[k])) > limit + TURN_TOLERANCE:
        out.append(("turn", abs(float(turn[k])), limit))
    heading = float(a[k - 1]) + float(turn[k])
    pos = math.hypot(
        float(x[k - 1]) + v * math.sin(heading) - float(x[k]),
        float(y[k - 1]) + v * math.cos(heading) - float(y[k]),
    )
    error = max(pos, abs(math.remainder(heading - float(a[k]), 2.0 * math.pi)))
    if error > MODEL_TOLERANCE:
        out.append(("model", error, MODEL_TOLERANCE))
    pose0 = (float(x[k - 1]), float(y[k - 1]), float(a[k - 1]))
    if footprint.step_collides(*pose0, float(x[k]), float(y[k]), float(a[k])):
        out.append(("footprint", 1.0, 0.0))
    return out


@dataclass(frozen=True)
class StepCheck:
    """How many steps break each limit, and the first break in words ("" when none)."""

    n_steps: int
    speed: int
    acceleration: int
    turn: int
    model: int
    footprint: int
    first: str

    @property
    def ok(self) -> bool:
        """Every step keeps every limit."""
        return not self.first


def check_steps(steps: Steps, robot, footprint) -> StepCheck:
    """The counts of :func:`step_violations`, for the comparison's rows.

    Parameters
    ----------
    steps, robot, footprint
        As for :func:`step_violations`.

    Returns
    -------
    StepCheck
        Per kind (speed, acceleration, turn, step model, swept footprint) the number of steps
        that break it; ``first`` names the first one (step number, what and by how much).
    """
    found = step_violations(steps, robot, footprint)
    counts = {kind: sum(v.limit == kind for v in found) for kind in LIMITS}
    first = _in_words(found[0], steps, robot) if found else ""
    return StepCheck(max(len(steps) - 1, 0), first=first, **counts)


def _in_words(v: Violation, steps: Steps, robot) -> str:
    k = v.step
    where = f"step {k} at ({steps.x[k]:.1f}, {steps.y[k]:.1f}): "
    if v.limit == "speed":
        low = "[0" if robot.turn_in_place else "(0"
        return where + f"speed {v.value:.3f} outside {low}, {v.bound:g}]"
    if v.limit == "acceleration":
        return where + f"speed change {v.value:.3f} > {v.bound:g}"
    if v.limit == "turn":
        return where + (
            f"turn {math.degrees(v.value):.1f} deg over the limit {math.degrees(v.bound):.1f} "
            f"deg at speed {steps.speed[k]:.2f}"
        )
    if v.limit == "model":
        return where + f"position off the step model by {v.value:.2g}"
    return where + "the swept footprint touches an obstacle"


def _polyline(path) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] == 0 or not np.isfinite(p).all():
        raise InputError(f"path must be a finite (K, 2) array, got shape {p.shape}", field="path")
    keep = np.concatenate([[True], np.hypot(*np.diff(p, axis=0).T) > 1e-12])
    p = p[keep]
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    return p, cum


def _at(p, cum, s):
    """(M, 2) points at arc lengths ``s`` along the polyline."""
    x = np.interp(s, cum, p[:, 0])
    y = np.interp(s, cum, p[:, 1])
    return np.column_stack([x, y])


def _speed_levels(robot, n: int = 16) -> np.ndarray:
    lo = min(robot.cruise_floor, robot.max_speed)
    return np.linspace(lo, robot.max_speed, n)


def braking_profile(p, cum, robot, start_heading: float) -> tuple[np.ndarray, np.ndarray]:
    """The fastest speed at each point of the path from which the robot can still take
    every later fold within the turn limit (or as slowly as it can).

    Parameters
    ----------
    p : (K, 2) ndarray
        The polyline; ``cum`` (K,) its arc lengths.
    robot : Robot
    start_heading : float

    Returns
    -------
    s, vmax : (M,) ndarray
        Arc lengths ``PROFILE_SPACING`` apart (end included) and the speed bound there. A
        point's own cap is the largest of 16 speeds at which the turn between the chords
        of that length before and after it is within the limit (the cruise floor when
        none is); the bound then lets the robot brake by ``max_acceleration`` per step
        into every later cap, and arrive at the end at the cruise floor.
    """
    total = float(cum[-1])
    n = max(int(math.ceil(total / PROFILE_SPACING)), 1) + 1
    s = np.linspace(0.0, total, n)
    levels = _speed_levels(robot)
    here = _at(p, cum, s)
    ok = np.zeros((levels.size, n), dtype=bool)
    for i, u in enumerate(levels):
        back = _at(p, cum, np.maximum(s - u, 0.0))
        ahead = _at(p, cum, np.minimum(s + u, total))
        h_in = np.arctan2(here[:, 0] - back[:, 0], here[:, 1] - back[:, 1])
        h_in[s < 1e-9] = start_heading
        h_out = np.arctan2(ahead[:, 0] - here[:, 0], ahead[:, 1] - here[:, 1])
        ok[i] = np.abs(wrap_array(h_out - h_in)) <= robot.turn_limit(float(u)) + TURN_TOLERANCE
    ok[:, -1] = False
    ok[0, -1] = True  # arrive at the cruise floor
    idx = np.where(ok.any(axis=0), levels.size - 1 - np.argmax(ok[::-1], axis=0), 0)
    cap = levels[idx]
    return s, _brake_backwards(s, cap, levels, robot)


def _brake_backwards(s, cap, levels, robot) -> np.ndarray:
    """The caps lowered so that braking by ``max_acceleration`` per step meets every later
    cap: a speed u is allowed at s when the next step's slowest speed u' = max(u - a, floor)
    is allowed where that step ends, s + u'."""
    a, floor = robot.max_acceleration, levels[0]
    vb = cap.copy()
    total = s[-1]
    for j in range(s.size - 2, -1, -1):
        for u in levels[::-1]:
            if u > cap[j] + 1e-12:
                continue
            nxt = max(u - a, floor)
            at = min(s[j] + nxt, total)
            if nxt <= _lookup(s, vb, at) + 1e-12:
                vb[j] = u
                break
        else:
            vb[j] = floor
    return vb


def _lookup(s, v, at) -> float:
    """The smaller profile value of the two grid points around arc length ``at``."""
    i = int(np.searchsorted(s, at, side="right")) - 1
    i = min(max(i, 0), s.size - 1)
    return float(min(v[i], v[min(i + 1, s.size - 1)]))


def _ahead(p, cum, seg: int, q, u: float):
    """The first point of the polyline after ``q`` (on segment ``seg``) at distance ``u``
    from q: (point, segment, arc length), or None when the rest stays within ``u``."""
    a = q
    for j in range(seg, p.shape[0] - 1):
        b = p[j + 1]
        if math.hypot(b[0] - q[0], b[1] - q[1]) >= u:
            dx, dy = b[0] - a[0], b[1] - a[1]
            fx, fy = a[0] - q[0], a[1] - q[1]
            aa = dx * dx + dy * dy
            bb = 2.0 * (fx * dx + fy * dy)
            cc = fx * fx + fy * fy - u * u
            t = (-bb + math.sqrt(max(bb * bb - 4.0 * aa * cc, 0.0))) / (2.0 * aa)
            t = min(max(t, 0.0), 1.0)
            pt = (a[0] + t * dx, a[1] + t * dy)
            s = cum[j] + math.hypot(pt[0] - p[j][0], pt[1] - p[j][1])
            return pt, j, s
        a = b
    return None


def drive_path(path, robot, start_heading: float, start_speed: float) -> Steps:
    """The robot's steps along a polyline, within the speed and acceleration limits and,
    where the path allows, the turn limit (see the module notes).

    Parameters
    ----------
    path : (K, 2) array_like
        Waypoints, start first (repeated points are dropped).
    robot : fuzzygk.robot.Robot
    start_heading, start_speed : float
        The start pose's heading and speed (row 0).

    Returns
    -------
    Steps
        Row 0 the start; each later row ends on the polyline one chord of its speed on.
        Each step's speed is the fastest of :data:`DRIVE_SPEED_LEVELS` in reach (acceleration
        limit, ``[cruise_floor, max_speed]``) whose turn is within the limit and which the
        braking profile allows. When none is, up to :data:`BACK_UP` steps before are taken
        again, trying :data:`BACK_UP_LEVELS` speeds each (a fold is often taken within the
        limit only by chords that split it evenly); failing that, the slowest step in
        reach is taken as it is. Driving stops
        when the end of the path is nearer (along it) than the slowest such step; the
        distance left to the end is the caller's to add.
    """
    p, cum = _polyline(path)
    start_heading = float(start_heading)
    rows = [(float(p[0, 0]), float(p[0, 1]), wrap(start_heading), float(start_speed), 0, 0.0)]
    if p.shape[0] < 2:
        return Steps.from_array([r[:4] for r in rows])
    drive = _Driver(p, cum, robot, *braking_profile(p, cum, robot, start_heading))
    floor = min(robot.cruise_floor, robot.max_speed)
    bound = int(2.0 * cum[-1] / min(floor, robot.max_acceleration)) + 100
    for _ in range(bound):
        nxt = drive.step(rows[-1])
        if nxt is None:
            break
        if not nxt[1]:
            rows = drive.back_up(rows)
            nxt = drive.step(rows[-1]) or nxt
        rows.append(nxt[0])
    return Steps.from_array([r[:4] for r in rows])


class _Driver:
    """One polyline, its braking profile and the robot: the steps :func:`drive_path`
    chooses. A row is (x, y, heading, speed, segment, arc length)."""

    def __init__(self, p, cum, robot, s_prof, v_prof):
        self.p, self.cum, self.robot = p, cum, robot
        self.s_prof, self.v_prof = s_prof, v_prof
        self.floor = min(robot.cruise_floor, robot.max_speed)

    def speeds(self, v: float) -> np.ndarray:
        """The speeds tried after a step at speed ``v``, fastest first."""
        r = self.robot
        hi = min(r.max_speed, v + r.max_acceleration)
        lo = min(max(self.floor, v - r.max_acceleration), hi)
        return np.linspace(hi, lo, DRIVE_SPEED_LEVELS)

    def step(self, row, speeds=None):
        """(next row, within the limits) or None when the path's end is within reach."""
        x, y, h, v, seg, s_q = row
        speeds = self.speeds(v) if speeds is None else speeds
        if self.cum[-1] - s_q < speeds[-1]:
            return None
        slowest = None
        for u in speeds:
            nxt = _ahead(self.p, self.cum, seg, (x, y), float(u))
            if nxt is None:
                continue
            (px, py), j, s = nxt
            h1 = math.atan2(px - x, py - y)
            new = (float(px), float(py), h1, float(u), j, s)
            turn_ok = abs(wrap(h1 - h)) <= self.robot.turn_limit(float(u)) + TURN_TOLERANCE
            if turn_ok and u <= _lookup(self.s_prof, self.v_prof, s) + 1e-9:
                return new, True
            slowest = (new, False)
        return slowest

    def ahead(self, row, depth: int):
        """``depth`` rows after ``row``, each step within the limits, or None: a
        depth-first search over :data:`BACK_UP_LEVELS` speeds per step, fastest first."""
        if depth == 0:
            return []
        r = self.robot
        hi = min(r.max_speed, row[3] + r.max_acceleration)
        lo = min(max(self.floor, row[3] - r.max_acceleration), hi)
        for u in np.linspace(hi, lo, BACK_UP_LEVELS):
            nxt = self.step(row, np.array([u]))
            if nxt is None:
                return [] if self.cum[-1] - row[5] < lo else None
            if nxt[1]:
                rest = self.ahead(nxt[0], depth - 1)
                if rest is not None:
                    return [nxt[0], *rest]
        return None

    def back_up(self, rows):
        """``rows`` with up to :data:`BACK_UP` last steps replaced so that one more step
        within the limits follows; ``rows`` unchanged when no such replacement exists."""
        for back in range(1, min(BACK_UP, len(rows) - 1) + 1):
            redo = self.ahead(rows[-1 - back], back + 1)
            if redo is not None and len(redo) == back + 1:
                return rows[:-back] + redo[:-1]
        return rows


@dataclass(frozen=True)
class StepsResult:
    """What a planner that plans the robot's own steps returns (Hybrid A*, OMPL's control
    planners): a :class:`fuzzygk.comparison.baselines.BaselineResult` with the steps.

    Attributes
    ----------
    planner : str
    success : bool
    reason : str
        ``"found"`` or why not.
    steps : Steps
        Row 0 the start pose; no rows on failure.
    seconds : float
        Wall time of the plan.
    expanded : int
        The planner's own count (Hybrid A*: nodes expanded).
    seed : int or None
    """

    planner: str
    success: bool
    reason: str
    steps: Steps
    seconds: float
    expanded: int = 0
    seed: int | None = None

    @property
    def path(self) -> np.ndarray:
        """(K, 2) the step positions."""
        return self.steps.points

    @property
    def length(self) -> float:
        return self.steps.length if self.success else math.nan
