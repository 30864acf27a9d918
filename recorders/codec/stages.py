"""The codecs of the stages before the first step, and of the stage timings."""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

from fuzzygk.records import (
    BoundaryPoints,
    GuideSequence,
    MapRecord,
    Markers,
    RunConfig,
    SearchGraph,
    StageTiming,
)

from .. import foxglove as fg
from .. import schemas as js
from .._json import dumps, loads
from . import base
from . import fields as f
from .base import (
    CONFIG_METADATA,
    MAP_METADATA,
    RULE_BASE_ATTACHMENT,
    SCENARIO_ATTACHMENT,
    Attachment,
    Codec,
    EncodeState,
    Message,
    Metadata,
    RunLayout,
    TimedCodec,
    first_row,
)


def scenario_attachment(path: str | None) -> str:
    """The attachment name of a scenario file's text."""
    return os.path.basename(path or "") or SCENARIO_ATTACHMENT


class ConfigCodec(Codec):
    """RunConfig: every field in the ``fuzzygk.config`` metadata (values JSON-encoded), the
    texts as attachments, and a flat copy on /planner/config for Polars."""

    record, topic, schema_name = RunConfig, "/planner/config", "planner.Config"
    attached = ("scenario_text", "rule_base_text")
    fields = (
        f.string("scenario_name"),
        f.maybe_string("scenario_path"),
        f.maybe_string("map_path"),
        f.string("map_sha256"),
        f.pair("map_shape", ("map_height", "map_width"), js.INT, int),
        f.pair("start", ("start_x", "start_y"), js.NUM),
        f.pair("goal", ("goal_x", "goal_y"), js.NUM),
        f.number("start_heading"),
        f.number("start_speed"),
        f.string("software_version"),
        f.json_text("robot"),
        f.json_text("planner"),
        f.json_text("rule_base"),
    )

    def encode(self, c: RunConfig, state: EncodeState) -> list:
        state.layout = RunLayout.of(c)
        meta = {k.name: getattr(c, k.name) for k in dataclasses.fields(c)}
        meta = {k: v for k, v in meta.items() if k not in self.attached}
        meta["schema_version"] = base.SCHEMA_VERSION  # read at call time (tests patch it)
        out: list = [Metadata(CONFIG_METADATA, {k: dumps(v).decode() for k, v in meta.items()})]
        if c.scenario_text is not None:
            name = scenario_attachment(c.scenario_path)
            out.append(Attachment(name, "text/plain", c.scenario_text.encode()))
        if c.rule_base_text is not None:
            text = c.rule_base_text.encode()
            out.append(Attachment(RULE_BASE_ATTACHMENT, "application/toml", text))
        radius = c.robot.get("goal_region_radius") if isinstance(c.robot, dict) else None
        radius = float(radius) if isinstance(radius, (int, float)) else 0.0
        now = state.now
        views = [
            Message("/tf", fg.frame_transform(now), now),
            Message("/viz/start_goal", fg.start_goal(c.start, c.goal, radius, now), now),
        ]
        return [*out, *super().encode(c, state), *views]

    def decode(self, rec) -> list:
        """From the metadata (each field by its declared type) and the attachments."""
        c = rec.config
        if not c:
            return []
        values = {}
        for k in dataclasses.fields(RunConfig):
            if k.name not in self.attached:
                read, missing = _CONFIG_TYPES.get(k.type, (_same, _none))
                values[k.name] = read(c[k.name]) if k.name in c else missing()
        if "scenario_name" not in c:
            values["scenario_name"] = rec.path.stem
        names = {"scenario_text": scenario_attachment(c.get("scenario_path"))}
        names["rule_base_text"] = RULE_BASE_ATTACHMENT
        for attr, name in names.items():
            data = rec.attachments.get(name)
            values[attr] = None if data is None else data.decode("utf-8", "replace")
        return [RunConfig(**values)]


def _same(v: Any) -> Any:
    return v


def _none() -> None:
    return None


def _floats(v: Any) -> tuple:
    return tuple(f.as_float(x) for x in v)


#: RunConfig field type -> (read a metadata value, the value when the file lacks it).
_CONFIG_TYPES = {
    "str": (str, str),
    "float": (f.as_float, float),
    "tuple[int, int]": (tuple, lambda: (0, 0)),
    "tuple[float, float]": (_floats, lambda: (0.0, 0.0)),
    "dict[str, Any]": (_same, dict),
}


