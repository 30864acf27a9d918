"""The distance-transform kernel against scipy's exact EDT, and the clearance bound."""

import math

import numpy as np
import pytest
from scipy import ndimage

from fuzzygk import clearance
from fuzzygk.clearance import HALF_CELL_DIAGONAL, center_distance_map, clearance_map
from fuzzygk.errors import InputError
from fuzzygk.maps import load_map


def scipy_center_distance(grid):
    padded = np.pad(grid == 0, 1, constant_values=False)
    return ndimage.distance_transform_edt(padded)[1:-1, 1:-1]


def test_matches_scipy_edt_on_random_and_real_maps(movingai):
    from fuzzygk.maps import load_map

    rng = np.random.default_rng(0)
    grids = [(rng.random((37, 53)) < p).astype(np.uint8) for p in (0.0, 0.01, 0.1, 0.5)]
    grids.append(load_map(movingai / "den312d.map").grid)
    grids.append(load_map(movingai / "Berlin_1_256.map").grid)
    for g in grids:
        np.testing.assert_allclose(center_distance_map(g), scipy_center_distance(g), atol=1e-9)


def test_hand_cases():
    g = np.zeros((5, 7), np.uint8)
    d = center_distance_map(g)
    # an empty map: the nearest obstacle is the ring outside it
    assert d[2, 3] == 3.0 and d[0, 0] == 1.0 and d[2, 0] == 1.0
    g[2, 3] = 1
    d = center_distance_map(g)
    assert d[2, 3] == 0.0 and d[1, 2] == math.sqrt(2)
    c = clearance_map(g)
    assert c[2, 3] == 0.0
    assert c[2, 2] == 1.0 - HALF_CELL_DIAGONAL


def test_exact_on_thin_full_and_empty_grids():
    """The squared distances are integers: the kernel equals scipy's EDT exactly (==), and
    clearance_map equals the bound computed from it, on grids of one row or column, with
    no free cell, no obstacle, or a random few."""
    rng = np.random.default_rng(1)
    for shape in [(1, 1), (1, 9), (8, 1), (2, 31), (37, 53)]:
        for p in (0.0, 0.05, 0.5, 1.0):
            g = (rng.random(shape) < p).astype(np.uint8)
            ref = scipy_center_distance(g)
            assert np.array_equal(center_distance_map(g), ref), (shape, p)
            want = np.maximum(ref - HALF_CELL_DIAGONAL, 0.0)
            assert np.array_equal(clearance_map(g), want), (shape, p)


def test_read_only_and_bool_grids_give_the_same_map():
    g = np.zeros((6, 9), dtype=bool)
    g[2, 3:7] = True
    want = clearance_map(g.astype(np.uint8))
    ro = g.astype(np.uint8)
    ro.flags.writeable = False
    assert np.array_equal(clearance_map(ro), want)
    assert np.array_equal(clearance_map(g), want)


@pytest.mark.parametrize("threads", [2, 3, 4])
def test_threaded_blocks_give_the_one_call_numbers(movingai, monkeypatch, threads):
    """A map above THREADED_CELLS is cut into blocks of columns, then rows, on threads: the
    same numbers, to the bit, as one kernel call and as scipy (odd sizes: blocks unequal)."""
    g = np.ascontiguousarray(load_map(movingai / "Berlin_1_256.map", upscale=5).grid)
    g = g[:1023, :1031].copy()  # 1.05 M cells, odd sides
    assert g.size >= clearance.THREADED_CELLS
    monkeypatch.setattr(clearance, "_threads", lambda cells: threads)
    assert clearance._blocks(1031, threads)[-1][1] == 1031
    want = clearance._k.distance_map(g, clearance.HALF_CELL_DIAGONAL)
    np.testing.assert_array_equal(clearance.clearance_map(g), want)
    np.testing.assert_allclose(
        clearance.center_distance_map(g), scipy_center_distance(g), rtol=0, atol=1e-9
    )


