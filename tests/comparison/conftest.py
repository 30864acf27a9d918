"""Scenarios the comparison tests share."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzygk.comparison.optimum import footprint_optimum
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario
from tests.conftest import MAPS


@pytest.fixture(scope="session")
def env2():
    return load_scenario(MAPS / "env2.yaml")


@pytest.fixture(scope="session")
def env2_optimum(env2):
    return footprint_optimum(env2)


def small_scenario():
    """A 40 x 30 map with two bars: the straight line is blocked, a 3 x 3 robot passes."""
    g = np.zeros((30, 40), np.uint8)
    g[5:22, 14:17] = 1
    g[12:30, 26:29] = 1
    robot = Robot(length=3, width=3, max_speed=3, max_acceleration=1.5)
    return make_scenario(g, (5, 25), (35, 4), robot, name="small")


@pytest.fixture
def small():
    return small_scenario()
