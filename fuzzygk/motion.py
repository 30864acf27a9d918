"""One step of the robot: the speed law, the step choice and the governor (paper section 4).

"From the turn angle obtained in the previous step, the speed maintained in the next step
can be calculated. The speed is calculated from the current speed, the size of the turn
angle, and the distance to the left and right front obstacles after traveling forward at
the current speed together."

The kinematic model (Table 1): the heading turns by ``turn``, then the robot drives
``speed`` cells along the new heading. A step is taken only when the robot's footprint,
swept from the old pose to the new (turn in place, then straight), stays on the map and
clear of obstacles (:meth:`fuzzygk.footprint.FootprintOnGrid.step_collides`).

**A way to stop stays clear.** A robot that can turn in place
(:attr:`~fuzzygk.robot.Robot.turn_in_place`) takes a step only when, after it, braking at
full deceleration (holding the turn, straightening, or turning at the limit) is clear all
the way to a stop where the robot can get going again (:class:`StopCheck`): so it is never
boxed in by a wall it saw too late, and it never parks nose-first in a corner it cannot
turn in. A car-like robot keeps the one-step look-ahead of :func:`viable` instead. When the
fuzzy step fails its check, the :func:`governor` picks the nearest step that passes.

**Turning on the spot.** A robot at rest (speed 0) whose heading deviates from the
temporary target by more than it could correct while driving off at the cruise floor
turns on the spot toward it first (:func:`spot_turn`), at most ``spot_turn`` radians a
step, slowing as it comes round.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import _motion_kernels as _mk
from . import angles
from .footprint import SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION

# angles.wrap as plain Python (the same code, py_func): a few calls a step, no dispatch
_wrap = getattr(angles.wrap, "py_func", angles.wrap)

__all__ = [
    "SpeedLaw",
    "StepChoice",
    "StepOptions",
    "StopCheck",
    "choose_step",
    "governor",
    "speed_law",
    "spot_turn",
    "step_clear",
    "viable",
    "Escape",
    "align_step",
]

#: Turns (as shares of the limit) tried by the one-step look-ahead of :func:`viable`.
LOOKAHEAD_SHARES = (0.0, 0.5, -0.5, 1.0, -1.0, 0.25, -0.25, 0.75, -0.75)
#: Weight of the diagonal ranges LFE, RFE in the speed law's free distance (see
#: :func:`speed_law`).
DIAGONAL_WEIGHT = math.sqrt(2.0)


class SpeedLaw(NamedTuple):
    """The speed law's answer for one step."""

    #: The next speed, within the acceleration limit and [floor, max_speed].
    speed: float
    #: The least ceiling, before the acceleration limit.
    target: float
    #: Which term set ``speed``: "turn", "braking", "goal", "corner", "max_speed" (a
    #: ceiling), "acceleration" or "deceleration" (the limit from the current speed),
    #: "cruise_floor", "stop" (braking to a stop).
    bound: str


def speed_law(robot, v, turn_prop, front, goal_dist, cap=math.inf) -> SpeedLaw:
    """The next speed, from the current speed, the size of the turn and the free distance
    ahead (paper sec. 4).

    Ceilings, then the acceleration limit:

    * turn: the speed at which ``|turn_prop|`` is still within the turn limit
      (inverting :meth:`Robot.turn_limit`), at least the cruise floor: large turns
      happen only at reduced speed;
    * brake: ``sqrt(2 a (d - 1))`` for the free distance ``d`` ahead, the speed from which
      the robot can still stop one cell short of it;
    * goal: ``sqrt(v_floor^2 + 2 a d_goal)`` with ``d_goal`` the distance to the goal
      region's edge, so it arrives there at the cruise floor speed;
    * corner: ``cap``, the guide's coming corners (:meth:`GuideFollower.speed_cap`).

    The result is clipped to ``v +- max_acceleration`` and to ``[cruise_floor,
    max_speed]``; a robot that turns in place may go below the floor, down to a stop,
    when the brake or corner ceiling is below the floor.

    Parameters
    ----------
    front : float
        ``min(F, w LFE, w RFE)`` with ``w`` = :data:`DIAGONAL_WEIGHT`: the diagonals one
        step ahead (as the paper's law asks) weigh less than the range straight ahead,
        since an obstacle 45 degrees off the heading is in the swept path only if the robot
        turns toward it (the stop check keeps every step safe; this law is about pace).
    """
    return _speed_law(_limits(robot), v, turn_prop, front, goal_dist, cap)


