"""The footprint kernels against the plain references in tests/naive_footprint.py."""

import math

import numpy as np
import pytest

from fuzzygk import footprint as fp
from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError
from tests import naive_footprint as naive


def random_grid(rng, h=40, w=50, n_blocks=6):
    g = np.zeros((h, w), np.uint8)
    for _ in range(n_blocks):
        r, c = rng.integers(0, h), rng.integers(0, w)
        g[r : r + rng.integers(1, 8), c : c + rng.integers(1, 8)] = 1
    return g


def test_rect_collision_matches_separating_axis_reference():
    rng = np.random.default_rng(1)
    agree = hits = 0
    for _ in range(25):
        g = random_grid(rng)
        for _ in range(40):
            x, y = rng.uniform(-2, 52), rng.uniform(-2, 42)
            a = rng.uniform(-math.pi, math.pi)
            L, W = rng.uniform(0.5, 9), rng.uniform(0.5, 9)
            want = naive.rect_collides(g, x, y, a, L, W)
            got = fp.footprint_collides(g, x, y, a, L, W)
            assert got == want, (x, y, a, L, W)
            agree += 1
            hits += want
    # both outcomes were exercised
    assert 0.2 * agree < hits < 0.9 * agree


def test_rect_scan_skipping_free_cells_by_the_clearance_map_answers_the_same(movingai):
    """rect_collides_skipping jumps over the cells of a row the clearance map proves free;
    its answer equals the scan of every cell (itself the separating-axis reference's, which
    is checked where it is quick) on random grids and beside real walls (a MovingAI map
    upscaled 4 times), for robots of 0.5 to 40 cells."""
    from fuzzygk import _footprint_kernels as fk
    from fuzzygk.maps import load_map

    rng = np.random.default_rng(5)
    real = np.ascontiguousarray(load_map(movingai / "den312d.map", upscale=4).grid)
    hits = total = 0
    for trial in range(24):
        if trial % 4 == 0:
            g = real
        elif trial % 4 == 1:  # lone obstacle cells: one in a row is often the only one hit
            g = (rng.random((60, 80)) < 0.004).astype(np.uint8)
        else:
            g = random_grid(rng, h=60, w=80, n_blocks=3 + trial % 5)
        c = clearance_map(g)
        h, w = g.shape
        for _ in range(200):
            x, y = rng.uniform(-2, w + 1), rng.uniform(-2, h + 1)
            a = rng.uniform(-math.pi, math.pi)
            L, W = rng.uniform(0.5, 40), rng.uniform(0.5, 40)
            want = fk.rect_collides(g, x, y, a, L, W)  # every cell looked at
            if max(L, W) < 9 and g is not real:  # quick for the plain Python reference
                assert want == naive.rect_collides(g, x, y, a, L, W)
            assert fk.rect_collides_skipping(g, c, x, y, a, L, W) == want, (trial, x, y, a, L, W)
            total += 1
            hits += want
    assert 0.2 * total < hits < 0.9 * total


def test_rect_exact_cases():
    g = np.zeros((30, 30), np.uint8)
    g[10, 20] = 1  # square [19.5, 20.5] x [9.5, 10.5]
    # 4 x 4 axis-aligned robot (heading pi/2 -> facing +x) centred at (17, 10): right edge x = 19
    assert not fp.footprint_collides(g, 17.0, 10.0, math.pi / 2, 4, 4)
    assert fp.footprint_collides(g, 17.5, 10.0, math.pi / 2, 4, 4)  # touches x = 19.5
    assert not fp.footprint_collides(g, 17.49, 10.0, math.pi / 2, 4, 4)
    # leaving the map
    assert fp.footprint_collides(g, 1.4, 5.0, 0.0, 4, 4)
    assert not fp.footprint_collides(g, 1.5, 5.0, 0.0, 4, 4)


def test_step_sweep_catches_a_thin_wall_between_poses():
    g = np.zeros((40, 40), np.uint8)
    g[:, 20] = 1  # a one-cell wall
    a = math.pi / 2  # facing +x
    assert not fp.footprint_collides(g, 12, 20, a, 4, 4)
    assert not fp.footprint_collides(g, 28, 20, a, 4, 4)
    assert fp.step_collides(g, (12, 20, a), (28, 20, a), 4, 4)
    assert not fp.step_collides(g, (12, 20, a), (16, 20, a), 4, 4)


