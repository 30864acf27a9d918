"""OMPL's kinodynamic peers (fuzzygk.comparison.kinodynamic): Dubins RRT*/BIT* and the control
planners on the robot's step model; their steps pass the exact checks."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from fuzzygk.comparison import harness as H
from fuzzygk.comparison import kinodynamic as KD
from fuzzygk.comparison.baselines.drive import check_steps
from fuzzygk.comparison.peers import PeerUnavailable
from fuzzygk.errors import InputError
from fuzzygk.footprint import FootprintOnGrid

#: The refusal of an OMPL path that grazes a corner between its discrete motion checks
#: (the module notes), which the exact re-check catches.
GRAZED = "collides under the exact swept-disc check"


@pytest.mark.parametrize("planner", list(KD.DUBINS_PLANNERS))
def test_dubins_planners_give_paths_the_robot_drives_within_its_limits(small, planner):
    """OMPL is not reproducible under a seed (its generators are seeded once a process, so
    a run depends on the tests before it) and its discrete motion check may let a path
    graze a corner, which the exact re-check refuses (one run in about 30 of the comparison
    tests drew that for BIT*). So up to 5 tries of each; every one is a path or that
    refusal, and one is a path."""
    pytest.importorskip("ompl", reason="OMPL is the optional peers extra")
    for _ in range(5):
        res = KD.ompl_dubins_plan(small, planner, seed=0, time_limit=0.3)
        if res.success:
            break
        assert res.reason.endswith(GRAZED), res.reason
    assert res.success, res.reason
    dense = np.hypot(*np.diff(res.path, axis=0).T)
    assert dense.max() <= 1.5 * KD.DUBINS_SAMPLE_SPACING  # OMPL spreads them per segment
    end = np.hypot(*(res.path[-1] - small.goal))
    assert end <= small.robot.goal_region_radius + 1e-6
    for _ in range(5):
        row = H.run_planner(small, planner, 0)
        if row["success"]:
            break
        assert row["reason"].endswith(GRAZED), row["reason"]
    assert row["success"] and row["drivable"], row["reason"]  # the driven steps keep every limit


@pytest.mark.parametrize("planner", list(KD.CONTROL_PLANNERS))
def test_control_planners_steps_pass_the_checks(small, planner):
    pytest.importorskip("ompl", reason="OMPL is the optional peers extra")
    res = KD.ompl_control_plan(small, planner, seed=0, time_limit=0.5)
    assert res.success, res.reason
    robot = small.robot
    check = check_steps(
        res.steps, robot, FootprintOnGrid(small.map.grid, robot.length, robot.width)
    )
    assert check.ok, check.first
    assert res.steps.speed[0] == small.start_speed
    assert np.hypot(*(res.path[-1] - small.goal)) <= robot.goal_region_radius + 1e-9


def test_unknown_names_and_missing_ompl(small, monkeypatch):
    with pytest.raises(InputError, match="unknown OMPL Dubins planner"):
        KD.ompl_dubins_plan(small, "ompl-dubins-prm")
    with pytest.raises(InputError, match="unknown OMPL control planner"):
        KD.ompl_control_plan(small, "ompl-control-sst")
    monkeypatch.setitem(sys.modules, "ompl.control", None)
    with pytest.raises(PeerUnavailable, match="OMPL's Python bindings"):
        KD.ompl_control_plan(small, "ompl-control-rrt")