def _speed_law(c: _Limits, v, turn_prop, front, goal_dist, cap) -> SpeedLaw:
    """:func:`speed_law` with the robot's numbers read once (:func:`_limits`); ``b if b >
    a else a`` is ``max(a, b)`` and ``b if b < a else a`` is ``min(a, b)``, NaN and all,
    without the builtins' calls."""
    a = c.max_acceleration
    floor = c.cruise_floor
    k = c.k
    top = c.max_speed
    share = abs(turn_prop) / c.max_rotation
    v_turn = top * (1.0 - share) / k if k > 0 else top
    d = front - 1.0
    brake = math.sqrt(2.0 * a * (0.0 if 0.0 > d else d))
    g = 0.0 if 0.0 > goal_dist else goal_dist
    ceilings = (
        (top, "max_speed"),
        (floor if floor > v_turn else v_turn, "turn"),
        (brake, "braking"),
        (math.sqrt(floor * floor + 2.0 * a * g), "goal"),
        (cap, "corner"),
    )
    v_target, bound = min(ceilings)
    low = floor
    if c.turn_in_place and (cap if cap < brake else brake) < floor:
        low = 0.0  # brake to a stop
    if v_target > v + a:
        v_target_clipped, bound = v + a, "acceleration"
    elif v_target < v - a:
        v_target_clipped, bound = v - a, "deceleration"
    else:
        v_target_clipped = v_target
    if v_target_clipped < low:
        return SpeedLaw(top if top < low else low, v_target, "cruise_floor")
    speed = top if top < v_target_clipped else v_target_clipped
    if speed <= 0.0:
        return SpeedLaw(0.0, v_target, "stop")
    return SpeedLaw(speed, v_target, bound)


class _Limits:
    """A robot's numbers that the step reads, taken once (a Robot's ``cruise_floor`` is a
    property computed at each read): :func:`_limits`."""

    __slots__ = (
        "robot",
        "max_speed",
        "max_acceleration",
        "max_rotation",
        "turn_at_max_speed",
        "cruise_floor",
        "turn_in_place",
        "k",
        "floor_limit",
    )

    def __init__(self, robot):
        self.robot = robot
        self.max_speed = robot.max_speed
        self.max_acceleration = robot.max_acceleration
        self.max_rotation = robot.max_rotation
        self.turn_at_max_speed = robot.turn_at_max_speed
        self.cruise_floor = robot.cruise_floor
        self.turn_in_place = robot.turn_in_place
        self.k = 1.0 - robot.turn_at_max_speed
        self.floor_limit = robot.turn_limit(self.cruise_floor)

    def turn_limit(self, speed: float) -> float:
        """:meth:`fuzzygk.robot.Robot.turn_limit`, the same arithmetic (``min(max(s, 0.0),
        1.0)`` written out, as :func:`_speed_law` does)."""
        s = speed / self.max_speed
        s = 0.0 if 0.0 > s else s
        s = 1.0 if 1.0 < s else s
        return self.max_rotation * (1.0 - (1.0 - self.turn_at_max_speed) * s)


_LIMITS: dict[int, _Limits] = {}  # id(robot) -> its numbers (the entry keeps the robot)


def _limits(robot) -> _Limits:
    """The :class:`_Limits` of ``robot`` (a Robot is frozen: they never change)."""
    c = _LIMITS.get(id(robot))
    if c is None or c.robot is not robot:
        if len(_LIMITS) >= 64:
            _LIMITS.clear()
        c = _LIMITS[id(robot)] = _Limits(robot)
    return c


