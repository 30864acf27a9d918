"""The obstacle distances the fuzzy controller reads (paper section 4): F = min(FL, FR),
LFN, RFN, LFE, RFE, by hand on maps with one block on one front diagonal, and all six
against the exact plain reference of tests/naive_footprint.py on random maps (hypothesis).

The geometry of every hand case: a 10 x 6 robot (length along the heading) at (20, 30)
facing +x (heading pi/2: forward (1, 0); the robot's left (cos a, -sin a) = (0, -1), so
left is -y). Its front-left corner is (20 + 5, 30 - 3) = (25, 27), its front-right corner
(25, 33). The left diagonal, heading + 45 deg, runs along (1, -1) / sqrt 2; the right one,
heading - 45 deg, along (1, 1) / sqrt 2. LFE and RFE start one step ahead: at speed 4 the
corners are at (29, 27) and (29, 33). Cells are unit squares centred on integers and the
map (60 x 60) ends at its outer cell edges, x = -0.5 and 59.5, y = -0.5 and 59.5.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzygk import footprint as fp
from tests import naive_footprint as naive

R2 = math.sqrt(2.0)
NAMES = ("FL", "FR", "LFN", "RFN", "LFE", "RFE")
POSE = dict(x=20.0, y=30.0, heading=math.pi / 2, length=10.0, width=6.0)


def distances(grid, speed=4.0, max_range=100.0):
    p = POSE
    return fp.obstacle_distances(
        grid, p["x"], p["y"], p["heading"], speed, p["length"], p["width"], max_range
    )


def empty():
    return np.zeros((60, 60), np.uint8)


# One block on one front diagonal, and its mirror image in y = 30: (block rows, the side it
# is on, the other side, the other side's distance to the map's edge in units of sqrt 2).
# Left, rows 15-19: the square x in [34.5, 39.5], y in [14.5, 19.5].
# - FL, FR, F: straight ahead from (25, 27) and (25, 33): rows 27 and 33 miss the block, so
#   both rays run to the map's edge x = 59.5: 59.5 - 25 = 34.5
# - LFN from (25, 27) along (1, -1)/sqrt 2: x = 34.5 after s = 9.5 (y = 17.5, in the block;
#   y = 19.5 came at s = 7.5, where x = 32.5 is not), t = 9.5 sqrt 2
# - LFE from (29, 27): y = 19.5 after s = 7.5 (x = 36.5, in the block; x = 34.5 came at
#   s = 5.5, where y = 21.5 is not), t = 7.5 sqrt 2: one step ahead, nearer than LFN
# - RFN from (25, 33) along (1, 1)/sqrt 2 leaves the block behind: the edge y = 59.5 after
#   s = 26.5 (x = 51.5 < 59.5). RFE from (29, 33): y = 59.5 after s = 26.5 as well
# Right, rows 41-45: x in [34.5, 39.5], y in [40.5, 45.5].
# - RFN from (25, 33) along (1, 1)/sqrt 2: x = 34.5 after s = 9.5 (y = 42.5, in the block)
# - RFE from (29, 33): y = 40.5 after s = 7.5 (x = 36.5, in the block)
# - LFN from (25, 27) along (1, -1)/sqrt 2: the edge y = -0.5 after s = 27.5 (x = 52.5);
#   LFE from (29, 27): the same edge after s = 27.5 (x = 56.5)
@pytest.mark.parametrize(
    "rows, near, far, edge",
    [(slice(15, 20), "L", "R", 26.5), (slice(41, 46), "R", "L", 27.5)],
    ids=["left", "right"],
)
def test_a_block_on_one_front_diagonal(rows, near, far, edge):
    g = empty()
    g[rows, 35:40] = 1
    d = distances(g)
    assert (d.FL, d.FR, d.F) == pytest.approx((34.5, 34.5, 34.5), abs=1e-12)
    assert getattr(d, near + "FN") == pytest.approx(9.5 * R2, abs=1e-12)
    assert getattr(d, near + "FE") == pytest.approx(7.5 * R2, abs=1e-12)
    assert getattr(d, far + "FN") == pytest.approx(edge * R2, abs=1e-12)
    assert getattr(d, far + "FE") == pytest.approx(edge * R2, abs=1e-12)


def test_the_step_ahead_is_the_current_speed():
    g = empty()
    g[15:20, 35:40] = 1
    # at speed 0 LFE is LFN (9.5 sqrt 2). At speed 6 it starts from (31, 27): y = 19.5 after
    # s = 7.5 (x = 38.5, in the block), 7.5 sqrt 2. At speed 9, from (34, 27): y = 19.5
    # after s = 7.5 at x = 41.5, past the block; the edge y = -0.5 would come after s = 27.5
    # (x = 61.5, off the map), so the edge x = 59.5 comes first, after s = 25.5
    assert distances(g, speed=0.0).LFE == pytest.approx(9.5 * R2, abs=1e-12)
    assert distances(g, speed=6.0).LFE == pytest.approx(7.5 * R2, abs=1e-12)
    assert distances(g, speed=9.0).LFE == pytest.approx(25.5 * R2, abs=1e-12)
    # the near ones do not move with the speed
    assert distances(g, speed=9.0).LFN == distances(g, speed=0.0).LFN


def test_a_block_ahead_of_one_corner_and_the_range_cap():
    g = empty()
    g[22:28, 40:42] = 1  # x in [39.5, 41.5], rows 22-27: ahead of the left corner (row 27) only
    d = distances(g)
    assert d.FL == pytest.approx(39.5 - 25, abs=1e-12)  # 14.5
    assert d.FR == pytest.approx(34.5, abs=1e-12)  # row 33 runs to the edge
    assert d.F == d.FL
    capped = distances(g, max_range=12.0)
    # every ray is longer than 12 cells: FL 14.5, FR 34.5; no block on a diagonal (the block's
    # rows 22-27 are passed at x < 30.5 by LFN and x < 34.5 by LFE), so those run to an edge
    assert [capped.FL, capped.FR, capped.LFN, capped.RFN, capped.LFE, capped.RFE] == [12.0] * 6


def test_a_corner_in_an_obstacle_or_off_the_map_reads_zero():
    g = empty()
    g[27, 25] = 1  # the cell of the front-left corner
    d = distances(g)
    assert (d.FL, d.LFN, d.F) == (0.0, 0.0, 0.0)
    assert d.FR == pytest.approx(34.5, abs=1e-12)
    # facing -x at x = 3: the front corners are at x = -2, off the map
    off = fp.obstacle_distances(empty(), 3.0, 30.0, -math.pi / 2, 4.0, 10.0, 6.0, 100.0)
    assert (off.FL, off.FR, off.LFN, off.RFN, off.LFE, off.RFE) == (0.0,) * 6


def test_facing_plus_y_the_left_is_plus_x():
    """Heading 0 points along +y; its left is (cos 0, -sin 0) = +x. A 4 x 2 robot at (10, 10):
    front-left corner (11, 12), front-right (9, 12)."""
    g = np.zeros((40, 40), np.uint8)
    g[20:23, 17:23] = 1  # x in [16.5, 22.5], y in [19.5, 22.5]
    d = fp.obstacle_distances(g, 10.0, 10.0, 0.0, 0.0, 4.0, 2.0, 100.0)
    # LFN from (11, 12) along (1, 1)/sqrt 2: y = 19.5 after s = 7.5 (x = 18.5, on the face;
    # x = 16.5 came at s = 5.5, where y = 17.5 is not)
    assert d.LFN == pytest.approx(7.5 * R2, abs=1e-12)
    # RFN from (9, 12) along (-1, 1)/sqrt 2: the edge x = -0.5 after s = 9.5 (y = 21.5)
    assert d.RFN == pytest.approx(9.5 * R2, abs=1e-12)
    # straight ahead (+y) to the edge y = 39.5 from y = 12
    assert (d.FL, d.FR) == pytest.approx((27.5, 27.5), abs=1e-12)


# -- all six against the plain reference --------------------------------------------------


@st.composite
def sensor_cases(draw):
    h, w = draw(st.integers(6, 30)), draw(st.integers(6, 30))
    g = np.zeros((h, w), np.uint8)
    for _ in range(draw(st.integers(0, 6))):
        r, c = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
        g[r : r + draw(st.integers(1, 6)), c : c + draw(st.integers(1, 6))] = 1
    x = draw(st.floats(-2.0, w + 1.0))
    y = draw(st.floats(-2.0, h + 1.0))
    a = draw(st.floats(-math.pi, math.pi))
    v = draw(st.floats(0.0, 10.0))
    length, width = draw(st.floats(0.5, 8.0)), draw(st.floats(0.5, 8.0))
    return g, x, y, a, v, length, width, draw(st.floats(0.5, 40.0))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sensor_cases())
def test_all_six_distances_match_the_plain_reference(case):
    g, x, y, a, v, length, width, max_range = case
    d = fp.obstacle_distances(g, x, y, a, v, length, width, max_range)
    got = [d.FL, d.FR, d.LFN, d.RFN, d.LFE, d.RFE]
    want = naive.sensors(g, x, y, a, v, length, width, max_range)
    for name, value, (touching, entering) in zip(NAMES, got, want, strict=True):
        # equal to the reference; where a ray grazes a square's edge or corner, between
        # "touching counts" and "only entering counts"
        assert touching - 1e-9 <= value <= entering + 1e-9, (name, value, touching, entering)


def test_the_reference_tells_the_six_rays_apart():
    """The comparison above can fail: on the left-diagonal map the reference gives LFE and
    LFN their own values, and RFN is not LFN."""
    g = empty()
    g[15:20, 35:40] = 1
    p = POSE
    ref = naive.sensors(g, p["x"], p["y"], p["heading"], 4.0, p["length"], p["width"], 100.0)
    touching = [t for t, _ in ref]
    assert touching == pytest.approx([34.5, 34.5, 9.5 * R2, 26.5 * R2, 7.5 * R2, 26.5 * R2])
    assert ref == [(t, t) for t in touching]  # no grazing here: both readings agree