def test_step_sweep_checks_the_end_pose():
    g = np.zeros((40, 40), np.uint8)
    g[20, 17] = 1  # the square x in [16.5, 17.5]
    a = math.pi / 2  # facing +x; a 4 x 4 robot's front edge is 2 cells ahead of its centre
    # from (10, 20) to (14.5, 20): only the end pose touches (its edge at x = 16.5); the
    # sub-poses before it, 0.5 cells apart, end at x = 14 + 2 = 16.0
    assert fp.footprint_collides(g, 14.5, 20, a, 4, 4)
    assert not fp.footprint_collides(g, 14.0, 20, a, 4, 4)
    assert fp.step_collides(g, (10, 20, a), (14.5, 20, a), 4, 4)
    assert not fp.step_collides(g, (10, 20, a), (14.4, 20, a), 4, 4)


def test_step_sweep_checks_the_turn_in_place():
    g = np.zeros((40, 40), np.uint8)
    g[10, 15] = 1
    # a long thin robot at (10, 10) facing +y; turning to +x swings its nose through (15, 10)
    assert not fp.footprint_collides(g, 10, 10, 0.0, 12, 2)
    assert not fp.footprint_collides(g, 10, 10 + 1e-9, 0.0, 12, 2)
    assert fp.footprint_collides(g, 10, 10, math.pi / 2, 12, 2)
    g2 = np.zeros((40, 40), np.uint8)
    g2[14, 14] = 1  # hit only mid-rotation (at 45 degrees), not at either end
    assert not fp.footprint_collides(g2, 10, 10, 0.0, 12, 2)
    assert not fp.footprint_collides(g2, 10, 10, math.pi / 2, 12, 2)
    assert fp.step_collides(g2, (10, 10, 0.0), (10, 10, math.pi / 2), 12, 2)


def test_ray_distance_matches_marching_reference():
    rng = np.random.default_rng(2)
    for _ in range(15):
        g = random_grid(rng)
        for _ in range(30):
            x, y = rng.uniform(0, 49), rng.uniform(0, 39)
            if g[int(math.floor(y + 0.5)), int(math.floor(x + 0.5))]:
                continue
            a = rng.uniform(-math.pi, math.pi)
            want = naive.ray_distance(g, x, y, a, 30.0)
            got = fp.ray_distance(g, x, y, a, 30.0)
            assert got == pytest.approx(want, abs=2e-3)


def test_footprint_clearance_is_a_tight_lower_bound():
    """The footprint clearance (each step's clearance column) against the exact distance."""
    rng = np.random.default_rng(3)
    checked, worst = 0, 0.0
    for _ in range(6):
        g = random_grid(rng, 30, 30, 4)
        c = clearance_map(g)
        for _ in range(10):
            x, y, a = rng.uniform(5, 25), rng.uniform(5, 25), rng.uniform(-3, 3)
            if naive.rect_collides(g, x, y, a, 4, 3):
                continue
            exact = naive.footprint_distance(g, x, y, a, 4, 3)
            got = fp.footprint_clearance(c, x, y, a, 4, 3)
            # the kernel's own estimate, computed plainly: equal to rounding
            plain = naive.footprint_clearance(c, x, y, a, 4, 3, fp.CLEARANCE_SPACING)
            assert got == pytest.approx(plain, abs=1e-12)
            assert got <= exact + 1e-9
            # at most 2 sqrt(0.5) (the sample's offset from its cell centre, twice) +
            # sqrt(0.5) - 0.5 (the cell clearance's slack) + 0.25 (half the spacing) low
            assert got >= exact - (2 * math.sqrt(0.5) + math.sqrt(0.5) - 0.5 + 0.25)
            worst = max(worst, exact - got)
            checked += 1
    assert checked > 20
    assert 0.3 < worst < 1.871  # the slack is used, and the bound is not loose by a cell


