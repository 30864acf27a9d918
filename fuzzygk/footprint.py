"""The robot's footprint on the grid: collision of the oriented rectangle, the swept
check of one step, clearance, and the obstacle distances the fuzzy controller reads
(paper section 4: F, FL, FR, LFN, RFN, LFE, RFE).

Cells are unit squares centred on integer coordinates and the outside of the map counts
as obstacle. Headings follow the paper (see :mod:`fuzzygk.robot`).

The module's functions check their arguments on every call (the grid check reads the whole
grid). :class:`FootprintOnGrid` checks a grid once and then answers the same questions with
no further checks: the planner's per-step fast path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _footprint_kernels as _k
from .checks import check_clearance, check_grid, check_positive, kernel_grid

#: Sub-pose spacing of the swept check: translation (cells) and rotation (radians).
SWEEP_MAX_MOVE = 0.5
SWEEP_MAX_ROTATION = math.radians(2.0)
#: Perimeter sample spacing of :func:`footprint_clearance`.
CLEARANCE_SPACING = 0.5


def footprint_collides(grid, x, y, heading, length, width) -> bool:
    """True when the rectangle ``length`` x ``width`` centred on (x, y) with ``heading``
    touches an obstacle cell or leaves the map."""
    return bool(
        _k.rect_collides(
            check_grid(grid), float(x), float(y), float(heading), float(length), float(width)
        )
    )


def step_collides(grid, pose0, pose1, length, width) -> bool:
    """The swept footprint of one step: turn in place from pose0's heading to pose1's,
    then drive straight to pose1. Poses are (x, y, heading)."""
    x0, y0, a0 = map(float, pose0)
    x1, y1, a1 = map(float, pose1)
    no_pre_test = np.zeros((0, 0))  # no clearance map
    pose = (x0, y0, a0, x1, y1, a1)
    return bool(_sweep(check_grid(grid), no_pre_test, pose, float(length), float(width)))


def _sweep(grid, pre_test, poses, length: float, width: float) -> bool:
    """The swept check at the module's sub-pose spacing; ``poses`` = (x0, y0, a0, x1, y1, a1)."""
    return _k.step_collides(
        grid, pre_test, *poses, length, width, SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION
    )


def footprint_clearance(clearance, x, y, heading, length, width, cap=1e9) -> float:
    """Lower bound on the distance from the footprint to the nearest obstacle (cells)."""
    return float(
        _k.footprint_clearance(
            np.ascontiguousarray(clearance, dtype=np.float64),
            float(x),
            float(y),
            float(heading),
            float(length),
            float(width),
            CLEARANCE_SPACING,
            float(cap),
        )
    )


def ray_distance(grid, x, y, heading, max_range) -> float:
    """Distance from (x, y) along ``heading`` to the first obstacle square, capped."""
    return float(
        _k.ray_distance(
            check_grid(grid),
            float(x),
            float(y),
            math.sin(heading),
            math.cos(heading),
            float(max_range),
        )
    )


@dataclass(frozen=True)
class ObstacleDistances:
    """The paper's obstacle distances, in cells, each capped at the sensor range."""

    FL: float
    FR: float
    LFN: float
    RFN: float
    LFE: float
    RFE: float

    @property
    def F(self) -> float:
        return min(self.FL, self.FR)


def obstacle_distances(grid, x, y, heading, speed, length, width, max_range):
    """F's parts and the diagonal distances (paper section 4).

    FL, FR: from the left/right front corner straight ahead. LFN, RFN: from the left/right
    front corner along heading +45 deg / -45 deg. LFE, RFE: the same after moving forward
    one step at ``speed``.
    """
    out = np.empty(6)
    _k.sensors(
        check_grid(grid),
        float(x),
        float(y),
        float(heading),
        float(speed),
        float(length),
        float(width),
        float(max_range),
        out,
    )
    return ObstacleDistances(*out.tolist())


class FootprintOnGrid:
    """A ``length`` x ``width`` robot on one occupancy grid, checked once when built.

    The methods are the module's functions without their per-call checks (a grid check
    reads the whole grid, far more than one footprint test costs): the caller passes finite
    Python floats. The planner asks them a few times per step (a few hundred when the
    governor searches).

    Parameters
    ----------
    grid : (H, W) array
        Occupancy grid, nonzero = obstacle (:func:`fuzzygk.checks.check_grid`).
    length, width : float
        Footprint in cells, ``length`` along the heading.
    clearance : (H, W) float64, optional
        :func:`fuzzygk.clearance.clearance_map` of ``grid``; needed by :meth:`clearance`.
    checked : bool
        True: ``grid`` and ``clearance`` are already the kernels' arrays (the planner's,
        checked where the plan entered), taken as they are.

    Raises
    ------
    InputError
        A bad grid, clearance map or size.
    """

    def __init__(self, grid, length, width, clearance=None, *, checked: bool = False):
        # a copy of our own when read-only, never written
        self.grid = grid if checked else kernel_grid(grid)
        self.length = check_positive(length, "length")
        self.width = check_positive(width, "width")
        self.clearance_map = (
            clearance
            if checked or clearance is None
            else check_clearance(clearance, self.grid.shape)
        )
        # the swept check's pre-test (speed only): a (0, 0) array when there is no map
        self._sweep_clearance = np.zeros((0, 0)) if clearance is None else self.clearance_map

    # The kernels return Python bools and floats: no conversion is needed here.

    def collides(self, x: float, y: float, heading: float) -> bool:
        """:func:`footprint_collides` at pose (x, y, heading)."""
        return _k.rect_collides(self.grid, x, y, heading, self.length, self.width)

    def step_collides(self, x0: float, y0: float, a0: float, x1, y1, a1) -> bool:
        """:func:`step_collides` from pose (x0, y0, a0) to pose (x1, y1, a1)."""
        return _k.step_collides(
            self.grid, self._sweep_clearance, x0, y0, a0, x1, y1, a1, self.length, self.width,
            SWEEP_MAX_MOVE, SWEEP_MAX_ROTATION,
        )  # fmt: skip

    def clearance(self, x: float, y: float, heading: float, cap: float = 1e9) -> float:
        """:func:`footprint_clearance` at pose (x, y, heading) (needs ``clearance``)."""
        return _k.footprint_clearance(
            self.clearance_map, x, y, heading, self.length, self.width, CLEARANCE_SPACING, cap
        )

    def sense(self, x: float, y: float, heading: float, speed, max_range, out) -> None:
        """:func:`obstacle_distances` into ``out``, a writable (6,) float64 array:
        FL, FR, LFN, RFN, LFE, RFE in that order."""
        _k.sensors(self.grid, x, y, heading, speed, self.length, self.width, max_range, out)
