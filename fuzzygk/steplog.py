"""The step loop's bookkeeping: one row per step (the paper's Table 1 and more), the fuzzy
internals of each step, and a :class:`~fuzzygk.records.StepRecord` per step for the
recorder.

:class:`StepLog` collects :class:`StepRow` s as the loop takes steps and ends with the
:class:`StepTable` and :class:`FuzzyTrace` a :class:`~fuzzygk.planner.PlanResult` holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import _gap_kernels
from .records import Event, StepRecord

__all__ = ["FuzzyTrace", "StepLog", "StepRow", "StepTable"]


@dataclass(frozen=True)
class StepTable:
    """The paper's Table 1 and more, one entry per step, as numpy columns.

    ``clearance`` is the gap (cells) after the step: the exact Euclidean distance from the
    footprint at the row's pose to the nearest obstacle square or the map's outside, 0 when
    they touch, capped at the sensor range (:func:`fuzzygk.gap.footprint_gap`).
    """

    step: np.ndarray
    x: np.ndarray
    y: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    price: np.ndarray
    turn: np.ndarray
    target_x: np.ndarray
    target_y: np.ndarray
    mode: np.ndarray  # str
    guide_index: np.ndarray
    clearance: np.ndarray
    fallback: np.ndarray  # str

    def __len__(self) -> int:
        return len(self.step)

    def columns(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    def to_polars(self):
        import polars as pl

        cols = self.columns()
        df = pl.DataFrame({k: (v.tolist() if v.dtype.kind == "U" else v) for k, v in cols.items()})
        return df.rename(
            {
                "step": "Step",
                "x": "X",
                "y": "Y",
                "angle": "Angle",
                "speed": "Speed",
                "price": "Price",
            }
        )


@dataclass(frozen=True)
class FuzzyTrace:
    """The fuzzy internals of every step (row 0, the start pose, is all zeros)."""

    inputs: np.ndarray  # (S, n_inputs)
    memberships: np.ndarray  # (S, n_terms)
    strengths: np.ndarray  # (S, n_rules)
    aggregated: np.ndarray  # (S, n_out)
    crisp: np.ndarray  # (S,)
    fired: np.ndarray  # (S,) bool


class StepRow(NamedTuple):
    """One step as the loop took it (the footprint's gap, ``clearance``, is added by the
    log)."""

    step: int
    x: float
    y: float
    #: Heading after the step, wrapped to [-pi, pi) (the start heading as given).
    angle: float
    speed: float
    price: float
    turn: float
    target_x: float
    target_y: float
    mode: str
    guide_index: int
    fallback: str
    crisp: float
    fired: bool
    speed_target: float
    #: What set the speed (:func:`fuzzygk.motion.speed_law`); "" for the start pose.
    speed_bound: str = ""


class StepLog:
    """The rows of one plan, and a StepRecord per row for ``emit``.

    Parameters
    ----------
    footprint : FootprintOnGrid
        Each row's clearance is the footprint's gap at the row's pose
        (:func:`fuzzygk.gap.footprint_gap`; the footprint's clearance map, when it has one,
        bounds the search).
    clearance_cap : float
        Gaps are capped here (the sensor range, cells).
    controller : TurnController
        Its :meth:`~fuzzygk.controller.TurnController.traced` is the row's fuzzy part.
    emit : callable or None
    """

    def __init__(self, footprint, clearance_cap: float, controller, emit: Callable | None):
        self.footprint = footprint
        self.cap = float(clearance_cap)
        clr = footprint.clearance_map
        self._clearance_map = np.zeros((0, 0)) if clr is None else clr
        self.controller = controller
        self.emit = emit
        self.rows: list[StepRow] = []
        self.clearances: list[float] = []
        self.fuzzy: list[np.ndarray] = []  # TurnController.traced() per row
        self._spans = controller.trace_spans()

    def add(self, row: StepRow) -> None:
        """Log one step: its gap, the controller's arrays, its record."""
        fp = self.footprint
        c = _gap_kernels.footprint_gap(
            fp.grid, self._clearance_map, row.x, row.y, row.angle, fp.length, fp.width, self.cap
        )
        # one copy of the controller's arrays serves the trace and the record (neither
        # is written to)
        traced = self.controller.traced()
        self.rows.append(row)
        self.clearances.append(c)
        self.fuzzy.append(traced)
        if self.emit:
            self.emit(_step_record(row, c, tuple(traced[i:j] for i, j in self._spans)))

    def finish(self, success: bool, reason: str):
        """(StepTable, FuzzyTrace, success, reason); the closing Event goes to ``emit``."""
        cols = {k: np.asarray(v) for k, v in zip(StepRow._fields, zip(*self.rows))}
        table = StepTable(
            **{k: cols[k] for k in StepTable.__dataclass_fields__ if k != "clearance"},
            clearance=np.asarray(self.clearances),
        )
        rows = np.array(self.fuzzy)
        inputs, memberships, strengths, aggregated = (rows[:, i:j].copy() for i, j in self._spans)
        trace = FuzzyTrace(inputs, memberships, strengths, aggregated, cols["crisp"], cols["fired"])
        if self.emit:
            self.emit(
                Event(
                    step=len(table),
                    level="info" if success else "error",
                    message=("success: " if success else "failure: ") + reason,
                )
            )
        return table, trace, success, reason


#: The step record's fields that are the row's, by the same name.
_ROW_FIELDS = tuple(f for f in StepRecord.__dataclass_fields__ if f in StepRow._fields)


def _step_record(row: StepRow, clearance: float, arrays) -> StepRecord:
    inputs, memberships, strengths, aggregated = arrays
    return StepRecord(
        **{f: getattr(row, f) for f in _ROW_FIELDS},
        target=(row.target_x, row.target_y),
        clearance=clearance,
        inputs=inputs,
        memberships=memberships,
        strengths=strengths,
        aggregated=aggregated,
    )
