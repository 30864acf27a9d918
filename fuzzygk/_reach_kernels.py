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
#: A cell's mark: open and not filled yet, filled by the start's or the goal's side, shut.
OPEN, START_SIDE, GOAL_SIDE, SHUT = 0, 1, 2, 3


@njit
def _marks(grid, clearance, radius):
    """((H + 2) * (W + 2),) uint8: the map with a ring of :data:`SHUT` cells around it,
    row-major; each cell :data:`OPEN` when open, else :data:`SHUT`."""
    h, w = grid.shape
    wp = w + 2
    mark = np.full((h + 2) * wp, SHUT, dtype=np.uint8)
    for y in range(h):
        for x in range(w):
            if grid[y, x] == 0 and clearance[y, x] + OPEN_SLACK > radius:
                mark[(y + 1) * wp + x + 1] = OPEN
    return mark


@njit
def reach_kernel(grid, clearance, start, goal, radius, queue):
    """Two breadth-first flood fills over the open cells (8-connected), one from the cell
    ``start`` and one from the cell ``goal`` ((x, y) int64; each is entered whether open or
    not), the one with the shorter queue taking the next step, until they meet or one of
    them runs out. ``queue`` is (H * W,) room for the cells filled (int32 unless the map
    has 2 ** 31 cells or more).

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
    mark = _marks(grid, clearance, radius)
    steps = (-wp - 1, -wp, -wp + 1, -1, 1, wp - 1, wp, wp + 1)
    n_cells = h * w
    a = (start[1] + 1) * wp + start[0] + 1
    b = (goal[1] + 1) * wp + goal[0] + 1
    mark[a], mark[b] = START_SIDE, GOAL_SIDE
    # one queue for both: the start's grows up from 0, the goal's down from the end
    queue[0], queue[n_cells - 1] = a, b
    head_s, tail_s = 0, 1  # the start's next cell to expand, and where its next goes
    head_g, tail_g = n_cells - 1, n_cells - 2  # the goal's, downwards
    for _ in range(n_cells + 1):
        if tail_s == head_s:
            return START_SIDE, tail_s
        if tail_g == head_g:
            return GOAL_SIDE, n_cells - 1 - tail_g
        if tail_s - head_s <= head_g - tail_g:
            mine = START_SIDE
            c = queue[head_s]
            head_s += 1
        else:
            mine = GOAL_SIDE
            c = queue[head_g]
            head_g -= 1
        for d in steps:
            n = c + d
            m = mark[n]
            if m == OPEN:
                mark[n] = mine
                if mine == START_SIDE:
                    queue[tail_s] = n
                    tail_s += 1
                else:
                    queue[tail_g] = n
                    tail_g -= 1
            elif m != mine and m != SHUT:
                return 0, 0  # a cell of the other side: they meet
    return 0, 0
