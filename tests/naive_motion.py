"""Plain-Python reference for fuzzygk._motion_kernels: the stop check, spelled out.

Built on the public footprint test (fuzzygk.footprint.step_collides) and the Robot's own
turn limit, not on the kernels it checks.
"""

from __future__ import annotations

import math

from fuzzygk import footprint as fp


def clear(grid, robot, x, y, a, turn, speed):
    a1 = a + turn
    pose1 = (x + speed * math.sin(a1), y + speed * math.cos(a1), a1)
    return not fp.step_collides(grid, (x, y, a), pose1, robot.length, robot.width)


def can_drive_off(grid, clearance, robot, x, y, a):
    cx, cy = math.floor(x + 0.5), math.floor(y + 0.5)
    h, w = clearance.shape
    if 0 <= cx < w and 0 <= cy < h:
        if clearance[cy, cx] - math.hypot(x - cx, y - cy) >= robot.half_diagonal:
            return True
    s = robot.cruise_floor
    lim = robot.turn_limit(s)
    reach = max(s, 1.0, 0.5 * robot.length)  # room to move off
    return any(clear(grid, robot, x, y, a, k * lim, reach) for k in (0.0, 0.5, -0.5, 1.0, -1.0))


def brake_level(grid, clearance, robot, x, y, a, v, turn):
    best = 0
    for mode in ("hold", "straight", "full"):
        bx, by, ba, s = x, y, a, v
        ok = True
        while s > 0:
            s = max(s - robot.max_acceleration, 0.0)
            if s == 0:
                break
            lim = robot.turn_limit(s)
            t = {"hold": min(max(turn, -lim), lim), "straight": 0.0}.get(
                mode, lim if turn >= 0 else -lim
            )
            if not clear(grid, robot, bx, by, ba, t, s):
                ok = False
                break
            ba += t
            bx, by = bx + s * math.sin(ba), by + s * math.cos(ba)
        if ok:
            if can_drive_off(grid, clearance, robot, bx, by, ba):
                return 2
            best = 1
    return best
