"""PlannerParams: checked when built, resolved into a frozen ResolvedParams whose asdict is
the run configuration's planner entry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fuzzygk.errors import InputError
from fuzzygk.params import PlannerParams, ResolvedParams
from fuzzygk.robot import Robot

#: The keys of RunConfig.planner, in order (recordings are compared byte for byte).
EXPECTED_KEYS = [
    "max_steps",
    "stall_steps",
    "stall_progress",
    "sensor_range",
    "lookahead",
    "lookahead_steps",
    "switch_radius",
    "fixed_corner_deg",
    "narrow_clearance",
    "use_guide",
    "governor_turns",
    "spot_turn_share",
    "max_replans",
    "blind_steps",
]


def test_resolved_fills_the_defaults_from_the_robot_and_the_guide():
    robot = Robot(length=10, width=10, max_speed=10, max_acceleration=3)
    p = PlannerParams().resolved(robot, 700.0, 1000.0)
    assert isinstance(p, ResolvedParams)
    d = dataclasses.asdict(p)
    assert list(d) == EXPECTED_KEYS and p.as_dict() == d
    assert d == {
        "max_steps": 100 + math.ceil(4 * 700 / 3),
        "stall_steps": 80,
        "stall_progress": 1.0,
        "sensor_range": 6.0,
        "lookahead": 15.0,  # 1.5 robot lengths
        "lookahead_steps": 4.0,
        "switch_radius": math.hypot(10, 10),
        "fixed_corner_deg": 75.0,
        "narrow_clearance": 2 * math.hypot(10, 10),
        "use_guide": True,
        "governor_turns": 12,
        "spot_turn_share": 0.5,
        "max_replans": 8,
        "blind_steps": 3,
    }
    # no guide: the budget assumes twice the map's extent
    assert PlannerParams().resolved(robot, math.nan, 1000.0).max_steps == 100 + math.ceil(
        4 * 2000 / 3
    )
    given = PlannerParams(max_steps=50, lookahead=7, switch_radius=4.5, narrow_clearance=0)
    r = given.resolved(robot, 700.0, 1000.0)
    assert (r.max_steps, r.lookahead, r.switch_radius, r.narrow_clearance) == (50, 7, 4.5, 0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.max_steps = 3


def test_numpy_scalars_are_taken_and_stored_as_python_numbers():
    p = PlannerParams(
        max_steps=np.int64(300),
        stall_progress=np.float32(0.5),
        sensor_range=np.float64(5.0),
        use_guide=np.bool_(False),
        governor_turns=np.int32(4),
    )
    assert p.max_steps == 300 and type(p.max_steps) is int
    assert type(p.stall_progress) is float and type(p.sensor_range) is float
    assert p.use_guide is False and type(p.governor_turns) is int


@pytest.mark.parametrize(
    "field, value, problem",
    [
        ("max_steps", 0, "must be an integer >= 1"),
        ("max_steps", 10.0, "must be an integer >= 1"),
        ("max_steps", True, "must be an integer >= 1"),
        ("stall_steps", -3, "must be an integer >= 1"),
        ("stall_progress", -0.1, "must be a finite number >= 0"),
        ("sensor_range", 0.0, "must be a finite number > 0"),
        ("sensor_range", math.inf, "must be a finite number > 0"),
        ("sensor_range", math.nan, "must be a finite number > 0"),
        ("sensor_range", "6", "must be a finite number > 0"),
        ("lookahead", -1, "must be a finite number > 0"),
        ("lookahead_steps", 0.0, "must be a finite number > 0"),
        ("spot_turn_share", 0.0, r"must be in \(0, 1\]"),
        ("spot_turn_share", 1.5, r"must be in \(0, 1\]"),
        ("max_replans", -1, "must be an integer >= 0"),
        ("blind_steps", 0, "must be an integer >= 1"),
        ("switch_radius", 0, "must be a finite number > 0"),
        ("fixed_corner_deg", 190.0, r"must be in \[0, 180\] degrees"),
        ("fixed_corner_deg", None, "must be a number"),
        ("narrow_clearance", -2.0, "must be a finite number >= 0"),
        ("use_guide", 1, "must be True or False"),
        ("use_guide", "yes", "must be True or False"),
        ("governor_turns", 0, "must be an integer >= 1"),
    ],
)
def test_bad_values_are_input_errors_naming_the_field(field, value, problem):
    with pytest.raises(InputError, match=problem) as e:
        PlannerParams(**{field: value})
    assert e.value.field == field
    assert e.value.source == "planner parameters"
    assert f"{field} = " in str(e.value)


def test_a_long_value_is_cut_short_in_the_message():
    with pytest.raises(InputError) as e:
        PlannerParams(sensor_range=list(range(10_000)))
    assert len(str(e.value)) < 200
