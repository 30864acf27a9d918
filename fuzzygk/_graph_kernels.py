"""Numba kernels of the visibility graph and the guide sequence (paper section 3, eqs. 1-4).

Private: :mod:`fuzzygk.guide` checks the inputs and assembles the records; the plain
references the tests compare against are in ``tests/naive.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ._disc_kernels import border_dist, squares_clear_near
from ._grid_kernels import BOUND_EPS, point_clearance_lb, point_distance_ub, point_fits
from ._numba import njit

#: Largest spacing between the points where :func:`segment_clear_kernel` may fail a sample.
SAMPLE_SPACING = 0.5
#: Cheap rejects of :func:`segment_clear_kernel`: up to this many bisection levels ...
PRECHECK_LEVELS = 4
#: ... while the checked points are at least this many cells apart.
PRECHECK_GAP = 4.0
#: Near misses of :func:`segment_clear_kernel` are decided exactly over pieces of
#: ``PIECE_RADII * radius + PIECE_MIN`` cells of the segment.
PIECE_RADII = 1.0
PIECE_MIN = 2.0


@njit
def _at(px, py, dx, dy, length, s):
    """The point at arc length ``s`` of the segment p -> p + (dx, dy); exactly q at the end."""
    if s >= length:
        return px + dx, py + dy
    t = s / length
    return px + t * dx, py + t * dy


@njit
def segment_clear_kernel(grid, clearance, px, py, qx, qy, radius, spacing):
    """Is the disc of ``radius`` swept from p to q farther than ``radius`` from every
    obstacle square and the map's outside? Exact with a grid, conservative without.

    ``grid`` is the (H, W) occupancy grid of ``clearance``, or a (0, 0) array for the
    conservative test (False where the lower bound cannot prove the segment clear).

    1. **Certificate.** Samples ``s`` along the segment each get the margin
       ``e(s) = point_clearance_lb(s) - radius - BOUND_EPS``: the disc at any point within
       ``e(s)`` of ``s`` is clear. A sample passes when ``e(s) >= spacing / 2`` and the next
       one is placed ``spacing / 2`` beyond the covered part (sphere tracing), so the
       covered intervals overlap and each step gains at least ``spacing``.
    2. **Refutation.** Where a sample fails, :func:`point_distance_ub` (an upper bound on
       the true distance) at samples at most ``spacing / 2`` apart over the next piece of
       the segment (``PIECE_RADII * radius + PIECE_MIN`` cells from the last proven point):
       a bound below ``radius`` proves the segment blocked.
    3. **Exact decision.** Otherwise the piece is a near miss and is decided square by
       square: every obstacle square near the piece is measured against the whole segment
       (:func:`fuzzygk._disc_kernels.squares_clear_near`, the arithmetic of
       :func:`fuzzygk._disc_kernels.segment_free_exact`); one within ``radius`` blocks the
       segment, else the piece joins the proven part and the sweep goes on. The map's
       outside is tested exactly once, first (its distance is least at an end point).

    Before the sweep the points at 1/2, 1/4, 3/4, 1/8, ... of the segment (a bisection
    order, while more than ``PRECHECK_GAP`` cells apart) are refuted cheaply: their lower
    bound fails and (with a grid) their upper bound is below ``radius``. End points are put
    in a canonical (lexicographic) order first. The bounds only decide when they clear
    ``radius`` by ``BOUND_EPS``, so rounding never decides a grazing case: with a grid the
    answer is that of :func:`fuzzygk._disc_kernels.segment_free_exact` on the canonically
    ordered segment (every square it measures is measured with the same arithmetic, every
    other is farther than ``radius + BOUND_EPS`` or nearer than ``radius - BOUND_EPS``), so
    it does not depend on the direction either.
    """
    exact = grid.shape[0] > 0
    if (px > qx) or (px == qx and py > qy):
        px, qx = qx, px
        py, qy = qy, py
    half = 0.5 * spacing
    dx = qx - px
    dy = qy - py
    length = math.hypot(dx, dy)
    if length == 0.0:
        if not exact:
            return point_clearance_lb(clearance, px, py) - radius - BOUND_EPS >= 0.0
        return point_fits(grid, clearance, px, py, radius)
    # cheap rejects first, in a bisection order, while the points are PRECHECK_GAP apart
    parts = 2
    for _ in range(PRECHECK_LEVELS):
        if length < parts * PRECHECK_GAP:
            break
        for k in range(1, parts, 2):
            t = k / parts
            x = px + t * dx
            y = py + t * dy
            if point_clearance_lb(clearance, x, y) - radius - BOUND_EPS < half:
                if not exact:
                    return False
                if point_distance_ub(grid, clearance, x, y) + BOUND_EPS <= radius:
                    return False
        parts *= 2
    if exact and border_dist(px, py, qx, qy, clearance.shape[0], clearance.shape[1]) <= radius:
        return False  # the map's outside is within reach (exactly: least at an end point)
    piece = PIECE_RADII * radius + PIECE_MIN
    proven = 0.0  # [0, proven] is known to be clear
    s = 0.0
    for _ in range(int(length / spacing) + 3):
        x, y = _at(px, py, dx, dy, length, s)
        e = point_clearance_lb(clearance, x, y) - radius - BOUND_EPS
        if e >= half:  # covers [s - e, s + e], which holds [proven, s] (s - proven <= half)
            covered = s + e
            if covered >= length:
                return True
            proven = covered
            s = min(covered + half, length)
            continue
        if not exact:
            return False
        end = min(proven + piece, length)
        # refute: upper bounds at most `half` apart over [proven, end]
        n = int(math.ceil((end - proven) / half)) + 1
        for k in range(n):
            u = proven + (end - proven) * k / (n - 1)
            x, y = _at(px, py, dx, dy, length, u)
            if point_distance_ub(grid, clearance, x, y) + BOUND_EPS <= radius:
                return False
        ux, uy = _at(px, py, dx, dy, length, proven)
        vx, vy = _at(px, py, dx, dy, length, end)
        if not squares_clear_near(grid, px, py, qx, qy, radius, ux, uy, vx, vy):
            return False
        if end >= length:
            return True
        proven = end
        s = min(end + half, length)
    return False  # not reached: each step proves at least `spacing` more


@njit
def visible_pairs_kernel(grid, clearance, nodes, radius, spacing):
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
                grid, clearance, nodes[i, 0], nodes[i, 1], nodes[j, 0], nodes[j, 1], radius, spacing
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
def _walk_back(found, pred, dst, elen, ehead, bound, start, start_heading, r):
    """The node sequence of the directed-edge state ``found`` (following ``pred`` back to
    the start, at most ``bound`` edges), its length and its turning price (eq. 3)."""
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
        before = start_heading if pred[e] < 0 else ehead[pred[e]]
        turning += 2.0 * r * abs(wrap_angle(ehead[e] - before))
        if pred[e] < 0:
            break
        e = pred[e]
    out[0] = start
    return out, length, turning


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
    out, length, turning = _walk_back(found, pred, nbr, elen, ehead, m, start, start_heading, r)
    return out, dist[found], length, turning, expanded


# -- lazy visibility: the guide search decides a pair only when the search needs it -----
#: Pair states of the visibility cache of :func:`lazy_guide_kernel`.
UNKNOWN = 0
VISIBLE = 1
BLOCKED = 2
#: Detour buckets per node in :func:`lazy_guide_kernel`: bucket j starts at
#: ``bucket * (2 ** (j / BUCKETS_PER_OCTAVE) - 1)``, at most BUCKETS of them (the last is
#: open-ended). Octaves of :data:`DETOUR_BUCKET` = 8 cells were the fastest of widths
#: 4..16 and 1..3 buckets per octave on maps/env3 and Berlin 2x (fewer continuations
#: against fewer pair tests).
BUCKETS = 40
BUCKETS_PER_OCTAVE = 1
DETOUR_BUCKET = 8.0


@njit
def _grow_f(a, cap):
    out = np.empty((a.shape[0], cap), dtype=a.dtype)
    out[:, : a.shape[1]] = a
    return out


@njit
def _push(hkey, hitem, size, k, item):
    """Push (k, item) on the binary min-heap ``hkey[:size]`` (room for one more)."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if hkey[parent] <= k:
            break
        hkey[i] = hkey[parent]
        hitem[i] = hitem[parent]
        i = parent
    hkey[i] = k
    hitem[i] = item


