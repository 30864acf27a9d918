"""The exact swept-disc test (segment_clear_kernel with a grid) against its definition on
long segments, where the bisection rejects and the points they keep for the sweep are used:
:func:`fuzzygk._disc_kernels.segment_free_exact` of the canonically ordered segment (every
square measured) and tests/naive.py, on random grids and a real map, with grazing radii and
radii below half a cell (the in-obstacle reject)."""

from __future__ import annotations

import math

import numba
import numpy as np

from fuzzygk import _disc_kernels as dk
from fuzzygk import _visibility_kernels as vk
from fuzzygk.clearance import clearance_map
from fuzzygk.maps import load_map
from fuzzygk.robot import Robot
from fuzzygk.search_space import markers
from tests import naive
from tests.conftest import MOVINGAI

#: Obstacle squares farther than this from a segment are not measured by _near_distance.
NEAR = 8.0


@numba.njit(cache=False)
def _near_distances(grid, pts):
    """(N,) distances of the segments (N, 4) to the obstacles (_near_distance)."""
    out = np.empty(pts.shape[0])
    for k in range(pts.shape[0]):
        out[k] = _near_distance(grid, pts[k, 0], pts[k, 1], pts[k, 2], pts[k, 3])
    return out


@numba.njit(cache=False)
def _near_distance(grid, ax, ay, bx, by):
    """The distance of segment ab to the obstacles, with segment_free_exact's arithmetic,
    when below NEAR (else NEAR)."""
    h, w = grid.shape
    best = min(NEAR, dk.border_dist(ax, ay, bx, by, h, w))
    x0 = max(int(math.floor(min(ax, bx) - NEAR)), 0)
    x1 = min(int(math.ceil(max(ax, bx) + NEAR)), w - 1)
    y0 = max(int(math.floor(min(ay, by) - NEAR)), 0)
    y1 = min(int(math.ceil(max(ay, by) + NEAR)), h - 1)
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            if grid[y, x] != 0:
                best = min(best, dk.seg_box_dist(ax, ay, bx, by, float(x), float(y)))
    return best


@numba.njit(cache=False)
def _compare(grid, clearance, pts, radii, out):
    """out[k]: 0 when the kernel agrees with segment_free_exact both ways, else 1."""
    for k in range(pts.shape[0]):
        px, py, qx, qy = pts[k, 0], pts[k, 1], pts[k, 2], pts[k, 3]
        r = radii[k]
        ok = vk.segment_clear_kernel(grid, clearance, px, py, qx, qy, r, vk.SAMPLE_SPACING)
        back = vk.segment_clear_kernel(grid, clearance, qx, qy, px, py, r, vk.SAMPLE_SPACING)
        if (px > qx) or (px == qx and py > qy):
            px, qx, py, qy = qx, px, qy, py
        out[k] = int(ok != dk.segment_free_exact(grid, px, py, qx, qy, r) or back != ok)


def _cases(rng, grid, count, longest):
    """Segments (count, 4) of lengths up to ``longest`` with radii (count,): random ones,
    exact grazes, just inside and just outside, below half a cell."""
    h, w = grid.shape
    p = rng.uniform(0.0, [w - 1.0, h - 1.0], size=(count, 2))
    q = p + rng.uniform(-longest, longest, size=(count, 2))
    lattice = rng.random(count) < 0.4  # on the half-cell lattice, some axis-aligned
    p[lattice] = np.round(p[lattice] * 2) / 2
    q[lattice] = np.round(q[lattice] * 2) / 2
    axis = lattice & (rng.random(count) < 0.5)
    q[axis, 1] = p[axis, 1]
    q = np.clip(q, 0.0, [w - 1.0, h - 1.0])
    pts = np.ascontiguousarray(np.column_stack([p, q]))
    d = _near_distances(np.ascontiguousarray(grid, dtype=np.uint8), pts)
    kind = np.arange(count) % 6
    radii = rng.uniform(0.0, 3.0, size=count)
    radii[kind == 1] = d[kind == 1]  # grazing: not clear
    radii[kind == 2] = np.nextafter(d[kind == 2], 0.0)
    radii[kind == 3] = d[kind == 3] - rng.choice([1e-12, 1e-9, 1e-6, 1e-3], size=(kind == 3).sum())
    radii[kind == 4] = d[kind == 4] + rng.choice([1e-12, 1e-9, 1e-6, 1e-3], size=(kind == 4).sum())
    radii[kind == 5] = rng.choice(
        [0.0, 0.1, 0.5, math.sqrt(0.5), 0.71, 0.9], size=(kind == 5).sum()
    )
    keep = (radii >= 0) & (radii < NEAR - 1)
    return pts[keep], np.ascontiguousarray(radii[keep]), d[keep]


def _check(grid, pts, radii):
    c = clearance_map(grid)
    out = np.empty(len(pts), dtype=np.int64)
    _compare(np.ascontiguousarray(grid, dtype=np.uint8), c, pts, radii, out)
    assert not out.any(), pts[out != 0][:5].tolist()
    return c


