"""One binary min-heap for the searches' open lists (numba kernels, private).

Used by the guide searches (:func:`fuzzygk._graph_kernels.guide_kernel`,
:func:`fuzzygk._lazy_kernels.lazy_guide_kernel`) and the A* baseline
(:func:`fuzzygk.comparison.baselines._astar_kernel.astar_kernel`). The tests compare it with
:mod:`heapq` and with the plain reference ``tests.naive.SiftHeap``.

A heap is a pair of arrays ``(fl, it)``:

* ``fl`` float64: the entries' keys ``fl[:cap]``, in heap order, then for a ranked heap
  each item's second key ``fl[cap + i]``;
* ``it`` int64: a header (:data:`SIZE`, :data:`CAP`, :data:`RANKED_FLAG`,
  :data:`INDEXED`), the entries' items ``it[HEADER:HEADER + cap]`` and, for an *indexed*
  heap of items ``0 .. n - 1``, each item's position ``it[HEADER + cap + i]`` (-1: none).

Two arrays and no more, because numba counts a reference per array each time a
heap is handed to a function: the five arrays of a first version made the sifts 3 times
slower.

**Kinds.** An indexed heap (:func:`new_indexed_heap`, :func:`new_ranked_heap`) holds each
item at most once and can lower its key (:func:`decrease`); it never grows. A heap of
entries (:func:`new_heap`) holds any integers, repeated at will (a search that skips
stale entries when it pops them), and grows (:func:`push_entry`).

**Order.** An entry moves past another (up past its parent, or down past a child; the
right child is taken only when it comes strictly before the left) only when it comes
strictly before it. A ranked heap compares ``(key, second key, item)`` lexicographically,
a total order (A*: f, then h, then the node). Any other heap compares the keys only:
entries with equal keys leave in the order the sifts put them, which the sequence of
operations fixes (the guide searches' order since they were written).
"""

from __future__ import annotations

import numpy as np

from ._numba import njit

#: Header slots of the int array.
SIZE, CAP, RANKED_FLAG, INDEXED = 0, 1, 2, 3
HEADER = 4


@njit
def _heap(cap, n_items, ranked):
    cap = max(cap, 1)
    fl = np.empty(cap + (n_items if ranked else 0))
    it = np.empty(HEADER + cap + n_items, dtype=np.int64)
    it[SIZE] = 0
    it[CAP] = cap
    it[RANKED_FLAG] = ranked
    it[INDEXED] = n_items > 0
    for i in range(HEADER + cap, HEADER + cap + n_items):
        it[i] = -1
    return fl, it


@njit
def new_heap(capacity):
    """An empty heap of entries ordered by key, room for ``capacity``; it grows."""
    return _heap(capacity, 0, False)


@njit
def new_indexed_heap(n_items):
    """An empty indexed heap over the items ``0 .. n_items - 1``, ordered by key."""
    return _heap(n_items, n_items, False)


@njit
def new_ranked_heap(n_items):
    """An empty indexed heap over the items ``0 .. n_items - 1``, ordered by
    ``(key, second key, item)``."""
    return _heap(n_items, n_items, True)


@njit(inline="always")
def heap_size(fl, it):
    """The number of entries."""
    return it[SIZE]


@njit(inline="always")
def in_heap(fl, it, item):
    """Does ``item`` have an entry (indexed heaps only)?"""
    return it[HEADER + it[CAP] + item] >= 0


@njit(inline="always")
def _before(fl, it, ka, ia, kb, ib):
    """Does entry (ka, ia) come strictly before entry (kb, ib)?"""
    if ka != kb:
        return ka < kb
    if it[RANKED_FLAG] == 0:
        return False
    cap = it[CAP]
    if fl[cap + ia] != fl[cap + ib]:
        return fl[cap + ia] < fl[cap + ib]
    return ia < ib