def test_footprint_on_grid_answers_as_the_checked_functions():
    """The planner's fast path: the same kernels, checked once, the same answers."""
    rng = np.random.default_rng(5)
    g = random_grid(rng)
    c = clearance_map(g)
    on = fp.FootprintOnGrid(g, 4, 3, clearance=c)
    out = np.empty(6)
    collided = 0
    for _ in range(200):
        x, y, a = rng.uniform(3, 47), rng.uniform(3, 37), rng.uniform(-3.2, 3.2)
        x1, y1, a1 = x + rng.uniform(-4, 4), y + rng.uniform(-4, 4), a + rng.uniform(-1, 1)
        hit = on.collides(x, y, a)
        assert (
            hit == fp.footprint_collides(g, x, y, a, 4, 3) == naive.rect_collides(g, x, y, a, 4, 3)
        )
        step = on.step_collides(x, y, a, x1, y1, a1)
        assert step == fp.step_collides(g, (x, y, a), (x1, y1, a1), 4, 3)
        collided += step
        assert on.clearance(x, y, a, 20.0) == fp.footprint_clearance(c, x, y, a, 4, 3, 20.0)
        on.sense(x, y, a, 2.0, 30.0, out)
        want = fp.obstacle_distances(g, x, y, a, 2.0, 4, 3, 30.0)
        assert out.tolist() == [want.FL, want.FR, want.LFN, want.RFN, want.LFE, want.RFE]
    assert 20 < collided < 180  # both outcomes exercised


def test_bad_grids_are_input_errors():
    with pytest.raises(InputError, match="non-empty 2-D"):
        fp.footprint_collides(np.zeros(5), 1, 1, 0, 1, 1)
    with pytest.raises(InputError, match="field 'grid'"):
        fp.FootprintOnGrid(np.zeros((3, 3, 3)), 1, 1)
    with pytest.raises(InputError, match="clearance map has shape"):
        fp.FootprintOnGrid(np.zeros((3, 3)), 1, 1, clearance=np.zeros((2, 3)))
    with pytest.raises(InputError, match="length"):
        fp.FootprintOnGrid(np.zeros((3, 3)), 0, 1)
    with pytest.raises(InputError, match="non-empty 2-D"):
        clearance_map(np.zeros((0, 4)))


def naive_far(g, x0, y0, x1, y1, reach, n=64):
    """Every obstacle square (and the ring outside the map) is farther than ``reach`` from
    n + 1 points of the segment (the distance from a point to a unit square, exactly)."""
    ys, xs = np.nonzero(np.pad(g, 1, constant_values=1))
    xs, ys = xs - 1.0, ys - 1.0
    for t in np.linspace(0.0, 1.0, n + 1):
        px, py = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        ddx = np.maximum(np.abs(px - xs) - 0.5, 0.0)
        ddy = np.maximum(np.abs(py - ys) - 0.5, 0.0)
        if np.hypot(ddx, ddy).min() <= reach:
            return False
    return True


def test_clearance_pretest_of_the_swept_check_never_changes_the_answer():
    """With a clearance map the swept check first tries to prove every obstacle square out
    of reach along the step; the answer equals the check without the map (every sub-pose's
    rectangle tested), on open maps where the pre-test often succeeds and beside walls
    where it fails, for robots from 1 to 12 cells."""
    from fuzzygk import _footprint_kernels as fk

    rng = np.random.default_rng(11)
    proven = collided = 0
    for trial in range(12):
        g = random_grid(rng, h=60, w=70, n_blocks=2 + trial % 4)
        if trial % 3 == 0:
            g[30, 10:60] = 1  # a long wall to slide along
        c = clearance_map(g)
        for _ in range(60):
            L, W = rng.uniform(1, 12), rng.uniform(1, 12)
            on = fp.FootprintOnGrid(g, L, W, clearance=c)
            x, y, a = rng.uniform(0, 70), rng.uniform(0, 60), rng.uniform(-3.2, 3.2)
            d, turn = rng.uniform(0, 8), rng.uniform(-1.5, 1.5)
            x1, y1, a1 = x + d * math.sin(a + turn), y + d * math.cos(a + turn), a + turn
            got = on.step_collides(x, y, a, x1, y1, a1)
            assert got == fp.step_collides(g, (x, y, a), (x1, y1, a1), L, W)
            reach = math.hypot(L / 2 + fk.SQUARE_REACH, W / 2 + fk.SQUARE_REACH)
            far = fk._far_along(c, x, y, x1, y1, reach, fk.PRETEST_SPACING)
            proven += far
            if far:  # the pre-test's claim itself: no obstacle square within reach
                assert naive_far(g, x, y, x1, y1, reach)
            collided += got
    assert proven > 50 and 50 < collided < 600  # both paths and both answers exercised
