"""TurnController.step, the step loop's one kernel call for the obstacle distances and the
fuzzy inference, gives the numbers of its plain form: measure() then propose()."""

from __future__ import annotations

import math

import numpy as np

from fuzzygk.controller import StepContext, TurnController, measure
from fuzzygk.footprint import FootprintOnGrid
from fuzzygk.planner import default_fuzzy_system
from fuzzygk.scenario import load_scenario
from tests.conftest import MAPS


def test_step_is_measure_then_propose_on_env1():
    scn = load_scenario(MAPS / "env1.yaml")
    rb = scn.robot
    grid = np.array(scn.map.grid, dtype=np.uint8)
    fp = FootprintOnGrid(grid, rb.length, rb.width, clearance=scn.map.clearance, checked=True)
    fis = default_fuzzy_system()
    fast, plain = TurnController(fis, rb), TurnController(fis, rb)
    rng = np.random.default_rng(7)
    h, w = grid.shape
    out = np.zeros(6)
    fired = unfired = 0
    for _ in range(400):
        x, y = rng.uniform(0.5 * rb.length, w - 0.5 * rb.length), rng.uniform(5.0, h - 5.0)
        a = rng.uniform(-math.pi, math.pi)
        v = float(rng.choice([0.0, 0.5 * rb.cruise_floor, rb.cruise_floor, rb.max_speed]))
        target = (x + rng.uniform(-40, 40), y + rng.uniform(-40, 40))
        ctx = StepContext(
            rng.uniform(-1, 1) * rb.max_rotation, rng.uniform(0, 300), rb.cruise_floor
        )
        pose = (float(x), float(y), float(a), v)
        readings = measure(fp, pose, target, ctx, 60.0, out)
        want = plain.propose(readings)
        got, deviation, front = fast.step(fp, pose, target, ctx, 60.0)
        assert repr(got) == repr(want)  # the same floats to the bit, NaN and all
        assert (deviation, front) == (readings.heading_deviation, readings.front)
        assert fast.traced().tobytes() == plain.traced().tobytes()
        fired, unfired = fired + want.fired, unfired + (not want.fired)
    assert fired > 0
