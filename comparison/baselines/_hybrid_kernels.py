"""Numba kernels of Hybrid A* (Dolgov, Thrun, Montemerlo and Diebel 2008) for the robot's
step model, and their plain-Python references.

A node is a continuous pose (x, y, heading) with the speed of the step that reached it; it
falls into a *bin* (x / res, y / res, heading bin, speed level) and each bin keeps its
cheapest open node and is closed once one of its nodes is expanded (Hybrid A*'s pruning).
The successors of a node are the motion primitives of :mod:`fuzzygk.motion`'s model: a
next speed among the speed levels within ``max_acceleration`` of the node's speed, a turn
of ``share * turn_limit(next speed)`` for each share, then the step; a successor is kept
when the robot's footprint swept over the step (turn in place, then straight) is clear
(the kernel of :meth:`fuzzygk.footprint.FootprintOnGrid.step_collides`). The cost of a
step is its length plus ``step_cost``. The open list is a binary heap ordered by
(f, -g, node number): deterministic.

Private: the public, checked function is :func:`fuzzygk.comparison.baselines.hybrid_astar`.
:func:`search_reference` is the same search in plain Python (heapq and dicts), which the
tests compare the kernel with; an exhaustive uniform-cost search over the same primitives
lives in the tests.
"""

from __future__ import annotations

import heapq
import math
from typing import NamedTuple

import numpy as np

from fuzzygk._footprint_kernels import step_collides
from fuzzygk._numba import njit

from ._dubins import dubins_disc_lower_bound
from ._field_kernels import GRID_OVERESTIMATE, GRID_SLACK, cell_of, field_value

#: A (0, 0) clearance for :func:`step_collides`: the exact check without its clearance
#: pre-test (this kernel certifies clear steps with its own disc test first).
_NO_PRETEST = np.zeros((0, 0))

_TWO_PI = 2.0 * math.pi
#: Node columns of the kernel's node table.
X, Y, A, V, G, F = range(6)
#: Search outcomes.
FOUND, NO_PATH, BUDGET = 0, 1, 2


# -- heap ---------------------------------------------------------------------------------
@njit
def _before(i, j, nd):
    if nd[i, F] != nd[j, F]:
        return nd[i, F] < nd[j, F]
    if nd[i, G] != nd[j, G]:
        return nd[i, G] > nd[j, G]
    return i < j


@njit
def _push(heap, size, node, nd):
    """Push ``node``; returns the heap (grown when full) and its new size."""
    if size == heap.size:
        bigger = np.empty(2 * heap.size, dtype=np.int64)
        bigger[:size] = heap[:size]
        heap = bigger
    i = size
    while i > 0:
        up = (i - 1) // 2
        if not _before(node, heap[up], nd):
            break
        heap[i] = heap[up]
        i = up
    heap[i] = node
    return heap, size + 1


@njit
def _pop(heap, size, nd):
    """Pop the first node; returns (node, new size)."""
    top = heap[0]
    size -= 1
    last = heap[size]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _before(heap[c + 1], heap[c], nd):
            c += 1
        if not _before(heap[c], last, nd):
            break
        heap[i] = heap[c]
        i = c
    if size > 0:
        heap[i] = last
    return top, size


# -- bins: an open-addressing hash table of 4 int64 keys ------------------------------------
@njit
def _hash(k0, k1, k2, k3, mask):
    h = (k0 * 73856093) ^ (k1 * 19349663) ^ (k2 * 83492791) ^ (k3 * 2654435761)
    return (h ^ (h >> 17)) & mask


@njit
def _slot(keys, k0, k1, k2, k3):
    """The slot of the key, or the empty slot where it would go (keys[s, 0] == -1)."""
    mask = keys.shape[0] - 1
    s = _hash(k0, k1, k2, k3, mask)
    for _ in range(keys.shape[0]):
        if keys[s, 0] == -1:
            return s
        if keys[s, 0] == k0 and keys[s, 1] == k1 and keys[s, 2] == k2 and keys[s, 3] == k3:
            return s
        s = (s + 1) & mask
    return -1  # unreachable: the table is never more than half full