def advance(x, y, a, turn, speed):
    """The pose (x, y, heading) after turning by ``turn`` and driving ``speed`` cells; the
    heading is not wrapped."""
    a1 = a + turn
    return x + speed * math.sin(a1), y + speed * math.cos(a1), a1


def step_clear(footprint, x, y, a, turn, speed) -> bool:
    """True when the step (turn, then drive ``speed``) keeps the swept footprint clear."""
    a1 = a + turn  # advance(), inline: this runs a few hundred times per step at worst
    return not footprint.step_collides(
        x, y, a, x + speed * math.sin(a1), y + speed * math.cos(a1), a1
    )


def viable(footprint, robot, x, y, a, v) -> bool:
    """A way on for a robot that cannot turn in place (nor stop): from pose (x, y, a) at
    speed ``v`` it can slow to its cruise floor at full deceleration, holding a straight
    course or the turn limit to either side, every step clear, and from there some arc
    at the turn limit that way (or straight ahead) stays clear for a quarter turn's
    length (:func:`way_on`). One step of look-ahead alone let a car that needs several
    steps to slow drive into a wall it could only have turned away from well before."""
    floor = robot.cruise_floor
    fp = footprint
    for side in (0.0, 1.0, -1.0):
        bx, by, ba, s = x, y, a, v
        ok = True
        for _ in range(MAX_BRAKE_STEPS):
            s = max(s - robot.max_acceleration, floor)
            t = side * robot.turn_limit(s)
            if not step_clear(fp, bx, by, ba, t, s):
                ok = False
                break
            bx, by, ba = advance(bx, by, ba, t, s)
            if s <= floor:
                break
        if ok and way_on(fp, bx, by, ba, floor, robot.turn_limit(floor), side):
            return True
    return False


#: Chords of the quarter turn :func:`way_on` sweeps; the most braking steps :func:`viable`
#: simulates (a bound on the loop, far above max_speed / max_acceleration of any robot
#: that plans in a sensible time).
WAY_ON_CHORDS = 4
MAX_BRAKE_STEPS = 1000


def way_on(footprint, x, y, a, s, lim, side=0.0) -> bool:
    """True when straight ahead, or the arc at the turn limit ``lim`` (per step at speed
    ``s``) to ``side`` (+1 left, -1 right, 0 either), is clear for a quarter turn's length,
    ``pi R / 2`` with ``R = s / (2 sin(lim / 2))`` (at least one step): the arc in
    :data:`WAY_ON_CHORDS` chords, each swept as the robot's own steps are (turn, then
    straight)."""
    radius = s / (2.0 * math.sin(0.5 * lim)) if lim > 0.0 else math.inf
    reach = max(s, 0.5 * math.pi * radius) if math.isfinite(radius) else s
    ahead = (x + reach * math.sin(a), y + reach * math.cos(a), a)
    if not footprint.step_collides(x, y, a, *ahead):
        return True
    if not math.isfinite(radius):
        return False
    turn = 0.5 * math.pi / WAY_ON_CHORDS
    chord = 2.0 * radius * math.sin(0.5 * turn)
    for k in (1.0, -1.0) if side == 0.0 else (side,):
        bx, by, ba = x, y, a
        for _ in range(WAY_ON_CHORDS):
            b1 = ba + k * turn
            nx, ny = bx + chord * math.sin(b1), by + chord * math.cos(b1)
            if footprint.step_collides(bx, by, ba, nx, ny, b1):
                break
            bx, by, ba = nx, ny, b1
        else:
            return True
    return False


