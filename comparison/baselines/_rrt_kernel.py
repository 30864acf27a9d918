"""The RRT growth loop as a numba kernel, and a plain-Python reference of the same loop.

Both consume the same pre-drawn uniforms, so for equal inputs they grow the same tree.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzygk._numba import njit

from ._collision import segment_free


@njit
def _nearest(nodes, count, qx, qy):
    """The tree node nearest to (qx, qy), lowest index on ties, and its squared distance."""
    best = 0
    best_d2 = np.inf
    for i in range(count):
        d2 = (nodes[i, 0] - qx) ** 2 + (nodes[i, 1] - qy) ** 2
        if d2 < best_d2:
            best_d2 = d2
            best = i
    return best, best_d2


@njit
def _steer(nx, ny, qx, qy, d, step):
    """(qx, qy), pulled to ``step`` from (nx, ny) when farther (``d`` apart)."""
    if d > step:
        return nx + (qx - nx) * (step / d), ny + (qy - ny) * (step / d)
    return qx, qy


@njit
def _reaches_goal(grid, clear, r, x, y, gx, gy, goal_radius):
    """Is (x, y) within ``goal_radius`` of the goal, with a free edge to it?"""
    return (x - gx) ** 2 + (y - gy) ** 2 <= goal_radius**2 and segment_free(
        grid, clear, x, y, gx, gy, r
    )


@njit
def rrt_kernel(grid, clear, r, sx, sy, gx, gy, step, goal_bias, goal_radius, u, lo, hi):
    """Grow a tree from (sx, sy) until a node within ``goal_radius`` of the goal has a free
    edge to it, or the ``u.shape[0]`` iterations run out.

    Parameters
    ----------
    u : (N, 3) float64 uniforms in [0, 1): goal-bias coin, x, y of each iteration.
    lo, hi : (2,) float64 bounds of the sampled (x, y) box.

    Returns
    -------
    found : bool
    nodes : (M, 2) float64 tree nodes (node 0 = start; the goal last when found).
    parent : (M,) int64 parent of each node (-1 for the start).
    iterations : int
    """
    n_iter = u.shape[0]
    nodes = np.empty((n_iter + 2, 2))
    parent = np.full(n_iter + 2, -1, dtype=np.int64)
    nodes[0, 0] = sx
    nodes[0, 1] = sy
    count = 1
    it = 0
    found = False
    if _reaches_goal(grid, clear, r, sx, sy, gx, gy, goal_radius):
        found = True
        if sx != gx or sy != gy:
            nodes[1, 0] = gx
            nodes[1, 1] = gy
            parent[1] = 0
            count = 2
    while not found and it < n_iter:
        if u[it, 0] < goal_bias:
            qx = gx
            qy = gy
        else:
            qx = lo[0] + u[it, 1] * (hi[0] - lo[0])
            qy = lo[1] + u[it, 2] * (hi[1] - lo[1])
        it += 1
        best, best_d2 = _nearest(nodes, count, qx, qy)
        d = math.sqrt(best_d2)
        if d == 0.0:
            continue
        nx = nodes[best, 0]
        ny = nodes[best, 1]
        qx, qy = _steer(nx, ny, qx, qy, d, step)
        if not segment_free(grid, clear, nx, ny, qx, qy, r):
            continue
        nodes[count, 0] = qx
        nodes[count, 1] = qy
        parent[count] = best
        count += 1
        if _reaches_goal(grid, clear, r, qx, qy, gx, gy, goal_radius):
            if qx != gx or qy != gy:
                nodes[count, 0] = gx
                nodes[count, 1] = gy
                parent[count] = count - 1
                count += 1
            found = True
    return found, nodes[:count].copy(), parent[:count].copy(), it


def rrt_reference(free_edge, sx, sy, gx, gy, step, goal_bias, goal_radius, u, lo, hi):
    """Plain-Python :func:`rrt_kernel`; ``free_edge(ax, ay, bx, by) -> bool`` is the
    collision check. Returns the same ``(found, nodes, parent, iterations)``."""
    nodes = [(float(sx), float(sy))]
    parent = [-1]

    def near_goal(x, y):
        return (x - gx) ** 2 + (y - gy) ** 2 <= goal_radius**2 and free_edge(x, y, gx, gy)

    found = False
    it = 0
    if near_goal(sx, sy):
        if (sx, sy) != (gx, gy):
            nodes.append((float(gx), float(gy)))
            parent.append(0)
        found = True
    while not found and it < len(u):
        if u[it][0] < goal_bias:
            qx, qy = gx, gy
        else:
            qx = lo[0] + u[it][1] * (hi[0] - lo[0])
            qy = lo[1] + u[it][2] * (hi[1] - lo[1])
        it += 1
        d2 = [(x - qx) ** 2 + (y - qy) ** 2 for x, y in nodes]
        best = int(np.argmin(d2))
        d = math.sqrt(d2[best])
        if d == 0.0:
            continue
        nx, ny = nodes[best]
        if d > step:
            qx, qy = nx + (qx - nx) * (step / d), ny + (qy - ny) * (step / d)
        if not free_edge(nx, ny, qx, qy):
            continue
        nodes.append((qx, qy))
        parent.append(best)
        if near_goal(qx, qy):
            if (qx, qy) != (gx, gy):
                nodes.append((float(gx), float(gy)))
                parent.append(len(nodes) - 2)
            found = True
    return found, np.array(nodes), np.array(parent, dtype=np.int64), it
