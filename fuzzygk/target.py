"""The temporary target: where the fuzzy controller steers at each step (paper section 4).

"Except for the last segment toward the endpoint, the mobile robot will call the next two
guide coordinates in the sequence to guide it together. As the current position approaches
the next guidance coordinate, the temporary target point will gradually shift to the second
guidance coordinate to make the path smoother." In a narrow, large-angle turn "this
section of the path will be guided by the next guide coordinates to make a fixed temporary
target point". "When no obstacle is detected between the current position and the
endpoint, the target point of the robot will be locked at the endpoint."

:class:`GuideFollower` makes the shift continuous: the temporary target lies on the guide
polyline Goal[], a look-ahead distance past the robot's nearest point on it (mode
``blend``). As the robot nears a guide point the target slides round it onto the next
segment, toward the guide point after it, as the paper describes; the robot is drawn back
onto the guide's corridor, whose edges the search checked clear. At a narrow, large-angle
guide point the target is held on it (mode ``fixed``) until the robot is there; once the
goal is in line of sight the target locks on it (mode ``goal``). The follower also gives
the speed at which the robot can still slow for the coming corners
(:meth:`GuideFollower.speed_cap`).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import NamedTuple

import numpy as np

from . import angles
from .checks import nearest_cell
from .search_space import LineOfSight

__all__ = ["GuideFollower", "Target"]

# plain Python forms of the angle functions (the same code, py_func): called from Python,
# they need neither a numba dispatch nor the load of their compiled code
_bearing = getattr(angles.bearing, "py_func", angles.bearing)
_difference = getattr(angles.difference, "py_func", angles.difference)


class Target(NamedTuple):
    """The temporary target of one step."""

    x: float
    y: float
    #: "blend", "fixed", "goal" or "reactive" (:data:`fuzzygk.planner.MODES`).
    mode: str
    #: What changed on the way (a guide point reached, the goal locked), for the recorder.
    events: list[str]


class GuideFollower:
    """Chooses the temporary target on the guide sequence Goal[] (paper sec. 4).

    Parameters
    ----------
    guide : (K, 2) float64
        The guide sequence, start first, goal last (K >= 2).
    clearance : (H, W) float64
        The clearance map; with ``grid`` the line-of-sight test is exact
        (:class:`fuzzygk.search_space.LineOfSight`).
    grid : (H, W) uint8
    robot : Robot
    params : ResolvedParams
        ``lookahead``, ``lookahead_steps``, ``switch_radius``, ``fixed_corner_deg``,
        ``narrow_clearance``, ``use_guide``.
    checked : bool
        True: ``clearance`` and ``grid`` are the planner's, checked where the plan entered
        (:class:`fuzzygk.search_space.LineOfSight` takes them as they are).
    lock_from : int
        The target locks on the goal in sight only once the next guide point's index is
        at least this (default 1: at once); the planner sets the goal's own index when the
        guide ends with an approach point to pass first (a goal heading for a robot that
        cannot turn in place).

    Attributes
    ----------
    i : int
        Index of the next guide point.
    fixed : list of bool
        Per guide point: a narrow, large-angle turn, where the target is held.
    """

    def __init__(
        self, guide: np.ndarray, clearance, grid, robot, params, *, checked=False, lock_from=1
    ):
        # Python floats: read a few times per step, cheaper than numpy scalars
        self.g = [(x, y) for x, y in guide.tolist()]
        self.n = len(guide)
        self.i = 1
        self.clearance = clearance
        self.grid = grid
        self.robot = robot
        self.sight = LineOfSight(clearance, grid, 0.5 * robot.width, checked=checked)
        self.ray = LineOfSight(clearance, grid, 0.0, checked=checked)  # seeing: a thin line
        self._sight = ((math.nan, math.nan, -1), False)  # the last thin-line answer
        self.p = params
        self.use_guide = params.use_guide
        self.locked = False
        # the target locks on the goal only once the next guide point is this one or a
        # later one (an approach point before the goal must be passed first)
        self.lock_from = int(lock_from)
        seg = np.hypot(*np.diff(guide, axis=0).T) if self.n > 1 else np.zeros(0)
        self.seg = seg.tolist()
        self.cum = np.concatenate([[0.0], np.cumsum(seg)]).tolist()  # arc length at point i
        self.total = self.cum[-1]
        self.s = 0.0  # arc length of the robot's nearest point, never decreasing
        self.off = 0.0  # the robot's distance from the guide
        turns = _corner_turns(guide, _corner_reach(params))
        self.fixed = _narrow_corners(guide, clearance, params, turns).tolist()
        self.hold: int | None = None  # the fixed guide point the target is held on
        self.heading = 0.0  # the robot's, at the last target()
        self.released = 0  # the last fixed guide point let go of
        self.corner_speed = _corner_speeds(guide, self.fixed, robot, turns)
        # speed_cap's braking reach and deceleration, the robot's own
        self._reach = robot.max_speed**2 / (2.0 * robot.max_acceleration) + robot.max_speed
        self._acc = robot.max_acceleration

    def remaining(self, x, y) -> float:
        """Distance to the goal along the guide, from the robot's nearest point, plus the
        robot's distance from the guide (the progress measure of the stall detector; the
        goal's straight distance once the target is locked on it)."""
        if self.locked or not self.use_guide:
            gx, gy = self.g[-1]
            return math.hypot(gx - x, gy - y)
        return self.total - self.s + self.off

    def target(self, x, y, speed: float = 0.0, heading: float = 0.0) -> Target:
        """The temporary target for the robot at (x, y) moving at ``speed`` with
        ``heading``."""
        events: list[str] = []
        self.heading = heading
        goal = self.g[-1]
        if not self.use_guide:
            return Target(goal[0], goal[1], "reactive", events)
        if not self.locked and self.i >= self.lock_from and self.in_sight(x, y, goal):
            self.locked = True
            self.i = self.n - 1
            events.append("goal in line of sight: target locked on the goal")
        if self.locked:
            return Target(goal[0], goal[1], "goal", events)
        self._project(x, y, events)
        ahead = self.s + max(self.p.lookahead, self.p.lookahead_steps * speed)
        j = self._held_corner(x, y, speed, ahead)
        if j is not None:
            gx, gy = self.g[j]
            return Target(gx, gy, "fixed", events)
        tx, ty = self.point_at(ahead)
        return Target(tx, ty, "blend", events)

    def lost(self, x, y) -> bool:
        """True when the robot cannot see the next guide point (a straight line to it
        crosses an obstacle): it has left the guide's corridor (the re-plan's trigger)."""
        if self.locked or not self.use_guide:
            return False
        return not self._sees(x, y, self.i)

    def _sees(self, x, y, j) -> bool:
        """A thin line from (x, y) to guide point ``j`` is clear; the last answer is kept,
        since :meth:`lost` and :meth:`sees_guide` ask the same once a step."""
        if self._sight[0] != (x, y, j):
            self._sight = ((x, y, j), self.ray.clear(x, y, self.g[j][0], self.g[j][1]))
        return self._sight[1]

    def sees_guide(self, x, y, ahead: int = 5) -> bool:
        """True when the robot at (x, y) sees (a thin line) the next guide point or one of
        the ``ahead`` after it, or the target is locked on the goal: it is in the guide's
        corridor, or round a corner of it that :meth:`rejoin` skips. The planner prefers
        steps that keep this true (:func:`fuzzygk.motion.choose_step`)."""
        if self.locked or not self.use_guide:
            return True
        return self._sees(x, y, self.i) or self._first_seen_after(x, y, ahead) is not None

    def _first_seen_after(self, x, y, ahead: int) -> int | None:
        """The first of the ``ahead`` guide points after the next one that a thin line
        from (x, y) reaches, or None."""
        for j in range(self.i + 1, min(self.i + 1 + ahead, self.n)):
            if self.ray.clear(x, y, self.g[j][0], self.g[j][1]):
                return j
        return None

    def rejoin(self, x, y, ahead: int = 5) -> bool:
        """Skip to the first of the next ``ahead`` guide points after the next one that the
        robot at (x, y) can see (it passed the next one out of sight, e.g. round a
        corner); True when there is one. The cheap remedy tried before a re-plan."""
        j = self._first_seen_after(x, y, ahead)
        if j is None:
            return False
        self.i = j
        self.s = max(self.s, self.cum[j - 1])
        return True

    def in_sight(self, x, y, point) -> bool:
        """Line of sight for the robot's width from (x, y) to ``point``."""
        return self.sight.clear(x, y, point[0], point[1])

    def point_at(self, s: float) -> tuple[float, float]:
        """The point of the guide polyline at arc length ``s`` (clipped to its ends)."""
        s = min(max(s, 0.0), self.total)
        # bisect_right on the list: np.searchsorted(side="right") without the list's
        # conversion to an array
        k = min(max(bisect_right(self.cum, s) - 1, 0), self.n - 2)
        t = 0.0 if self.seg[k] == 0.0 else (s - self.cum[k]) / self.seg[k]
        (ax, ay), (bx, by) = self.g[k], self.g[k + 1]
        return ax + t * (bx - ax), ay + t * (by - ay)

    def speed_cap(self, x, y) -> float:
        """The highest speed from which the robot can still slow to each coming guide
        corner's speed ``v_c`` (:func:`_corner_speeds`), stepping: a step at ``v`` then
        braking by ``a`` a step covers ``v + (v^2 - v_c^2) / (2 a)``, so ``v = sqrt(a^2 +
        2 a d + v_c^2) - a`` for the guide distance ``d`` to the corner (the straight one
        for a corner where it stops); the least over the corners within braking reach."""
        if self.locked or not self.use_guide:
            return math.inf
        reach = self._reach
        acc = self._acc
        cap = math.inf
        first = self.i if self.hold is None else min(self.i, self.hold)
        for j in range(first, self.n - 1):
            d = self.cum[j] - self.s
            if d > reach:
                break
            vc = self.corner_speed[j]
            if vc <= 0.0:
                if j <= self.released:
                    continue  # let go of: the robot stopped there
                if j == self.hold:  # held: stop at it (its marker has room to turn)
                    d = math.hypot(self.g[j][0] - x, self.g[j][1] - y)
                    if d <= self.p.switch_radius and self._behind(x, y, j):
                        d = 0.0  # passing it: stop here rather than circle back
            cap = min(cap, math.sqrt(acc * acc + 2.0 * acc * max(d, 0.0) + vc * vc) - acc)
        return cap

    def settling(self, x, y) -> bool:
        """True when the robot (one that turns in place) is within the switch radius of
        the held corner: it brakes to a stop straight ahead rather than steering onto the
        point, which at a crawl curls round it and back across its own path; the turn on
        the spot that follows points it onto the next leg."""
        if self.hold is None or self.locked or not self.robot.turn_in_place:
            return False
        gx, gy = self.g[self.hold]
        return math.hypot(gx - x, gy - y) <= self.p.switch_radius

    def _behind(self, x, y, j) -> bool:
        """True when guide point ``j`` lies more than 90 degrees off the robot's heading
        (the robot is passing it)."""
        return abs(_difference(_bearing(x, y, *self.g[j]), self.heading)) > 0.5 * math.pi

    def _project(self, x, y, events: list[str]) -> None:
        """Move the robot's nearest guide point forward (over at most the next three
        segments) and note the guide points passed."""
        i = self.i
        best, bk, bs = math.inf, i - 1, self.s
        g, hypot = self.g, math.hypot
        for k in range(i - 1, min(i + 2, self.n - 1)):
            (ax, ay), (bx, by) = g[k], g[k + 1]
            dx, dy = bx - ax, by - ay
            l2 = dx * dx + dy * dy
            if l2 == 0.0:
                t = 0.0
            else:  # min(max(u, 0.0), 1.0), written out
                t = ((x - ax) * dx + (y - ay) * dy) / l2
                t = 0.0 if 0.0 > t else t
                t = 1.0 if 1.0 < t else t
            d = hypot(ax + t * dx - x, ay + t * dy - y)
            if d < best - 1e-9:
                best, bk, bs = d, k, self.cum[k] + t * self.seg[k]
        for k in range(self.i, bk + 1):
            events.append(f"guide point {k} reached; next is {k + 1}")
        self.i = max(self.i, bk + 1)
        self.s = max(self.s, bs)
        self.off = best

    def _held_corner(self, x, y, speed, ahead) -> int | None:
        """The narrow, large-angle guide point the target is held on (mode "fixed").

        A fixed guide point between the robot and the look-ahead point is held until the
        robot is there: for a robot that turns in place, at rest within the switch radius
        (it stops there, the corner speed is 0, and turns on the spot onto the next leg);
        for a car-like robot, within the switch radius. A released point is not held
        again.
        """
        rb = self.robot
        if self.hold is None:
            for j in range(self.i, self.n - 1):
                if self.cum[j] > ahead:
                    return None
                if self.fixed[j] and j > self.released:
                    self.hold = j
                    break
            else:
                return None
        j = self.hold
        gx, gy = self.g[j]
        near = math.hypot(gx - x, gy - y) <= self.p.switch_radius
        if near and (speed <= 0.0 or not rb.turn_in_place):
            self.hold, self.released = None, j
            self.i = max(self.i, j + 1)
            self.s = max(self.s, self.cum[j])
            return None
        return j


