"""Numba kernel of the lazy guide search: the minimum of
:func:`fuzzygk._graph_kernels.guide_kernel` on the visibility graph of the nodes, testing
only the pairs the search needs (paper section 3, eqs. 1-4).

Private: :func:`fuzzygk.guide.lazy_guide` checks the inputs and assembles the records.

The same A* over directed-edge states (v -> w), with the same costs and the same
consistent key (:func:`fuzzygk._graph_kernels.state_key`); but a node's neighbour list is
built only as far as the search asks for it, and every tested pair is cached both ways in
``vis`` (:func:`fuzzygk._visibility_kernels.decide_pair`):

* **Successor bucketing** (:func:`detour_buckets`, :func:`_sort_block`). When v first
  becomes current, the other nodes w are counting-sorted into buckets of their detour
  ``x = |v w| + |w g| - |v g|`` (g the goal), v's *block*; bucket j starts at
  ``lo[j] = bucket * (2 ** j - 1)``.
* **Partial expansion** (:func:`_search`). A successor (v -> w) of a state (u -> v) of
  cost ``dist`` has a key of at least ``dist + |v g| + x`` (the turning terms are >= 0).
  So expanding (u -> v) relaxes bucket after bucket while ``dist + |v g| + lo[j]`` is at
  most the key (u -> v) was popped with, and leaves the rest in the heap as a
  *continuation* with that lower bound as its key. A* only needs each successor in the
  heap before the heap's minimum passes the successor's key, and this never pushes one
  later, so the first state popped into the goal has the minimum cost of the full search.
  Far-off nodes are never looked at.
* **Lazy lists** (:func:`_build_bucket`). The visible nodes of bucket j of v are found
  (with :func:`~fuzzygk._visibility_kernels.segment_clear_kernel`, or the cached answer)
  the first time any state at v needs bucket j, and kept; they become the states
  (v -> w), in a growing *pool*.
* **Pruning** (in :func:`_search`). Going straight back (u -> v -> u), and u -> v -> w
  when u sees w, are never relaxed (the shortcut u -> w is no longer and turns no more,
  see :mod:`fuzzygk._graph_kernels`). With ``prune_checks`` an untested pair (u, w) is
  tested for this; without, only pairs already known to be visible prune. Either way a
  fully shortcut optimal path stays, so the minimum is unchanged.

* **Dominance** (:func:`_dominated`). A state closed at a node is compared with the
  states closed there before it; one that cannot beat an earlier one on any successor is
  closed without being expanded.
* **A bound other than the straight line** (``bound`` of :func:`lazy_guide_begin`, e.g.
  :func:`fuzzygk.guide.distance_bounds`) takes the place of ``|v g|`` in the keys and the
  detours; when it is consistent only to within ``slack``, bucket 0 starts at ``-slack``
  and a closed state reached again for less is opened again (from its first bucket), so the
  first state popped into the goal is still the minimum (the bound is admissible).
* **Proofs** (``marks``, :func:`fuzzygk._geodesic_kernels.apart`) answer some pairs blocked
  without a segment test, with the answer the test would give.

The open list is a :mod:`fuzzygk._heap` of entries ordered by key alone (stale entries are
skipped when popped): a state f's entry is ``(key, f)``, a
continuation of state e is ``(bound, -(e + 2))`` (e = -1 is the start).

State passed between the helpers:

* ``sight`` = ``(grid, clearance, nodes, vis, radius, spacing, prune_checks)``;
* ``cost`` = ``(to_goal, r, start, start_heading)``, ``to_goal`` of
  :func:`~fuzzygk._graph_kernels.goal_terms`;
* ``buckets`` = ``(lo, table, q)`` of :func:`detour_buckets`;
* ``blocks`` = ``(blk, order, bptr, vstart, vcnt, vmin, built, count)``: ``blk[v]`` is v's
  block (-1: none yet), ``order[b]`` its nodes by bucket, ``bptr[b]`` the bucket starts
  in that order; ``vstart[b, j]``, ``vcnt[b, j]`` where bucket j's visible states are in
  the pool and ``vmin[b, j]`` their least detour (for the ``built[b]`` buckets built);
  ``count[0]`` blocks in use;
* ``pool`` = ``(fl, it, count)``: rows :data:`LEN`, :data:`HEAD`, :data:`DIST`, :data:`KEY`
  of ``fl`` and :data:`SRC`, :data:`DST`, :data:`PRED`, :data:`NEXT` (the next bucket to
  relax), :data:`CLOSED` of ``it``, per state; ``count[0]`` states in use.
"""

