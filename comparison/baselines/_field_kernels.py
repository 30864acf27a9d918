"""Numba kernels: the lazy 2-D distance field of Hybrid A*'s heuristic, a reverse resumable
A* over the grid, 16-connected; tests/fuzzygk/test_hybrid_astar.py compares it with a plain
heapq Dijkstra.

Private: :func:`fuzzygk.comparison.baselines.hybrid_astar.goal_field_state` builds the field's state
(:func:`field_start`); the search asks :func:`field_value` for the cells it reaches.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzygk._numba import njit

#: The 16 moves of the distance field (dx, dy): 8 neighbours and 8 knight moves.
MOVES_DX = np.array([1, -1, 0, 0, 1, 1, -1, -1, 1, 1, -1, -1, 2, 2, -2, -2], dtype=np.int64)
MOVES_DY = np.array([0, 0, 1, -1, 1, -1, 1, -1, 2, -2, 2, -2, 1, -1, 1, -1], dtype=np.int64)
MOVE_COST = np.sqrt(MOVES_DX.astype(np.float64) ** 2 + MOVES_DY.astype(np.float64) ** 2)
#: The worst ratio of a 16-connected distance to the Euclidean one (between the moves
#: (1, 0) and (2, 1)): 1 / this scales the field into a lower bound (``admissible``).
GRID_OVERESTIMATE = 1.0274862967459106
#: Subtracted from the field: the snapping of positions to cell centres.
GRID_SLACK = 1.5


@njit
def _move_open(usable, r, c, dx, dy):
    """The move from cell (c, r) by (dx, dy) ends on a usable cell and passes only usable
    cells: a diagonal both cells beside it, a knight move the two cells it crosses."""
    hgt, wid = usable.shape
    vr, vc = r + dy, c + dx
    if vr < 0 or vc < 0 or vr >= hgt or vc >= wid or usable[vr, vc] == 0:
        return False
    if abs(dx) == 2:
        sx = dx // 2
        return usable[r, c + sx] != 0 and usable[vr, c + sx] != 0
    if abs(dy) == 2:
        sy = dy // 2
        return usable[r + sy, c] != 0 and usable[r + sy, vc] != 0
    return True


@njit
def _fbefore(i, j, key, dist):
    """Field heap order: smaller key (g + distance to the start cell), then larger g, then
    the smaller cell number."""
    if key[i] != key[j]:
        return key[i] < key[j]
    if dist[i] != dist[j]:
        return dist[i] > dist[j]
    return i < j


@njit(inline="always")
def _fplace(heap, pos, i, node):
    """Write ``node`` at heap slot ``i`` and record its position."""
    heap[i] = node
    pos[node] = i


@njit
def _fup(heap, pos, key, dist, i):
    node = heap[i]
    while i > 0:
        up = (i - 1) // 2
        if not _fbefore(node, heap[up], key, dist):
            break
        _fplace(heap, pos, i, heap[up])
        i = up
    _fplace(heap, pos, i, node)


@njit
def _fdown(heap, pos, key, dist, size, i):
    node = heap[i]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _fbefore(heap[c + 1], heap[c], key, dist):
            c += 1
        if not _fbefore(heap[c], node, key, dist):
            break
        _fplace(heap, pos, i, heap[c])
        i = c
    _fplace(heap, pos, i, node)


@njit
def field_start(usable, seeds, sx, sy):
    """The state of the lazy 2-D field: a reverse A* from the seed cells toward cell
    (sx, sy) over the usable cells, 16-connected (moves 1, sqrt 2, sqrt 5; see
    :func:`_move_open`), resumed by :func:`field_value` only as far as the cells asked for
    (Silver's "reverse resumable A*", 2005). The distances it settles are exact shortest
    distances: the heuristic (the straight distance to (sx, sy)) is consistent.

    Returns
    -------
    tuple
        (usable, dist, key, closed, heap, pos, meta): per cell (flattened, ``y * W + x``)
        the distance, its heap key and whether it is settled; the indexed heap and each
        cell's place in it; ``meta`` = [heap size, sx, sy].
    """
    hgt, wid = usable.shape
    n = hgt * wid
    dist = np.full(n, np.inf)
    key = np.full(n, np.inf)
    closed = np.zeros(n, dtype=np.bool_)
    heap = np.empty(n, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int64)
    meta = np.array([0, sx, sy], dtype=np.int64)
    for r in range(hgt):
        for c in range(wid):
            if seeds[r, c] != 0 and usable[r, c] != 0:
                i = r * wid + c
                dist[i] = 0.0
                key[i] = math.hypot(c - sx, r - sy)
                heap[meta[0]] = i
                _fup(heap, pos, key, dist, meta[0])
                meta[0] += 1
    return usable, dist, key, closed, heap, pos, meta


@njit
def _settle_next(fs):
    """Settle the first open cell of the field's heap and relax its moves."""
    usable, dist, key, closed, heap, pos, meta = fs
    hgt, wid = usable.shape
    u = heap[0]
    meta[0] -= 1
    pos[u] = -1
    if meta[0] > 0:
        heap[0] = heap[meta[0]]
        pos[heap[0]] = 0
        _fdown(heap, pos, key, dist, meta[0], 0)
    closed[u] = True
    ur, uc = u // wid, u % wid
    for k in range(16):
        if not _move_open(usable, ur, uc, MOVES_DX[k], MOVES_DY[k]):
            continue
        v = (ur + MOVES_DY[k]) * wid + uc + MOVES_DX[k]
        nd = dist[u] + MOVE_COST[k]
        if closed[v] or nd >= dist[v]:
            continue
        dist[v] = nd
        vr, vc = v // wid, v % wid
        key[v] = nd + math.hypot(vc - meta[1], vr - meta[2])
        if pos[v] < 0:
            heap[meta[0]] = v
            pos[v] = meta[0]
            meta[0] += 1
        _fup(heap, pos, key, dist, pos[v])


@njit
def field_value(fs, c, r):
    """The field at cell (c, r): its distance to the seeds, inf when it cannot reach them;
    the reverse search is resumed until the cell is settled."""
    wid = fs[0].shape[1]
    i = r * wid + c
    closed, meta = fs[3], fs[6]
    while not closed[i] and meta[0] > 0:
        _settle_next(fs)
    return fs[1][i] if closed[i] else np.inf


@njit
def field_all(fs):
    """The whole field, (H, W): the reverse search run to its end."""
    while fs[6][0] > 0:
        _settle_next(fs)
    hgt, wid = fs[0].shape
    out = fs[1].copy()
    out[~fs[3]] = np.inf
    return out.reshape(hgt, wid)


@njit
def cell_of(fs, x, y):
    """The nearest cell (fuzzygk.checks.nearest_cell's rule), clipped onto the map."""
    hgt, wid = fs[0].shape
    c = min(max(int(math.floor(x + 0.5)), 0), wid - 1)
    r = min(max(int(math.floor(y + 0.5)), 0), hgt - 1)
    return c, r
