"""McapRecorder: every stage of a plan into one MCAP file, the canonical log.

Layout (see :mod:`recorders.schemas` for the topics and schemas):

* JSON messages (``json`` encoding) with JSON Schema channel schemas, zstd chunks; each
  channel's metadata carries ``fuzzygk.schema_version``.
* The run configuration as the metadata record ``fuzzygk.config`` (each value a JSON
  string); the scenario file and the rule base TOML as attachments.
* Log times come from the step index (step k at ``k * step_ns``; stages before the first
  step at 0), never from the clock, so the same plan always gives the same bytes. The only
  wall-clock data, stage timings and ``PlanSummary.stage_seconds``, go on
  ``/planner/timings`` and are left out altogether with ``timings=False``.
* Messages are written as they arrive. Leaving the ``with`` block always finishes the file;
  an exception (or Ctrl-C) is logged on ``/events`` first, and the metadata record
  ``fuzzygk.recording`` tells whether the plan's summary arrived.

Example::

    with McapRecorder("plan.mcap", timings=False) as rec:
        plan(scenario, recorder=rec)
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from fuzzygk.records import SCHEMA_VERSION

from . import foxglove as fg
from ._json import dumps
from .schemas import (
    CONFIG_METADATA,
    STATUS_METADATA,
    TOPICS,
    VERSION_KEY,
    analysis_schemas,
    foxglove_schema_bytes,
    schema_bytes,
    step_keys,
    step_schema,
)

#: Nanoseconds of log time per step (step k is logged at k * STEP_NS).
STEP_NS = 100_000_000
_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


def _f(v: Any) -> Any:
    """Floats as they are (the JSON encoder writes NaN/inf as null)."""
    return float(v)


class McapRecorder:
    """Write the records of one plan to an MCAP file.

    Parameters
    ----------
    path : str or Path
        The file to write (overwritten).
    timings : bool
        Record wall-clock stage timings (``/planner/timings`` and the summary's
        ``stage_seconds``). False gives files that depend only on the plan.
    step_ns : int
        Log time per step, in nanoseconds.
    chunk_size : int
        Bytes of messages per chunk before it is compressed and written. Moderate chunks
        keep most of a file readable when it is cut short.
    compression : {"zstd", "lz4", "none"}
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        timings: bool = True,
        step_ns: int = STEP_NS,
        chunk_size: int = 64 * 1024,
        compression: str = "zstd",
    ) -> None:
        self.path = Path(path)
        self.timings = bool(timings)
        self.step_ns = int(step_ns)
        self.chunk_size = int(chunk_size)
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {sorted(_COMPRESSION)}")
        self.compression = compression
        self._file = None
        self._writer: Writer | None = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._seq: dict[int, int] = {}
        self._now = 0
        self._config = None
        self._step_keys: tuple[list[str], list[str], list[str]] | None = None
        self._robot_size = (1.0, 1.0)
        self._steps = 0
        self._summary = False
        self._error = ""
        self._closed = False
        self._dispatch = {
            "config": self._config_rec,
            "map": self._map_rec,
            "boundary_points": self._boundary_rec,
            "markers": self._markers_rec,
            "graph": self._graph_rec,
            "guide": self._guide_rec,
            "timing": self._timing_rec,
            "step": self._step_rec,
            "event": self._event_rec,
            "summary": self._summary_rec,
        }

    # -- lifecycle -------------------------------------------------------------------
    def open(self) -> McapRecorder:
        """Create the file and write the MCAP header (done by ``with`` and ``record``)."""
        if self._writer is None:
            if self._closed:
                raise RuntimeError(f"{self.path}: recorder already closed")
            self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
            self._writer = Writer(
                self._file,
                chunk_size=self.chunk_size,
                compression=_COMPRESSION[self.compression],
            )
            self._writer.start(profile="", library=f"fuzzygk-recorders; {LIBRARY_IDENTIFIER}")
        return self

    def __enter__(self) -> McapRecorder:
        return self.open()

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is not None:
            self.record_error(exc)
        self.close()
        return False

    def record_error(self, exc: BaseException) -> None:
        """Log an error event naming ``exc`` (at the current log time)."""
        self._error = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        try:
            self._log("error", f"recording interrupted by {self._error}", "fuzzygk.recorder")
        except Exception:  # noqa: BLE001 - finishing the file matters more
            pass

    def close(self) -> None:
        """Finish the file (summary section, footer). Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        if self._writer is None:
            return
        try:
            status = {
                "complete": "true" if (self._summary and not self._error) else "false",
                "summary": "true" if self._summary else "false",
                "error": self._error,
                "steps": str(self._steps),
                "schema_version": str(SCHEMA_VERSION),
            }
            self._writer.add_metadata(STATUS_METADATA, status)
            self._writer.finish()
        finally:
            self._file.close()
            self._writer = None

    # -- protocol --------------------------------------------------------------------
    def record(self, record) -> None:
        """Write one :mod:`fuzzygk.records` record (never modifies it)."""
        if self._writer is None:
            self.open()
        handler = self._dispatch.get(getattr(record, "kind", None))
        if handler is None:
            raise TypeError(f"McapRecorder cannot record {type(record).__name__}")
        handler(record)

    # -- plumbing --------------------------------------------------------------------
    def _channel(self, topic: str, schema: dict | None = None) -> int:
        cid = self._channels.get(topic)
        if cid is not None:
            return cid
        name = TOPICS[topic]
        sid = self._schemas.get(name)
        if sid is None:
            if name.startswith("foxglove."):
                data = foxglove_schema_bytes(name)
            else:
                data = schema_bytes(schema if schema is not None else analysis_schemas()[name])
            sid = self._writer.register_schema(name, SchemaEncoding.JSONSchema, data)
            self._schemas[name] = sid
        cid = self._writer.register_channel(
            topic, MessageEncoding.JSON, sid, {VERSION_KEY: str(SCHEMA_VERSION)}
        )
        self._channels[topic] = cid
        self._seq[cid] = 0
        return cid

    def _write(self, topic: str, payload: dict, ns: int | None = None, schema=None) -> None:
        cid = self._channel(topic, schema)
        t = self._now if ns is None else int(ns)
        seq = self._seq[cid]
        self._seq[cid] = seq + 1
        self._writer.add_message(cid, log_time=t, data=dumps(payload), publish_time=t, sequence=seq)

    def _log(self, level: str, message: str, name: str, ns: int | None = None) -> None:
        t = self._now if ns is None else ns
        self._write("/events", fg.log(t, level, message, name), t)

    # -- records ---------------------------------------------------------------------
    def _config_rec(self, c) -> None:
        self._config = c
        robot = c.robot or {}
        try:
            self._robot_size = (float(robot.get("length", 1.0)), float(robot.get("width", 1.0)))
        except (TypeError, ValueError):
            self._robot_size = (1.0, 1.0)
        meta = {
            "scenario_name": c.scenario_name,
            "scenario_path": c.scenario_path,
            "map_path": c.map_path,
            "map_sha256": c.map_sha256,
            "map_shape": list(c.map_shape),
            "start": list(c.start),
            "goal": list(c.goal),
            "start_heading": c.start_heading,
            "start_speed": c.start_speed,
            "robot": c.robot,
            "planner": c.planner,
            "rule_base": c.rule_base,
            "software_version": c.software_version,
            "schema_version": SCHEMA_VERSION,
        }
        self._writer.add_metadata(CONFIG_METADATA, {k: dumps(v).decode() for k, v in meta.items()})
        if c.scenario_text is not None:
            name = os.path.basename(c.scenario_path) if c.scenario_path else "scenario.txt"
            self._writer.add_attachment(0, 0, name, "text/plain", c.scenario_text.encode())
        if c.rule_base_text is not None:
            self._writer.add_attachment(
                0, 0, "rule_base.toml", "application/toml", c.rule_base_text.encode()
            )
        self._write(
            "/planner/config",
            {
                "scenario_name": c.scenario_name,
                "scenario_path": c.scenario_path,
                "map_path": c.map_path,
                "map_sha256": c.map_sha256,
                "map_height": int(c.map_shape[0]),
                "map_width": int(c.map_shape[1]),
                "start_x": _f(c.start[0]),
                "start_y": _f(c.start[1]),
                "goal_x": _f(c.goal[0]),
                "goal_y": _f(c.goal[1]),
                "start_heading": _f(c.start_heading),
                "start_speed": _f(c.start_speed),
                "software_version": c.software_version,
                "robot": dumps(c.robot).decode(),
                "planner": dumps(c.planner).decode(),
                "rule_base": dumps(c.rule_base).decode(),
            },
        )

    def _map_rec(self, m) -> None:
        self._write("/map", fg.grid(m.grid, self._now))

    def _boundary_rec(self, b) -> None:
        p = b.points
        self._write("/planner/boundary_points", {"x": p[:, 0].tolist(), "y": p[:, 1].tolist()})
        ent = fg.points("boundary_points", p, self._now, (0.9, 0.2, 0.2, 1.0), 0.9, cubes=True)
        self._write("/viz/boundary_points", fg.scene(ent))

    def _markers_rec(self, m) -> None:
        self._write(
            "/planner/markers",
            {
                "raw_x": m.raw[:, 0].tolist(),
                "raw_y": m.raw[:, 1].tolist(),
                "x": m.points[:, 0].tolist(),
                "y": m.points[:, 1].tolist(),
                "source": [int(i) for i in m.source.tolist()],
                "merge_radius": _f(m.merge_radius),
                "dropped_no_fit": int(m.dropped_no_fit),
                "merged": int(m.merged),
            },
        )
        raw = fg.points("markers_raw", m.raw, self._now, (0.6, 0.6, 0.6, 0.6), 0.4)
        kept = fg.points("markers", m.points, self._now, (0.1, 0.7, 0.2, 1.0), 0.8)
        self._write("/viz/markers", fg.scene(raw, kept))

    def _graph_rec(self, g) -> None:
        e = g.edges
        self._write(
            "/planner/graph",
            {
                "node_x": g.nodes[:, 0].tolist(),
                "node_y": g.nodes[:, 1].tolist(),
                "edge_i": [int(i) for i in e[:, 0].tolist()],
                "edge_j": [int(j) for j in e[:, 1].tolist()],
                "weight": g.weights.tolist(),
                "start_index": int(g.start_index),
                "goal_index": int(g.goal_index),
                "turning_radius": _f(g.turning_radius),
                "pruned_edges": int(g.pruned_edges),
                "complete": bool(g.complete),
            },
        )
        # a LINE_LIST over the nodes, indexed by the edges: each node's coordinates once
        # (an empty index list would mean "no indexing", so no edges -> no points)
        pts = g.nodes if len(e) else g.nodes[:0]
        ent = fg.lines(
            "graph_edges",
            pts,
            self._now,
            (0.5, 0.5, 0.9, 0.6),
            line_type=2,
            indices=e.reshape(-1),
        )
        ent_nodes = fg.points("graph_nodes", g.nodes, self._now, (0.3, 0.3, 0.9, 1.0), 0.5)
        self._write("/viz/graph", fg.scene(ent, ent_nodes))

    def _guide_rec(self, q) -> None:
        self._write(
            "/planner/guide",
            {
                "x": q.points[:, 0].tolist(),
                "y": q.points[:, 1].tolist(),
                "node_index": [int(i) for i in q.node_indices.tolist()],
                "cost": _f(q.cost),
                "length": _f(q.length),
                "turning_cost": _f(q.turning_cost),
                "found": bool(q.found),
            },
        )
        path = fg.lines("guide", q.points, self._now, (1.0, 0.8, 0.0, 1.0), thickness=0.35)
        pts = fg.points("guide_points", q.points, self._now, (1.0, 0.6, 0.0, 1.0), 1.0)
        self._write("/viz/guide", fg.scene(path, pts))

    def _timing_rec(self, t) -> None:
        if self.timings:
            self._write("/planner/timings", {"stage": str(t.stage), "seconds": _f(t.seconds)})

    def _step_rec(self, s) -> None:
        if self._step_keys is None:
            rb = self._config.rule_base if self._config is not None else None
            self._step_keys = step_keys(rb, len(s.inputs), len(s.memberships), len(s.strengths))
            self._channel("/planner/steps", step_schema(*self._step_keys))
        in_k, mu_k, rule_k = self._step_keys
        t = max(0, int(s.step)) * self.step_ns
        self._now = max(self._now, t)
        row = {
            "step": int(s.step),
            "x": float(s.x),
            "y": float(s.y),
            "angle": float(s.angle),
            "speed": float(s.speed),
            "price": float(s.price),
            "turn": float(s.turn),
            "target_x": float(s.target[0]),
            "target_y": float(s.target[1]),
            "mode": str(s.mode),
            "guide_index": int(s.guide_index),
            "clearance": float(s.clearance),
            "crisp": float(s.crisp),
            "fired": bool(s.fired),
            "fallback": str(s.fallback),
            "speed_target": float(s.speed_target),
        }
        row.update(zip(in_k, s.inputs.tolist(), strict=False))
        row.update(zip(mu_k, s.memberships.tolist(), strict=False))
        row.update(zip(rule_k, s.strengths.tolist(), strict=False))
        self._write("/planner/steps", row, t)
        lo, hi = self._universe()
        self._write(
            "/planner/fuzzy_output",
            {"step": int(s.step), "universe_lo": lo, "universe_hi": hi, "aggregated": s.aggregated},
            t,
        )
        length, width = self._robot_size
        self._write("/viz/robot", fg.robot(s.x, s.y, s.angle, length, width, t, s.step), t)
        self._write("/viz/pose", fg.pose(s.x, s.y, s.angle, t), t)
        self._steps += 1

    def _universe(self) -> tuple[float | None, float | None]:
        try:
            lo, hi = self._config.rule_base["output"]["universe"]
            return float(lo), float(hi)
        except (AttributeError, KeyError, TypeError, ValueError):
            return None, None

    def _event_rec(self, e) -> None:
        t = max(0, int(e.step)) * self.step_ns
        self._now = max(self._now, t)
        self._log(e.level, e.message, "fuzzygk.planner", t)

    def _summary_rec(self, p) -> None:
        payload = {
            "success": bool(p.success),
            "reason": str(p.reason),
            "steps": int(p.steps),
            "path_length": _f(p.path_length),
            "min_clearance": _f(p.min_clearance),
            "max_abs_turn": _f(p.max_abs_turn),
            "max_abs_speed_change": _f(p.max_abs_speed_change),
            "guide_cost": _f(p.guide_cost),
        }
        if self.timings:
            payload["stage_seconds"] = {str(k): _f(v) for k, v in p.stage_seconds.items()}
        self._write("/planner/summary", payload)
        outcome = "succeeded" if p.success else "failed"
        self._log(
            "info" if p.success else "error",
            f"plan {outcome}: {p.reason} (steps={p.steps}, path length={p.path_length:.3f})",
            "fuzzygk.summary",
        )
        self._summary = True
