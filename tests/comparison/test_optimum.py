"""The footprint-aware optimum (fuzzygk.comparison.optimum): A* for the disc, string-pulled."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.comparison.baselines import astar
from fuzzygk.comparison.baselines._collision import segment_free_reference
from fuzzygk.comparison.optimum import attach_ends, footprint_optimum, string_pull
from fuzzygk.errors import InputError
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario


def test_string_pulled_optimum_between_straight_line_and_astar(env2, env2_optimum):
    o = env2_optimum
    straight = math.dist(env2.start, env2.goal)
    assert o.found
    assert straight <= o.length <= o.astar_length
    assert o.length < o.astar_length - 10  # the 8-connected detours are shortened
    assert np.allclose(o.path[0], env2.start) and np.allclose(o.path[-1], env2.goal)
    a = astar(env2.map.grid, env2.start, env2.goal, o.radius)
    # env2's start (250, 250) and goal (490, 490) are cell centres: nothing to attach
    assert o.astar_length == pytest.approx(a.length, rel=1e-12)
    assert o.astar_length == pytest.approx(1119.1442277, abs=1e-6)  # docs/comparison.md


def test_astar_length_counts_the_snapped_ends(small):
    """A start and goal off the cell centres: A* runs between the nearest cells, the
    optimum's A* length adds the two short legs to the true ends."""
    scn = make_scenario(small.map, (5.3, 24.6), (34.8, 4.45), small.robot)
    o = footprint_optimum(scn)
    a = astar(scn.map.grid, scn.start, scn.goal, o.radius)
    assert a.path[0].tolist() == [5.0, 25.0] and a.path[-1].tolist() == [35.0, 4.0]
    legs = math.hypot(0.3, 0.4) + math.hypot(0.2, 0.45)  # 0.5 + 0.4924
    assert o.astar_length == pytest.approx(a.length + legs, rel=1e-12)
    assert o.path[0].tolist() == [5.3, 24.6] and o.path[-1].tolist() == [34.8, 4.45]


def test_env2_optimum_value(env2_optimum):
    # docs/comparison.md's optimum_length for env2; a change of the string pulling or of the
    # collision test shows here
    assert env2_optimum.length == pytest.approx(1081.530, abs=5e-4)


def test_string_pull_is_collision_free_against_brute_force(small):
    o = footprint_optimum(small)
    assert o.found and len(o.path) < 10
    for p, q in zip(o.path[:-1], o.path[1:]):
        assert segment_free_reference(small.map.grid, p, q, o.radius)
    assert math.dist(small.start, small.goal) <= o.length <= o.astar_length


def test_string_pull_hand_case():
    g = np.zeros((20, 20), np.uint8)
    g[5:15, 9:11] = 1  # a wall in the middle
    path = np.array([[2.0, 10.0], [2.0, 17.0], [10.0, 17.0], [18.0, 17.0], [18.0, 10.0]])
    pulled = string_pull(path, g, 0.5)
    # greedy: (2, 10) sees (10, 17) past the wall's end but not (18, 17); (10, 17) sees the end
    assert np.array_equal(pulled, path[[0, 2, 4]])
    for p, q in zip(pulled[:-1], pulled[1:]):
        assert segment_free_reference(g, p, q, 0.5)
    assert np.array_equal(string_pull(path[:2], g, 0.5), path[:2])
    with pytest.raises(InputError, match="finite"):
        string_pull([[0, 0, 0]], g, 0.5)
    with pytest.raises(InputError, match="radius"):
        string_pull(path, g, -1.0)


def test_attach_ends_adds_only_what_is_missing():
    p = np.array([[1.0, 1.0], [5.0, 5.0]])
    assert np.array_equal(attach_ends(p, (1, 1), (5, 5)), p)
    out = attach_ends(p, (0.6, 1.2), (5.4, 5.0))
    assert np.array_equal(out, [[0.6, 1.2], [1, 1], [5, 5], [5.4, 5.0]])


def test_optimum_not_found_when_the_disc_cannot_pass():
    g = np.zeros((20, 30), np.uint8)
    g[:, 14:16] = 1
    g[9:11, 14:16] = 0  # a 2-cell gap: too narrow for a 3 x 3 robot's disc
    scn = make_scenario(g, (4, 10), (25, 10), Robot(length=3, width=3, max_speed=3))
    o = footprint_optimum(scn)
    assert not o.found and math.isnan(o.length) and o.path.shape == (0, 2)
