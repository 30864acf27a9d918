"""One codec per stage record: its JSON Schema, its MCAP messages and its decoding, together.

Each :class:`Codec` keeps, side by side (as the mcap package's ``records.py`` keeps each
record's ``write`` and ``read``), what one kind of :mod:`fuzzygk.records` record becomes in
the MCAP log and how it comes back:

* ``fields``: the record's fields as message keys (:mod:`fuzzygk.recorders.codec.fields`), which
give
  the topic's JSON Schema (``schema()``), its payload (``payload()``) and the decoding of
  a message row (``from_row()``);
* ``encode(record, state)``: every MCAP item the record is written as, in write order
  (:mod:`.base`'s ``Message``, ``Metadata``, ``Attachment``), visual topics included;
* ``decode(recording)``: the records rebuilt from a file read back with
  :func:`fuzzygk.recorders.mcap_reader.read_recording`.

:data:`CODECS` (record kind -> codec, in the planner's order) is the one dispatch table:
:func:`codec_of` serves the MCAP recorder, the Rerun recorder and the viewer. Adding a
field to a record takes its line in ``fuzzygk/records.py`` and one ``Field`` line in its
codec (RunConfig fields need not even that: the config is written and read back field by
field, by type, see :class:`ConfigCodec`). The codecs live in :mod:`.stages` (the stages
before the first step, and the timings) and :mod:`.steps` (steps, events, summary), on
:mod:`.base` (the log's constants, the encoding state, the base class).

Log times come from the step index (step k at ``k * step_ns``; records before the first
step at 0), never from the clock: the same plan always gives the same bytes.
"""

from __future__ import annotations

from functools import cache

from .. import schemas as js
from .base import (
    CONFIG_METADATA,
    LEVEL_NAMES,
    MAP_METADATA,
    RULE_BASE_ATTACHMENT,
    SCENARIO_ATTACHMENT,
    STATUS_METADATA,
    STEP_NS,
    STEP_PREFIXES,
    VERSION_KEY,
    Codec,
    EncodeState,
    channel_metadata,
    describe_error,
    error_message,
    sanitize,
    status_metadata,
    step_ns_of,
    summary_text,
)
from .stages import (
    BoundaryCodec,
    ConfigCodec,
    GraphCodec,
    GuideCodec,
    MapCodec,
    MarkersCodec,
    TimingCodec,
    scenario_attachment,
)
from .steps import EventCodec, StepCodec, SummaryCodec

__all__ = [
    # the one dispatch table, and what reads and writes through it
    "CODECS",
    "TOPICS",
    "codec_of",
    "analysis_schemas",
    "schema_of",
    "decode_records",
    "step_ns_of",
    # the log's constants, defined once
    "STEP_NS",
    "VERSION_KEY",
    "CONFIG_METADATA",
    "STATUS_METADATA",
    "MAP_METADATA",
    "RULE_BASE_ATTACHMENT",
    "SCENARIO_ATTACHMENT",
    "STEP_PREFIXES",
    "LEVEL_NAMES",
    # the base class and the encoding's state (the items a record is written as, and the
    # run's layout, are fuzzygk.recorders.codec.base's)
    "Codec",
    "EncodeState",
    "channel_metadata",
    "status_metadata",
    "error_message",
    "describe_error",
    "summary_text",
    "sanitize",
    "scenario_attachment",
    # one codec per record kind
    "ConfigCodec",
    "MapCodec",
    "BoundaryCodec",
    "MarkersCodec",
    "GraphCodec",
    "GuideCodec",
    "TimingCodec",
    "StepCodec",
    "EventCodec",
    "SummaryCodec",
]

#: Record kind -> its codec, in the planner's order: the one dispatch table.
CODECS: dict[str, Codec] = {
    c.kind: c
    for c in (
        ConfigCodec(),
        MapCodec(),
        BoundaryCodec(),
        MarkersCodec(),
        GraphCodec(),
        GuideCodec(),
        TimingCodec(),
        StepCodec(),
        EventCodec(),
        SummaryCodec(),
    )
}

#: Topic -> schema name. Analysis topics first, then the visual ones.
TOPICS: dict[str, str] = {
    "/planner/config": "planner.Config",
    "/planner/boundary_points": "planner.BoundaryPoints",
    "/planner/markers": "planner.Markers",
    "/planner/graph": "planner.Graph",
    "/planner/guide": "planner.Guide",
    "/planner/steps": "planner.Step",
    "/planner/fuzzy_output": "planner.FuzzyOutput",
    "/planner/summary": "planner.Summary",
    "/planner/timings": "planner.Timing",
    "/map": "foxglove.Grid",
    "/viz/boundary_points": "foxglove.SceneUpdate",
    "/viz/markers": "foxglove.SceneUpdate",
    "/viz/graph": "foxglove.SceneUpdate",
    "/viz/guide": "foxglove.SceneUpdate",
    "/viz/robot": "foxglove.SceneUpdate",
    "/viz/pose": "foxglove.PoseInFrame",
    "/viz/path": "foxglove.SceneUpdate",
    "/viz/target": "foxglove.SceneUpdate",
    "/viz/start_goal": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransform",
    "/events": "foxglove.Log",
}


def codec_of(record, who: object = None) -> Codec:
    """The codec of ``record`` by its kind; TypeError naming ``who`` for anything else."""
    codec = CODECS.get(getattr(record, "kind", None))
    if codec is None or not isinstance(record, codec.record):
        name = type(who).__name__ if who is not None else "fuzzygk.recorders.codec"
        raise TypeError(f"{name} cannot record {type(record).__name__}")
    return codec


@cache
def analysis_schemas() -> dict[str, dict]:
    """Every planner.* schema but planner.Step (which depends on the rule base), by name."""
    out = {
        c.schema_name: c.schema() for c in CODECS.values() if c.schema_name.startswith("planner.")
    }
    del out["planner.Step"]
    out["planner.FuzzyOutput"] = CODECS["step"].output_schema()
    return out


def schema_of(topic: str, state: EncodeState) -> tuple[str, bytes]:
    """(schema name, schema bytes) of ``topic`` (planner.Step: from ``state.step_keys``)."""
    name = TOPICS[topic]
    if name.startswith("foxglove."):
        return name, js.foxglove_schema_bytes(name)
    if name == "planner.Step":
        return name, js.schema_bytes(CODECS["step"].schema(state.step_keys))
    return name, js.schema_bytes(analysis_schemas()[name])


#: Order of records logged at the same time: the static stages (all at 0), then a step,
#: the events of that step, a timing taken then, the summary.
_ORDER = ("config", "map", "boundary_points", "markers", "graph", "guide")
_ORDER += ("step", "event", "timing", "summary")


def decode_records(rec, steps: range | None = None, kinds=None) -> list:
    """Every record rebuilt from ``rec`` (a :class:`fuzzygk.recorders.mcap_reader.Recording`), in
    the planner's order: by log time, then by :data:`_ORDER`.

    ``steps`` keeps only those steps and their events (every other record is kept);
    ``kinds`` only records of those kinds.
    """
    timed = []
    for rank, kind in enumerate(_ORDER):
        if kinds is None or kind in kinds:
            got = CODECS[kind].timed(rec, steps)
            timed += [(int(t), rank, i, r) for i, (t, r) in enumerate(got)]
    return [t[-1] for t in sorted(timed, key=lambda t: t[:3])]
