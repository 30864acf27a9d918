"""fuzzygk._heap against heapq (the order) and tests.naive.SiftHeap (the order of ties)."""

from __future__ import annotations

import heapq

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk import _heap as hp
from tests import naive

N_ITEMS = 12
BY_KEY, RANKED = 0, 1
ops = st.lists(
    st.tuples(
        st.sampled_from(["push", "push", "pop"]),
        st.integers(0, 6),  # key: few values, many ties
        st.integers(0, 2),  # tie
        st.integers(0, N_ITEMS - 1),  # item
    ),
    max_size=80,
)


def run_indexed(order, program):
    """Apply ``program`` to an indexed heap and to the reference; returns their pop
    sequences of (key, item), and what heapq (lazy deletion of stale entries) pops from
    the same entries, removing each time the item the heap popped."""
    heap = hp.new_ranked_heap(N_ITEMS) if order == RANKED else hp.new_indexed_heap(N_ITEMS)
    ref = naive.SiftHeap(ranked=order == RANKED, indexed=True)
    model, current = [], {}
    got, want, model_pops = [], [], []
    for op, key, tie, item in program:
        if op == "push":
            if item in current and key >= current[item][0]:
                continue  # decrease-key only lowers
            if item in current:
                assert hp.in_heap(*heap, item)
                hp.decrease(*heap, item, float(key))
                ref.decrease(item, float(key))
                tie = current[item][1]
            else:
                assert not hp.in_heap(*heap, item)
                hp.push(*heap, float(key), item, float(tie))
                ref.push(float(key), float(tie), item)
            current[item] = (key, tie)
            heapq.heappush(model, (key, tie, item))
        elif current:
            k, it = hp.pop(*heap)
            got.append((k, it))
            want.append(ref.pop())
            while current.get(model[0][2]) != model[0][:2]:
                heapq.heappop(model)  # stale
            mk, _, mi = model[0]
            model_pops.append((float(mk), mi))
            del current[it]
        assert hp.heap_size(*heap) == len(current) == len(ref)
    return got, want, model_pops


@settings(max_examples=200, deadline=None)
@given(ops)
def test_ranked_indexed_heap_pops_in_heapq_order(program):
    got, want, model = run_indexed(RANKED, program)
    assert got == model  # (key, tie, item) is a total order: heapq's order exactly
    assert got == want


@settings(max_examples=200, deadline=None)
@given(ops)
def test_by_key_indexed_heap_pops_keys_in_order_and_ties_as_sifted(program):
    got, want, model = run_indexed(BY_KEY, program)
    assert [k for k, _ in got] == [k for k, _ in model]  # always a least key
    assert got == want  # the ties leave as the sifts put them (the guide searches' order)


@settings(max_examples=200, deadline=None)
@given(ops, st.integers(1, 4))
def test_entry_heap_grows_and_keeps_repeated_items(program, capacity):
    heap = hp.new_heap(capacity)
    ref = naive.SiftHeap(ranked=False, indexed=False)
    model = []
    for op, key, tie, item in program:
        if op == "push":
            heap = hp.push_entry(*heap, float(key), -item - 2)  # any integers, repeated
            ref.push(float(key), float(tie), -item - 2)
            heapq.heappush(model, key)
        elif model:
            k, it = hp.pop(*heap)
            assert (k, it) == ref.pop()
            assert k == heapq.heappop(model)
        assert hp.heap_size(*heap) == len(model)
    rest = [hp.pop(*heap)[0] for _ in range(hp.heap_size(*heap))]
    assert rest == sorted(model)


def test_ranked_ties_break_by_tie_then_item():
    heap = hp.new_ranked_heap(5)
    entries = [(1.0, 2.0, 0), (1.0, 1.0, 3), (1.0, 1.0, 1), (0.5, 9.0, 4), (2.0, 0.0, 2)]
    for key, tie, item in entries:
        hp.push(*heap, key, item, tie)
    hp.decrease(*heap, 2, 1.0)  # now (1.0, 0.0, 2): first of the key-1 entries
    assert [hp.pop(*heap)[1] for _ in range(5)] == [4, 2, 1, 3, 0]
    assert hp.heap_size(*heap) == 0
    assert not any(hp.in_heap(*heap, i) for i in range(5))


def test_unranked_indexed_push_or_decrease():
    heap = hp.new_indexed_heap(3)
    hp.push_or_decrease(*heap, 5.0, 0)
    hp.push_or_decrease(*heap, 4.0, 1)
    hp.push_or_decrease(*heap, 3.0, 0)  # decreases item 0
    assert hp.heap_size(*heap) == 2
    assert [hp.pop(*heap) for _ in range(2)] == [(3.0, 0), (4.0, 1)]


def test_pop_settled_marks_each_item_it_pops_and_says_when_the_heap_is_empty():
    heap = hp.new_indexed_heap(4)
    settled = np.zeros(4, dtype=np.bool_)
    for key, item in ((2.0, 3), (1.0, 0), (3.0, 2)):
        hp.push(*heap, key, item)
    assert hp.pop_settled(*heap, settled) == 0
    assert settled.tolist() == [True, False, False, False]
    assert [hp.pop_settled(*heap, settled) for _ in range(3)] == [3, 2, -1]
    assert settled.tolist() == [True, False, True, True]
