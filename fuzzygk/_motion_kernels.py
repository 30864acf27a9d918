"""Numba kernels: can the robot still stop, and get going again, after a step?

Private: the public entry is :class:`fuzzygk.motion.StopCheck`; the plain reference is
``tests/naive_motion.py``. A *limits* tuple holds the robot's numbers, in this order::

    (length, width, max_speed, max_acceleration, max_rotation, turn_at_max_speed,
     cruise_floor, half_diagonal)

Headings follow :mod:`fuzzygk.robot` (``(sin a, cos a)``); the sweep of one step is
:func:`fuzzygk._footprint_kernels.step_collides` (turn in place, then straight).
"""

from __future__ import annotations

import math

from ._footprint_kernels import step_collides
from ._numba import njit

#: The turns held while braking, as modes of :func:`brake_level`: the step's own turn,
#: straight, and the full turn limit on the step's side.
BRAKE_MODES = 3
#: Turn shares (of the limit at the cruise floor) tried by :func:`can_drive_off`.
DRIVE_OFF_SHARES = (0.0, 0.5, -0.5, 1.0, -1.0)
#: The least distance, cells, of the drive-off :func:`can_drive_off` tests: one cell, the
#: map's own grain. A robot whose step is under a cell (a TurtleBot on a 5 cm map moves
#: half a cell) would otherwise count a pose as one it can leave when a single crawl
#: step is clear, and creep a step at a time into a wedge it cannot turn or drive out of.
DRIVE_OFF_CELLS = 1.0
#: ... and at least this share of the robot's length: room to move off, not to inch into
#: a wedge (a robot stopped with a corner on an obstacle, a cell clear ahead and its
#: rotation blocked both ways, can only creep on into it).
DRIVE_OFF_LENGTHS = 0.5


@njit
def turn_limit(speed, limits):
    """:meth:`fuzzygk.robot.Robot.turn_limit` from a limits tuple."""
    s = min(max(speed / limits[2], 0.0), 1.0)
    return limits[4] * (1.0 - (1.0 - limits[5]) * s)


@njit
def step_clear(grid, clearance, x, y, a, turn, speed, limits, sweep):
    """True when turning by ``turn`` then driving ``speed`` keeps the swept footprint clear
    (``sweep`` = (max_move, max_rotation) of the sub-poses; ``clearance`` only speeds it)."""
    a1 = a + turn
    return not step_collides(
        grid,
        clearance,
        x,
        y,
        a,
        x + speed * math.sin(a1),
        y + speed * math.cos(a1),
        a1,
        limits[0],
        limits[1],
        sweep[0],
        sweep[1],
    )


@njit
def can_drive_off(grid, clearance, x, y, a, limits, sweep):
    """True when a robot stopped at (x, y, a) can get going again without reversing: its
    disc of half the diagonal fits (it can turn on the spot to any heading: its nearest
    cell's clearance, less the point's offset from that cell's centre, is at least the
    half diagonal, the test a scenario's start passes), or it can drive
    off at the cruise floor speed with some turn of :data:`DRIVE_OFF_SHARES`, the swept
    footprint clear for the cruise floor's step or :data:`DRIVE_OFF_CELLS`, the longer."""
    h, w = clearance.shape
    cx = int(math.floor(x + 0.5))
    cy = int(math.floor(y + 0.5))
    if 0 <= cx < w and 0 <= cy < h:
        # the point's clearance is at least its cell's less its offset from the centre
        if clearance[cy, cx] - math.sqrt((x - cx) ** 2 + (y - cy) ** 2) >= limits[7]:
            return True
    s = limits[6]
    lim = turn_limit(s, limits)
    reach = max(s, DRIVE_OFF_CELLS, DRIVE_OFF_LENGTHS * limits[0])
    for k in DRIVE_OFF_SHARES:
        if step_clear(grid, clearance, x, y, a, k * lim, reach, limits, sweep):
            return True
    return False


@njit
def _brake_turn(mode, turn, lim):
    """The turn held at one braking step: the step's own (mode 0), none (1), or the full
    limit on the step's side (2), within the limit ``lim``."""
    if mode == 1:
        return 0.0
    if mode == 2:
        return lim if turn >= 0.0 else -lim
    return min(max(turn, -lim), lim)


@njit
def brake_level(grid, clearance, x, y, a, v, turn, limits, sweep):
    """How well the robot at (x, y, a), moving at ``v`` after a step of ``turn``, can stop.

    For each braking mode (:func:`_brake_turn`), the robot slows by the full
    ``max_acceleration`` every step until it stands, each step swept. Returns 2 when some
    mode's steps are all clear and it stops where :func:`can_drive_off` holds, 1 when some
    mode stops clear but none where the robot can get going again, 0 when every mode
    collides. A robot standing (``v == 0``) needs no braking.
    """
    acc = limits[3]
    n = int(math.ceil(v / acc - 1e-12))
    best = 0
    for mode in range(BRAKE_MODES):
        bx, by, ba, s = x, y, a, v
        ok = True
        for _ in range(n):
            s = max(s - acc, 0.0)
            if s <= 0.0:
                break
            t = _brake_turn(mode, turn, turn_limit(s, limits))
            if not step_clear(grid, clearance, bx, by, ba, t, s, limits, sweep):
                ok = False
                break
            ba = ba + t
            bx, by = bx + s * math.sin(ba), by + s * math.cos(ba)
        if not ok:
            continue
        if can_drive_off(grid, clearance, bx, by, ba, limits, sweep):
            return 2
        best = 1
    return best


@njit
def step_level(grid, clearance, x, y, a, x1, y1, a1, v, turn, limits, sweep):
    """One step from (x, y, a) to (x1, y1, a1) at speed ``v`` after a turn ``turn``: -1
    when its swept footprint collides, else :func:`brake_level` at its end (the two
    kernels the step asks in turn, in one call)."""
    if step_collides(
        grid, clearance, x, y, a, x1, y1, a1, limits[0], limits[1], sweep[0], sweep[1]
    ):
        return -1
    return brake_level(grid, clearance, x1, y1, a1, v, turn, limits, sweep)