class MapCodec(Codec):
    """MapRecord: the grid as a foxglove.Grid on /map (resolution, origin: MAP_METADATA)."""

    record, topic, schema_name = MapRecord, "/map", "foxglove.Grid"

    def schema(self) -> dict:  # pragma: no cover - Foxglove's published schema is used
        raise NotImplementedError("/map uses Foxglove's published foxglove.Grid schema")

    def encode(self, m: MapRecord, state: EncodeState) -> list:
        out: list = []
        # -0.0 == 0.0, but an origin of -0.0 must come back as -0.0: compare the signs too
        plain = all(float(v) == 0.0 and math.copysign(1.0, float(v)) > 0 for v in m.origin)
        if float(m.resolution) != 1.0 or not plain:
            origin = [float(m.origin[0]), float(m.origin[1])]
            values = {"resolution": dumps(float(m.resolution)).decode()}
            out.append(Metadata(MAP_METADATA, values | {"origin": dumps(origin).decode()}))
        return [*out, Message(self.topic, fg.grid(m.grid, state.now), state.now)]

    def decode(self, rec) -> list:
        row = first_row(rec, self.topic)
        if row is None:
            return []
        meta = rec.metadata.get(MAP_METADATA, {})
        resolution = float(loads(meta["resolution"])) if "resolution" in meta else 1.0
        origin = tuple(float(v) for v in loads(meta["origin"])) if "origin" in meta else (0.0, 0.0)
        grid = fg.grid_cells(row, source=str(rec.path))
        return [MapRecord(grid=grid, resolution=resolution, origin=origin)]


class BoundaryCodec(Codec):
    record, topic, schema_name = (
        BoundaryPoints,
        "/planner/boundary_points",
        "planner.BoundaryPoints",
    )
    fields = (f.points("points", "x", "y"),)

    def encode(self, b: BoundaryPoints, state: EncodeState) -> list:
        ent = fg.points(
            "boundary_points", b.points, state.now, (0.9, 0.2, 0.2, 1.0), 0.9, cubes=True
        )
        return [
            *super().encode(b, state),
            Message("/viz/boundary_points", fg.scene(ent), state.now),
        ]


class MarkersCodec(Codec):
    record, topic, schema_name = Markers, "/planner/markers", "planner.Markers"
    fields = (
        f.points("raw", "raw_x", "raw_y"),
        f.points("points", "x", "y"),
        f.ints("source"),
        f.maybe_number("merge_radius"),
        f.integer("dropped_no_fit"),
        f.integer("merged"),
    )

    def encode(self, m: Markers, state: EncodeState) -> list:
        raw = fg.points("markers_raw", m.raw, state.now, (0.6, 0.6, 0.6, 0.6), 0.4)
        kept = fg.points("markers", m.points, state.now, (0.1, 0.7, 0.2, 1.0), 0.8)
        return [*super().encode(m, state), Message("/viz/markers", fg.scene(raw, kept), state.now)]


class GraphCodec(Codec):
    record, topic, schema_name = SearchGraph, "/planner/graph", "planner.Graph"
    fields = (
        f.points("nodes", "node_x", "node_y"),
        f.index_pairs("edges", "edge_i", "edge_j"),
        f.number_list("weights", "weight"),
        f.integer("start_index"),
        f.integer("goal_index"),
        f.maybe_number("turning_radius"),
        f.integer("pruned_edges"),
        f.flag("complete", True),
    )

    def encode(self, g: SearchGraph, state: EncodeState) -> list:
        # a LINE_LIST over the nodes, indexed by the edges: each node's coordinates once
        # (an empty index list would mean "no indexing", so no edges -> no points)
        now, e = state.now, g.edges
        pts = g.nodes if len(e) else g.nodes[:0]
        color = (0.5, 0.5, 0.9, 0.6)
        edges = fg.lines("graph_edges", pts, now, color, line_type=2, indices=e.reshape(-1))
        nodes = fg.points("graph_nodes", g.nodes, now, (0.3, 0.3, 0.9, 1.0), 0.5)
        return [*super().encode(g, state), Message("/viz/graph", fg.scene(edges, nodes), now)]


class GuideCodec(Codec):
    record, topic, schema_name = GuideSequence, "/planner/guide", "planner.Guide"
    fields = (
        f.points("points", "x", "y"),
        f.ints("node_indices", "node_index"),
        f.maybe_number("cost"),
        f.maybe_number("length"),
        f.maybe_number("turning_cost"),
        f.boolean("found"),
    )

    def encode(self, q: GuideSequence, state: EncodeState) -> list:
        state.guide = tuple((float(x), float(y)) for x, y in q.points.tolist())
        path = fg.lines("guide", q.points, state.now, (1.0, 0.8, 0.0, 1.0), thickness=0.35)
        pts = fg.points("guide_points", q.points, state.now, (1.0, 0.6, 0.0, 1.0), 1.0)
        return [*super().encode(q, state), Message("/viz/guide", fg.scene(path, pts), state.now)]


class TimingCodec(TimedCodec):
    """StageTiming: wall-clock data, left out altogether with ``timings=False``."""

    record, topic, schema_name = StageTiming, "/planner/timings", "planner.Timing"
    fields = (f.string("stage"), f.maybe_number("seconds"))

    def encode(self, t: StageTiming, state: EncodeState) -> list:
        return super().encode(t, state) if state.timings else []

    def timed(self, rec, steps: range | None = None) -> list[tuple[int, StageTiming]]:
        df = rec.topic(self.topic)
        rows = [] if df is None else df.iter_rows(named=True)
        return [(row["log_time"], self.from_row(row)) for row in rows]
