"""Numba kernels of a lower bound on the length of any guide from a node to the goal.

Private: :func:`fuzzygk.guide.distance_bounds` checks the inputs; the tests compare with a
plain breadth-first search (``tests/naive_guide.py``).

The straight line to the goal bounds a guide's length from below, but on a maze or a city
it is a poor bound, and the guide search (:mod:`fuzzygk._lazy_kernels`, eqs. 1-4) then
looks at every node whose straight-line detour fits under the optimum. This bound goes
round the walls. The map is cut into blocks of ``B x B`` cells; a block is **open** when
one of its cells is open (:mod:`fuzzygk._reach_kernels`: some point of the cell's square may
be farther than the disc's radius from every obstacle). ``hops[b]`` is the least number of
steps between 8-neighbouring open blocks from block ``b`` to the goal's block.

**Why it is a lower bound.** Every point of a guide segment is farther than the radius
from every obstacle, so it lies in an open cell, in an open block. Walk along a guide of
length ``l`` from a node to the goal and mark a point each time the walk has moved ``B``
cells (less a hair) from the last mark in x or in y: two marked points are then less than
``B`` apart in each coordinate, so their blocks are 8-neighbours (or the same), and there
are at most ``l / B + 1`` steps. So ``hops <= l / B + 1``: ``B (hops - 1) <= l``. The node's
bound is the larger of that and the straight-line distance; nodes whose block the search
from the goal never reaches get ``inf`` (no guide joins them to the goal).

**Not consistent, by at most B.** For nodes ``v, w`` that see each other the same walk
along the segment gives ``bound(v) <= bound(w) + |v w| + B``: so the search keeps the
optimum by reopening a state it reaches again at a lower cost, and by treating detours down
to ``-B`` (:func:`fuzzygk._lazy_kernels.detour_buckets`).
"""

from __future__ import annotations

import math

import numpy as np

from ._numba import njit
from ._reach_kernels import OPEN_SLACK

#: Blocks of the bound's search at most (the block side grows with the map to keep it so).
MAX_BLOCKS = 1 << 16
#: A node within this of a square's edge counts as in the squares on both sides.
EDGE = 1e-9
#: Rounding guard of the clearance map's growth bound (a block decided by its middle cell).
LIPSCHITZ_EPS = 1e-6


