"""The codecs of the records that have a log time of their own: steps, events, summary."""

from __future__ import annotations

import numpy as np

from fuzzygk.records import Event, PlanSummary, StepRecord

from .. import foxglove as fg
from .. import schemas as js
from ..trail import trail
from . import fields as f
from .base import (
    LEVEL_NAMES,
    STEP_PREFIXES,
    EncodeState,
    Message,
    TimedCodec,
    step_ns_of,
    summary_text,
)


class StepCodec(TimedCodec):
    """StepRecord: a flat row on /planner/steps (a key per input, input term and rule,
    named after the run's rule base), its aggregated output set on /planner/fuzzy_output
    and the robot on /viz/robot and /viz/pose, all at the step's log time."""

    record, topic, schema_name = StepRecord, "/planner/steps", "planner.Step"
    output_topic = "/planner/fuzzy_output"
    #: foxglove.Log name of the warnings of steps with a fallback (not planner events).
    warning_source = "fuzzygk.step"
    arrays = ("inputs", "memberships", "strengths")  #: keyed by STEP_PREFIXES
    fields = (
        f.integer("step"),
        f.maybe_number("x"),
        f.maybe_number("y"),
        f.maybe_number("angle"),
        f.maybe_number("speed"),
        f.maybe_number("price"),
        f.maybe_number("turn"),
        f.pair("target", ("target_x", "target_y"), js.NUM_OR_NULL),
        f.string("mode"),
        f.integer("guide_index"),
        f.maybe_number("clearance"),
        f.maybe_number("crisp"),
        f.boolean("fired"),
        f.string("fallback"),
        f.maybe_number("speed_target"),
        f.string("speed_bound"),
    )
    output_fields = (
        f.integer("step"),
        f.maybe_number("universe_lo"),
        f.maybe_number("universe_hi"),
        f.numbers("aggregated"),
    )

    def schema(self, keys: tuple = ((), (), ())) -> dict:
        """planner.Step with the array keys ``keys`` (:meth:`RunLayout.step_keys`)."""
        extra = {k: js.NUM_OR_NULL for group in keys for k in group}
        return f.row_schema(self.schema_name, self.fields, extra)

    def output_schema(self) -> dict:
        return f.row_schema("planner.FuzzyOutput", self.output_fields)

    def encode(self, s: StepRecord, state: EncodeState) -> list:
        if state.step_keys is None:
            sizes = (len(getattr(s, a)) for a in self.arrays)
            state.step_keys = state.layout.step_keys(*sizes)
        t = state.at_step(s.step)
        row = self.payload(s)
        for keys, a in zip(state.step_keys, self.arrays, strict=True):
            row.update(zip(keys, getattr(s, a).tolist(), strict=False))
        lo, hi = state.layout.universe or (None, None)
        out = {
            "step": int(s.step),
            "universe_lo": lo,
            "universe_hi": hi,
            "aggregated": s.aggregated,
        }
        length, width = state.layout.robot_size
        state.steps += 1
        return [
            Message(self.topic, row, t),
            Message(self.output_topic, out, t),
            Message("/viz/robot", fg.robot(s.x, s.y, s.angle, length, width, t, s.step), t),
            Message("/viz/pose", fg.pose(s.x, s.y, s.angle, t), t),
            *self.views(s, state, t),
        ]

    def views(self, s: StepRecord, state: EncodeState, t: int) -> list:
        """/viz/path (the path so far), /viz/target, and a warning on /events when the
        planner did not take the fuzzy step as it was."""
        state.path.append((float(s.x), float(s.y)))
        g, i = state.guide, int(s.guide_index)
        guide = g[i] if 0 <= i < len(g) and s.mode != "start" else None
        tx, ty = s.target
        out = [
            Message("/viz/path", fg.path(trail(np.asarray(state.path)), t), t),
            Message("/viz/target", fg.target(tx, ty, s.mode, guide, i, t), t),
        ]
        if s.fallback:
            text = f"step {s.step}: {s.fallback}"
            out.append(Message("/events", fg.log(t, "warning", text, self.warning_source), t))
        return out

    def timed(self, rec, steps: range | None = None) -> list[tuple[int, StepRecord]]:
        """The steps sorted by step (only those in ``steps``). A step of a damaged file
        whose /planner/fuzzy_output message was lost is left out (it would be incomplete)."""
        df = rec.topic(self.topic)
        if df is None:
            return []
        df = df.sort("step")
        if steps is not None:
            df = df.filter(df["step"].is_between(steps.start, steps.stop - 1))
        cols = [[c for c in df.columns if c.startswith(p)] for p in STEP_PREFIXES]
        blocks = [_float_block(df, c) for c in cols]
        agg = self._aggregated(rec)
        keys = [k for fld in self.fields for k in fld.keys if k in df.columns]
        out = []
        for i, row in enumerate(df.select(*keys, "log_time").iter_rows(named=True)):
            step = int(row["step"])
            if agg is not None and step not in agg:
                continue  # a step whose messages were cut off half way (damaged file)
            arrays = {a: b[i].copy() for a, b in zip(self.arrays, blocks, strict=True)}
            a = np.zeros(0) if agg is None else agg[step]
            out.append((row["log_time"], self.from_row(row, **arrays, aggregated=a)))
        return out

    def _aggregated(self, rec) -> dict[int, np.ndarray] | None:
        fo = rec.topic(self.output_topic)
        if fo is None:
            return None
        rows = fo.select("step", "aggregated").iter_rows()
        return {int(step): f.float_array(a) for step, a in rows}