class StopCheck:
    """How safe a step leaves the robot: 2 it can stop and get going again, 1 it can only
    stop, 0 not even that (:func:`fuzzygk._motion_kernels.brake_level`).

    For a robot that cannot turn in place the answer is :func:`viable` (2 or 0).

    Parameters
    ----------
    footprint : FootprintOnGrid
        With its clearance map.
    robot : Robot
    """

    def __init__(self, footprint, robot):
        self.footprint = footprint
        self.robot = robot
        self.grid = footprint.grid
        self.clearance = footprint.clearance_map
        self.limits = (
            float(robot.length),
            float(robot.width),
            float(robot.max_speed),
            float(robot.max_acceleration),
            float(robot.max_rotation),
            float(robot.turn_at_max_speed),
            float(robot.cruise_floor),
            float(robot.half_diagonal),
        )
        self.sweep = (SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION)

    def level(self, x, y, a, v, turn) -> int:
        """The level after a step that ends at pose (x, y, a) with speed ``v`` and turn
        ``turn``."""
        if not self.robot.turn_in_place:
            return 2 if viable(self.footprint, self.robot, x, y, a, v) else 0
        return _mk.brake_level(self.grid, self.clearance, x, y, a, v, turn, self.limits, self.sweep)

    def step_level(self, x, y, a, x1, y1, a1, v, turn) -> int:
        """-1 when the step from (x, y, a) to (x1, y1, a1) collides
        (:meth:`FootprintOnGrid.step_collides`), else :meth:`level` after it: for a
        robot that turns in place in one kernel call."""
        if not self.robot.turn_in_place:
            if self.footprint.step_collides(x, y, a, x1, y1, a1):
                return -1
            return self.level(x1, y1, a1, v, turn)
        return _mk.step_level(
            self.grid, self.clearance, x, y, a, x1, y1, a1, v, turn, self.limits, self.sweep
        )


def spot_turn(robot, deviation: float, rate: float) -> float | None:
    """The turn on the spot toward a target ``deviation`` radians off the heading, for a
    robot at rest: None when it needs none (it can turn that far while driving off at the
    cruise floor, or cannot turn in place); else at most ``rate`` radians, and no more than
    the deviation, so the heading comes round onto the target."""
    return _spot_turn(_limits(robot), deviation, rate)


def _spot_turn(c: _Limits, deviation: float, rate: float) -> float | None:
    if not c.turn_in_place or abs(deviation) <= c.floor_limit:
        return None
    return math.copysign(min(abs(deviation), rate), deviation)


def governor(stop, robot, pose, v_next, turn_prop, n_turns, move=False, keep=None):
    """A (turn, speed) within the limits whose step is clear, nearest the fuzzy proposal,
    or None.

    Tried in order: speeds ``v_next``, then slower ones down to ``v - max_acceleration``
    (to a stop for a robot that turns in place); at each, ``2 n_turns + 1`` turns over the
    allowed range, nearest ``turn_prop`` first. The first step after which the robot can
    stop and get going again (:class:`StopCheck` level 2) is taken; else the first after
    which it can at least stop, then the first that is merely clear. ``move``: the robot is
    at rest and its own step would leave it there (or turn it on the spot into a wall):
    the speeds run from ``v + max_acceleration`` down, and standing still is the last
    resort. ``keep``: a test of the pose after the step, (x, y) -> bool (the robot still
    sees the guide, :meth:`GuideFollower.sees_guide`); a step that passes it is taken
    before any that fails it at the same :class:`StopCheck` level.
    """
    x, y, a, v = pose
    low = 0.0 if robot.turn_in_place else robot.cruise_floor
    v_lo = max(v - robot.max_acceleration, low)
    if move:
        speeds = np.linspace(min(v + robot.max_acceleration, robot.max_speed), v_lo, 4).tolist()
    else:
        speeds = [v_next] + [s for s in np.linspace(v_next, v_lo, 3)[1:] if s < v_next - 1e-9]
    fallback = {}
    both = getattr(stop, "step_level", None)  # the sweep and the stop check in one call
    for s in speeds:
        lim = robot.turn_limit(s)
        t0 = min(max(turn_prop, -lim), lim)
        for t in sorted(
            np.linspace(-lim, lim, 2 * n_turns + 1).tolist(), key=lambda t: (abs(t - t0), t)
        ):
            x1, y1, a1 = advance(x, y, a, t, s)  # the pose step_clear() sweeps to
            if both is not None:
                level = both(x, y, a, x1, y1, a1, s, t)
                if level < 0:
                    continue
            else:
                if not step_clear(stop.footprint, x, y, a, t, s):
                    continue
                level = stop.level(x1, y1, a1, s, t)
            if level == 2 and keep is not None and not keep(x1, y1):
                level = 1.75  # safe, but it leaves the guide: only if no step keeps it
            if level == 2 and not (move and s <= 0.0 and t == 0.0):
                return t, float(s)
            fallback.setdefault(level if level < 2 else 1.5, (t, float(s)))
    for level in (1.75, 1.5, 1, 0):
        if level in fallback:
            return fallback[level]
    return None