def block_side(height: int, width: int) -> int:
    """The block side ``B`` for a map: 1 up to :data:`MAX_BLOCKS` cells, else the least
    ``B`` with at most that many blocks."""
    cells = height * width
    if cells <= MAX_BLOCKS:
        return 1
    b = math.isqrt(cells // MAX_BLOCKS)
    while -(-height // b) * -(-width // b) > MAX_BLOCKS:
        b += 1
    return b


@njit
def open_blocks_kernel(grid, clearance, radius, side):
    """(ceil(H / B), ceil(W / B)) uint8: 1 where some cell of the block is free with
    ``clearance + OPEN_SLACK > radius``. A block is decided by its middle cell when it is
    open, or when its clearance is so low that no cell of the block can be (the clearance
    map grows by at most the distance between cell centres); only the others are scanned."""
    h, w = grid.shape
    hb = (h + side - 1) // side
    wb = (w + side - 1) // side
    out = np.zeros((hb, wb), dtype=np.uint8)
    for by in range(hb):
        y0, y1 = by * side, min(by * side + side, h)
        my = (y0 + y1 - 1) // 2
        for bx in range(wb):
            x0, x1 = bx * side, min(bx * side + side, w)
            mx = (x0 + x1 - 1) // 2
            c = clearance[my, mx]
            if grid[my, mx] == 0 and c + OPEN_SLACK > radius:
                out[by, bx] = 1
                continue
            reach = math.hypot(max(mx - x0, x1 - 1 - mx), max(my - y0, y1 - 1 - my))
            if c + reach + OPEN_SLACK + LIPSCHITZ_EPS <= radius:
                continue  # no cell of the block is open
            for y in range(y0, y1):
                for x in range(x0, x1):
                    if grid[y, x] == 0 and clearance[y, x] + OPEN_SLACK > radius:
                        out[by, bx] = 1
                        break
                if out[by, bx]:
                    break
    return out


@njit
def block_hops_kernel(blocks, sources):
    """(hb, wb) int32: 8-connected steps through open blocks from the nearest of the
    blocks ``sources`` (k, 2) int64 (x, y) that are open; -1 where none leads."""
    hb, wb = blocks.shape
    hops = np.full((hb, wb), -1, dtype=np.int32)
    queue = np.empty(hb * wb, dtype=np.int64)
    head, tail = 0, 0
    for i in range(sources.shape[0]):
        gx, gy = sources[i, 0], sources[i, 1]
        if 0 <= gx < wb and 0 <= gy < hb and blocks[gy, gx] != 0 and hops[gy, gx] < 0:
            hops[gy, gx] = 0
            queue[tail] = gy * wb + gx
            tail += 1
    while head < tail:  # each open block enters the queue once: at most hb * wb passes
        c = queue[head]
        head += 1
        y, x = c // wb, c % wb
        d = hops[y, x] + 1
        for dy in range(-1, 2):
            yy = y + dy
            if yy < 0 or yy >= hb:
                continue
            for dx in range(-1, 2):
                xx = x + dx
                if 0 <= xx < wb and blocks[yy, xx] != 0 and hops[yy, xx] < 0:
                    hops[yy, xx] = d
                    queue[tail] = yy * wb + xx
                    tail += 1
    return hops


@njit
def point_blocks(x, y, side, height, width):
    """(4, 2) int64 (x, y): the blocks of the cells whose squares hold the point (the same
    block repeated when it is in one square)."""
    out = np.empty((4, 2), dtype=np.int64)
    k = 0
    for ex in (-EDGE, EDGE):
        cx = min(max(int(math.floor(x + 0.5 + ex)), 0), width - 1)
        for ey in (-EDGE, EDGE):
            cy = min(max(int(math.floor(y + 0.5 + ey)), 0), height - 1)
            out[k, 0] = cx // side
            out[k, 1] = cy // side
            k += 1
    return out


@njit
def node_bounds_kernel(nodes, goal, hops, side, height, width):
    """(n,) float64: each node's lower bound on a guide's length to node ``goal`` (the
    module docstring): ``max(|v g|, B (hops - 1))``, ``hops`` the least of the blocks of
    the cells whose squares hold the node; inf where that is -1."""
    n = nodes.shape[0]
    out = np.empty(n, dtype=np.float64)
    gx, gy = nodes[goal, 0], nodes[goal, 1]
    for v in range(n):
        x, y = nodes[v, 0], nodes[v, 1]
        k = -1  # the least over the cells whose squares hold the node (2 on an edge)
        cells = point_blocks(x, y, side, height, width)
        for i in range(4):
            kk = hops[cells[i, 1], cells[i, 0]]
            if kk >= 0 and (k < 0 or kk < k):
                k = kk
        straight = math.hypot(x - gx, y - gy)
        if k < 0:
            out[v] = np.inf
        else:
            out[v] = max(straight, side * (k - 1.0))
    out[goal] = 0.0
    return out


#: Blocks of the landmarks' hop fields at most (:func:`landmark_side`).
LANDMARK_BLOCKS = 1 << 14
#: Hop fields from landmarks of the map, besides the goal's (:func:`landmark_fields`).
LANDMARKS = 4
#: A node's hops when they prove nothing: any pair passes (:func:`node_marks_kernel`).
UNSURE_LO, UNSURE_HI = -(1 << 40), 1 << 40


def landmark_side(height: int, width: int) -> int:
    """The block side of the landmarks' fields: at most :data:`LANDMARK_BLOCKS` blocks."""
    b = 1
    while -(-height // b) * -(-width // b) > LANDMARK_BLOCKS:
        b += 1
    return b


@njit
def landmark_fields(blocks, count):
    """(count, hb, wb) int32 hop fields (:func:`block_hops_kernel`) from ``count`` open
    blocks spread over the map: the first the one farthest in hops from the first open block
    in row order, each next the open block farthest from those before (farthest-point
    sampling), so that walls between two nodes show in one of them. Fewer fields (down to
    none) when the map has fewer open blocks reachable that way."""
    hb, wb = blocks.shape
    fields = np.full((count, hb, wb), -1, dtype=np.int32)
    first = -1
    for c in range(hb * wb):
        if blocks[c // wb, c % wb] != 0:
            first = c
            break
    if first < 0:
        return fields[:0]
    src = np.empty((1, 2), dtype=np.int64)
    src[0, 0], src[0, 1] = first % wb, first // wb
    near = block_hops_kernel(blocks, src)  # only to pick the first landmark
    nearest = np.full((hb, wb), -1, dtype=np.int64)  # hops to the nearest landmark so far
    for k in range(count):
        best, at = -1, -1
        for y in range(hb):
            for x in range(wb):
                d = near[y, x] if k == 0 else nearest[y, x]
                if d > best:
                    best, at = d, y * wb + x
        if best <= 0:
            return fields[:k]
        src[0, 0], src[0, 1] = at % wb, at // wb
        fields[k] = block_hops_kernel(blocks, src)
        for y in range(hb):
            for x in range(wb):
                f = fields[k, y, x]
                if f >= 0 and (nearest[y, x] < 0 or f < nearest[y, x]):
                    nearest[y, x] = f
    return fields


@njit
def node_marks_kernel(nodes, fields, blocks, side, height, width):
    """``(lo, hi)`` (n, F) int64: per node and field the least and most hops of the open
    blocks that may hold the node (those of the cells whose squares hold it); when one of
    them is open but not reached, :data:`UNSURE_LO` and :data:`UNSURE_HI` (they prove
    nothing)."""
    n = nodes.shape[0]
    nf = fields.shape[0]
    lo = np.empty((n, nf), dtype=np.int64)
    hi = np.empty((n, nf), dtype=np.int64)
    for v in range(n):
        cells = point_blocks(nodes[v, 0], nodes[v, 1], side, height, width)
        for f in range(nf):
            a, b = UNSURE_HI, UNSURE_LO
            for i in range(4):
                x, y = cells[i, 0], cells[i, 1]
                if blocks[y, x] == 0:
                    continue  # not open: not the node's block
                k = fields[f, y, x]
                if k < 0:
                    a, b = UNSURE_LO, UNSURE_HI
                    break
                a, b = min(a, k), max(b, k)
            if a > b:  # no open block holds it (not a valid node): prove nothing
                a, b = UNSURE_LO, UNSURE_HI
            lo[v, f], hi[v, f] = a, b
    return lo, hi


@njit(inline="always")
def apart(marks, v, w, dx, dy):
    """Whether the hop fields prove that no segment from node v to node w, displaced by
    (dx, dy), stays in open blocks: for some field, v's least hops exceed w's most by more
    than the ``floor(max(|dx|, |dy|) / side) + 1`` steps such a segment can take (marks
    every ``side`` cells of it land in neighbouring blocks), or the other way round.
    ``marks`` is ``(lo, hi, side)`` of :func:`node_marks_kernel` (no fields: never)."""
    lo, hi, side = marks
    steps = np.int64(math.floor(max(abs(dx), abs(dy)) / side)) + 1
    for f in range(lo.shape[1]):
        if lo[v, f] > hi[w, f] + steps or lo[w, f] > hi[v, f] + steps:
            return True
    return False