@njit
def _rehash(keys, vals, closed):
    """The table at twice the size."""
    n = keys.shape[0] * 2
    k2 = np.full((n, 4), -1, dtype=np.int64)
    v2 = np.full(n, -1, dtype=np.int64)
    c2 = np.zeros(n, dtype=np.bool_)
    for s in range(keys.shape[0]):
        if keys[s, 0] != -1:
            t = _slot(k2, keys[s, 0], keys[s, 1], keys[s, 2], keys[s, 3])
            k2[t] = keys[s]
            v2[t] = vals[s]
            c2[t] = closed[s]
    return k2, v2, c2


@njit
def bin_of(x, y, a, level, res, n_headings):
    """The bin (4 int64) of a pose: its cells of size ``res``, heading bin, speed level."""
    ah = (a % _TWO_PI) / _TWO_PI * n_headings
    ih = int(math.floor(ah)) % n_headings
    return int(math.floor(x / res)), int(math.floor(y / res)), ih, level


# -- the search ---------------------------------------------------------------------------
class SearchConfig(NamedTuple):
    """The scalars of one search (numba takes it as one argument)."""

    length: float  # the footprint (cells)
    width: float
    half_diagonal: float
    sweep_move: float  # sub-pose spacing of the swept check
    sweep_rot: float
    gx: float  # the goal region
    gy: float
    goal_r: float
    max_speed: float  # the robot's limits (fuzzygk.robot.Robot)
    max_acc: float
    max_rot: float
    turn_at_max: float
    floor: float
    res: float  # bin size (cells) and heading bins
    n_headings: int
    step_cost: float  # added to every step's length
    weight: float  # of the heuristic
    rho: float  # the Dubins radius of the heuristic and the start shift (see hybrid_astar)
    shift: float
    budget: int  # expansions
    shot_every: int  # expansions between analytic shots; 0: no shots
    admissible: bool  # a lower-bound 2-D field and the goal test at expansion


@njit
def turn_limit(cfg, u):
    """:meth:`fuzzygk.robot.Robot.turn_limit`, the same arithmetic."""
    s = min(max(u / cfg.max_speed, 0.0), 1.0)
    return cfg.max_rot * (1.0 - (1.0 - cfg.turn_at_max) * s)


@njit
def heuristic(fs, cfg, x, y, a):
    """max(2-D distance, Dubins bound) * weight; inf where the 2-D field does not reach.
    The 2-D distance is the field (``fs``, :func:`._field_kernels.field_start`) at the
    nearest cell less ``GRID_SLACK``, first divided by ``GRID_OVERESTIMATE`` when
    ``cfg.admissible``."""
    c, r = cell_of(fs, x, y)
    d = field_value(fs, c, r)
    if d == np.inf:
        return np.inf
    h = (d / GRID_OVERESTIMATE if cfg.admissible else d) - GRID_SLACK
    straight = math.hypot(cfg.gx - x, cfg.gy - y) - cfg.goal_r
    if h < straight + 2.0 * _TWO_PI * cfg.rho:  # else the Dubins bound cannot be larger
        sx, sy = x - cfg.shift * math.sin(a), y - cfg.shift * math.cos(a)
        dub = dubins_disc_lower_bound(sx, sy, a, cfg.gx, cfg.gy, cfg.goal_r, cfg.rho)
        h = max(h, dub - cfg.shift)
    return max(h, 0.0) * cfg.weight


@njit
def step_clear(grid, clear, cfg, x0, y0, a0, x1, y1, a1):
    """The swept footprint of the step is clear: certified by the clearance of the disc
    that holds the whole sweep, else by the exact swept check."""
    hgt, wid = grid.shape
    mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    c, r = int(math.floor(mx + 0.5)), int(math.floor(my + 0.5))
    if 0 <= c < wid and 0 <= r < hgt:
        need = cfg.half_diagonal + 0.5 * math.hypot(x1 - x0, y1 - y0)
        if clear[r, c] - math.hypot(mx - c, my - r) > need:
            return True
    f = cfg
    return not step_collides(
        grid, _NO_PRETEST, x0, y0, a0, x1, y1, a1, f.length, f.width, f.sweep_move, f.sweep_rot
    )