class Escape:
    """A committed way out for a robot at rest that cannot drive toward its target.

    A robot at rest whose governor finds no safe step that moves it (the fuzzy turn and
    every turn near it drive into the obstacle ahead, or leave no way to stop) would
    otherwise turn on the spot to and fro for ever: each spot turn makes the other side
    look better. The escape decides once (:meth:`start`): of the headings the robot can
    turn to on the spot, sweeping clear, the one nearest the target's bearing from which
    it can drive a body length straight ahead (half of one, one drive-off step, when none
    can), and holds it: it turns on the spot to that heading and then drives straight
    ahead that distance (:meth:`step`), before the fuzzy controller steers again. It lets
    go only when a step of its own would collide or leave no way to stop.

    Parameters
    ----------
    stop : StopCheck
    robot : Robot
    rate : float
        Radians per step of its turns on the spot (the planner's spot rate).
    """

    def __init__(self, stop, robot, rate: float):
        self.stop, self.robot = stop, robot
        self.rate = float(rate)
        self.heading: float | None = None  # the heading turned to, then driven along
        self.left = 0.0  # cells still to drive
        self.count = 0  # escapes started in this plan

    @property
    def active(self) -> bool:
        return self.heading is not None

    def cancel(self) -> None:
        self.heading, self.left = None, 0.0

    def start(self, pose, deviation: float) -> bool:
        """Choose the escape from ``pose`` = (x, y, heading, speed) for a target
        ``deviation`` radians off the heading; False when there is none."""
        x, y, a, _ = pose
        rb = self.robot
        fp = self.stop.footprint
        go = min(rb.max_acceleration, rb.max_speed)  # the drive-off speed
        step = max(self.rate / 2.0, 1e-3)
        k = int(math.ceil(math.pi / step))
        turns = [0.0] + [s * i * step for i in range(1, k + 1) for s in (1.0, -1.0)]
        turns = [t for t in turns if abs(t) <= math.pi + 1e-12]
        # rotations whose sweep on the spot is clear, nearest first: a blocked rotation
        # blocks every larger one of its side
        open_turns, blocked = [], {1.0: False, -1.0: False}
        for t in turns:
            side = 1.0 if t >= 0.0 else -1.0
            if t != 0.0 and blocked[side]:
                continue
            if t != 0.0 and fp.step_collides(x, y, a, x, y, a + t):
                blocked[side] = True
                continue
            open_turns.append(t)
        for reach in (rb.length, 0.5 * rb.length, go):
            best = None
            for t in open_turns:
                h = a + t
                sx, sy = math.sin(h), math.cos(h)
                if fp.step_collides(x, y, h, x + reach * sx, y + reach * sy, h):
                    continue
                if self.stop.level(x + go * sx, y + go * sy, h, go, 0.0) != 2:
                    continue
                off = abs(_wrap(t - deviation))
                if best is None or (off, abs(t)) < best[0]:
                    best = ((off, abs(t)), t)
            if best is not None:
                self.heading, self.left = a + best[1], float(reach)
                self.count += 1
                return True
        return False

    def step(self, pose, law: SpeedLaw) -> StepChoice | None:
        """The escape's next step from ``pose``: a turn on the spot toward its heading,
        then straight ahead; None (and the escape let go) when that step would collide or
        leave no way to stop, or the distance is driven."""
        if self.heading is None:
            return None
        x, y, a, v = pose
        rb = self.robot
        off = _wrap(self.heading - a)
        if v <= 0.0 and abs(off) > 1e-9:
            turn = math.copysign(min(abs(off), self.rate), off)
            if not step_clear(self.stop.footprint, x, y, a, turn, 0.0):
                self.cancel()
                return None
            why = f"escape: turn on the spot to {math.degrees(_wrap(self.heading)):.1f} deg"
            return StepChoice(turn, 0.0, x, y, a + turn, law.target, why, "escape")
        turn = off if abs(off) <= rb.turn_limit(v) else 0.0
        speed = min(v + rb.max_acceleration, rb.max_speed)
        if speed > self.left:  # the last piece, as short as the acceleration limit lets it
            speed = max(self.left, v - rb.max_acceleration, 1e-9)
        x1, y1, a1 = advance(x, y, a, turn, speed)
        if not step_clear(self.stop.footprint, x, y, a, turn, speed) or (
            self.stop.level(x1, y1, a1, speed, turn) != 2
        ):
            self.cancel()
            return None
        self.left -= speed
        if self.left <= 1e-9:
            self.cancel()
        return StepChoice(turn, speed, x1, y1, a1, law.target, "escape: straight ahead", "escape")