def test_long_segments_on_random_grids_match_the_definition():
    rng = np.random.default_rng(7)
    outcomes = []
    for trial in range(24):
        h, w = rng.integers(40, 90, size=2)
        g = (rng.random((h, w)) < [0.0005, 0.002, 0.005, 0.02][trial % 4]).astype(np.uint8)
        pts, radii, d = _cases(rng, g, 600, 80.0)
        c = _check(g, pts, radii)
        outcomes.append(d > radii)
        if trial % 4 == 1:  # the plain numpy reference on a few, away from grazing (its
            # arithmetic differs from the kernels' in the last bits)
            far = np.flatnonzero(np.abs(d - radii) > 1e-6)[:25]
            for (px, py, qx, qy), r in zip(pts[far], radii[far], strict=True):
                ok = vk.segment_clear_kernel(g, c, px, py, qx, qy, r, vk.SAMPLE_SPACING)
                assert ok == naive.segment_clear(g, (px, py), (qx, qy), r)
    both = np.concatenate(outcomes)
    assert 0.2 < both.mean() < 0.8  # both answers, many of each


def test_marker_pairs_on_a_real_map_match_the_definition():
    """Pairs of the markers of Berlin_1_256 x2 for the 4 x 4 robot (the guide search's
    nodes), near and far, with their own radius and grazing ones; and random segments."""
    g = load_map(MOVINGAI / "Berlin_1_256.map", upscale=2).grid
    c = clearance_map(g)
    mk = markers(g, Robot(length=4, width=4), clearance=c).points
    rng = np.random.default_rng(11)
    i = rng.integers(0, len(mk), size=3000)
    near = np.argsort(np.hypot(*(mk[:, None, :] - mk[i[:60]][None, :, :]).T), axis=1)
    j = np.concatenate([near[:, :40].ravel(), rng.integers(0, len(mk), size=3000 - 2400)])
    pts = np.ascontiguousarray(np.column_stack([mk[i], mk[j]]))
    d = _near_distances(np.ascontiguousarray(g, dtype=np.uint8), pts)
    radii = np.full(len(pts), 2.0)
    radii[::5] = d[::5]  # grazing
    radii[1::5] = np.minimum(d[1::5], 7.0) - 1e-9
    _check(g, pts, radii)
    clear = (d > radii).sum()
    assert clear > 300 and len(pts) - clear > 1000, clear
    pts, radii, d = _cases(rng, g, 1000, 100.0)
    _check(g, pts, radii)


@numba.njit(cache=False)
def _box_scan_free(grid, ax, ay, bx, by, r):
    """segment_free_exact scanning every cell of the grown bounding box (no row bands)."""
    h, w = grid.shape
    if dk.border_dist(ax, ay, bx, by, h, w) <= r:
        return False
    x0 = max(int(math.floor(min(ax, bx) - r - 0.5)), 0)
    x1 = min(int(math.ceil(max(ax, bx) + r + 0.5)), w - 1)
    y0 = max(int(math.floor(min(ay, by) - r - 0.5)), 0)
    y1 = min(int(math.ceil(max(ay, by) + r + 0.5)), h - 1)
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            if grid[y, x] == 0:
                continue
            if dk.point_seg_dist(float(x), float(y), ax, ay, bx, by) > r + dk.REACH_SLACK:
                continue
            if dk.seg_box_dist(ax, ay, bx, by, float(x), float(y)) <= r:
                return False
    return True


@numba.njit(cache=False)
def _band_differences(grid, pts, radii):
    bad = 0
    for k in range(pts.shape[0]):
        a = dk.segment_free_exact(grid, pts[k, 0], pts[k, 1], pts[k, 2], pts[k, 3], radii[k])
        bad += a != _box_scan_free(grid, pts[k, 0], pts[k, 1], pts[k, 2], pts[k, 3], radii[k])
    return bad


def test_row_bands_of_squares_clear_near_skip_only_far_cells():
    """segment_free_exact (squares_clear_near's row bands) against the whole box, on steep,
    shallow and nearly horizontal segments, on and off the quarter-cell lattice."""
    rng = np.random.default_rng(5)
    for trial in range(16):
        h, w = rng.integers(10, 90, size=2)
        g = (rng.random((h, w)) < [0.01, 0.05, 0.2, 0.5][trial % 4]).astype(np.uint8)
        p = rng.uniform(-0.5, [w - 0.5, h - 0.5], size=(4000, 2))
        q = p + rng.uniform(-50, 50, size=(4000, 2)) * rng.choice([1.0, 0.1], size=(4000, 1))
        lattice = rng.random(4000) < 0.5
        p[lattice] = np.round(p[lattice] * 4) / 4
        q[lattice] = np.round(q[lattice] * 4) / 4
        flat = rng.random(4000) < 0.3
        q[flat, 1] = p[flat, 1] + rng.choice([0.0, 1e-9, 0.25, 1.0], size=flat.sum())
        pts = np.ascontiguousarray(np.column_stack([p, q]))
        radii = rng.choice([0.0, 0.5, 1.0, 2.0, 2.5, 5.0, 12.0], size=4000)
        radii = np.maximum(radii + rng.choice([0.0, 1e-12, -1e-12, 0.1], size=4000), 0.0)
        assert _band_differences(np.ascontiguousarray(g, dtype=np.uint8), pts, radii) == 0
