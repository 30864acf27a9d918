"""Numba kernels of the visibility graph and the guide sequence (paper section 3, eqs. 1-4).

Private: :mod:`fuzzygk.guide` checks the inputs and assembles the records; the plain
references the tests compare against are in ``tests/naive.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ._grid_kernels import point_clearance_lb
from ._numba import njit

#: Largest spacing between the points where :func:`segment_clear_kernel` may fail a sample.
SAMPLE_SPACING = 0.5
#: Cheap rejects of :func:`segment_clear_kernel`: up to this many bisection levels ...
PRECHECK_LEVELS = 4
#: ... while the checked points are at least this many cells apart.
PRECHECK_GAP = 4.0


@njit
def segment_clear_kernel(clearance, px, py, qx, qy, radius, spacing):
    """True only if a disc of ``radius`` swept from p to q touches no obstacle square.

    Samples ``s`` along the segment each get ``e(s) = point_clearance_lb(s) - radius``, the
    margin by which the disc at ``s`` clears every obstacle; the disc at any point within
    ``e(s)`` of ``s`` is clear too. A sample fails when ``e(s) < spacing / 2``; otherwise
    the next sample is placed ``spacing / 2`` beyond the covered part (sphere tracing), so
    consecutive samples are at least ``spacing`` apart, the covered intervals overlap and
    the loop ends after at most ``length / spacing + 2`` samples. The midpoint is checked
    first (a cheap reject for segments through an obstacle). Endpoints are put in a
    canonical (lexicographic) order first, so the answer does not depend on direction.
    """
    if (px > qx) or (px == qx and py > qy):
        px, qx = qx, px
        py, qy = qy, py
    half = 0.5 * spacing
    dx = qx - px
    dy = qy - py
    length = math.hypot(dx, dy)
    if length == 0.0:
        return point_clearance_lb(clearance, px, py) - radius >= half
    # cheap rejects first: the points at 1/2, 1/4, 3/4, 1/8, ... of the segment (a
    # bisection order), while they are more than PRECHECK_GAP cells apart
    parts = 2
    for _ in range(PRECHECK_LEVELS):
        if length < parts * PRECHECK_GAP:
            break
        for k in range(1, parts, 2):
            t = k / parts
            if point_clearance_lb(clearance, px + t * dx, py + t * dy) - radius < half:
                return False
        parts *= 2
    ux = dx / length
    uy = dy / length
    s = 0.0
    for _ in range(int(length / spacing) + 3):
        e = point_clearance_lb(clearance, px + s * ux, py + s * uy) - radius
        if e < half:
            return False
        covered = s + e
        if covered >= length:
            return True
        s = min(covered + half, length)
    return False  # not reached: each step covers at least `spacing` more


@njit
def visible_pairs_kernel(clearance, nodes, radius, spacing):
    """All pairs i < j of distinct nodes whose segment passes :func:`segment_clear_kernel`.

    Returns
    -------
    (E, 2) int64 pairs, row-major in (i, j)
    """
    n = nodes.shape[0]
    vis = np.zeros((n, n), dtype=np.bool_)
    for i in range(n):
        for j in range(i + 1, n):
            if nodes[i, 0] == nodes[j, 0] and nodes[i, 1] == nodes[j, 1]:
                continue  # zero-length: no heading
            vis[i, j] = segment_clear_kernel(
                clearance, nodes[i, 0], nodes[i, 1], nodes[j, 0], nodes[j, 1], radius, spacing
            )
    m = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j]:
                m += 1
    out = np.empty((m, 2), dtype=np.int64)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j]:
                out[k, 0] = i
                out[k, 1] = j
                k += 1
    return out


@njit
def collinear_redundant_kernel(nodes, pairs):
    """Mark pairs (i, k) for which some node j strictly inside the segment has both (i, j)
    and (j, k) among ``pairs``.

    The detour i -> j -> k then has the same length, the same headings at i and at k and a
    zero turning price at j (exact collinearity: the cross product is exactly 0), so it
    costs what i -> k costs (eq. 1, up to rounding of atan2) and dropping i -> k cannot
    change the optimal guide cost. Each dropped pair is replaced by strictly shorter pairs,
    which are either kept or replaced in turn, so the induction on length ends. Only the
    j nearest to k among those inside the segment and visible from i is tried, so some
    redundant pairs may stay (safe, just not minimal).

    Returns
    -------
    (E,) bool, True = redundant
    """
    n = nodes.shape[0]
    m = pairs.shape[0]
    deg = np.zeros(n + 1, dtype=np.int64)
    for e in range(m):
        deg[pairs[e, 0] + 1] += 1
        deg[pairs[e, 1] + 1] += 1
    ptr = np.cumsum(deg)
    fill = ptr[:-1].copy()
    nbr = np.empty(2 * m, dtype=np.int64)
    for e in range(m):
        a = pairs[e, 0]
        b = pairs[e, 1]
        nbr[fill[a]] = b
        fill[a] += 1
        nbr[fill[b]] = a
        fill[b] += 1
    # adjacency rows sorted, for binary-search look-ups of (j, k)
    for v in range(n):
        nbr[ptr[v] : ptr[v + 1]] = np.sort(nbr[ptr[v] : ptr[v + 1]])
    redundant = np.zeros(m, dtype=np.bool_)
    for e in range(m):
        i = pairs[e, 0]
        k = pairs[e, 1]
        ax = nodes[k, 0] - nodes[i, 0]
        ay = nodes[k, 1] - nodes[i, 1]
        l2 = ax * ax + ay * ay
        best = -1
        best_t = -1.0
        for a in range(ptr[i], ptr[i + 1]):
            j = nbr[a]
            if j == k:
                continue
            bx = nodes[j, 0] - nodes[i, 0]
            by = nodes[j, 1] - nodes[i, 1]
            if ax * by - ay * bx != 0.0:
                continue
            t = ax * bx + ay * by
            if 0.0 < t < l2 and t > best_t:
                best_t = t
                best = j
        if best >= 0:
            row = nbr[ptr[best] : ptr[best + 1]]
            pos = np.searchsorted(row, k)
            if pos < row.shape[0] and row[pos] == k:
                redundant[e] = True
    return redundant


@njit
def heading(dx, dy):
    """Paper convention: a step (dx, dy) has heading atan2(dx, dy)."""
    return math.atan2(dx, dy)


@njit
def wrap_angle(a):
    """``a`` wrapped to [-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


@njit
def heading_change(a, b):
    """|a - b| wrapped to [0, pi], for headings a, b in [-pi, pi] (no transcendentals)."""
    d = abs(a - b)
    if d > math.pi:
        d = 2.0 * math.pi - d
    return d


# -- indexed binary min-heap over integer keys (decrease-key) ---------------------------
@njit
def _sift_up(heap, pos, key, k):
    item = heap[k]
    kv = key[item]
    while k > 0:
        parent = (k - 1) >> 1
        p = heap[parent]
        if key[p] <= kv:
            break
        heap[k] = p
        pos[p] = k
        k = parent
    heap[k] = item
    pos[item] = k


@njit
def _sift_down(heap, pos, key, k, size):
    item = heap[k]
    kv = key[item]
    while True:
        c = 2 * k + 1
        if c >= size:
            break
        if c + 1 < size and key[heap[c + 1]] < key[heap[c]]:
            c += 1
        if key[heap[c]] >= kv:
            break
        heap[k] = heap[c]
        pos[heap[c]] = k
        k = c
    heap[k] = item
    pos[item] = k


@njit
def guide_kernel(nodes, ptr, nbr, start, goal, start_heading, r):
    """Minimum-cost guide sequence from ``start`` to ``goal`` under eqs. 1-4.

    States are directed edges (u -> v): "at v, arrived from u", since the turning price of
    the next move depends on the previous point. The start state is the start node with
    the start heading. The cost of moving v -> w after u -> v is ``|vw| + 2 r |dtheta|``
    (eq. 3: ``2 pi r |dtheta| / pi``), ``dtheta`` the heading change wrapped to [-pi, pi].
    The search is A* (Dijkstra on reduced costs) with a consistent heuristic, the
    straight-line distance to the goal plus the least turning price still to pay (see the
    key below): the first goal state popped is the true minimum, as plain Dijkstra would
    find, with fewer states expanded. Consistency: ``|v g| <= |v w| + |w g|``, and with
    ``m(x) = min(x, pi / 2)`` and ``d`` the angular distance,
    ``m(d(aim_v, h_e)) <= d(h_f, h_e) + m(d(aim_v, h_f)) <= d(h_f, h_e) + m(d(aim_w, h_f))``
    because ``aim_v`` lies on the shorter arc between ``h_f`` and ``aim_w``.
    Going straight back (v -> u after u -> v) is never expanded: it closes a loop, and a
    loop never lowers the cost (its length is > 0 and its turns add up to at least the
    turn it skips). Nor is v -> w after u -> v when u and w are joined (see ``seen``).

    Parameters
    ----------
    nodes : (n, 2) float64
    ptr : (n + 1,) int64, nbr : (2E,) int64
        CSR adjacency: the directed edges leaving v are ``ptr[v] .. ptr[v + 1] - 1``,
        pointing at ``nbr[...]``.

    Returns
    -------
    path : (G,) int64 node indices, empty when the goal is unreachable
    cost, length, turning : float
    expanded : int, states popped
    """
    m = nbr.shape[0]
    src = np.empty(m, dtype=np.int64)
    for v in range(ptr.shape[0] - 1):
        for e in range(ptr[v], ptr[v + 1]):
            src[e] = v
    elen = np.empty(m, dtype=np.float64)
    ehead = np.empty(m, dtype=np.float64)
    for e in range(m):
        dx = nodes[nbr[e], 0] - nodes[src[e], 0]
        dy = nodes[nbr[e], 1] - nodes[src[e], 1]
        elen[e] = math.hypot(dx, dy)
        ehead[e] = heading(dx, dy)
    n = nodes.shape[0]
    togo = np.empty(n, dtype=np.float64)  # straight-line distance to the goal
    aim = np.empty(n, dtype=np.float64)  # heading straight at the goal
    for v in range(n):
        togo[v] = math.hypot(nodes[v, 0] - nodes[goal, 0], nodes[v, 1] - nodes[goal, 1])
        aim[v] = heading(nodes[goal, 0] - nodes[v, 0], nodes[goal, 1] - nodes[v, 1])
    # A* key of the state (u -> w): cost so far + |w g| + 2 r min(|aim[w] - heading|, pi/2).
    # The turning part is a lower bound: the rest of the path sums to w -> g, so one of its
    # headings deviates from the current heading by at least min(|aim - heading|, pi / 2)
    # (a sum of vectors within an arc narrower than pi stays within it), and the turning
    # price pays at least that deviation.
    half_pi = 0.5 * math.pi
    # seen[u, w]: u and w are joined. Moving u -> v -> w when u sees w is never needed: the
    # shortcut u -> w is no longer, and no more turning, since heading(u -> w) lies on the
    # shorter arc between heading(u -> v) and heading(v -> w), so an optimal path exists
    # that never uses such a move (shortcut until none is left).
    seen = np.zeros((n, n), dtype=np.bool_)
    for e in range(m):
        seen[src[e], nbr[e]] = True
    inf = np.inf
    dist = np.full(m, inf)
    key = np.full(m, inf)
    pred = np.full(m, -1, dtype=np.int64)
    done = np.zeros(m, dtype=np.bool_)
    heap = np.empty(m, dtype=np.int64)
    pos = np.full(m, -1, dtype=np.int64)
    size = 0
    if start == goal:
        out = np.empty(1, dtype=np.int64)
        out[0] = start
        return out, 0.0, 0.0, 0.0, 0
    for e in range(ptr[start], ptr[start + 1]):
        w = nbr[e]
        d = elen[e] + 2.0 * r * abs(wrap_angle(ehead[e] - start_heading))
        dist[e] = d
        key[e] = d + togo[w]
        if w != goal:
            key[e] += 2.0 * r * min(heading_change(aim[w], ehead[e]), half_pi)
        heap[size] = e
        pos[e] = size
        size += 1
        _sift_up(heap, pos, key, size - 1)
    found = -1
    expanded = 0
    for _ in range(m):  # each state is popped at most once
        if size == 0:
            break
        e = heap[0]
        size -= 1
        if size > 0:
            heap[0] = heap[size]
            pos[heap[0]] = 0
            _sift_down(heap, pos, key, 0, size)
        pos[e] = -1
        done[e] = True
        expanded += 1
        v = nbr[e]
        if v == goal:
            found = e
            break
        u = src[e]
        for f in range(ptr[v], ptr[v + 1]):
            w = nbr[f]
            if w == u or done[f] or seen[u, w]:
                continue
            d = dist[e] + elen[f] + 2.0 * r * heading_change(ehead[f], ehead[e])
            if d < dist[f]:
                dist[f] = d
                key[f] = d + togo[w]
                if w != goal:
                    key[f] += 2.0 * r * min(heading_change(aim[w], ehead[f]), half_pi)
                pred[f] = e
                if pos[f] < 0:
                    heap[size] = f
                    pos[f] = size
                    size += 1
                    _sift_up(heap, pos, key, size - 1)
                else:
                    _sift_up(heap, pos, key, pos[f])
    if found < 0:
        return np.empty(0, dtype=np.int64), inf, inf, inf, expanded
    # walk back the directed edges
    nedges = 0
    e = found
    for _ in range(m):
        nedges += 1
        e = pred[e]
        if e < 0:
            break
    out = np.empty(nedges + 1, dtype=np.int64)
    e = found
    k = nedges
    length = 0.0
    turning = 0.0
    for _ in range(m):
        out[k] = nbr[e]
        k -= 1
        length += elen[e]
        before = start_heading if pred[e] < 0 else ehead[pred[e]]
        turning += 2.0 * r * abs(wrap_angle(ehead[e] - before))
        if pred[e] < 0:
            break
        e = pred[e]
    out[0] = start
    return out, dist[found], length, turning, expanded