@njit(inline="always")
def _place(fl, it, i, k, item, pos, indexed):
    """Write the entry (k, item) at position ``i``; an indexed heap records ``item``'s new
    position (its slot ``pos + item``)."""
    fl[i] = k
    it[HEADER + i] = item
    if indexed:
        it[pos + item] = i


@njit
def _sift_up(fl, it, i, k, item):
    """Put the entry (k, item) at position ``i`` or above it."""
    pos = HEADER + it[CAP]
    indexed = it[INDEXED] != 0
    while i > 0:
        parent = (i - 1) >> 1
        if not _before(fl, it, k, item, fl[parent], it[HEADER + parent]):
            break
        _place(fl, it, i, fl[parent], it[HEADER + parent], pos, indexed)
        i = parent
    _place(fl, it, i, k, item, pos, indexed)


@njit
def _sift_down(fl, it, i, k, item):
    """Put the entry (k, item) at position ``i`` or below it."""
    size = it[SIZE]
    pos = HEADER + it[CAP]
    indexed = it[INDEXED] != 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        d = c + 1
        if d < size and _before(fl, it, fl[d], it[HEADER + d], fl[c], it[HEADER + c]):
            c = d
        if not _before(fl, it, fl[c], it[HEADER + c], k, item):
            break
        _place(fl, it, i, fl[c], it[HEADER + c], pos, indexed)
        i = c
    _place(fl, it, i, k, item, pos, indexed)


@njit(inline="always")
def push(fl, it, key, item, tie=0.0):
    """Add the entry (key, item) to an indexed heap (``item`` must have no entry yet),
    with the second key ``tie`` in a ranked heap."""
    if it[RANKED_FLAG] != 0:
        fl[it[CAP] + item] = tie
    size = it[SIZE]
    it[SIZE] = size + 1
    _sift_up(fl, it, size, key, item)


@njit(inline="always")
def push_entry(fl, it, key, item):
    """Add the entry (key, item) to a heap of :func:`new_heap`; returns the heap, new
    arrays when it grew."""
    size = it[SIZE]
    if size == it[CAP]:
        cap = 2 * it[CAP]
        fl2 = np.empty(cap)
        it2 = np.empty(HEADER + cap, dtype=np.int64)
        for i in range(size):  # loops: no shape checks to compile
            fl2[i] = fl[i]
        for i in range(HEADER + size):
            it2[i] = it[i]
        it2[CAP] = cap
        fl, it = fl2, it2
    it[SIZE] = size + 1
    _sift_up(fl, it, size, key, item)
    return fl, it


@njit(inline="always")
def decrease(fl, it, item, key):
    """Lower the key of ``item``'s entry to ``key`` (indexed heaps; the second key stays)."""
    _sift_up(fl, it, it[HEADER + it[CAP] + item], key, item)


@njit(inline="always")
def push_or_decrease(fl, it, key, item):
    """:func:`decrease` when ``item`` has an entry, else :func:`push` (unranked indexed
    heaps)."""
    i = it[HEADER + it[CAP] + item]
    if i >= 0:
        _sift_up(fl, it, i, key, item)
    else:
        size = it[SIZE]
        it[SIZE] = size + 1
        _sift_up(fl, it, size, key, item)


@njit(inline="always")
def pop(fl, it):
    """Remove the first entry; returns its (key, item). The heap must not be empty."""
    k0 = fl[0]
    item0 = it[HEADER]
    if it[INDEXED] != 0:
        it[HEADER + it[CAP] + item0] = -1
    size = it[SIZE] - 1
    it[SIZE] = size
    if size > 0:
        _sift_down(fl, it, 0, fl[size], it[HEADER + size])
    return k0, item0


@njit(inline="always")
def pop_settled(fl, it, settled):
    """The head of a search that settles each item once: remove the first entry, mark its
    item in ``settled`` (bool, one per item) and return the item; -1 when the heap is empty."""
    if it[SIZE] == 0:
        return -1
    _, item = pop(fl, it)
    settled[item] = True
    return item