def align_step(stop, robot, pose, heading: float, rate: float) -> StepChoice | None:
    """A step that turns a robot in the goal region to the goal ``heading``: braking (turning
    toward it within the limit, or straight) while it moves, then on the spot by at most
    ``rate`` radians a step; None when that step would collide (the robot then drives on
    toward the goal, where its disc fits)."""
    x, y, a, v = pose
    off = _wrap(heading - a)
    fp = stop.footprint
    if v > 0.0:
        s = max(v - robot.max_acceleration, 0.0)
        lim = robot.turn_limit(s)
        for t in (min(max(off, -lim), lim), 0.0):
            if step_clear(fp, x, y, a, t, s):
                x1, y1, a1 = advance(x, y, a, t, s)
                why = "goal region: braking to turn to the goal heading"
                return StepChoice(t, s, x1, y1, a1, 0.0, why, ALIGN)
        return None
    t = math.copysign(min(abs(off), rate), off)
    if not step_clear(fp, x, y, a, t, 0.0):
        return None
    why = "goal region: turn on the spot to the goal heading"
    return StepChoice(t, 0.0, x, y, a + t, 0.0, why, ALIGN)


#: The speed bound of an :func:`align_step`.
ALIGN = "goal heading"


class StepChoice(NamedTuple):
    """The step taken: its turn and speed, the pose it ends in, and why it differs from
    the fuzzy one."""

    turn: float
    speed: float
    x: float
    y: float
    #: Heading after the turn, not wrapped.
    heading: float
    #: The speed law's target speed (before the acceleration limit).
    speed_target: float
    #: "" for the fuzzy step, else "governor: ..." (why the fuzzy step was replaced) or
    #: "turn on the spot".
    governor: str
    #: Which term of the speed law set the speed (:class:`SpeedLaw`); "governor" or
    #: "spot" when those chose it.
    speed_bound: str = ""


class StepOptions(NamedTuple):
    """What the step loop tells :func:`choose_step` besides the pose and the readings."""

    #: Candidate turns the governor tries (:attr:`fuzzygk.params.PlannerParams.governor_turns`).
    governor_turns: int
    #: Radians per step of a turn on the spot (``spot_turn_share * max_rotation``).
    spot_rate: float
    #: The speed cap of the corner ahead (:meth:`fuzzygk.target.GuideFollower.speed_cap`).
    speed_cap: float
    #: Settling at a held corner (:meth:`fuzzygk.target.GuideFollower.settling`).
    settling: bool
    #: The plan's :class:`Escape` (None: a robot at rest that cannot drive off stays
    #: with the governor's spot turns).
    escape: Escape | None = None