@njit
def in_goal(cfg, x, y):
    return math.hypot(cfg.gx - x, cfg.gy - y) <= cfg.goal_r


@njit
def _grow_nodes(nd, parent, level, n):
    if n < nd.shape[0]:
        return nd, parent, level
    nd2 = np.empty((2 * nd.shape[0], 6))
    p2 = np.empty(2 * nd.shape[0], dtype=np.int64)
    l2 = np.empty(2 * nd.shape[0], dtype=np.int64)
    nd2[:n], p2[:n], l2[:n] = nd[:n], parent[:n], level[:n]
    return nd2, p2, l2


@njit
def _path(nd, parent, node):
    """(K, 4) rows (x, y, heading, speed) from the root to ``node``."""
    count, k = 1, node
    while parent[k] >= 0:
        k = parent[k]
        count += 1
    out = np.empty((count, 4))
    k = node
    for i in range(count - 1, -1, -1):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = nd[k, X], nd[k, Y], nd[k, A], nd[k, V]
        k = parent[k]
    return out


@njit
def _wrap(a):
    return (a + math.pi) % _TWO_PI - math.pi


@njit
def shot(grid, clear, cfg, x, y, a, v):
    """The analytic shot: the discrete CS Dubins path to the goal region at a constant
    speed, turning by the limit until the goal is ahead, then straight (accelerating where
    the turn still fits the limit at the higher speed). (K, 4) steps after the pose, or an
    empty array when a step collides or the region is not reached in time."""
    u = min(max(v, cfg.floor), v + cfg.max_acc)
    lim = turn_limit(cfg, cfg.max_speed)
    r_big = cfg.max_speed / (2.0 * math.sin(0.5 * lim))
    n_max = int(2.0 * (math.hypot(cfg.gx - x, cfg.gy - y) + _TWO_PI * r_big) / cfg.floor) + 10
    out = np.empty((n_max, 4))
    for k in range(n_max):
        err = _wrap(math.atan2(cfg.gx - x, cfg.gy - y) - a)
        faster = min(u + cfg.max_acc, cfg.max_speed)
        if abs(err) <= turn_limit(cfg, faster):
            u = faster
        lim = turn_limit(cfg, u)
        a1 = a + min(max(err, -lim), lim)
        x1, y1 = x + u * math.sin(a1), y + u * math.cos(a1)
        if not step_clear(grid, clear, cfg, x, y, a, x1, y1, a1):
            return out[:0]
        x, y, a = x1, y1, _wrap(a1)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = x, y, a, u
        if in_goal(cfg, x, y):
            return out[: k + 1]
    return out[:0]


@njit
def _near_goal(fs, cfg, x, y):
    """The 2-D distance is about the straight one: the goal is probably in sight."""
    c, r = cell_of(fs, x, y)
    return field_value(fs, c, r) <= 1.05 * math.hypot(cfg.gx - x, cfg.gy - y) + 2.0 * cfg.max_speed


@njit
def _new_node(nd, parent, level, n_nodes, x, y, a, v, g, f, up, lev):
    """Append a node; returns the (maybe grown) arrays and its number."""
    nd, parent, level = _grow_nodes(nd, parent, level, n_nodes)
    nd[n_nodes, X], nd[n_nodes, Y], nd[n_nodes, A], nd[n_nodes, V] = x, y, a, v
    nd[n_nodes, G], nd[n_nodes, F] = g, f
    parent[n_nodes], level[n_nodes] = up, lev
    return nd, parent, level, n_nodes


@njit
def _claim(keys, vals, closed, used, k):
    """The slot of bin ``k``, inserted when new (the table grown when half full)."""
    s = _slot(keys, k[0], k[1], k[2], k[3])
    if keys[s, 0] == -1:
        if 2 * (used + 1) > keys.shape[0]:
            keys, vals, closed = _rehash(keys, vals, closed)
            s = _slot(keys, k[0], k[1], k[2], k[3])
        keys[s, 0], keys[s, 1], keys[s, 2], keys[s, 3] = k[0], k[1], k[2], k[3]
        used += 1
    return keys, vals, closed, used, s