@njit
def _pop(hkey, hitem, size):
    """Remove and return the root (key, item) of the binary min-heap ``hkey[:size]``."""
    k0 = hkey[0]
    item0 = hitem[0]
    size -= 1
    if size > 0:
        k = hkey[size]
        item = hitem[size]
        i = 0
        while True:
            c = 2 * i + 1
            if c >= size:
                break
            if c + 1 < size and hkey[c + 1] < hkey[c]:
                c += 1
            if hkey[c] >= k:
                break
            hkey[i] = hkey[c]
            hitem[i] = hitem[c]
            i = c
        hkey[i] = k
        hitem[i] = item
    return k0, item0


@njit
def _check(grid, clearance, nodes, radius, spacing, vis, a, b):
    """Decide the pair (a, b) with :func:`segment_clear_kernel`, cached both ways."""
    if segment_clear_kernel(
        grid, clearance, nodes[a, 0], nodes[a, 1], nodes[b, 0], nodes[b, 1], radius, spacing
    ):
        s = VISIBLE
    else:
        s = BLOCKED
    vis[a, b] = s
    vis[b, a] = s
    return s


@njit
def lazy_guide_kernel(
    grid, clearance, nodes, radius, spacing, start, goal, start_heading, r, bucket, prune_checks
):
    """The minimum of :func:`guide_kernel` on the visibility graph of ``nodes``, testing
    only the pairs the search needs.

    The same A* over directed-edge states (v -> w), with the same costs and the same
    consistent key, on the visibility graph of ``nodes``; but a node's neighbour list is
    built only as far as the search asks for it, and every tested pair is cached both
    ways in ``vis``:

    * **Partial expansion.** When v first becomes current, the other nodes w are
      counting-sorted into buckets of their detour ``x = |v w| + |w g| - |v g|`` (g the
      goal); bucket j starts at ``lo[j] = bucket * (2 ** j - 1)``. A successor
      (v -> w) of a state (u -> v) of cost ``dist`` has a key of at least
      ``dist + |v g| + x`` (the turning terms are >= 0). So expanding (u -> v) relaxes
      bucket after bucket while ``dist + |v g| + lo[j]`` is at most the key (u -> v) was
      popped with, and leaves the rest in the heap as a continuation with that lower
      bound as its key. A* only needs each successor in the heap before the heap's
      minimum passes the successor's key, and this never pushes one later, so the first
      state popped into the goal has the minimum cost of the full search. Far-off nodes
      are never looked at.
    * **Lazy lists.** The visible nodes of bucket j of v are found (with
      :func:`segment_clear_kernel`, or the cached answer) the first time any state at v
      needs bucket j, and kept; they become the states (v -> w), in a growing pool.
    * **Pruning.** Going straight back (u -> v -> u), and u -> v -> w when u sees w, are
      never relaxed (the shortcut u -> w is no longer and turns no more, see
      :func:`guide_kernel`). With ``prune_checks`` an untested pair (u, w) is tested for
      this; without, only pairs already known to be visible prune. Either way a fully
      shortcut optimal path stays, so the minimum is unchanged.

    Returns
    -------
    path : (G,) int64 node indices, empty when the goal is unreachable
    cost, length, turning : float
    vis : (n, n) uint8, ``VISIBLE`` / ``BLOCKED`` for every tested pair, else ``UNKNOWN``
    stats : (7,) int64
        states expanded, pairs tested with :func:`segment_clear_kernel`, nodes that have
        been current, continuations pushed, relaxations, states pushed, stale heap entries
    """
    n = nodes.shape[0]
    inf = np.inf
    half_pi = 0.5 * math.pi
    vis = np.zeros((n, n), dtype=np.uint8)
    stats = np.zeros(7, dtype=np.int64)
    if start == goal:
        out = np.empty(1, dtype=np.int64)
        out[0] = start
        return out, 0.0, 0.0, 0.0, vis, stats
    # bucket lower edges, up to the largest detour there can be (twice the diagonal of
    # the nodes' bounding box); the last bucket is open-ended
    span = 2.0 * math.hypot(
        nodes[:, 0].max() - nodes[:, 0].min(), nodes[:, 1].max() - nodes[:, 1].min()
    )
    nb = 1
    for _ in range(BUCKETS - 1):
        if bucket * (2.0 ** (nb / BUCKETS_PER_OCTAVE) - 1.0) > span:
            break
        nb += 1
    lo = np.empty(nb + 1, dtype=np.float64)
    for j in range(nb):
        lo[j] = bucket * (2.0 ** (j / BUCKETS_PER_OCTAVE) - 1.0)
    lo[nb] = inf
    # the narrowest bucket's width q: a table from int(x / q) to x's bucket
    q = bucket * (2.0 ** (1.0 / BUCKETS_PER_OCTAVE) - 1.0)
    tmax = int(lo[nb - 1] / q) + 1
    table = np.empty(tmax + 1, dtype=np.int64)
    j = 0
    for t in range(tmax + 1):
        while j + 1 < nb and lo[j + 1] <= t * q:
            j += 1
        table[t] = j  # lo[j] <= t * q <= x
    togo = np.empty(n, dtype=np.float64)  # straight-line distance to the goal
    aim = np.empty(n, dtype=np.float64)  # heading straight at the goal
    for v in range(n):
        togo[v] = math.hypot(nodes[v, 0] - nodes[goal, 0], nodes[v, 1] - nodes[goal, 1])
        aim[v] = heading(nodes[goal, 0] - nodes[v, 0], nodes[goal, 1] - nodes[v, 1])
    # per node that has been current (a block): its other nodes by bucket, the bucket
    # starts in that order, and where each built bucket's visible states are in the pool
    blk = np.full(n, -1, dtype=np.int64)
    nblocks = 0
    bcap = min(n, 16)
    order = np.empty((bcap, n), dtype=np.int32)
    bptr = np.empty((bcap, nb + 1), dtype=np.int64)
    vstart = np.empty((bcap, nb), dtype=np.int64)
    vcnt = np.empty((bcap, nb), dtype=np.int64)
    vmin = np.empty((bcap, nb), dtype=np.float64)  # least detour of a visible node
    built = np.empty(bcap, dtype=np.int64)  # buckets built
    cnt = np.empty(nb + 1, dtype=np.int64)
    bucket_of = np.empty(n, dtype=np.int64)
    # the pool of states (v -> w), v's visible nodes in bucket order
    cap = 16 * n
    fl = np.empty((4, cap), dtype=np.float64)  # rows: length, heading, dist, key
    it = np.empty((5, cap), dtype=np.int64)  # rows: v, w, pred, next bucket, closed
    plen, phead, pdist, pkey = fl[0], fl[1], fl[2], fl[3]
    psrc, pdst, pred, pcur, closed = it[0], it[1], it[2], it[3], it[4]
    used = 0
    hcap = 16 * n
    hkey = np.empty(hcap, dtype=np.float64)
    hitem = np.empty(hcap, dtype=np.int64)
    size = 0
    start_cur = 0
    found = -1
    e = -1  # the state to expand; -1: the start
    pop_key = -inf  # the key it was popped with
    # each pass expands a state or a continuation: at most n * n states, each continued
    # at most once per bucket; the loop ends at the goal or when the heap runs dry
    for _ in range(n * n * (nb + 1) + 1):
        if e < 0:
            u = -1
            v = start
        else:
            u = psrc[e]
            v = pdst[e]
        if blk[v] < 0:  # v's block: sorted when v first becomes current
            if nblocks == bcap:
                bcap = min(2 * bcap, n)
                order = _grow_f(order.T, bcap).T.copy()
                bptr = _grow_f(bptr.T, bcap).T.copy()
                vstart = _grow_f(vstart.T, bcap).T.copy()
                vcnt = _grow_f(vcnt.T, bcap).T.copy()
                vmin = _grow_f(vmin.T, bcap).T.copy()
                nbuilt = np.empty(bcap, dtype=np.int64)
                nbuilt[:nblocks] = built[:nblocks]
                built = nbuilt
            b = nblocks
            blk[v] = b
            nblocks += 1
            stats[2] += 1
            cnt[:] = 0
            vx = nodes[v, 0]
            vy = nodes[v, 1]
            for w in range(n):
                dx = nodes[w, 0] - vx
                dy = nodes[w, 1] - vy
                d2 = dx * dx + dy * dy
                if d2 == 0.0:  # v itself, or a node at the same position: never joined
                    if w != v:
                        vis[v, w] = BLOCKED
                        vis[w, v] = BLOCKED
                    bucket_of[w] = -1
                    continue
                x = math.sqrt(d2) + togo[w] - togo[v]
                t = int(x / q) if x > 0.0 else 0
                j = table[min(t, tmax)]
                bucket_of[w] = j
                cnt[j + 1] += 1
            for j in range(nb):
                cnt[j + 1] += cnt[j]
            bptr[b] = cnt
            for w in range(n):
                j = bucket_of[w]
                if j >= 0:
                    order[b, cnt[j]] = w
                    cnt[j] += 1
            built[b] = 0
        b = blk[v]
        j = start_cur if e < 0 else pcur[e]
        de = 0.0 if e < 0 else pdist[e]
        eh = start_heading if e < 0 else phead[e]
        # relax bucket after bucket while their lower bound does not exceed pop_key
        for _ in range(nb):
            while j < nb and (bptr[b, j] == bptr[b, j + 1] or (j < built[b] and vcnt[b, j] == 0)):
                j += 1  # no node, or no visible node, in bucket j
            if j >= nb:
                break
            # a lower bound on the key of every successor in buckets j, j + 1, ...
            bound = de + togo[v] + (vmin[b, j] if j < built[b] else lo[j]) - 1e-9
            if bound > pop_key:  # the rest waits as a continuation
                if size == hcap:
                    hcap *= 2
                    hkey = np.concatenate((hkey, np.empty(hcap - size)))
                    hitem = np.concatenate((hitem, np.empty(hcap - size, dtype=np.int64)))
                _push(hkey, hitem, size, bound, -(e + 2))
                size += 1
                stats[3] += 1
                break
            for jj in range(built[b], j + 1):  # the visible states of bucket jj
                need = used + bptr[b, jj + 1] - bptr[b, jj]
                if need > cap:
                    cap = max(2 * cap, need)
                    fl = _grow_f(fl, cap)
                    it = _grow_f(it, cap)
                    plen, phead, pdist, pkey = fl[0], fl[1], fl[2], fl[3]
                    psrc, pdst, pred, pcur, closed = it[0], it[1], it[2], it[3], it[4]
                vstart[b, jj] = used
                xmin = inf
                for a in range(bptr[b, jj], bptr[b, jj + 1]):
                    w = order[b, a]
                    s = vis[v, w]
                    if s == UNKNOWN:
                        stats[1] += 1
                        s = _check(grid, clearance, nodes, radius, spacing, vis, v, w)
                    if s == VISIBLE:
                        dx = nodes[w, 0] - nodes[v, 0]
                        dy = nodes[w, 1] - nodes[v, 1]
                        plen[used] = math.hypot(dx, dy)
                        xmin = min(xmin, plen[used] + togo[w] - togo[v])
                        phead[used] = heading(dx, dy)
                        pdist[used] = inf
                        pkey[used] = inf
                        psrc[used] = v
                        pdst[used] = w
                        pred[used] = -1
                        pcur[used] = 0
                        closed[used] = 0
                        used += 1
                vcnt[b, jj] = used - vstart[b, jj]
                vmin[b, jj] = max(xmin, lo[jj])
                built[b] = jj + 1
            for f in range(vstart[b, j], vstart[b, j] + vcnt[b, j]):
                w = pdst[f]
                stats[4] += 1
                if closed[f] != 0 or w == u:
                    continue
                if u >= 0:
                    s = vis[u, w]
                    if s == UNKNOWN and prune_checks:
                        stats[1] += 1
                        s = _check(grid, clearance, nodes, radius, spacing, vis, u, w)
                    if s == VISIBLE:
                        continue
                hd = phead[f]
                if e < 0:
                    d = plen[f] + 2.0 * r * abs(wrap_angle(hd - start_heading))
                else:
                    d = de + plen[f] + 2.0 * r * heading_change(hd, eh)
                if d < pdist[f]:
                    pdist[f] = d
                    k = d + togo[w]
                    if w != goal:
                        k += 2.0 * r * min(heading_change(aim[w], hd), half_pi)
                    pkey[f] = k
                    pred[f] = e
                    if size == hcap:
                        hcap *= 2
                        hkey = np.concatenate((hkey, np.empty(hcap - size)))
                        hitem = np.concatenate((hitem, np.empty(hcap - size, dtype=np.int64)))
                    _push(hkey, hitem, size, k, f)
                    size += 1
                    stats[5] += 1
            j += 1
        if e < 0:
            start_cur = j
        else:
            pcur[e] = j
        # the next entry: a continuation or an open state
        e = -2
        for _ in range(size):
            k, item = _pop(hkey, hitem, size)
            size -= 1
            if item < 0:  # continuation of state -(item + 2)
                e = -(item + 2)
                pop_key = k
                break
            if closed[item] != 0 or k > pkey[item]:
                stats[6] += 1
                continue  # stale entry
            closed[item] = 1
            stats[0] += 1
            if pdst[item] == goal:
                found = item
                break
            e = item
            pop_key = k
            break
        if found >= 0 or e == -2:
            break
    if found < 0:
        return np.empty(0, dtype=np.int64), inf, inf, inf, vis, stats
    out, length, turning = _walk_back(found, pred, pdst, plen, phead, used, start, start_heading, r)
    return out, pdist[found], length, turning, vis, stats


@njit
def visible_pairs_of(vis):
    """(E, 2) int64 pairs i < j with ``vis[i, j] == VISIBLE``, row-major."""
    n = vis.shape[0]
    m = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j] == VISIBLE:
                m += 1
    out = np.empty((m, 2), dtype=np.int64)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            if vis[i, j] == VISIBLE:
                out[k, 0] = i
                out[k, 1] = j
                k += 1
    return out