def _narrow_corners(guide: np.ndarray, clearance, params, turns) -> np.ndarray:
    """(K,) bool: guide points where the sequence turns by more than
    ``fixed_corner_deg`` (``turns``: :func:`_corner_turns` over :func:`_corner_reach`)
    and the clearance (at the point's cell) is under ``narrow_clearance``: narrow,
    large-angle turns, where the target is held."""
    n = len(guide)
    fixed = np.zeros(n, bool)
    lim = math.radians(params.fixed_corner_deg)
    for i in range(1, n - 1):
        cx, cy = nearest_cell(guide[i][0], guide[i][1], clearance.shape)
        fixed[i] = abs(turns[i]) > lim and clearance[cy, cx] < params.narrow_clearance
    return fixed


def _corner_reach(params) -> float:
    """How close guide points are to count as one corner: ``max(switch_radius,
    lookahead)``, the least reach of the temporary target past the robot (so the
    controller steers round them as one) or of the robot's arrival at a point."""
    return max(params.switch_radius, params.lookahead)


def _corner_turns(guide, radius: float) -> list[float]:
    """Per guide point, the turn the robot makes there, radians: :func:`_corner_angle`,
    except that a run of guide points less than ``radius`` apart (:func:`_corner_reach`)
    is one corner, whose whole turn, from the leg into its first point to the leg out of
    its last, counts at its first point (the others keep their own). A sharp turn split
    over two close points (as the markers or the string-pull of the guide,
    :func:`fuzzygk.guide.pull_guide`, may leave it) is still a sharp corner, and the robot
    slows for all of it. Start and goal: 0."""
    n = len(guide)
    turns = [0.0] * n
    for i in range(1, n - 1):
        turns[i] = _corner_angle(guide, i)
    i = 1
    while i < n - 1:
        k = i
        while k + 1 < n - 1 and math.dist(guide[k], guide[k + 1]) < radius:
            k += 1
        if k > i:
            turns[i] = _difference(
                _bearing(*guide[k], *guide[k + 1]), _bearing(*guide[i - 1], *guide[i])
            )
        i = k + 1
    return turns


def _corner_angle(guide, i) -> float:
    """The guide's turn at point ``i``, radians in [-pi, pi)."""
    a0 = _bearing(*guide[i - 1], *guide[i])
    a1 = _bearing(*guide[i], *guide[i + 1])
    return _difference(a1, a0)


def _corner_speeds(guide: np.ndarray, fixed, robot, turns=None) -> list[float]:
    """Per guide point, the speed to pass it at: 0 at a narrow, large-angle point where a
    robot that turns in place stops to turn; else ``max_speed cos^2(theta / 2)`` for a
    turn of ``theta`` (``turns``, default :func:`_corner_angle`), at least the cruise floor
    (full speed straight on, the cruise floor for a right angle or more at ``max_speed`` =
    2 floors); the goal and the start: inf."""
    speeds = [math.inf] * len(guide)
    for i in range(1, len(guide) - 1):
        if fixed[i] and robot.turn_in_place:
            speeds[i] = 0.0
            continue
        c = math.cos(0.5 * (_corner_angle(guide, i) if turns is None else turns[i]))
        speeds[i] = max(robot.cruise_floor, robot.max_speed * c * c)
    return speeds
