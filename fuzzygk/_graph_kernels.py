"""Numba kernels of the search graph and the guide sequence (paper section 3, eqs. 1-4).

Private: :mod:`fuzzygk.guide` checks the inputs and assembles the records; the plain
references the tests compare against are in ``tests/naive.py``. The visibility test is in
:mod:`fuzzygk._visibility_kernels`, the lazy search in :mod:`fuzzygk._lazy_kernels`.

**Costs (eqs. 1-4).** Moving to the next point w from the current point v after the
previous point u costs ``|v w| + 2 r |dtheta|`` (:func:`move_cost`; eq. 3's
``2 pi r |dtheta| / pi`` is :func:`turning_price`, the one place the price is computed),
``dtheta`` the heading change wrapped to [-pi, pi] (:func:`fuzzygk.angles.abs_difference`);
the first move turns from the start heading (:func:`first_turning_price`; it and
:func:`walk_back` wrap with :func:`wrap_exact_twin`, which the recorded costs need).

**The search** (:func:`guide_kernel`). States are directed edges (u -> v): "at v, arrived
from u", since the turning price of the next move depends on the previous point. It is A*
(Dijkstra on reduced costs) with a consistent heuristic, the straight-line distance to the
goal plus the least turning price still to pay (:func:`state_key`): the first goal state
popped is the true minimum, as plain Dijkstra would find, with fewer states expanded. The
turning part is a lower bound: the rest of the path sums to w -> g, so one of its headings
deviates from the current heading by at least ``min(|aim - heading|, pi / 2)`` (a sum of
vectors within an arc narrower than pi stays within it), and the turning price pays at
least that deviation. Consistency: ``|v g| <= |v w| + |w g|``, and with
``m(x) = min(x, pi / 2)`` and ``d`` the angular distance,
``m(d(aim_v, h_e)) <= d(h_f, h_e) + m(d(aim_v, h_f)) <= d(h_f, h_e) + m(d(aim_w, h_f))``
because ``aim_v`` lies on the shorter arc between ``h_f`` and ``aim_w``.

**Pruning.** Going straight back (v -> u after u -> v) is never expanded: it closes a loop,
and a loop never lowers the cost (its length is > 0 and its turns add up to at least the
turn it skips). Nor is u -> v -> w when u and w are joined: the shortcut u -> w is no
longer, and no more turning, since heading(u -> w) lies on the shorter arc between
heading(u -> v) and heading(v -> w), so an optimal path exists that never uses such a move
(shortcut until none is left).

The open list is an indexed :mod:`fuzzygk._heap` ordered by key alone.
"""

from __future__ import annotations

import math

import numpy as np

from ._heap import new_indexed_heap, pop_settled, push, push_or_decrease
from ._numba import njit
from .angles import abs_difference, heading

HALF_PI = 0.5 * math.pi


@njit
def turning_price(dtheta, r):
    """Eq. 3, ``2 pi r |dtheta| / pi`` (``= 2 r |dtheta|``), for a turn ``dtheta`` in
    [-pi, pi] of a robot of minimum turning radius ``r``: every turning price of the guide
    (the search, its lower bound, the walk-back and :func:`fuzzygk.guide.turning_price`)
    is this function."""
    return 2.0 * r * abs(dtheta)


@njit
def wrap_exact_twin(a):
    """``a`` wrapped to [-pi, pi] as ``atan2(sin a, cos a)``: the guide costs' wrap since
    they were first recorded. :func:`fuzzygk.angles.wrap` (the mod formula) rounds
    differently, which moved recorded guide costs by an ulp (the baseline MCAPs of
    maps/env1, env3 and mk changed, no path did), so the first turn and the walk-back
    keep this twin."""
    return math.atan2(math.sin(a), math.cos(a))


@njit
def first_turning_price(a, start_heading, r):
    """Eq. 3 for the first move, of heading ``a``, from ``start_heading``; 0 when the start
    heading is free (NaN: a robot at rest that turns on the spot first, see
    :attr:`fuzzygk.robot.Robot.turn_in_place`)."""
    if start_heading != start_heading:
        return 0.0
    return turning_price(wrap_exact_twin(a - start_heading), r)


@njit
def move_cost(dist, length, a, b, r):
    """Eq. 1: the cost so far plus the step's length (eq. 2) and turning price (eq. 3)."""
    return dist + length + turning_price(abs_difference(a, b), r)


@njit
def goal_terms(nodes, goal):
    """``(togo, aim, goal)``: each node's straight-line distance to the goal and heading
    straight at it, (n,) float64 each, and the goal's index."""
    n = nodes.shape[0]
    togo = np.empty(n, dtype=np.float64)
    aim = np.empty(n, dtype=np.float64)
    for v in range(n):
        togo[v] = math.hypot(nodes[v, 0] - nodes[goal, 0], nodes[v, 1] - nodes[goal, 1])
        aim[v] = heading(nodes[goal, 0] - nodes[v, 0], nodes[goal, 1] - nodes[v, 1])
    return togo, aim, goal


