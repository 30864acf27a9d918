"""fuzzygk.gap: the exact gap between the footprint and the nearest obstacle square, against
hand-computed cases, the brute-force numpy reference on a real ROS map (random poses and
hypothesis), a dense perimeter sampling of tests/naive_footprint.py, and in a real plan's
step table."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzygk import _gap_kernels
from fuzzygk.clearance import clearance_map
from fuzzygk.errors import InputError
from fuzzygk.gap import footprint_gap, footprint_gap_reference
from fuzzygk.maps import load_map
from fuzzygk.planner import plan
from tests import naive_footprint as naive
from tests.conftest import DATA, MAPS

TB3 = DATA / "ros-maps" / "turtlebot3_world" / "map.yaml"


@pytest.fixture(scope="module")
def tb3():
    """The TurtleBot3 world map (384 x 384), its grid and its clearance map."""
    m = load_map(TB3)
    grid = np.array(m.grid, dtype=np.uint8)
    return grid, clearance_map(grid)


def one_cell(shape=(20, 20), at=(10, 10)):
    g = np.zeros(shape, dtype=np.uint8)
    g[at[1], at[0]] = 1
    return g


def both(grid, *pose_and_size):
    """The kernel with the clearance map, without it, and the reference: all three."""
    with_map = footprint_gap(grid, clearance_map(grid), *pose_and_size)
    without = footprint_gap(grid, None, *pose_and_size)
    ref = footprint_gap_reference(grid, *pose_and_size)
    return with_map, without, ref


# hand-computed cases -------------------------------------------------------------------


def test_axis_aligned_rectangle_a_quarter_cell_from_one_obstacle_cell():
    g = one_cell()  # the square [9.5, 10.5] x [9.5, 10.5]
    # heading 0: length 4 along +y; front edge at y = 7.25 + 2 = 9.25, the square's at 9.5
    assert both(g, 10.0, 7.25, 0.0, 4.0, 2.0, 50.0) == (0.25, 0.25, 0.25)
    # heading pi/2: length along +x; the left side (width 2) 0.25 below the square
    assert both(g, 12.0, 8.25, math.pi / 2, 4.0, 2.0, 50.0) == pytest.approx((0.25,) * 3)
    # beside it, the rectangle's corner (10.0 - 0.5 - 0.3, 9.5 - 0.4) to the square's corner
    x, y = 9.2 - 1.0, 9.1 - 2.0  # centre of a 2 x 4 rectangle, heading 0 (width along x)
    assert both(g, x, y, 0.0, 4.0, 2.0, 50.0) == pytest.approx((0.5,) * 3, abs=1e-12)


def test_rotated_rectangle_touching_a_corner_then_moved_off_it():
    g = one_cell()
    a = math.pi / 4  # heading along (1, 1) / sqrt(2)
    f = np.array([math.sin(a), math.cos(a)])
    corner = np.array([9.5, 9.5])  # the square's corner nearest the rectangle
    length, width = 4.0, 3.0
    # the front edge's midpoint on the square's corner: touching is a gap of 0
    x, y = corner - 0.5 * length * f
    assert both(g, x, y, a, length, width, 50.0) == pytest.approx((0.0,) * 3, abs=1e-12)
    # backed off by 0.3 along the heading: the corner is 0.3 from the front edge
    x, y = corner - (0.5 * length + 0.3) * f
    assert both(g, x, y, a, length, width, 50.0) == pytest.approx((0.3,) * 3, abs=1e-12)
    # the rectangle's front-left corner on the square's left edge: touching
    left = np.array([f[1], -f[0]])
    x, y = np.array([9.5, 10.0]) - 0.5 * length * f - 0.5 * width * left
    assert both(g, x, y, a, length, width, 50.0) == pytest.approx((0.0,) * 3, abs=1e-12)


def test_overlap_and_an_obstacle_inside_the_footprint_are_a_gap_of_zero():
    g = one_cell()
    assert both(g, 10.3, 10.2, 0.4, 3.0, 2.0, 50.0) == (0.0, 0.0, 0.0)
    # an 8 x 8 footprint around the cell: no corner near it, the cell strictly inside
    assert both(g, 10.0, 10.0, 0.3, 8.0, 8.0, 50.0) == (0.0, 0.0, 0.0)
    # the perimeter's distance (tests/naive_footprint.py) is not the gap here
    assert naive.footprint_distance(g, 10.0, 10.0, 0.3, 8.0, 8.0) > 2.0


def test_the_map_outside_counts_as_obstacle():
    g = np.zeros((20, 30), dtype=np.uint8)
    # heading 0: width 2 along x; the left side at x = 1.3 - 1 = 0.3, the edge at -0.5
    assert both(g, 1.3, 10.0, 0.0, 4.0, 2.0, 50.0) == pytest.approx((0.8,) * 3)
    # the bottom edge (y = 19.5) below a front edge at 18.0
    assert both(g, 15.0, 16.0, 0.0, 4.0, 2.0, 50.0) == pytest.approx((1.5,) * 3)
    # on the outer edge, and past it
    assert both(g, 0.5, 10.0, 0.0, 4.0, 2.0, 50.0) == (0.0, 0.0, 0.0)
    assert both(g, -3.0, 10.0, 0.0, 4.0, 2.0, 50.0) == (0.0, 0.0, 0.0)


def test_the_gap_is_capped_at_the_range():
    g = one_cell((40, 40), (20, 20))
    assert both(g, 20.0, 10.0, 0.0, 4.0, 2.0, 3.0) == (3.0, 3.0, 3.0)  # the gap is 7.5
    assert both(g, 20.0, 10.0, 0.0, 4.0, 2.0, 7.5 + 1e-9)[2] == pytest.approx(7.5)
    assert both(g, 20.0, 10.0, 0.0, 4.0, 2.0, 0.0) == (0.0, 0.0, 0.0)


def test_bad_input_is_refused_naming_the_field():
    g = one_cell()
    with pytest.raises(InputError, match="clearance"):
        footprint_gap(g, np.zeros((3, 3)), 5.0, 5.0, 0.0, 2.0, 2.0, 5.0)
    with pytest.raises(InputError, match="max_range"):
        footprint_gap(g, None, 5.0, 5.0, 0.0, 2.0, 2.0, -1.0)
    with pytest.raises(InputError, match="heading"):
        footprint_gap(g, None, 5.0, 5.0, math.nan, 2.0, 2.0, 5.0)
    with pytest.raises(InputError, match="width"):
        footprint_gap(g, None, 5.0, 5.0, 0.0, 2.0, 0.0, 5.0)


# a real map ----------------------------------------------------------------------------


def test_kernel_equals_the_reference_on_the_turtlebot3_map(tb3):
    grid, clr = tb3
    rng = np.random.default_rng(7)
    free = np.argwhere(clr > 0.5)
    rows = free[rng.integers(len(free), size=120)]
    positive = 0
    for r, c in rows:
        x, y = c + rng.uniform(-0.5, 0.5), r + rng.uniform(-0.5, 0.5)
        a, length, width = rng.uniform(-math.pi, math.pi), rng.uniform(1, 9), rng.uniform(1, 9)
        cap = rng.uniform(0.5, 12.0)
        ref = footprint_gap_reference(grid, x, y, a, length, width, cap)
        fast = _gap_kernels.footprint_gap(grid, clr, x, y, a, length, width, cap)
        plain = _gap_kernels.footprint_gap(grid, np.zeros((0, 0)), x, y, a, length, width, cap)
        assert fast == pytest.approx(ref, abs=1e-12), (x, y, a, length, width, cap)
        assert plain == pytest.approx(ref, abs=1e-12)
        positive += 0.0 < ref < cap
    assert positive > 20  # the search was measured, not only capped or zero


def test_kernel_is_the_dense_perimeter_distance_where_nothing_overlaps(tb3):
    """tests/naive_footprint.py samples the perimeter (n points a side) and measures each
    sample to every square: the same number up to the samples' spacing."""
    grid, clr = tb3
    rng = np.random.default_rng(3)
    free = np.argwhere(clr > 3.0)
    n = 200
    for r, c in free[rng.integers(len(free), size=40)]:
        x, y, a = float(c), float(r), rng.uniform(-math.pi, math.pi)
        length, width, cap = 6.0, 4.0, 8.0
        gap = _gap_kernels.footprint_gap(grid, clr, x, y, a, length, width, cap)
        dense = naive.footprint_distance(grid, x, y, a, length, width, n=n, reach=cap + 6)
        assert gap <= min(dense, cap) + 1e-12
        assert gap >= min(dense, cap) - 0.5 * length / n - 1e-12