from __future__ import annotations

import math

import numpy as np

from ._geodesic_kernels import apart
from ._graph_kernels import (
    first_turning_price,
    goal_terms,
    move_cost,
    state_key,
    turning_price,
    walk_back,
)
from ._heap import heap_size, new_heap, pop, push_entry
from ._numba import njit
from ._visibility_kernels import BLOCKED, UNKNOWN, VISIBLE, decide_pair
from .angles import abs_difference, heading

#: Detour buckets per node: bucket j starts at ``bucket * (2 ** (j / BUCKETS_PER_OCTAVE) -
#: 1)``, at most BUCKETS of them (the last is open-ended). Octaves of :data:`DETOUR_BUCKET`
#: = 8 cells were the fastest of widths 4..16 and 1..3 buckets per octave on maps/env3 and
#: Berlin 2x (fewer continuations against fewer pair tests).
BUCKETS = 40
BUCKETS_PER_OCTAVE = 1
DETOUR_BUCKET = 8.0
#: A continuation's bound is lowered by this much, against rounding.
BOUND_SLACK = 1e-9
#: What :func:`lazy_guide_step` returns for a search not done when its budget ran out.
PAUSED = -3
#: Rows of the pool's float and int arrays.
LEN, HEAD, DIST, KEY = 0, 1, 2, 3
SRC, DST, PRED, NEXT, CLOSED, LINK = 0, 1, 2, 3, 4, 5
#: Closed states at a node that a popped state is compared with for dominance (at most).
DOMINANCE_SCAN = 32
#: ``LINK`` of a state not among its node's kept states.
NOT_KEPT = -2
#: A pair state (``UNKNOWN``, ``VISIBLE``, ``BLOCKED``) is ``vis[v, w] & STATE``; the search
#: sets the bit ``SEEN`` where it read it (:func:`looked_up_visible_pairs`).
STATE = 3
SEEN = 4


@njit
def _diagonal(nodes):
    """The diagonal of the nodes' bounding box."""
    x0 = x1 = nodes[0, 0]
    y0 = y1 = nodes[0, 1]
    for v in range(1, nodes.shape[0]):
        x0 = min(x0, nodes[v, 0])
        x1 = max(x1, nodes[v, 0])
        y0 = min(y0, nodes[v, 1])
        y1 = max(y1, nodes[v, 1])
    return math.hypot(x1 - x0, y1 - y0)


@njit
def detour_buckets(nodes, bucket):
    """``(lo, table, q)``: the buckets' lower edges (nb + 1,), ``lo[nb] = inf``, up to the
    largest detour there can be (twice the diagonal of the nodes' bounding box); ``q`` the
    narrowest bucket's width and ``table`` the bucket of ``x`` by ``int(x / q)``."""
    span = 2.0 * _diagonal(nodes)
    nb = 1
    for _ in range(BUCKETS - 1):
        if bucket * (2.0 ** (nb / BUCKETS_PER_OCTAVE) - 1.0) > span:
            break
        nb += 1
    lo = np.empty(nb + 1, dtype=np.float64)
    for j in range(nb):
        lo[j] = bucket * (2.0 ** (j / BUCKETS_PER_OCTAVE) - 1.0)
    lo[nb] = np.inf
    q = bucket * (2.0 ** (1.0 / BUCKETS_PER_OCTAVE) - 1.0)
    tmax = int(lo[nb - 1] / q) + 1
    table = np.empty(tmax + 1, dtype=np.int64)
    j = 0
    for t in range(tmax + 1):
        while j + 1 < nb and lo[j + 1] <= t * q:
            j += 1
        table[t] = j  # lo[j] <= t * q <= x
    return lo, table, q


@njit
def _more_rows(a, rows):
    """``a`` (R, C) with ``rows`` rows, the first R copied (loops: no shape checks to
    compile)."""
    out = np.empty((rows, a.shape[1]), dtype=a.dtype)
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            out[i, k] = a[i, k]
    return out