@njit
def state_key(d, togo_w, aim_w, at_goal, hd, r):
    """The A* key of the state arriving at w with heading ``hd`` at cost ``d``:
    ``d + |w g| + 2 r min(|aim_w - hd|, pi / 2)``, no turning term at the goal (``togo_w``,
    ``aim_w`` are w's entries of :func:`goal_terms`)."""
    k = d + togo_w
    if not at_goal:
        k += turning_price(min(abs_difference(aim_w, hd), HALF_PI), r)
    return k


@njit
def walk_back(found, states, bound, start, start_heading, r):
    """The node sequence of the directed-edge state ``found`` (following ``pred`` back to
    the start, at most ``bound`` edges), its length and its turning price (eq. 3).

    ``states`` is ``(pred, dst, length, heading)``, (S,) arrays over the states.
    """
    pred, dst, elen, ehead = states
    nedges = 0
    e = found
    for _ in range(bound):
        nedges += 1
        e = pred[e]
        if e < 0:
            break
    out = np.empty(nedges + 1, dtype=np.int64)
    e = found
    k = nedges
    length = 0.0
    turning = 0.0
    for _ in range(bound):
        out[k] = dst[e]
        k -= 1
        length += elen[e]
        if pred[e] < 0:
            turning += first_turning_price(ehead[e], start_heading, r)
        else:
            turning += turning_price(wrap_exact_twin(ehead[e] - ehead[pred[e]]), r)  # as recorded
        if pred[e] < 0:
            break
        e = pred[e]
    out[0] = start
    return out, length, turning


@njit
def csr_of_pairs(n, pairs):
    """``(ptr (n + 1,), nbr (2E,))``: the adjacency of undirected ``pairs``, rows sorted."""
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
    for v in range(n):
        row = np.sort(nbr[ptr[v] : ptr[v + 1]])
        for a in range(row.shape[0]):  # a loop: no shape checks to compile
            nbr[ptr[v] + a] = row[a]
    return ptr, nbr


@njit
def _nearest_collinear(nodes, ptr, nbr, i, k):
    """The node j nearest to k strictly inside the segment i -> k (cross product exactly 0)
    and joined to i; -1 when there is none."""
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
    return best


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
    ptr, nbr = csr_of_pairs(nodes.shape[0], pairs)
    redundant = np.zeros(pairs.shape[0], dtype=np.bool_)
    for e in range(pairs.shape[0]):
        k = pairs[e, 1]
        best = _nearest_collinear(nodes, ptr, nbr, pairs[e, 0], k)
        if best >= 0:
            row = nbr[ptr[best] : ptr[best + 1]]
            pos = np.searchsorted(row, k)
            if pos < row.shape[0] and row[pos] == k:
                redundant[e] = True
    return redundant


@njit
def _directed_edges(nodes, ptr, nbr):
    """``(src, dst, length, heading)`` of each directed edge of the CSR adjacency."""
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
    return src, nbr, elen, ehead


@njit
def _joined(n, edges):
    """(n, n) bool: ``seen[u, w]``, u and w are joined (the shortcut rule)."""
    src, dst = edges[0], edges[1]
    seen = np.zeros((n, n), dtype=np.bool_)
    for e in range(src.shape[0]):
        seen[src[e], dst[e]] = True
    return seen


@njit
def guide_kernel(nodes, ptr, nbr, start, goal, start_heading, r):
    """Minimum-cost guide sequence from ``start`` to ``goal`` under eqs. 1-4 (the module
    docstring has the search).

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
    if start == goal:
        return np.full(1, start, dtype=np.int64), 0.0, 0.0, 0.0, 0
    edges = _directed_edges(nodes, ptr, nbr)
    src, _, elen, ehead = edges
    togo, aim, _ = goal_terms(nodes, goal)
    seen = _joined(nodes.shape[0], edges)
    dist = np.full(m, np.inf)
    pred = np.full(m, -1, dtype=np.int64)
    done = np.zeros(m, dtype=np.bool_)
    hf, hi = new_indexed_heap(m)
    for e in range(ptr[start], ptr[start + 1]):
        dist[e] = elen[e] + first_turning_price(ehead[e], start_heading, r)
        w = nbr[e]
        push(hf, hi, state_key(dist[e], togo[w], aim[w], w == goal, ehead[e], r), e)
    found = -1
    expanded = 0
    for _ in range(m):  # each state is popped at most once
        e = pop_settled(hf, hi, done)
        if e < 0:
            break
        expanded += 1
        if nbr[e] == goal:
            found = e
            break
        u = src[e]  # relax the moves out of (u -> v) but straight back and shortcuts
        v = nbr[e]
        for f in range(ptr[v], ptr[v + 1]):
            w = nbr[f]
            if w == u or done[f] or seen[u, w]:
                continue
            d = move_cost(dist[e], elen[f], ehead[f], ehead[e], r)
            if d < dist[f]:
                dist[f] = d
                pred[f] = e
                push_or_decrease(hf, hi, state_key(d, togo[w], aim[w], w == goal, ehead[f], r), f)
    if found < 0:
        return np.empty(0, dtype=np.int64), np.inf, np.inf, np.inf, expanded
    path, length, turning = walk_back(found, (pred, nbr, elen, ehead), m, start, start_heading, r)
    return path, dist[found], length, turning, expanded
