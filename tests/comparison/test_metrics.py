"""fuzzygk.comparison.metrics: loops by a proper segment-crossing test, turn and speed chatter, the
ratio to the optimum; hand-made paths with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzygk.comparison.metrics import plan_measures, self_crossings, speed_chatter, turn_chatter
from fuzzygk.comparison.optimum import footprint_optimum
from fuzzygk.planner import plan


def pairs(points) -> list[tuple[int, int]]:
    return [tuple(p) for p in self_crossings(points).tolist()]


def test_a_path_that_crosses_itself_once():
    # segment 3, (1, 2) -> (1, -1), crosses segment 0, (0, 0) -> (2, 0), at (1, 0)
    assert pairs([(0, 0), (2, 0), (2, 2), (1, 2), (1, -1)]) == [(0, 3)]


def test_a_figure_eight_crosses_once_and_a_double_loop_twice():
    assert pairs([(0, 0), (2, 2), (2, 0), (0, 2)]) == [(0, 2)]
    spiral_in = [(0, 0), (4, 0), (4, 4), (1, 4), (1, -1), (3, -1), (3, 5)]
    assert pairs(spiral_in) == [(0, 3), (0, 5), (2, 5)]


@pytest.mark.parametrize(
    "path",
    [
        [(0, 0), (2, 0), (2, 2), (1, 2), (1, 0)],  # ends on segment 0: touches, no crossing
        [(0, 0), (4, 0), (4, 2), (2, 2), (2, 0), (1, 0)],  # touches, then runs along it
        [(0, 0), (2, 0), (1, 0)],  # folds back onto the adjacent segment
        [(0, 0), (1, 0), (2, 1), (2, 3), (0, 3)],  # convex, open
        [(0, 0), (1, 0), (1, 0), (1, 1)],  # a turn on the spot repeats a point
        [(0, 0), (1, 1)],
        [(3, 3)],
        [],
    ],
)
def test_touching_collinear_and_simple_paths_do_not_cross(path):
    assert pairs(path) == []


def test_repeated_points_merge_so_neighbours_stay_adjacent():
    # (1, 0) twice: merged, the segments are numbered along the merged polyline
    assert pairs([(0, 0), (1, 0), (1, 0), (1, 1), (0, 1), (0.5, -1)]) == [(0, 3)]


@given(st.lists(st.tuples(st.integers(-5, 5), st.integers(-5, 5)), min_size=0, max_size=12))
def test_matches_a_plain_pairwise_reference(points):
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) > 1:
        p = p[np.concatenate([[True], np.any(np.diff(p, axis=0) != 0, axis=1)])]
    want = []
    for i in range(len(p) - 1):
        for j in range(i + 2, len(p) - 1):
            a, b, c, d = p[i], p[i + 1], p[j], p[j + 1]

            def o(u, v, w):
                return np.sign((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]))

            if o(a, b, c) * o(a, b, d) < 0 and o(c, d, a) * o(c, d, b) < 0:
                want.append((i, j))
    assert pairs(points) == want


def test_turn_chatter_by_hand():
    d = math.radians(10)
    got = turn_chatter([d, -d, d, d])  # changes 20, 20, 0 deg; signs flip twice of three
    assert got["mean_abs_dturn_deg"] == pytest.approx(40 / 3)
    assert got["max_abs_dturn_deg"] == pytest.approx(20)
    assert got["turn_sign_change_share"] == pytest.approx(2 / 3)
    assert turn_chatter([0.0, 0.0, 0.0])["turn_sign_change_share"] == 0.0  # straight: no sign
    assert turn_chatter([d])["mean_abs_dturn_deg"] == 0.0


def test_speed_chatter_by_hand():
    got = speed_chatter([0.0, 1.5, 3.0, 1.5, 3.0])  # +1.5 +1.5 -1.5 +1.5
    assert got["mean_abs_dspeed"] == pytest.approx(1.5)
    assert got["speed_sign_change_share"] == pytest.approx(2 / 3)


def test_plan_measures_of_a_real_plan(small):
    res = plan(small)
    opt = footprint_optimum(small)
    m = plan_measures(res, opt.length)
    t = res.table
    gap = math.hypot(small.goal[0] - t.x[-1], small.goal[1] - t.y[-1])
    assert res.success and m["steps"] == len(t)
    assert m["end_gap"] == pytest.approx(gap)
    assert m["ratio"] == pytest.approx((res.path_length + gap) / opt.length)
    assert m["detour"] == (m["ratio"] > 1.3)
    assert m["loops"] == 0
    want = np.degrees(np.abs(np.diff(t.turn[1:]))).mean()
    assert m["mean_abs_dturn_deg"] == pytest.approx(want)
    assert plan_measures(res, math.nan)["ratio"] is None
