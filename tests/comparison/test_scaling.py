"""fuzzygk.comparison.scaling: the narrowest passage of hand-made maps and of the real MovingAI
maps, and the scale ``--scale auto`` picks from it."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzygk.comparison.scaling import (
    auto_scale,
    narrowest_passage,
    passage_coverage,
    scale_of,
    upscaled_point,
)
from fuzzygk.maps import load_map
from fuzzygk.robot import Robot

ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=1.5)


def two_rooms(door: int) -> np.ndarray:
    """(20, 41): two 20 x 20 rooms joined by a door ``door`` cells wide in the wall."""
    g = np.zeros((20, 41), np.uint8)
    g[:, 20] = 1
    g[8 : 8 + door, 20] = 0
    return g


@pytest.mark.parametrize("door", [1, 2, 3, 5])
def test_a_door_is_the_narrowest_passage(door):
    assert narrowest_passage(two_rooms(door)) == door
    assert passage_coverage(two_rooms(door), door + 1) < 0.55  # one room without the door


def test_a_nook_narrower_than_the_corridor_does_not_count():
    g = np.ones((30, 30), np.uint8)
    g[5:25, 5:25] = 0  # a 20 x 20 room ...
    g[14, 25:28] = 0  # ... with a one-cell nook of 3 cells, 0.7 % of the free area
    assert narrowest_passage(g) == 20


def test_auto_scale_makes_passages_twice_the_robot_width():
    assert auto_scale(two_rooms(1), ROBOT) == 8
    assert auto_scale(two_rooms(3), ROBOT) == 4  # 3 x 2 = 6 < 8 <= 3 x 4
    assert auto_scale(two_rooms(8), ROBOT) == 1
    assert auto_scale(two_rooms(1), ROBOT, max_cells=4 * two_rooms(1).size) == 2  # area cap


@pytest.mark.parametrize(
    "name, scale",
    [("den312d", 4), ("room-32-32-4", 8), ("random-32-32-10", 4), ("warehouse-10-20-10-2-1", 8)],
)
def test_auto_scale_of_real_maps(movingai, name, scale):
    assert auto_scale(load_map(movingai / f"{name}.map").grid, ROBOT) == scale


def test_scale_of_and_block_centres():
    g = two_rooms(1)
    assert scale_of(3, g, ROBOT) == 3 and scale_of("auto", g, ROBOT) == 8
    assert upscaled_point((2, 5), 4) == (9.5, 21.5)
    assert upscaled_point((2, 5), 1) == (2.0, 5.0)
