"""Numba kernel of the reach test: can any path of a disc join the start and the goal?

Private: :func:`fuzzygk.guide.reach` checks the inputs and words the answer; the plain
reference the tests compare against is :func:`scipy.ndimage.label` on
:func:`fuzzygk.guide.open_cells`.

A cell is **open** when some point of its square may lie farther than ``radius`` from every
obstacle square (and the map's outside): it is free and its clearance lower bound plus
:data:`OPEN_SLACK` (how far the true distance can exceed that bound anywhere in the square)
is above ``radius``. A path of points each farther than ``radius`` from the obstacles (the
guide search's segments, :func:`fuzzygk.search_space.segment_clear`) crosses a chain of
open cells, each sharing an edge or a corner with the next: so when the start's cell and
the goal's are not 8-connected through open cells, no such path joins them.
"""

from __future__ import annotations

import math

import numpy as np

from ._grid_kernels import BOUND_EPS, UB_SLACK
from ._numba import njit

#: How far the distance from a point of a cell's square to the nearest obstacle square can
#: exceed the cell's clearance map value: the centre's upper bound
#: (``clearance + sqrt(1/2) - 1/2``) plus the half diagonal to the square's corners, and
#: the bound tests' rounding guard.
OPEN_SLACK = UB_SLACK + math.sqrt(0.5) + BOUND_EPS
#: A cell's mark: not looked at yet, filled by the start's or the goal's side, not open.
UNSEEN, START_SIDE, GOAL_SIDE, SHUT = 0, 1, 2, 3


@njit
def _marks(h, w):
    """((H + 2) * (W + 2),) uint8 marks of the map with a ring of :data:`SHUT` cells around
    it, row-major; the map's cells :data:`UNSEEN` (a cell is tested when a fill reaches it:
    a fill that runs out soon reads little of the map)."""
    wp = w + 2
    mark = np.zeros((h + 2) * wp, dtype=np.uint8)
    for x in range(wp):
        mark[x] = SHUT
        mark[(h + 1) * wp + x] = SHUT
    for y in range(1, h + 1):
        mark[y * wp] = SHUT
        mark[y * wp + w + 1] = SHUT
    return mark


def _toward_orders():
    """(3, 3, 8) int64: for the signs (sx + 1, sy + 1) of the way to a target, the eight
    neighbour steps (indices into :data:`STEP_DX`, :data:`STEP_DY`) from the farthest from
    that way to the nearest (the fill pushes them in this order, so the nearest is taken
    next)."""
    out = np.empty((3, 3, 8), dtype=np.int64)
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            dots = [STEP_DX[k] * sx + STEP_DY[k] * sy for k in range(8)]
            out[sx + 1, sy + 1] = sorted(range(8), key=lambda k: (dots[k], -k))
    return out


#: The eight neighbour steps (dx, dy).
STEP_DX = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
STEP_DY = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
TOWARD = _toward_orders()


@njit
def _sign(v):
    return (v > 0) - (v < 0)


@njit
def reach_kernel(grid, clearance, start, goal, radius, stack):
    """Two flood fills over the open cells (8-connected), one from the cell ``start`` and
    one from the cell ``goal`` ((x, y) int64; each is entered whether open or not), the one
    that has filled fewer cells taking the next step, until they meet or one of them runs
    out. Each is depth first, the neighbour nearest the way to the other's cell taken first,
    so that on open ground they run toward each other. ``stack`` is (H * W,) room for the
    cells filled (int32 unless the padded map has 2 ** 31 cells or more).

    Returns
    -------
    side : int
        0 when they meet (or start == goal); else the side that ran out,
        :data:`START_SIDE` or :data:`GOAL_SIDE`: every cell it can reach, and none of the
        other's.
    cells : int
        The cells that side filled (0 when they meet).
    """
    h, w = grid.shape
    if start[0] == goal[0] and start[1] == goal[1]:
        return 0, 0
    wp = w + 2
    mark = _marks(h, w)
    step = STEP_DY * wp + STEP_DX
    n_cells = h * w
    a = (start[1] + 1) * wp + start[0] + 1
    b = (goal[1] + 1) * wp + goal[0] + 1
    mark[a], mark[b] = START_SIDE, GOAL_SIDE
    # one stack for both: the start's grows up from 0, the goal's down from the end
    stack[0], stack[n_cells - 1] = a, b
    top_s, top_g = 1, n_cells - 2  # where each side's next cell goes
    filled_s = filled_g = 1
    for _ in range(2 * n_cells + 1):
        if top_s == 0:
            return START_SIDE, filled_s
        if top_g == n_cells - 1:
            return GOAL_SIDE, filled_g
        mine = START_SIDE if filled_s <= filled_g else GOAL_SIDE
        if mine == START_SIDE:
            top_s -= 1
            c, target = stack[top_s], b
        else:
            top_g += 1
            c, target = stack[top_g], a
        cy, cx = divmod(c, wp)
        ty, tx = divmod(target, wp)
        order = TOWARD[_sign(tx - cx) + 1, _sign(ty - cy) + 1]
        for k in order:
            n = c + step[k]
            m = mark[n]
            if m == UNSEEN:
                y, x = divmod(n, wp)
                if grid[y - 1, x - 1] != 0 or clearance[y - 1, x - 1] + OPEN_SLACK <= radius:
                    mark[n] = SHUT
                    continue
                mark[n] = mine
                if mine == START_SIDE:
                    stack[top_s] = n
                    top_s += 1
                    filled_s += 1
                else:
                    stack[top_g] = n
                    top_g -= 1
                    filled_g += 1
            elif m != mine and m != SHUT:
                return 0, 0  # a cell of the other side: they meet
    return 0, 0