@njit
def _new_blocks(n, nb):
    """Room for 16 blocks' node orders (it grows), for n of the rest."""
    return (
        np.full(n, -1, dtype=np.int64),
        np.empty((min(n, 16), n), dtype=np.int32),
        np.empty((n, nb + 1), dtype=np.int64),
        np.empty((n, nb), dtype=np.int64),
        np.empty((n, nb), dtype=np.int64),
        np.empty((n, nb), dtype=np.float64),
        np.empty(n, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
    )


@njit
def _sort_block(blocks, v, nodes, togo, buckets, vis, stats):
    """Start v's block: its other nodes counting-sorted by detour bucket. Nodes at v's
    position are never joined (marked blocked). Returns the blocks (grown when full)."""
    blk, order, bptr, vstart, vcnt, vmin, built, count = blocks
    if count[0] == order.shape[0]:
        order = _more_rows(order, min(2 * order.shape[0], order.shape[1]))
        blocks = (blk, order, bptr, vstart, vcnt, vmin, built, count)
    n = nodes.shape[0]
    lo, table, q = buckets
    nb = lo.shape[0] - 1
    b = count[0]
    blk[v] = b
    count[0] += 1
    stats[2] += 1
    cnt = np.zeros(nb + 1, dtype=np.int64)
    bucket_of = np.empty(n, dtype=np.int64)
    xv, yv, tv, ftmax = nodes[v, 0], nodes[v, 1], togo[v], float(table.shape[0] - 1)
    for w in range(n):  # the detour's table entry: no branch, so the loop vectorises
        dx = nodes[w, 0] - xv
        dy = nodes[w, 1] - yv
        x = math.sqrt(dx * dx + dy * dy) + togo[w] - tv
        bucket_of[w] = int(min(max(x, 0.0) / q, ftmax))  # an infinite bound: the last
    for w in range(n):
        if nodes[w, 0] == xv and nodes[w, 1] == yv:  # v itself, or a node at its position
            if w != v:  # never joined
                vis[v, w] = BLOCKED
                vis[w, v] = BLOCKED
            bucket_of[w] = -1
            continue
        j = table[bucket_of[w]]
        bucket_of[w] = j
        cnt[j + 1] += 1
    for j in range(nb):
        cnt[j + 1] += cnt[j]
    for j in range(nb + 1):
        bptr[b, j] = cnt[j]
    for w in range(n):
        j = bucket_of[w]
        if j >= 0:
            order[b, cnt[j]] = w
            cnt[j] += 1
    built[b] = 0
    return blocks


@njit
def _new_pool(cap):
    return (np.empty((4, cap)), np.empty((6, cap), dtype=np.int64), np.zeros(1, dtype=np.int64))


@njit
def _grown_pool(pool, need):
    fl, it, count = pool
    cap = max(2 * fl.shape[1], need)
    f2 = np.empty((4, cap))
    i2 = np.empty((6, cap), dtype=np.int64)
    for f in range(count[0]):
        for k in range(4):
            f2[k, f] = fl[k, f]
        for k in range(6):
            i2[k, f] = it[k, f]
    return (f2, i2, count)


@njit(inline="always")
def _decide(grid, clearance, nodes, vis, radius, spacing, a, b, mlo, mhi, mside, stats):
    """The state of the pair (a, b), cached both ways in ``vis``: blocked without a segment
    test where the landmarks' hop fields prove it (:func:`fuzzygk._geodesic_kernels.apart`,
    counted in ``stats[8]``), else :func:`decide_pair` (counted in ``stats[1]``)."""
    dx = nodes[b, 0] - nodes[a, 0]
    dy = nodes[b, 1] - nodes[a, 1]
    if apart((mlo, mhi, mside), a, b, dx, dy):
        stats[8] += 1
        vis[a, b] = BLOCKED
        vis[b, a] = BLOCKED
        return np.int64(BLOCKED)
    stats[1] += 1
    return np.int64(decide_pair(grid, clearance, nodes, vis, radius, spacing, a, b))


@njit
def _build_bucket(order_b, a0, a1, v, fl, it, used, grid, clearance, nodes, vis, radius,
                  spacing, togo, stats, mlo, mhi, mside):  # fmt: skip
    """Add the states (v -> w) for the visible nodes ``w = order_b[a0:a1]`` (a bucket of
    v's block) to the pool from ``used`` on (there is room); returns the new ``used`` and
    the least detour of those w. The arrays come one by one (a tuple of arrays costs
    reference counts at each call)."""
    xmin = np.inf
    for a in range(a0, a1):
        w = np.int64(order_b[a])
        s = np.int64(vis[v, w] & STATE)
        if s == UNKNOWN:
            s = _decide(grid, clearance, nodes, vis, radius, spacing, v, w, mlo, mhi, mside, stats)
        vis[v, w] = np.uint8(s | SEEN)
        if s != VISIBLE:
            continue
        dx = nodes[w, 0] - nodes[v, 0]
        dy = nodes[w, 1] - nodes[v, 1]
        fl[LEN, used] = math.hypot(dx, dy)
        xmin = min(xmin, fl[LEN, used] + togo[w] - togo[v])
        fl[HEAD, used] = heading(dx, dy)
        fl[DIST, used] = np.inf
        fl[KEY, used] = np.inf
        it[SRC, used] = v
        it[DST, used] = w
        it[PRED, used] = -1
        it[NEXT, used] = 0
        it[CLOSED, used] = 0
        it[LINK, used] = NOT_KEPT
        used += 1
    return used, xmin


@njit
def _build_buckets(blocks, b, v, j, pool, sight, togo, lo, stats):
    """Add v's visible states of its block ``b``'s buckets not yet built, to ``j``, to the
    pool (:func:`_build_bucket`, the pool grown as needed); returns the pool."""
    grid, clearance, nodes, vis, radius, spacing, _, marks = sight
    mlo, mhi, mside = marks
    _, order, bptr, vstart, vcnt, vmin, built, _ = blocks
    for jj in range(built[b], j + 1):
        a0, a1 = bptr[b, jj], bptr[b, jj + 1]
        if pool[2][0] + a1 - a0 > pool[0].shape[1]:
            pool = _grown_pool(pool, pool[2][0] + a1 - a0)
        fl, it, count = pool
        used, xmin = _build_bucket(
            order[b], a0, a1, v, fl, it, count[0], grid, clearance, nodes, vis, radius,
            spacing, togo, stats, mlo, mhi, mside,
        )  # fmt: skip
        vstart[b, jj], vcnt[b, jj], count[0] = count[0], used - count[0], used
        vmin[b, jj] = max(xmin, lo[jj])
        built[b] = jj + 1
    return pool


@njit
def _pop_next(hf, hi, fl, it, stats):
    """Pop what the search does next: ``(e, key, closed)``, ``e`` the state to expand
    (``closed``: popped and closed here) or the state of a continuation (-1 the start's),
    -2 when the heap is empty, and the key it was popped with. Stale entries (closed, or
    pushed again at a lower key) are dropped."""
    for _ in range(heap_size(hf, hi)):
        k, item = pop(hf, hi)
        if item < 0:  # continuation of state -(item + 2)
            return -(item + 2), k, False
        if it[CLOSED, item] != 0 or k > fl[KEY, item]:
            stats[6] += 1
            continue  # stale entry
        it[CLOSED, item] = 1
        stats[0] += 1
        return item, k, True
    return np.int64(-2), -np.inf, False


@njit
def _dominated(e, fl, it, kept, r):
    """Whether the state ``e``, just closed, is dominated by a state closed before it at
    the same node: one arrived at cost ``d1`` heading ``h1`` with ``d1 + 2 r |h1 - h| <= d``
    (``d``, ``h`` those of ``e``) reaches every successor at no more cost than ``e`` (eq. 3:
    the turn from ``h1`` is at most ``|h1 - h|`` more than the turn from ``h``). Otherwise
    ``e`` joins the node's kept states (``kept[v]``, linked through ``LINK``; the first
    :data:`DOMINANCE_SCAN` are compared)."""
    v = it[DST, e]
    d = fl[DIST, e]
    h = fl[HEAD, e]
    k = kept[v]
    for _ in range(DOMINANCE_SCAN):
        if k < 0:
            break
        if k != e and fl[DIST, k] + turning_price(abs_difference(fl[HEAD, k], h), r) <= d:
            return True
        k = it[LINK, k]
    if it[LINK, e] == NOT_KEPT:  # (closed again after it was reached for less: kept already)
        it[LINK, e] = kept[v]
        kept[v] = e
    return False


@njit
def _search(sight, cost, buckets, blocks, pool, stats, run, budget):
    """The passes: expand a state or a continuation, pop the next (module docstring), until
    the goal is popped, the heap runs out or this call's ``budget`` of work (passes plus
    segment tests) is spent. ``run`` is ``(hf, hi, at, key)``: the heap, ``at`` = (the state
    to expand, the start's next bucket, passes so far) and ``key`` = (the key it was popped
    with,), where the next call goes on. Returns ``(found, blocks, pool, run)``, ``found``
    the state into the goal, -1 when there is none, :data:`PAUSED` when the budget ran out.
    The relaxation stays inline: numba counts a reference per array at each call of a helper
    taking arrays, and a relaxation helper made the search 25 % slower on maps/env2; building
    the buckets (:func:`_build_buckets`) and popping (:func:`_pop_next`) happen once a pass."""
    grid, clearance, nodes, vis, radius, spacing, prune_checks, marks = sight
    mlo, mhi, mside = marks
    (togo, aim, goal), r, start, start_heading = cost
    lo = buckets[0]
    nb = lo.shape[0] - 1
    blk, _, bptr, vstart, vcnt, vmin, built, _ = blocks
    hf, hi, at, key, kept = run
    e, start_next, pop_key = at[0], at[1], key[0]  # e = -1: the start
    spent = stats[1] + at[2] + budget  # segment tests plus passes, when the budget is spent
    reopen = lo[0] < 0.0  # an inconsistent bound: states may be reached again for less
    passes = nodes.shape[0] ** 2 * (nb + 1) * (4 if reopen else 1) + 1  # n * n states, nb conts.
    for _ in range(passes - at[2]):
        if stats[1] + at[2] >= spent:
            at[0], at[1], key[0] = e, start_next, pop_key
            return PAUSED, blocks, pool, (hf, hi, at, key, kept)
        at[2] += 1
        fl, it, _ = pool
        u, v = (-1, start) if e < 0 else (it[SRC, e], it[DST, e])
        de, eh = (0.0, start_heading) if e < 0 else (fl[DIST, e], fl[HEAD, e])
        j = start_next if e < 0 else it[NEXT, e]
        if blk[v] < 0:
            blocks = _sort_block(blocks, v, nodes, togo, buckets, vis, stats)
        b = blk[v]
        for _ in range(nb):
            while j < nb and (bptr[b, j] == bptr[b, j + 1] or (j < built[b] and vcnt[b, j] == 0)):
                j += 1  # no node, or no visible node, in bucket j
            if j >= nb:
                break
            # a lower bound on the key of every successor in buckets j, j + 1, ...
            bound = de + togo[v] + (vmin[b, j] if j < built[b] else lo[j]) - BOUND_SLACK
            if bound > pop_key:  # the rest waits as a continuation
                hf, hi = push_entry(hf, hi, bound, -(e + 2))
                stats[3] += 1
                break
            if built[b] <= j:
                pool = _build_buckets(blocks, b, v, j, pool, sight, togo, lo, stats)
                fl, it, _ = pool
            for f in range(vstart[b, j], vstart[b, j] + vcnt[b, j]):
                w = it[DST, f]
                stats[4] += 1
                if w == u or (it[CLOSED, f] != 0 and not reopen):
                    continue
                if u >= 0:
                    sv = np.int64(vis[u, w] & STATE)
                    if sv == UNKNOWN and prune_checks:
                        sv = _decide(
                            grid, clearance, nodes, vis, radius, spacing, u, w, mlo, mhi, mside,
                            stats,
                        )  # fmt: skip
                    vis[u, w] = np.uint8(sv | SEEN)
                    if sv == VISIBLE:
                        continue  # the shortcut u -> w
                hd = fl[HEAD, f]
                if e < 0:
                    d = fl[LEN, f] + first_turning_price(hd, start_heading, r)
                else:
                    d = move_cost(de, fl[LEN, f], hd, eh, r)
                if d < fl[DIST, f]:
                    k = state_key(d, togo[w], aim[w], w == goal, hd, r)
                    if k == np.inf:  # w cannot reach the goal (its bound is infinite)
                        continue
                    if it[CLOSED, f] != 0:  # reached again at less cost: open again
                        it[CLOSED, f] = 0
                        it[NEXT, f] = 0
                    fl[DIST, f] = d
                    fl[KEY, f] = k
                    it[PRED, f] = e
                    hf, hi = push_entry(hf, hi, k, f)
                    stats[5] += 1
            j += 1
        if e < 0:
            start_next = j
        else:
            it[NEXT, e] = j
        e, pop_key, closed = _pop_next(hf, hi, pool[0], pool[1], stats)
        if closed and pool[1][DST, e] == goal:
            return e, blocks, pool, (hf, hi, at, key, kept)
        if e == -2:
            break
        if closed and _dominated(e, pool[0], pool[1], kept, r):
            pool[1][NEXT, e] = nb  # nothing to relax: a kept state does it as well
            stats[7] += 1
    return -1, blocks, pool, (hf, hi, at, key, kept)


@njit
def lazy_guide_begin(nodes, goal, bucket, known, bound, slack, marks):
    """The state of a lazy guide search over ``nodes`` toward node ``goal`` that has not
    started: ``(vis, stats, buckets, to_goal, blocks, pool, run)`` (the module
    docstring; ``run`` as :func:`_search` takes it, its heap empty). ``known`` is an
    (n, n) matrix of pair states of earlier searches over the same nodes but the first
    two (:class:`fuzzygk.memo.SearchMemo`): the search reads and extends it in place, its
    rows and columns 0 and 1 (start and goal) reset first; any other shape: a fresh
    matrix. ``bound`` (n,), when given, is a lower bound on each node's guide length to the
    goal in place of the straight line (:mod:`fuzzygk._geodesic_kernels`), consistent to
    within ``slack`` (> 0: states reached again for less are opened again, detours start at
    ``-slack``); an empty array: the straight line. ``marks`` = ``(lo, hi, side)`` of
    :func:`fuzzygk._geodesic_kernels.node_marks_kernel` (hop fields with no columns: none)
    proves pairs blocked without a segment test. The search sets :data:`SEEN` in
    ``vis[v, w]`` where it read the state of (v, w); :func:`looked_up_visible_pairs` clears
    it."""
    n = nodes.shape[0]
    if known.shape[0] == n and known.shape[1] == n:
        vis = known
        for k in range(n):
            for a in range(min(2, n)):
                vis[a, k] = UNKNOWN
                vis[k, a] = UNKNOWN
    else:
        vis = np.zeros((n, n), dtype=np.uint8)
    stats = np.zeros(9, dtype=np.int64)
    buckets = detour_buckets(nodes, bucket)
    togo, aim, gi = goal_terms(nodes, goal)
    if bound.shape[0] == n:
        togo = bound.copy()
        if slack > 0.0:
            buckets[0][0] = -slack  # bucket 0 holds the detours below its top
    blocks = _new_blocks(n, buckets[0].shape[0] - 1)
    hf, hi = new_heap(16 * n)
    at = np.array([-1, 0, 0], dtype=np.int64)
    run = (hf, hi, at, np.full(1, -np.inf), np.full(n, -1, dtype=np.int64))
    return vis, stats, buckets, (togo, aim, gi), blocks, _new_pool(16 * n), run, marks


@njit
def lazy_guide_step(grid, clearance, nodes, radius, spacing, start, start_heading, r,
                    prune_checks, state, budget):  # fmt: skip
    """Go on with the search ``state`` (:func:`lazy_guide_begin`) for at most ``budget``
    passes and segment tests. Returns ``(found, state)``: ``found`` the state into the goal,
    -1 when the goal is unreachable, :data:`PAUSED` when the search is not done."""
    vis, stats, buckets, to_goal, blocks, pool, run, marks = state
    sight = (grid, clearance, nodes, vis, radius, spacing, prune_checks, marks)
    cost = (to_goal, r, start, start_heading)
    found, blocks, pool, run = _search(sight, cost, buckets, blocks, pool, stats, run, budget)
    return found, (vis, stats, buckets, to_goal, blocks, pool, run, marks)


@njit
def lazy_guide_end(state, found, start, start_heading, r):
    """``(path, cost, length, turning)`` of a search ``state`` that ended with ``found``
    (:func:`lazy_guide_step`): the node indices from the start, empty with infinite costs
    when the goal was not found."""
    pool = state[5]
    if found < 0:
        return np.empty(0, dtype=np.int64), np.inf, np.inf, np.inf
    fl, it, count = pool
    states = (it[PRED], it[DST], fl[LEN], fl[HEAD])
    path, length, turning = walk_back(found, states, count[0], start, start_heading, r)
    return path, fl[DIST, found], length, turning


@njit
def lazy_guide_first(grid, clearance, nodes, radius, spacing, start, goal, start_heading, r,
                     bucket, prune_checks, budget, known, bound, slack, marks):  # fmt: skip
    """A lazy guide search started (:func:`lazy_guide_begin`) and run for at most ``budget``
    passes and segment tests (:func:`lazy_guide_step`), in one call: a search that ends
    within it loads and runs one kernel. Returns ``(found, path, cost, length, turning,
    state)``: the path and costs of :func:`lazy_guide_end` unless ``found`` is
    :data:`PAUSED` (then empty and infinite: go on with ``state``)."""
    state = lazy_guide_begin(nodes, goal, bucket, known, bound, slack, marks)
    found = np.int64(-1)
    if start == goal:  # already there
        found = np.int64(-4)
    elif state[3][0][start] == np.inf:  # its bound says no guide leaves the start
        found = np.int64(-1)
    else:
        found, state = lazy_guide_step(
            grid, clearance, nodes, radius, spacing, start, start_heading, r, prune_checks,
            state, budget,
        )  # fmt: skip
    if found == -4:
        path = np.full(1, start, dtype=np.int64)
        return found, path, 0.0, 0.0, 0.0, state
    if found == PAUSED:
        return found, np.empty(0, dtype=np.int64), np.inf, np.inf, np.inf, state
    path, cost, length, turning = lazy_guide_end(state, found, start, start_heading, r)
    return found, path, cost, length, turning, state


@njit
def looked_up_visible_pairs(vis, blk):
    """(E, 2) int64 pairs i < j whose state the search read (:data:`SEEN` either way)
    and that are visible, row-major: the pairs this search tested and found visible, as if
    it had started from nothing (:func:`lazy_guide_begin`). Clears :data:`SEEN`. The search
    reads only rows of nodes that have been current (``blk[v] >= 0``: a bucket's node, or a
    state's previous node), so only those rows are looked at."""
    n = vis.shape[0]
    keys = np.empty(16, dtype=np.int64)
    m = 0
    for v in range(n):
        if blk[v] < 0:
            continue
        for w in range(n):
            s = vis[v, w]
            if s & SEEN == 0:
                continue
            vis[v, w] = s & STATE
            if s & STATE != VISIBLE:
                continue
            if m == keys.shape[0]:  # (a pair read both ways comes twice: one is dropped)
                grown = np.empty(2 * m, dtype=np.int64)
                grown[:m] = keys
                keys = grown
            keys[m] = min(v, w) * n + max(v, w)
            m += 1
    keys = np.sort(keys[:m])
    out = np.empty((m, 2), dtype=np.int64)
    k = 0
    for i in range(m):
        if i > 0 and keys[i] == keys[i - 1]:
            continue
        out[k, 0] = keys[i] // n
        out[k, 1] = keys[i] % n
        k += 1
    return out[:k]


@njit
def no_marks(n):
    """Hop-field marks that prove nothing (no fields), for ``n`` nodes."""
    return (np.zeros((n, 0), dtype=np.int64), np.zeros((n, 0), dtype=np.int64), 1.0)


@njit
def lazy_guide_kernel(
    grid, clearance, nodes, radius, spacing, start, goal, start_heading, r, bucket, prune_checks
):
    """The minimum of :func:`fuzzygk._graph_kernels.guide_kernel` on the visibility graph
    of ``nodes``, testing only the pairs the search needs (see the module docstring): the
    search of :func:`lazy_guide_first` with no limit, in one call.

    Returns
    -------
    path : (G,) int64 node indices, empty when the goal is unreachable
    cost, length, turning : float
    vis : (n, n) uint8, ``VISIBLE`` / ``BLOCKED`` for every tested pair, else ``UNKNOWN``
    stats : (9,) int64
        states expanded, pairs tested with :func:`segment_clear_kernel`, nodes that have
        been current, continuations pushed, relaxations, states pushed, stale heap entries,
        states dominated (closed, not expanded: :func:`_dominated`), pairs proved blocked by
        the hop fields (no segment test)
    """
    _, path, cost, length, turning, state = lazy_guide_first(
        grid, clearance, nodes, radius, spacing, start, goal, start_heading, r, bucket,
        prune_checks, np.int64(1 << 62), np.zeros((0, 0), dtype=np.uint8), np.empty(0), 0.0,
        no_marks(nodes.shape[0]),
    )  # fmt: skip
    vis = state[0]
    for i in range(vis.shape[0]):
        for j in range(vis.shape[1]):
            vis[i, j] &= STATE
    return path, cost, length, turning, vis, state[1]