def test_thread_count_rule(monkeypatch):
    monkeypatch.delenv("FUZZYGK_THREADS", raising=False)
    assert clearance._threads(clearance.THREADED_CELLS - 1) == 1
    monkeypatch.setattr(clearance.os, "sched_getaffinity", lambda pid: {0, 1, 2, 3, 4, 5, 6, 7})
    assert clearance._threads(clearance.THREADED_CELLS) == clearance.MAX_THREADS
    monkeypatch.setattr(clearance.os, "sched_getaffinity", lambda pid: {0, 1})
    assert clearance._threads(1 << 24) == 2
    monkeypatch.setenv("FUZZYGK_THREADS", "1")
    assert clearance._threads(1 << 24) == 1
    monkeypatch.setenv("FUZZYGK_THREADS", "3")
    assert clearance._threads(1 << 24) == 2  # never more than the CPUs
    for bad in ("0", "two", "-1", ""):
        monkeypatch.setenv("FUZZYGK_THREADS", bad)
        with pytest.raises(InputError, match="FUZZYGK_THREADS"):
            clearance._threads(1 << 24)
    assert clearance._threads(10) == 1  # small maps never read it
    assert clearance._blocks(10, 3) == [(0, 3), (3, 6), (6, 10)]
    assert clearance._blocks(2, 4) == [(0, 1), (1, 2)]


def test_kernel_grid_copies_only_a_read_only_grid():
    """The grid every kernel reads (fuzzygk.checks.kernel_grid): checked, and a writable
    copy of a read-only one (a map's grid is read-only)."""
    from fuzzygk.checks import kernel_grid

    g = np.zeros((3, 4), np.uint8)
    g[1, 2] = 1
    assert kernel_grid(g) is g  # already a writable 0/1 uint8 grid: no copy
    g.setflags(write=False)
    k = kernel_grid(g)
    assert k is not g and k.flags.writeable and np.array_equal(k, g)
    with pytest.raises(InputError, match="2-D"):
        kernel_grid(np.zeros(3))


def test_a_maps_clearance_is_computed_once_and_shared_by_its_scenarios_and_plans():
    """GridMap.clearance: checking the scenario computes it, every plan on the map takes
    that one (its clearance stage then costs nothing), no plan writes into it, and a pickled
    map leaves it behind (a copy computes its own)."""
    import pickle
    from dataclasses import replace

    from fuzzygk.planner import plan
    from fuzzygk.scenario import load_scenario
    from tests.conftest import MAPS

    scn = load_scenario(MAPS / "env2.yaml")
    kept = scn.map.__dict__["_clearance"]  # computed when the scenario was checked
    assert scn.map.clearance is kept
    np.testing.assert_array_equal(kept, clearance_map(scn.map.grid))
    first, again = plan(scn), plan(scn)
    assert np.shares_memory(first.search.clearance, kept)
    assert np.shares_memory(again.search.clearance, kept)
    assert first.table.to_polars().equals(again.table.to_polars())
    np.testing.assert_array_equal(kept, clearance_map(scn.map.grid))  # not written into
    copy = pickle.loads(pickle.dumps(scn.map))
    assert copy == scn.map and "_clearance" not in copy.__dict__
    assert len(pickle.dumps(scn.map)) < scn.map.grid.nbytes + 4096  # not its 8 bytes a cell
    fresh = replace(scn, map=replace(scn.map))  # a map no plan has seen: the stage computes it
    res = plan(fresh)
    assert np.shares_memory(fresh.map.__dict__["_clearance"], res.search.clearance)
    assert not np.shares_memory(kept, res.search.clearance)
    assert res.summary.stage_seconds["clearance"] > 0.0
    assert res.table.to_polars().equals(first.table.to_polars())


def test_tall_and_wide_maps_take_their_own_paths_with_the_same_numbers():
    """65535 rows or more: the column distances as int32 in the result's rows; a side of
    MAX_SIDE or more: the float64 kernels (the envelope's int64 products would not fit).
    Both equal scipy's exact EDT, on one call and on threaded blocks."""
    from fuzzygk import _clearance_kernels as k

    rng = np.random.default_rng(3)
    tall = (rng.random((k.UINT16_ROWS + 3, 3)) < 0.001).astype(np.uint8)
    tall[:, 1] = 0
    assert k.column_store(np.empty(tall.shape))[0].dtype == np.int32
    wide = (rng.random((1, k.MAX_SIDE + 5)) < 0.0001).astype(np.uint8)
    for g in (tall, wide, wide.T.copy()):
        ref = scipy_center_distance(g)
        assert np.array_equal(k.distance_map(g, 0.0), ref)
        assert np.array_equal(clearance._distance_map(g, 0.0), ref)
        want = np.maximum(ref - HALF_CELL_DIAGONAL, 0.0)
        assert np.array_equal(clearance.clearance_map(g), want)
