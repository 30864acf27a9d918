"""A* on an 8-connected grid: the numba kernel and its plain heapq reference.

Moves cost 1 (orthogonal) and sqrt(2) (diagonal); a diagonal move needs both orthogonal
cells it passes between to be usable (no corner cutting). The heuristic is the octile
distance, which is consistent, so a node's cost is final when it is expanded. The open list
is the indexed binary heap of :mod:`fuzzygk._heap` with decrease-key, ordered by (f, h, node
index): deterministic ties, preferring nodes nearer the goal.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from fuzzygk._heap import decrease, in_heap, new_ranked_heap, pop_settled, push
from fuzzygk._numba import njit

SQRT2 = math.sqrt(2.0)
#: The 8 moves (dx, dy), orthogonal first.
MOVES_DX = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
MOVES_DY = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)


@njit
def _octile(x, y, gx, gy):
    dx = abs(x - gx)
    dy = abs(y - gy)
    return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)


@njit
def _relax_moves(usable, u, g, h, parent, closed, hf, hi, goal_xy, moves):
    """Relax the (up to) 8 moves out of cell ``u``."""
    hgt, wid = usable.shape
    gx, gy = goal_xy
    dx_moves, dy_moves = moves
    ux = u % wid
    uy = u // wid
    for k in range(8):
        mx = dx_moves[k]
        my = dy_moves[k]
        vx = ux + mx
        vy = uy + my
        if vx < 0 or vx >= wid or vy < 0 or vy >= hgt or usable[vy, vx] == 0:
            continue
        diagonal = mx != 0 and my != 0
        if diagonal and (usable[uy, vx] == 0 or usable[vy, ux] == 0):
            continue  # no corner cutting
        v = vy * wid + vx
        if closed[v]:
            continue
        ng = g[u] + (SQRT2 if diagonal else 1.0)
        if ng < g[v]:
            g[v] = ng
            parent[v] = u
            if in_heap(hf, hi, v):
                decrease(hf, hi, v, ng + h[v])
            else:
                h[v] = _octile(vx, vy, gx, gy)
                push(hf, hi, ng + h[v], v, h[v])


@njit
def _path_back(parent, start, goal, n):
    """(K,) node indices from ``start`` to ``goal`` along ``parent``."""
    count = 1
    v = goal
    for _ in range(n):
        if v == start:
            break
        v = parent[v]
        count += 1
    nodes = np.empty(count, dtype=np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        nodes[i] = v
        v = parent[v]
    return nodes


@njit
def astar_kernel(usable, sx, sy, gx, gy, dx_moves, dy_moves):
    """A* from (sx, sy) to (gx, gy) over cells with ``usable[y, x] != 0``.

    The open list is a ranked :mod:`fuzzygk._heap` (key f, then h, then the node index).

    Returns
    -------
    found : bool
    cost : float
        Path cost (inf when not found).
    nodes : (K,) int64
        Node indices ``y * W + x`` of the path, start first (empty when not found).
    expanded : int
        Nodes expanded.
    """
    hgt, wid = usable.shape
    n = hgt * wid
    g = np.full(n, np.inf)
    h = np.zeros(n)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    hf, hi = new_ranked_heap(n)
    start = sy * wid + sx
    goal = gy * wid + gx
    g[start] = 0.0
    h[start] = _octile(sx, sy, gx, gy)
    push(hf, hi, h[start], start, h[start])
    expanded = 0
    found = False
    for _ in range(n):  # each node is expanded at most once
        u = pop_settled(hf, hi, closed)
        if u < 0:
            break
        expanded += 1
        if u == goal:
            found = True
            break
        _relax_moves(usable, u, g, h, parent, closed, hf, hi, (gx, gy), (dx_moves, dy_moves))
    if not found:
        return False, np.inf, np.empty(0, dtype=np.int64), expanded
    return True, g[goal], _path_back(parent, start, goal, n), expanded


def astar_reference(usable: np.ndarray, start, goal):
    """Plain-Python A* (heapq, lazy deletion) with the same moves and costs.

    Returns ``(cost, path)``: ``path`` a list of (x, y) cells, start first; ``(inf, [])``
    when the goal cannot be reached.
    """
    usable = np.asarray(usable) != 0
    hgt, wid = usable.shape
    (sx, sy), (gx, gy) = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))

    def heuristic(x, y):
        dx, dy = abs(x - gx), abs(y - gy)
        return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)

    g = {(sx, sy): 0.0}
    parent = {}
    closed = set()
    open_list = [(heuristic(sx, sy), 0, (sx, sy))]
    counter = 1
    while open_list:
        _, _, u = heapq.heappop(open_list)
        if u in closed:
            continue
        closed.add(u)
        if u == (gx, gy):
            path = [u]
            while path[-1] != (sx, sy):
                path.append(parent[path[-1]])
            return g[u], path[::-1]
        ux, uy = u
        for mx, my in zip(MOVES_DX.tolist(), MOVES_DY.tolist(), strict=True):
            vx, vy = ux + mx, uy + my
            if not (0 <= vx < wid and 0 <= vy < hgt) or not usable[vy, vx]:
                continue
            if mx and my and not (usable[uy, vx] and usable[vy, ux]):
                continue
            ng = g[u] + (SQRT2 if mx and my else 1.0)
            if ng < g.get((vx, vy), math.inf):
                g[(vx, vy)] = ng
                parent[(vx, vy)] = u
                heapq.heappush(open_list, (ng + heuristic(vx, vy), counter, (vx, vy)))
                counter += 1
    return math.inf, []