def choose_step(
    stop, robot, pose, turn_prop, deviation, front, goal_dist, options: StepOptions, keep=None
):
    """The next step from ``pose`` = (x, y, heading, speed) for the fuzzy turn ``turn_prop``.

    When settling (``options.settling``, :meth:`GuideFollower.settling`) the robot brakes
    straight ahead. A robot at rest
    facing away from its target turns on the spot (:func:`spot_turn`). Otherwise the speed
    law gives the speed and the turn is clipped to the turn limit at that speed; when that
    step collides or fails the :class:`StopCheck`, the :func:`governor` picks another.
    ``keep`` ((x, y) -> bool, optional): the guide stays in sight after the step
    (:meth:`GuideFollower.sees_guide`); a step that loses it is replaced by the governor's
    nearest one that keeps it, when there is one (the fuzzy controller dodges an obstacle
    by its ranges alone and may take the side away from the guide, into a pocket the
    robot can only leave across its own path).

    Returns
    -------
    StepChoice or None
        None when no collision-free step within the limits exists (boxed in).
    """
    x, y, a, v = pose
    n_turns, spot_rate, cap, settle, escape = options
    c = _limits(robot)
    law = _speed_law(c, v, turn_prop, front, goal_dist, cap)
    if escape is not None and escape.active:
        held = escape.step(pose, law)
        if held is not None:
            return held
    spot = _spot_turn(c, deviation, spot_rate) if v <= 0.0 else None
    if spot is not None:
        turn, v_next, how, bound = spot, 0.0, "turn on the spot", "spot"
    else:
        v_next, bound = law.speed, law.bound
        lim = c.turn_limit(v_next)
        turn, how = min(max(turn_prop, -lim), lim), ""
        if settle:
            turn, how = 0.0, "settling at a held corner: straight"
    a1 = a + turn  # advance(), inline: its pose is the one step_clear() sweeps to
    x1, y1 = x + v_next * math.sin(a1), y + v_next * math.cos(a1)
    # at rest, the robot turns on the spot toward its target (spot) or drives off: a fuzzy
    # turn at speed 0 (the speed law braking for an obstacle ahead) is no step of its own
    standing = c.turn_in_place and v <= 0.0 and v_next <= 0.0 and spot is None
    both = None if standing else getattr(stop, "step_level", None)
    if both is not None:  # the sweep and the stop check in one call
        level = both(x, y, a, x1, y1, a1, v_next, turn)
        ok, safe = level >= 0, level == 2
    else:
        ok = not stop.footprint.step_collides(x, y, a, x1, y1, a1)
        safe = ok and not standing and stop.level(x1, y1, a1, v_next, turn) == 2
    if safe and (keep is None or settle or keep(x1, y1)):
        return StepChoice(turn, v_next, x1, y1, a1, law.target, how, bound)
    if safe:  # safe, but it loses the guide: the nearest safe step that keeps it, if any
        alt = governor(stop, robot, pose, v_next, turn_prop, n_turns, keep=keep)
        if alt is not None and keep(*advance(x, y, a, *alt)[:2]):
            x1, y1, a1 = advance(x, y, a, *alt)
            why = "governor: fuzzy step lost sight of the guide"
            return StepChoice(*alt, x1, y1, a1, law.target, why, "governor")
        return StepChoice(turn, v_next, x1, y1, a1, law.target, how, bound)
    # at rest (standing, or a turn on the spot that collides) the governor may also drive
    # off, toward the target
    at_rest = robot.turn_in_place and v <= 0.0 and v_next <= 0.0
    target_turn = deviation if at_rest else turn_prop
    alt = governor(stop, robot, pose, v_next, target_turn, n_turns, move=at_rest, keep=keep)
    if robot.turn_in_place and v <= 0.0 and escape is not None and (alt is None or alt[1] <= 0.0):
        # no safe step drives off: a committed escape rather than spot turns to and fro
        if escape.start(pose, deviation):
            held = escape.step(pose, law)
            if held is not None:
                return held
    if alt is None:
        return None
    if standing:
        why = "standing: get going"
    elif not ok:
        why = ("turn on the spot" if spot is not None else "fuzzy step") + " collided"
    else:
        why = "fuzzy step left no way to stop and go on"
    turn, v_next = alt
    x1, y1, a1 = advance(x, y, a, turn, v_next)
    return StepChoice(turn, v_next, x1, y1, a1, law.target, "governor: " + why, "governor")