@settings(max_examples=150, deadline=None)
@given(
    x=st.floats(-2.0, 385.0),
    y=st.floats(-2.0, 385.0),
    a=st.floats(-7.0, 7.0),
    length=st.floats(0.05, 12.0),
    width=st.floats(0.05, 12.0),
    cap=st.floats(0.0, 20.0),
)
def test_property_kernel_equals_the_reference_anywhere(tb3, x, y, a, length, width, cap):
    grid, clr = tb3
    ref = footprint_gap_reference(grid, x, y, a, length, width, cap)
    assert 0.0 <= ref <= cap
    assert _gap_kernels.footprint_gap(grid, clr, x, y, a, length, width, cap) == pytest.approx(
        ref, abs=1e-12
    )


@settings(max_examples=100, deadline=None)
@given(
    cells=st.lists(st.tuples(st.integers(0, 11), st.integers(0, 11)), max_size=6),
    x=st.floats(0.0, 11.0),
    y=st.floats(0.0, 11.0),
    a=st.floats(-4.0, 4.0),
    length=st.floats(0.05, 5.0),
    width=st.floats(0.05, 5.0),
)
def test_property_sparse_maps(cells, x, y, a, length, width):
    """Few obstacle cells, thin footprints (a cross of a thin rectangle and a square can
    overlap with no corner of either inside the other)."""
    g = np.zeros((12, 12), dtype=np.uint8)
    for c, r in cells:
        g[r, c] = 1
    got = both(g, x, y, a, length, width, 30.0)
    assert got == pytest.approx((got[2],) * 3, abs=1e-12)


# the step table ------------------------------------------------------------------------


def test_the_step_tables_clearance_is_the_gap_of_each_row():
    res = plan(MAPS / "mk.yaml")
    t, robot = res.table, res.scenario.robot
    grid = np.array(res.scenario.map.grid, dtype=np.uint8)
    cap = res.params.sensor_range * robot.max_speed
    for k in range(len(t)):
        ref = footprint_gap_reference(
            grid, t.x[k], t.y[k], t.angle[k], robot.length, robot.width, cap
        )
        assert t.clearance[k] == pytest.approx(ref, abs=1e-12), k
    assert res.summary.min_clearance == float(np.min(t.clearance)) > 0.0