@njit
def _expand(st, n, grid, clear, fs, levels, lims, shares, cfg):
    """Push the clear successors of node ``n`` that improve their bins; returns the new
    state and a successor in the goal region (goal test at generation, unless
    ``cfg.admissible``), or -1."""
    nd, parent, level, keys, vals, closed, heap, used, n_nodes, size = st
    x, y, a, v, g = nd[n, X], nd[n, Y], nd[n, A], nd[n, V], nd[n, G]
    for j in range(levels.size):
        u = levels[j]
        if abs(u - v) > cfg.max_acc + 1e-9:
            continue
        for share in shares:
            a1 = a + share * lims[j]
            x1, y1 = x + u * math.sin(a1), y + u * math.cos(a1)
            a1 = _wrap(a1)
            g1 = g + u + cfg.step_cost
            k = bin_of(x1, y1, a1, j, cfg.res, cfg.n_headings)
            s = _slot(keys, k[0], k[1], k[2], k[3])
            if closed[s] or (vals[s] >= 0 and nd[vals[s], G] <= g1):
                continue
            if not step_clear(grid, clear, cfg, x, y, a, x1, y1, a1):
                continue
            goal = in_goal(cfg, x1, y1)
            h1 = 0.0 if goal else heuristic(fs, cfg, x1, y1, a1)
            if h1 == np.inf:
                continue
            keys, vals, closed, used, s = _claim(keys, vals, closed, used, k)
            nd, parent, level, m = _new_node(
                nd, parent, level, n_nodes, x1, y1, a1, u, g1, g1 + h1, n, j
            )
            n_nodes += 1
            vals[s] = m
            heap, size = _push(heap, size, m, nd)
            if goal and not cfg.admissible:
                return (nd, parent, level, keys, vals, closed, heap, used, n_nodes, size), m
    return (nd, parent, level, keys, vals, closed, heap, used, n_nodes, size), -1


@njit
def _start(fs, cfg, nl, x0, y0, a0, v0):
    """The search state holding the start node alone."""
    nd = np.empty((1 << 14, 6))
    parent = np.empty(1 << 14, dtype=np.int64)
    level = np.empty(1 << 14, dtype=np.int64)
    keys = np.full((1 << 15, 4), -1, dtype=np.int64)
    vals = np.full(1 << 15, -1, dtype=np.int64)
    closed = np.zeros(1 << 15, dtype=np.bool_)
    heap = np.empty(1 << 12, dtype=np.int64)
    a0 = _wrap(a0)
    f0 = heuristic(fs, cfg, x0, y0, a0)
    nd, parent, level, m = _new_node(nd, parent, level, 0, x0, y0, a0, v0, 0.0, f0, -1, nl)
    keys, vals, closed, used, s = _claim(
        keys, vals, closed, 0, bin_of(x0, y0, a0, nl, cfg.res, cfg.n_headings)
    )
    vals[s] = 0
    heap, size = _push(heap, 0, 0, nd)
    return nd, parent, level, keys, vals, closed, heap, used, 1, size


