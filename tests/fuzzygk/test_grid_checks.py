"""The grid is checked once where it enters, and trusted below: the planner's stages read
it without a check of their own, while each public stage still refuses a bad grid."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import checks
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.guide import graph_nodes, lazy_guide, pull_guide
from fuzzygk.planner import plan
from fuzzygk.records import GuideSequence
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario
from fuzzygk.search_space import LineOfSight, boundary_points, markers
from fuzzygk.stages import build_search_space, replan_guide

MAPS = Path(__file__).resolve().parents[2] / "maps"
ROBOT = Robot(length=4, width=4)
BAD = np.zeros((4, 4, 4))  # not 2-D
C = np.full((20, 20), 5.0)
GUIDE = GuideSequence(
    np.array([(2.0, 2.0), (10.0, 10.0), (17.0, 2.0)]), np.array([0, 2, 1]), 1.0, 1.0, 0.0, True
)


@pytest.fixture
def grid_checks(monkeypatch):
    """The number of grid checks (:func:`fuzzygk.checks.check_grid`, which
    :func:`~fuzzygk.checks.kernel_grid` calls), counted in every fuzzygk module."""
    calls = []
    real = checks.check_grid

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    for name, module in list(sys.modules.items()):
        if name.startswith("fuzzygk") and getattr(module, "check_grid", None) is real:
            monkeypatch.setattr(module, "check_grid", counted)
    return calls


def test_a_plan_checks_no_grid_below_its_map(grid_checks):
    """The map checked its grid when it was built; the plan's five stages, the footprint,
    the line-of-sight tests and the re-plans take it as it is."""
    scn = load_scenario(MAPS / "env2.yaml")
    loaded = len(grid_checks)
    assert loaded >= 1  # the map's own check
    res = plan(scn)
    assert res.success
    assert len(grid_checks) == loaded


@pytest.mark.parametrize("full_graph", [False, True])
def test_a_public_stage_called_directly_checks_its_grid_once(grid_checks, full_graph):
    grid = np.zeros((30, 30), dtype=np.uint8)
    grid[10:20, 14:16] = 1
    space = build_search_space(grid, ROBOT, (3, 15), (26, 15), 0.0, full_graph=full_graph)
    assert space.guide.found and len(space.guide.points) > 2
    assert len(grid_checks) == 1


@pytest.mark.parametrize(
    "call",
    [
        lambda: boundary_points(BAD),
        lambda: markers(BAD, ROBOT),
        lambda: build_search_space(BAD, ROBOT, (2, 2), (10, 10), 0.0),
        lambda: replan_guide(BAD, C, ROBOT, np.zeros((0, 2)), (2, 2), (10, 10), 0.0),
        lambda: lazy_guide(C, ROBOT, graph_nodes((2, 2), (10, 10), []), 0.0, grid=BAD),
        lambda: pull_guide(GUIDE, C, BAD, ROBOT),
        lambda: FootprintOnGrid(BAD, 4, 4),
        lambda: LineOfSight(C, BAD, 1.0),
    ],
    ids=[
        "boundary_points",
        "markers",
        "build_search_space",
        "replan_guide",
        "lazy_guide",
        "pull_guide",
        "FootprintOnGrid",
        "LineOfSight",
    ],
)
def test_each_public_stage_refuses_a_bad_grid(call):
    with pytest.raises(InputError, match="grid"):
        call()