def _float_block(df, cols: list[str]) -> np.ndarray:
    """(rows, len(cols)) float64 of the columns ``cols``, null as NaN."""
    if not cols:
        return np.zeros((df.height, 0))
    import polars as pl

    return df.select(pl.col(cols).cast(pl.Float64).fill_null(float("nan"))).to_numpy()


class EventCodec(TimedCodec):
    """Event: a foxglove.Log line on /events at the event's step."""

    record, topic, schema_name = Event, "/events", "foxglove.Log"
    source = "fuzzygk.planner"

    def schema(self) -> dict:  # pragma: no cover - Foxglove's published schema is used
        raise NotImplementedError("/events uses Foxglove's published foxglove.Log schema")

    def encode(self, e: Event, state: EncodeState) -> list:
        t = state.at_step(e.step)
        return [Message(self.topic, fg.log(t, e.level, e.message, self.source), t)]

    def timed(self, rec, steps: range | None = None) -> list[tuple[int, Event]]:
        """Planner events (and an interrupting error); the summary's own log line is left
        out: it is rebuilt from the PlanSummary."""
        ev = rec.topic(self.topic)
        if ev is None:
            return []
        ns = step_ns_of(rec)
        out = []
        for t, level, text, name in ev.select("log_time", "level", "message", "name").iter_rows():
            step = int(t) // ns
            if name in (SummaryCodec.source, StepCodec.warning_source):
                continue  # rebuilt from the PlanSummary and the StepRecords
            if steps is not None and step not in steps:
                continue
            out.append(
                (t, Event(step=step, level=LEVEL_NAMES.get(int(level), "info"), message=text))
            )
        return out


class SummaryCodec(TimedCodec):
    """PlanSummary: /planner/summary (``stage_seconds`` only with timings) and its log line."""

    record, topic, schema_name = PlanSummary, "/planner/summary", "planner.Summary"
    source = "fuzzygk.summary"
    fields = (
        f.boolean("success"),
        f.string("reason"),
        f.integer("steps"),
        f.maybe_number("path_length"),
        f.maybe_number("min_clearance"),
        f.maybe_number("max_abs_turn"),
        f.maybe_number("max_abs_speed_change"),
        f.maybe_number("guide_cost"),
        f.number_map("stage_seconds"),
    )

    def payload(self, p: PlanSummary, timings: bool = True) -> dict:
        out = super().payload(p)
        if not timings:
            del out["stage_seconds"]
        return out

    def encode(self, p: PlanSummary, state: EncodeState) -> list:
        level = "info" if p.success else "error"
        state.summary = True
        return [
            Message(self.topic, self.payload(p, state.timings), state.now),
            Message("/events", fg.log(state.now, level, summary_text(p), self.source), state.now),
        ]

    def timed(self, rec, steps: range | None = None) -> list[tuple[int, PlanSummary]]:
        df = rec.topic(self.topic)
        return [] if df is None else [(df["log_time"][0], self.from_row(df.row(0, named=True)))]