@njit
def search(grid, clear, fs, levels, lims, shares, cfg, x0, y0, a0, v0):
    """Hybrid A* from pose (x0, y0, a0) at speed v0 into the goal region.

    The state is the node table ``nd`` (N, 6: columns X, Y, A, V, G, F) with ``parent`` and
    ``level`` (the speed level; the start's is ``levels.size``), the bin table ``keys``
    (T, 4), ``vals`` (its open node) and ``closed``, and the heap of node numbers.

    Returns
    -------
    status : int
        FOUND, NO_PATH or BUDGET.
    steps : (K, 4) ndarray
        (x, y, heading, speed) from the start; empty unless FOUND.
    expanded, nodes, shots : int
        Nodes expanded, nodes created, analytic shots tried.
    """
    st = _start(fs, cfg, levels.size, x0, y0, a0, v0)
    expanded, shots, last_shot = 0, 0, -cfg.shot_every
    while st[9] > 0:
        nd, parent, level, keys, vals, closed, heap, used, n_nodes, size = st
        n, size = _pop(heap, size, nd)
        st = (nd, parent, level, keys, vals, closed, heap, used, n_nodes, size)
        x, y, a, v = nd[n, X], nd[n, Y], nd[n, A], nd[n, V]
        k = bin_of(x, y, a, level[n], cfg.res, cfg.n_headings)
        s = _slot(keys, k[0], k[1], k[2], k[3])
        if closed[s] or vals[s] != n:
            continue
        closed[s] = True
        if in_goal(cfg, x, y):
            return FOUND, _path(nd, parent, n), expanded, n_nodes, shots
        if expanded >= cfg.budget:
            return BUDGET, nd[:0, :4], expanded, n_nodes, shots
        expanded += 1
        if cfg.shot_every > 0 and expanded - last_shot >= cfg.shot_every:
            if _near_goal(fs, cfg, x, y):
                last_shot, shots = expanded, shots + 1
                tail = shot(grid, clear, cfg, x, y, a, v)
                if tail.shape[0] > 0:
                    steps = np.vstack((_path(nd, parent, n), tail))
                    return FOUND, steps, expanded, n_nodes, shots
        st, m = _expand(st, n, grid, clear, fs, levels, lims, shares, cfg)
        if m >= 0:
            return FOUND, _path(st[0], st[1], m), expanded, st[8], shots
    return NO_PATH, st[0][:0, :4], expanded, st[8], shots


def search_reference(grid, clear, fs, levels, lims, shares, cfg, x0, y0, a0, v0):
    """:func:`search` in plain Python (heapq, a dict of bins), without analytic shots; the
    2-D field ``fs`` is the kernel's (:func:`._field_kernels.field_start`), shared, not under test.

    Returns ``(status, steps, expanded)`` as :func:`search` does.
    """
    h_of = getattr(heuristic, "py_func", heuristic)
    a0 = _wrap.py_func(a0) if hasattr(_wrap, "py_func") else _wrap(a0)
    nodes = [(x0, y0, a0, v0, 0.0, len(levels), -1)]  # x, y, a, v, g, level, parent
    bins = {bin_of(x0, y0, a0, len(levels), cfg.res, cfg.n_headings): [0, False]}
    heap = [(h_of(fs, cfg, x0, y0, a0), -0.0, 0)]
    expanded = 0
    while heap:
        _, _, n = heapq.heappop(heap)
        x, y, a, v, g, lev, _ = nodes[n]
        entry = bins[bin_of(x, y, a, lev, cfg.res, cfg.n_headings)]
        if entry[1] or entry[0] != n:
            continue
        entry[1] = True
        if in_goal(cfg, x, y):
            return FOUND, _walk(nodes, n), expanded
        if expanded >= cfg.budget:
            return BUDGET, np.empty((0, 4)), expanded
        expanded += 1
        for j, u in enumerate(levels):
            if abs(u - v) > cfg.max_acc + 1e-9:
                continue
            for share in shares:
                a1 = a + share * lims[j]
                x1, y1 = x + u * math.sin(a1), y + u * math.cos(a1)
                a1 = (a1 + math.pi) % _TWO_PI - math.pi
                g1 = g + u + cfg.step_cost
                key = bin_of(x1, y1, a1, j, cfg.res, cfg.n_headings)
                old = bins.get(key)
                if old is not None and (old[1] or (old[0] >= 0 and nodes[old[0]][4] <= g1)):
                    continue
                if not step_clear(grid, clear, cfg, x, y, a, x1, y1, a1):
                    continue
                h1 = 0.0 if in_goal(cfg, x1, y1) else h_of(fs, cfg, x1, y1, a1)
                if h1 == math.inf:
                    continue
                nodes.append((x1, y1, a1, float(u), g1, j, n))
                bins[key] = [len(nodes) - 1, False]
                heapq.heappush(heap, (g1 + h1, -g1, len(nodes) - 1))
                if h1 == 0.0 and in_goal(cfg, x1, y1) and not cfg.admissible:
                    return FOUND, _walk(nodes, len(nodes) - 1), expanded
    return NO_PATH, np.empty((0, 4)), expanded


def _walk(nodes, n) -> np.ndarray:
    rows = []
    while n >= 0:
        x, y, a, v, _, _, n = nodes[n]
        rows.append((x, y, a, v))
    return np.array(rows[::-1])
