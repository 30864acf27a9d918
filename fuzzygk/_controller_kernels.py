"""Numba kernel: one step's obstacle distances and fuzzy inference in one call.

Private: the public entry is :meth:`fuzzygk.controller.TurnController.step`; its plain
reference is :func:`fuzzygk.controller.measure` then
:meth:`fuzzygk.controller.TurnController.propose` (the sensors,
:func:`fuzzygk._footprint_kernels.sensors`, and the evaluation,
:func:`fuzzygk.fuzzy._kernel.evaluate_flat`, each with its own reference), which a test
compares it with. Each njit call from Python costs about a microsecond of dispatch: the
step asks these two once each.
"""

from __future__ import annotations

import math

from ._footprint_kernels import sensors
from ._numba import njit
from .fuzzy._kernel import evaluate_flat


@njit
def sense_and_evaluate(
    grid, x, y, a, v, length, width, max_range, deviation, distance, previous_turn,
    goal_distance, pace, row, fields, divisors, fdata, idata, flat,
):  # fmt: skip
    """The readings of :class:`fuzzygk.controller.Readings` into ``row`` (its field
    order): F = min(FL, FR), the six sensed distances at pose (x, y, a) and speed ``v``
    (capped at ``max_range``), then ``deviation`` (to the target), ``distance`` (to it),
    ``previous_turn``, ``goal_distance`` and ``pace``. Then the fuzzy inputs, ``flat[i] =
    row[fields[i]] / divisors[i]`` (by the pace where the divisor is NaN), and their
    evaluation (:func:`fuzzygk.fuzzy._kernel.evaluate_flat`): (crisp, status)."""
    sensors(grid, x, y, a, v, length, width, max_range, row[1:7])
    fl = row[1]
    fr = row[2]
    row[0] = fr if fr < fl else fl  # Python's min(FL, FR)
    row[7] = deviation
    row[8] = distance
    row[9] = previous_turn
    row[10] = goal_distance
    row[11] = pace
    for i in range(fields.size):
        d = divisors[i]
        flat[i] = row[fields[i]] / (pace if math.isnan(d) else d)
    return evaluate_flat(fdata, idata, flat)
