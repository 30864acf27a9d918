"""Dubins lengths (fuzzygk.comparison.baselines._dubins): pose to pose against OMPL's
DubinsStateSpace, pose to a point against the least pose-to-pose length over final
headings, and the lower bound into a disc against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.comparison.baselines._dubins import (
    dubins_disc_lower_bound,
    dubins_length,
    dubins_point_length,
)


def _poses(n, seed, span=20.0):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-span, span, (n, 4))
    a = rng.uniform(-math.pi, math.pi, (n, 2))
    return [(*p[:2], b[0], *p[2:], b[1]) for p, b in zip(xy, a)]


def test_pose_to_pose_equals_ompl():
    pytest.importorskip("ompl", reason="OMPL is the optional peers extra")
    from ompl import base as ob

    r = 3.0
    space = ob.DubinsStateSpace(r)
    for x0, y0, a0, x1, y1, a1 in _poses(500, 1):
        s, t = space.allocState(), space.allocState()
        for st, x, y, a in ((s, x0, y0, a0), (t, x1, y1, a1)):
            st.setX(x)
            st.setY(y)
            st.setYaw(math.pi / 2 - a)  # OMPL's yaw points along (cos, sin)
        assert dubins_length(x0, y0, a0, x1, y1, a1, r) == pytest.approx(
            space.distance(s, t), abs=1e-9
        )


def test_pose_to_pose_hand_cases():
    # straight ahead (heading 0 points along +y): the distance
    assert dubins_length(0, 0, 0, 0, 7, 0, 2.0) == pytest.approx(7.0)
    # a quarter circle to the left (+x is the robot's left at heading 0... on this map)
    quarter = dubins_length(0, 0, 0, 2.0, 2.0, math.pi / 2, 2.0)
    assert quarter == pytest.approx(math.pi, abs=1e-9)


def test_pose_to_point_is_the_least_over_final_headings():
    headings = np.linspace(-math.pi, math.pi, 3600, endpoint=False)
    for x0, y0, a0, x1, y1, _ in _poses(60, 2, span=10.0):
        best = min(dubins_length(x0, y0, a0, x1, y1, h, 2.5) for h in headings)
        got = dubins_point_length(x0, y0, a0, x1, y1, 2.5)
        assert got <= best + 1e-9  # never above the sampled least
        assert got == pytest.approx(best, abs=5e-3)  # and equal to it up to the sampling


def test_disc_lower_bound_is_below_every_path_into_the_disc():
    rng = np.random.default_rng(3)
    ring = np.linspace(0, 2 * math.pi, 720, endpoint=False)
    gained = 0
    for _ in range(200):
        x0, y0 = rng.uniform(-40, 40, 2)
        a0, rad, r = rng.uniform(-math.pi, math.pi), rng.uniform(0.5, 8), rng.uniform(1, 5)
        lb = dubins_disc_lower_bound(x0, y0, a0, 0.0, 0.0, rad, r)
        straight = max(math.hypot(x0, y0) - rad, 0.0)
        if straight == 0.0:
            assert lb == 0.0
            continue
        brute = min(
            dubins_point_length(x0, y0, a0, rad * math.cos(t), rad * math.sin(t), r) for t in ring
        )
        assert straight - 1e-9 <= lb <= brute + 1e-9
        gained += lb > straight + 0.5
    assert gained >= 20  # the bound is more than the straight distance in many cases
