"""The turn controller: inputs filled by name from one step's readings, and its fallbacks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.controller import CONTROLLER_INPUTS, Readings, TurnController, bind_inputs
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.robot import Robot

ROBOT = Robot(length=10, width=10, max_speed=8, max_acceleration=3)


def readings(**changes) -> Readings:
    values = dict(
        F=12.0,
        FL=12.0,
        FR=20.0,
        LFN=30.0,
        RFN=9.0,
        LFE=25.0,
        RFE=7.0,
        heading_deviation=-0.4,
        target_distance=44.0,
        previous_turn=0.2,
        goal_distance=300.0,
        pace=5.0,
    )
    values.update(changes)
    return Readings(**values)


def test_the_packaged_rule_base_reads_every_measurement():
    fis = FuzzySystem.from_toml()
    assert sorted(fis.input_names) == sorted(CONTROLLER_INPUTS)
    assert [m.reading for m in bind_inputs(fis)][:2] == ["F", "LFN"]


def test_inputs_are_filled_by_name_in_the_rule_bases_order():
    controller = TurnController(FuzzySystem.from_toml(), ROBOT)
    r = readings()
    controller.propose(r)
    got = dict(zip(controller.fis.input_names, controller.buffers.inputs.tolist()))
    # obstacle distances in steps at the current pace (5), the goal in steps at full speed
    assert got == {
        "F": 12.0 / 5,
        "LFN": 30.0 / 5,
        "RFN": 9.0 / 5,
        "LFE": 25.0 / 5,
        "RFE": 7.0 / 5,
        "HE": -0.4,
        "DG": 300.0 / 8,
        "PT": 0.2 / ROBOT.max_rotation,
    }
    for name, value in got.items():
        assert CONTROLLER_INPUTS[name].value(r, ROBOT) == value


def test_the_proposal_is_the_fuzzy_turn_or_a_fallback_that_says_why():
    controller = TurnController(FuzzySystem.from_toml(), ROBOT)
    p = controller.propose(readings())
    e = controller.fis.evaluate(controller.buffers.inputs)
    assert p.fired and p.fallback == "" and p.crisp == e.crisp
    assert p.turn == e.crisp * ROBOT.max_rotation
    # a NaN reading: no inference, steer at the target within max_rotation
    p = controller.propose(readings(F=math.nan, heading_deviation=-3.0))
    assert (p.fired, p.fallback, p.crisp) == (False, "nan input", 0.0)
    assert p.turn == -ROBOT.max_rotation
    a, b = controller.snapshot()[0], controller.snapshot()[0]
    assert a is not b and np.isnan(a[0])


def test_the_front_is_the_least_distance_ahead_the_diagonals_weighed_sqrt2():
    # min(FL 12, FR 20, sqrt2 * LFE 25, sqrt2 * RFE 7 = 9.899)
    assert readings().front == pytest.approx(7.0 * math.sqrt(2.0))
    assert readings(RFE=40.0, LFE=40.0).front == 12.0
    assert readings(FL=30.0, RFE=8.0).front == pytest.approx(8.0 * math.sqrt(2.0))


@pytest.mark.parametrize("name", sorted(CONTROLLER_INPUTS))
def test_every_measure_names_a_reading(name):
    m = CONTROLLER_INPUTS[name]
    assert m.reading in Readings._fields and m.what
    assert m.per is None or m.per == "pace" or getattr(ROBOT, m.per) > 0
    assert m.value(readings(), ROBOT) == pytest.approx(
        getattr(readings(), m.reading) / (readings().pace if m.per == "pace" else 1.0)
        if m.per in (None, "pace")
        else getattr(readings(), m.reading) / getattr(ROBOT, m.per)
    )


def test_when_no_rule_fires_the_robot_steers_at_the_target():
    """A rule base whose one rule (R13: blocked ahead) does not fire on an open road: the
    turn is the heading deviation, within max_rotation, and says why."""
    text = FuzzySystem.from_toml().toml_text
    head, _, rules = text.partition("\n[[rules]]")
    r13 = [r for r in rules.split("\n[[rules]]") if 'name = "R13"' in r]
    only = FuzzySystem.from_text(head + "\n[[rules]]" + r13[0])
    assert only.n_rules == 1
    controller = TurnController(only, ROBOT)
    p = controller.propose(readings(F=40.0, FL=40.0, heading_deviation=-0.4))
    assert (p.fired, p.fallback, p.crisp, p.turn) == (
        False,
        "no rule fired: steer at target",
        0.0,
        -0.4,
    )
    far = controller.propose(readings(F=40.0, FL=40.0, heading_deviation=2.0))
    assert far.turn == ROBOT.max_rotation  # 2 rad clipped to 60 deg
    assert not controller.snapshot()[2].any()  # no strength
