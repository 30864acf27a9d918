"""Cells <-> the ROS map frame (fuzzygk.frames): hand-computed cases and round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzygk.errors import InputError
from fuzzygk.frames import (
    MapFrame,
    cells_to_metres,
    grid_to_occupancy,
    heading_to_yaw,
    metres_to_cells,
    occupancy_to_grid,
    quaternion_to_yaw,
    yaw_to_heading,
    yaw_to_heading_deg,
    yaw_to_quaternion,
)


def test_cell_centres_by_hand():
    # 4 rows, 5 cm cells, origin (-1, 2): our row 3 is the OccupancyGrid's row 0
    f = MapFrame(0.05, (-1.0, 2.0, 0.0), 4)
    got = cells_to_metres(f, [[0, 3], [0, 0], [4, 1]])
    want = [[-1.0 + 0.025, 2.0 + 0.025], [-1.0 + 0.025, 2.0 + 0.175], [-1.0 + 0.225, 2.125]]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # the corner of the map (our bottom-left cell's outer corner) is the origin
    np.testing.assert_allclose(cells_to_metres(f, [-0.5, 3.5]), [-1.0, 2.0], atol=1e-12)


def test_env1_start_and_goal_are_exact():
    f = MapFrame(1.0, (0.0, 0.0, 0.0), 500)
    m = cells_to_metres(f, [[10, 10], [490, 490]])
    assert m.tolist() == [[10.5, 489.5], [490.5, 9.5]]
    assert metres_to_cells(f, m).tolist() == [[10.0, 10.0], [490.0, 490.0]]


def test_rotated_origin_by_hand():
    # a quarter turn: the grid's columns run along +y of the map
    f = MapFrame(2.0, (10.0, 0.0, math.pi / 2), 1)
    # cell (0, 0) is 1 m along the grid's x and 1 m along its y: (-1, 1) after the turn
    np.testing.assert_allclose(cells_to_metres(f, [0, 0]), [10.0 - 1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(cells_to_metres(f, [1, 0]), [10.0 - 1.0, 3.0], atol=1e-12)


def test_headings_by_hand():
    f = MapFrame(1.0, (0.0, 0.0, 0.0), 10)
    # paper heading 0 points down the rows (+y cells) = -y in the map: yaw -90 deg
    assert heading_to_yaw(f, 0.0) == pytest.approx(-math.pi / 2)
    # heading 90 deg points along +x cells = +x in the map
    assert heading_to_yaw(f, math.pi / 2) == pytest.approx(0.0)
    # env1's start heading 60 deg is -30 deg in the map
    assert math.degrees(heading_to_yaw(f, math.radians(60))) == pytest.approx(-30.0)
    assert yaw_to_heading(f, math.radians(-30)) == pytest.approx(math.radians(60))
    # in degrees, whole degrees convert exactly
    assert yaw_to_heading_deg(f, -30) == 60.0
    assert yaw_to_heading_deg(f, 100) == -170.0
    turned = MapFrame(1.0, (0.0, 0.0, math.radians(45)), 10)
    assert yaw_to_heading_deg(turned, 0.0) == pytest.approx(45.0)
    for yaw in (-179.0, -30.0, 0.0, 33.3, 180.0):
        want = math.degrees(yaw_to_heading(turned, math.radians(yaw)))
        assert abs(math.remainder(yaw_to_heading_deg(turned, yaw) - want, 360)) < 1e-9


def test_heading_agrees_with_the_points():
    """A step along heading a, mapped to metres, points along the map yaw."""
    f = MapFrame(0.3, (1.0, -2.0, 0.7), 50)
    for a in np.linspace(-math.pi, math.pi, 13):
        p0 = np.array([20.0, 20.0])
        p1 = p0 + [math.sin(a), math.cos(a)]
        d = cells_to_metres(f, p1) - cells_to_metres(f, p0)
        yaw = heading_to_yaw(f, a)
        assert math.cos(yaw) * d[1] - math.sin(yaw) * d[0] == pytest.approx(0.0, abs=1e-12)
        assert math.hypot(*d) == pytest.approx(0.3)
        assert math.cos(yaw) * d[0] + math.sin(yaw) * d[1] > 0


finite = st.floats(-1e4, 1e4, allow_nan=False)


@given(
    res=st.floats(1e-3, 10.0),
    ox=finite,
    oy=finite,
    yaw=st.floats(-math.pi, math.pi),
    h=st.integers(1, 5000),
    x=st.floats(-10, 6000),
    y=st.floats(-10, 6000),
)
def test_round_trip_both_ways(res, ox, oy, yaw, h, x, y):
    f = MapFrame(res, (ox, oy, yaw), h)
    scale = max(1.0, abs(x), abs(y), abs(ox) / res, abs(oy) / res, h)
    back = metres_to_cells(f, cells_to_metres(f, [x, y]))
    np.testing.assert_allclose(back, [x, y], rtol=0, atol=1e-9 * scale)
    m = cells_to_metres(f, [x, y])
    again = cells_to_metres(f, metres_to_cells(f, m))
    np.testing.assert_allclose(again, m, rtol=0, atol=1e-9 * scale * res)


@given(a=st.floats(-10, 10), yaw0=st.floats(-math.pi, math.pi))
def test_heading_round_trip(a, yaw0):
    f = MapFrame(1.0, (0.0, 0.0, yaw0), 3)
    back = yaw_to_heading(f, heading_to_yaw(f, a))
    assert abs(math.remainder(back - a, 2 * math.pi)) < 1e-9
    arr = yaw_to_heading(f, heading_to_yaw(f, np.array([a, -a])))
    np.testing.assert_allclose(np.cos(arr - [a, -a]), 1.0, atol=1e-12)


@given(yaw=st.floats(-math.pi, math.pi - 1e-9))
def test_quaternion_round_trip(yaw):
    q = yaw_to_quaternion(yaw)
    assert abs(math.remainder(quaternion_to_yaw(*q) - yaw, 2 * math.pi)) < 1e-12


def test_tilted_quaternion_is_refused():
    with pytest.raises(InputError, match="tilts the map"):
        quaternion_to_yaw(0.1, 0.0, 0.0, 1.0)
    with pytest.raises(InputError, match="no rotation"):
        quaternion_to_yaw(0.0, 0.0, 0.0, 0.0)


def test_occupancy_thresholds_and_row_order():
    # OccupancyGrid row 0 (the first 3 values) is our bottom row
    data = [-1, 0, 19, 20, 65, 100]
    g = occupancy_to_grid(data, 3, 2)
    assert g.dtype == np.uint8
    assert g.tolist() == [[1, 1, 1], [1, 0, 0]]  # 19 < 19.6 free, 20 obstacle, unknown obstacle


def test_occupancy_round_trip():
    rng = np.random.default_rng(3)
    grid = (rng.random((7, 5)) < 0.3).astype(np.uint8)
    data = grid_to_occupancy(grid)
    assert data.dtype == np.int8 and set(data.tolist()) <= {0, 100}
    assert data.reshape(7, 5)[0].tolist() == (grid[-1] * 100).tolist()
    np.testing.assert_array_equal(occupancy_to_grid(data, 5, 7), grid)


def test_bad_occupancy_is_refused():
    with pytest.raises(InputError, match="holds 5 values, but the map is 3 x 2"):
        occupancy_to_grid([0] * 5, 3, 2)
    with pytest.raises(InputError, match="occupancy 101 at index 1"):
        occupancy_to_grid([0, 101], 2, 1, source="m.mcap")


def test_bad_frame_is_refused():
    with pytest.raises(InputError, match="resolution"):
        MapFrame(0.0, (0.0, 0.0, 0.0), 3)
    with pytest.raises(InputError, match="height"):
        MapFrame(1.0, (0.0, 0.0, 0.0), 0)
    with pytest.raises(InputError, match="origin"):
        MapFrame(1.0, (0.0, 0.0), 3)
