"""Montana and Keshari's fuzzy PRM, reconstructed (fuzzygk.comparison.baselines.mk_fuzzy_prm): the
fillet geometry, the fuzzy rules' direction, and a smoothed path that stays collision-free
and turns less than the PRM path it starts from."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.comparison.baselines import DiscChecker, prm
from fuzzygk.comparison.baselines.mk_fuzzy_prm import (
    ARC_SPACING,
    fillet,
    mk_fuzzy_prm,
    smooth_path,
    smoother,
)
from fuzzygk.scenario import load_scenario
from tests.conftest import MAPS


def _max_fold(path) -> float:
    d = np.diff(np.asarray(path), axis=0)
    h = np.arctan2(d[:, 0], d[:, 1])
    return float(np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi).max())


def test_a_right_angle_fillet_is_a_quarter_circle_tangent_to_both_legs():
    pts = fillet((0, 0), (10, 0), (10, 10), share=1.0)  # legs of 10: tangent length 5
    assert pts[0] == pytest.approx([5, 0]) and pts[-1] == pytest.approx([10, 5])
    centre = np.array([5.0, 5.0])  # radius 5 / tan(45 deg) = 5
    assert np.hypot(*(pts - centre).T) == pytest.approx(np.full(len(pts), 5.0))
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert steps.max() <= ARC_SPACING + 1e-9
    assert len(fillet((0, 0), (10, 0), (10, 10), share=0.0)) == 1  # no smoothing: the vertex
    assert np.array_equal(fillet((0, 0), (5, 0), (9, 0), 1.0), [[5, 0]])  # straight


def test_the_rules_smooth_sharp_open_folds_most():
    fis = smoother()
    share = {k: fis.evaluate(list(k)).crisp for k in [(5, 3), (60, 3), (120, 3), (120, 0.1)]}
    assert share[(5, 3)] < 0.3 < share[(60, 3)] < share[(120, 3)]
    assert share[(120, 0.1)] < share[(120, 3)]  # less near an obstacle


def test_smoothing_keeps_the_disc_clear_and_turns_less():
    scn = load_scenario(MAPS / "mk.yaml")
    r = scn.robot.half_diagonal
    base = prm(scn.map.grid, scn.start, scn.goal, r, seed=3)
    path = np.vstack([scn.start, base.path, scn.goal])  # repeats the ends: dropped
    smooth = smooth_path(path, scn.map.grid, r, scn.robot.width)
    path = base.path
    assert DiscChecker(scn.map.grid, r).first_collision(smooth) is None
    assert np.array_equal(smooth[0], path[0]) and np.array_equal(smooth[-1], path[-1])
    assert _max_fold(smooth) < _max_fold(path)
    assert len(smooth) > len(path)  # arc points were inserted


def test_mk_fuzzy_prm_is_seeded_and_says_why_it_fails():
    scn = load_scenario(MAPS / "mk.yaml")
    args = (scn.map.grid, scn.start, scn.goal, scn.robot.half_diagonal, scn.robot.width)
    a, b = mk_fuzzy_prm(*args, seed=1), mk_fuzzy_prm(*args, seed=1)
    assert a.success and a.planner == "mk-fuzzy-prm" and np.array_equal(a.path, b.path)
    g = np.zeros((20, 30), np.uint8)
    g[:, 14:16] = 1
    res = mk_fuzzy_prm(g, (4, 10), (25, 10), 1.5, 2.0)
    assert not res.success and math.isnan(res.length) and res.reason
