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
from fuzzygk.recorders.codec import (
    CODECS,
    STEP_PREFIXES,
    decode_records,
    step_ns_of,
)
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
        stderr (the command line), or nothing. The warning ends with the steps read.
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
        what = (
            "no such recording file"
            if not p.exists()
            else "a folder, not a recording file (give its .mcap files)"
            if p.is_dir()
            else f"{_kind(p)}, not a recording file: give an .mcap file"
        )
        raise InputError(what, source=str(p))
    rec = read_recording(p)
    loaded = Loaded(**{f.name: getattr(rec, f.name) for f in dataclasses.fields(rec)})
    if steps_required:
        require_steps(loaded)  # before the warning: its one line names the damage
    if not rec.report.ok:
        text = rec.report.describe() + _steps_used(loaded)
        if on_damage == "warn":
            warnings.warn(text, McapDamageWarning, stacklevel=2)
        elif on_damage == "print":
            print("fuzzygk: warning: " + text, file=sys.stderr)
    return loaded


def _steps_used(rec: Loaded) -> str:
    """The line a damage warning ends with: the steps that were read, and are used."""
    st = rec.steps
    if not st.height:
        return ""
    lo, hi = int(st["step"].min()), int(st["step"].max())
    return f"\n  the {st.height} steps read ({lo} to {hi}) are used; the rest is lost"


def _kind(p: Path) -> str:
    """What stands at ``p`` that is neither a file nor a folder, in words."""
    import stat

    mode = p.stat().st_mode
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "a socket" if stat.S_ISSOCK(mode) else "not a regular file"


def require_steps(rec: Recording):
    """``rec``, checked to hold planner steps, each with its ``step`` number.

    Raises
    ------
    InputError
        Naming the file: no ``/planner/steps`` messages (another program's MCAP, a run
        killed before its first step, a file truncated before it), messages without a
        ``step`` field, or without the other fields of a planner step (of their type).
    """
    df = rec.topics.get("/planner/steps")
    src = str(rec.path)
    if df is None or df.height == 0:
        raise InputError(f"no planner steps to read: {_why_no_steps(rec)}", source=src)
    if "step" not in df.columns or df["step"].null_count() or not df["step"].dtype.is_integer():
        bad = df.height if "step" not in df.columns else df["step"].null_count() or df.height
        raise InputError(
            f"{bad} of {df.height} messages have no whole-number 'step' field",
            source=src,
            field="/planner/steps",
        )
    wrong = _wrong_step_fields(df)
    if wrong:
        shown = "; ".join(wrong[:6]) + (f"; and {len(wrong) - 6} more" if len(wrong) > 6 else "")
        raise InputError(
            f"not a fuzzygk recording: its step messages do not have the planner's fields "
            f"({shown})",
            source=src,
            field="/planner/steps",
        )
    return rec


def _why_no_steps(rec: Recording) -> str:
    """Why a file has no /planner/steps messages, in words: truncated or damaged (the first
    damage named), ended before its first step, or another program's MCAP."""
    planner = any(t.startswith("/planner/") for t in rec.topics)
    if rec.report.damage:
        return (
            f"the file is truncated or damaged ({rec.report.damage[0]}) and none of the "
            "planner's steps survives"
        )
    if planner:
        return "the recording ended before the first step (the planner stopped before it)"
    held = ", ".join(sorted(rec.topics)[:5]) or "no messages at all"
    return f"not a fuzzygk recording (no /planner topics; it holds {held})"


#: The dtype tests of the JSON Schema types of the step fields (null: a key always null).
_DTYPE_OK = {
    "integer": lambda d: d.is_integer(),
    "number": lambda d: d.is_numeric() or d == pl.Null,
    "string": lambda d: d in (pl.String, pl.Null),
    "boolean": lambda d: d in (pl.Boolean, pl.Null),
}


def _wrong_step_fields(df: pl.DataFrame) -> list[str]:
    """The step fields the codec (:class:`fuzzygk.recorders.codec.steps.StepCodec`) reads
    that ``df`` lacks, or holds with another type, or (whole numbers) with nulls."""
    wrong = []
    for fld in CODECS["step"].fields:
        for key, schema in fld.keys.items():
            kinds = schema.get("type", [])
            kind = next(k for k in ([kinds] if isinstance(kinds, str) else kinds) if k != "null")
            if key not in df.columns:
                wrong.append(f"no {key!r}")
            elif not _DTYPE_OK[kind](df[key].dtype):
                wrong.append(f"{key!r} is {df[key].dtype}, not {kind}")
            elif kind == "integer" and df[key].null_count():
                wrong.append(f"{key!r} is missing in {df[key].null_count()} messages")
    return wrong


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
    keeps only those steps and their events (an end past the recorded steps is brought
    back to them)."""
    st = rec.steps
    if steps is not None and st.height:
        lo, hi = int(st["step"].min()), int(st["step"].max()) + 1
        steps = range(min(max(steps.start, lo), hi), max(min(steps.stop, hi), lo))
    return decode_records(rec, steps)
