"""Open an MCAP recording and rebuild its :mod:`fuzzygk.records` stage records.

Shared by replay, analysis and report. The file is read with
:func:`fuzzygk.recorders.mcap_reader.read_recording` (damage-tolerant: every complete chunk is
returned and the damage listed in a report) and the records are rebuilt by their codecs
(:mod:`fuzzygk.recorders.codec`), the same that wrote them. Rebuilding the records lets the replay
hand them to :class:`fuzzygk.recorders.rerun_recorder.RerunRecorder`, so a replayed .rrd has the
same entities and blueprint as a live recording by construction.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl

from fuzzygk.errors import InputError
from fuzzygk.recorders.codec import CODECS, STEP_PREFIXES, decode_records, step_ns_of
from fuzzygk.recorders.mcap_reader import Recording

#: The stages before the first step, in the planner's order.
STATIC_KINDS = ("config", "map", "boundary_points", "markers", "graph", "guide")


@dataclass
class Loaded(Recording):
    """One opened recording (a :class:`fuzzygk.recorders.mcap_reader.Recording`) with the views
    the viewer's commands share."""

    @property
    def steps(self) -> pl.DataFrame:
        """/planner/steps sorted by step (an empty frame when the file has no steps)."""
        df = self.topic("/planner/steps")
        if df is None:
            return pl.DataFrame(schema={"step": pl.Int64})
        return df.sort("step")

    def step_columns(self) -> tuple[list[str], list[str], list[str]]:
        """Column names of the inputs, input terms and rules, in record order."""
        cols = self.steps.columns
        return tuple([c for c in cols if c.startswith(p)] for p in STEP_PREFIXES)

    @property
    def robot(self) -> dict:
        return dict(self.config.get("robot") or {})

    @property
    def step_ns(self) -> int:
        """Log time per step (the recorder's ``step_ns``)."""
        return step_ns_of(self)


def open_recording(
    path: str | os.PathLike, *, on_damage: str = "warn", steps_required: bool = False
) -> Loaded:
    """Read ``path`` into a :class:`Loaded`.

    Parameters
    ----------
    on_damage : {"warn", "print", "ignore"}
        A damaged file is still read (every complete chunk); this says how to tell:
        a :class:`fuzzygk.recorders.mcap_reader.McapDamageWarning`, a ``warning:`` paragraph on
        stderr (the command line), or nothing.
    steps_required : bool
        Refuse a file without usable planner steps (:func:`require_steps`): what every
        reading command needs.

    Raises
    ------
    InputError
        The file is missing or not MCAP; :class:`fuzzygk.recorders.mcap_reader.SchemaVersionError`
        (an InputError) when a topic was written with a newer schema version.
    """
    from fuzzygk.recorders.mcap_reader import McapDamageWarning, read_recording

    p = Path(path)
    if not p.is_file():
        raise InputError("no such recording file", source=str(p))
    rec = read_recording(p)
    if not rec.report.ok:
        if on_damage == "warn":
            warnings.warn(rec.report.describe(), McapDamageWarning, stacklevel=2)
        elif on_damage == "print":
            print("fuzzygk: warning: " + rec.report.describe(), file=sys.stderr)
    loaded = Loaded(**{f.name: getattr(rec, f.name) for f in dataclasses.fields(rec)})
    return require_steps(loaded) if steps_required else loaded


def require_steps(rec: Recording):
    """``rec``, checked to hold planner steps, each with its ``step`` number.

    Raises
    ------
    InputError
        Naming the file: no ``/planner/steps`` messages (another program's MCAP, or a run
        killed before its first step), or messages without a ``step`` field.
    """
    df = rec.topics.get("/planner/steps")
    src = str(rec.path)
    if df is None or df.height == 0:
        planner = sorted(t for t in rec.topics if t.startswith("/planner/"))
        if planner:
            why = "the recording ended before the first step (killed early or cut short)"
        else:
            held = ", ".join(sorted(rec.topics)[:5]) or "no messages at all"
            why = f"not a fuzzygk recording (no /planner topics; it holds {held})"
        raise InputError(f"no planner steps to read: {why}", source=src)
    if "step" not in df.columns or df["step"].null_count() or not df["step"].dtype.is_integer():
        bad = df.height if "step" not in df.columns else df["step"].null_count() or df.height
        raise InputError(
            f"{bad} of {df.height} messages have no whole-number 'step' field",
            source=src,
            field="/planner/steps",
        )
    return rec


def grid_of(rec: Recording) -> np.ndarray | None:
    """The (H, W) uint8 occupancy grid from the /map topic, or None."""
    maps = CODECS["map"].decode(rec)
    return maps[0].grid if maps else None


def static_records(rec: Recording) -> list:
    """RunConfig, MapRecord, BoundaryPoints, Markers, SearchGraph, GuideSequence (those
    present in the file), in the planner's order."""
    return decode_records(rec, kinds=STATIC_KINDS)


def all_records(rec: Recording, steps: range | None = None) -> list:
    """Every record rebuilt, in the planner's order
    (:func:`fuzzygk.recorders.codec.decode_records`):
    static stages, then each step with its events, the timings, the summary. ``steps``
    keeps only those steps and their events."""
    return decode_records(rec, steps)
