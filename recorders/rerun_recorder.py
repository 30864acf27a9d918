"""RerunRecorder: a plan as a Rerun .rrd file with a default blueprint; and read_rrd.

Entities (2-D map space, x = column, y = row, y down like the grid image):

* ``map`` AnnotationContext (0 free, 1 obstacle) and ``map/grid`` SegmentationImage,
  shifted by -0.5 so that cells are centred on integer coordinates;
* ``map/boundary_points``, ``map/markers/raw``, ``map/markers/kept`` Points2D;
  ``map/graph`` LineStrips2D (one strip per edge); ``map/guide`` LineStrips2D and
  ``map/guide/points``; ``map/start_goal``;
* per step: ``map/robot/footprint`` (closed rectangle), ``map/robot/heading`` (Arrows2D
  half a length long along the heading), ``map/robot/position``, ``map/robot/target``;
* ``plots/motion/{speed,angle,turn,price,clearance,crisp}`` Scalars,
  ``plots/memberships/<input>`` (one series per term), ``plots/rules`` (one per rule);
* ``fuzzy/aggregated``: the aggregated output set of each step as a line strip of
  ``(u, -mu)`` over the output universe (drawn upwards in the 2-D view);
* ``events`` TextLog (planner events, the summary, an interrupting exception).

Timelines: ``step`` (sequence) and ``sim_time`` (``step * dt`` seconds). No wall-clock
data: log_time/log_tick are disabled and the recording id is derived from the config, so
two recordings of one plan compare equal with ``rerun rrd compare``. Per-step data is
buffered and sent with ``send_columns`` every ``flush_every`` steps and at close.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from pathlib import Path

import numpy as np
import rerun as rr

from ._json import dumps
from .blueprint import default_blueprint
from .schemas import sanitize

_LEVELS = {"debug": "DEBUG", "info": "INFO", "warning": "WARN", "error": "ERROR"}


def config_hash(config) -> str:
    """sha256 hex of a RunConfig's content (deterministic)."""
    if config is None:
        return hashlib.sha256(b"fuzzygk: no config").hexdigest()
    fields = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}
    return hashlib.sha256(dumps(fields)).hexdigest()


def footprint_corners(xy: np.ndarray, angle: np.ndarray, length: float, width: float):
    """(N, 5, 2) closed rectangles of a robot ``length`` along heading ``angle``.

    Heading ``a`` points along ``(sin a, cos a)``; the robot's left is ``(cos a, -sin a)``.
    """
    a = np.asarray(angle, dtype=np.float64)
    u = np.stack([np.sin(a), np.cos(a)], axis=-1) * (0.5 * length)
    v = np.stack([np.cos(a), -np.sin(a)], axis=-1) * (0.5 * width)
    c = np.asarray(xy, dtype=np.float64)
    corners = [c + u + v, c + u - v, c - u - v, c - u + v, c + u + v]
    return np.stack(corners, axis=1)


class RerunRecorder:
    """Write the records of one plan to a Rerun .rrd file.

    Parameters
    ----------
    path : str or Path
        The .rrd file to write.
    application_id : str
    recording_id : str, optional
        Default: ``"fuzzygk-"`` + the first 32 hex digits of the config's hash.
    dt : float
        Seconds of ``sim_time`` per step.
    flush_every : int
        Send buffered step data every this many steps (an interrupted run keeps them).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        application_id: str = "fuzzygk",
        recording_id: str | None = None,
        dt: float = 0.1,
        flush_every: int = 250,
    ) -> None:
        self.path = Path(path)
        self.application_id = application_id
        self.recording_id = recording_id
        self.dt = float(dt)
        self.flush_every = max(1, int(flush_every))
        self._rec: rr.RecordingStream | None = None
        self._config = None
        self._robot_size = (1.0, 1.0)
        self._inputs: list[str] = []
        self._terms: list[list[str]] = []
        self._rules: list[str] = []
        self._universe: tuple[float, float] | None = None
        self._rows: list = []
        self._path: list[tuple[float, float]] = []  # every step's (x, y), for map/path
        self._events: list[tuple[int, str, str]] = []
        self._last_step = 0
        self._closed = False
        self._dispatch = {
            "config": self._config_rec,
            "map": self._map_rec,
            "boundary_points": self._boundary_rec,
            "markers": self._markers_rec,
            "graph": self._graph_rec,
            "guide": self._guide_rec,
            "timing": lambda r: None,  # wall clock: not in the deterministic .rrd
            "step": self._step_rec,
            "event": self._event_rec,
            "summary": self._summary_rec,
        }

    # -- lifecycle -------------------------------------------------------------------
    def _stream(self) -> rr.RecordingStream:
        if self._rec is None:
            if self._closed:
                raise RuntimeError(f"{self.path}: recorder already closed")
            rid = self.recording_id or f"fuzzygk-{config_hash(self._config)[:32]}"
            rec = rr.RecordingStream(self.application_id, recording_id=rid, send_properties=False)
            rec.set_log_time_enabled(False)
            rec.set_log_tick_enabled(False)
            rec.save(self.path, default_blueprint=default_blueprint(self._inputs))
            self._rec = rec
        return self._rec

    def __enter__(self) -> RerunRecorder:
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is not None:
            self.record_error(exc)
        self.close()
        return False

    def record_error(self, exc: BaseException) -> None:
        """Log an error naming ``exc`` on ``events`` (at the last step)."""
        what = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        self._events.append((self._last_step, "ERROR", f"recording interrupted by {what}"))

    def flush(self) -> None:
        """Send buffered steps and events."""
        if self._rows:
            self._send_steps(self._rows)
            self._rows = []
        if self._events:
            self._send_events(self._events)
            self._events = []

    def close(self) -> None:
        """Send what is buffered and finish the file. Safe to call twice."""
        if self._closed:
            return
        try:
            if self._rec is not None or self._rows or self._events:
                self._stream()
                self.flush()
            if self._path:
                # the whole path, as in the paper's fig. 5 (the footprint moves along it)
                self._static(
                    "map/path",
                    rr.LineStrips2D([np.asarray(self._path)], colors=[(214, 39, 40)], radii=0.4),
                )
        finally:
            self._closed = True
            if self._rec is not None:
                self._rec.flush()
                self._rec.disconnect()
                self._rec = None

    # -- protocol --------------------------------------------------------------------
    def record(self, record) -> None:
        """Take one :mod:`fuzzygk.records` record (never modifies it)."""
        handler = self._dispatch.get(getattr(record, "kind", None))
        if handler is None:
            raise TypeError(f"RerunRecorder cannot record {type(record).__name__}")
        handler(record)

    # -- static stages ---------------------------------------------------------------
    def _static(self, entity: str, *archetypes) -> None:
        self._stream().log(entity, *archetypes, static=True)

    def _config_rec(self, c) -> None:
        self._config = c
        rb = c.rule_base or {}
        try:
            self._robot_size = (float(c.robot["length"]), float(c.robot["width"]))
        except (KeyError, TypeError, ValueError):
            self._robot_size = (1.0, 1.0)
        try:
            self._inputs = [sanitize(i["name"]) for i in rb["inputs"]]
            self._terms = [[str(t["name"]) for t in i["terms"]] for i in rb["inputs"]]
            self._rules = [str(r["name"]) for r in rb["rules"]]
        except (KeyError, TypeError):
            self._inputs, self._terms, self._rules = [], [], []
        try:
            lo, hi = rb["output"]["universe"]
            self._universe = (float(lo), float(hi))
        except (KeyError, TypeError, ValueError):
            self._universe = None
        rec = self._stream()
        rec.send_recording_name(c.scenario_name)
        rec.log(
            "config",
            rr.TextDocument(
                dumps({f.name: getattr(c, f.name) for f in dataclasses.fields(c)}).decode()
            ),
            static=True,
        )
        start_goal = np.array([c.start, c.goal], dtype=np.float64)
        self._static(
            "map/start_goal",
            rr.Points2D(
                start_goal, radii=1.0, colors=[(0, 160, 0), (200, 0, 200)], labels=["start", "goal"]
            ),
        )
        for name, terms in zip(self._inputs, self._terms, strict=False):
            self._static(f"plots/memberships/{name}", rr.SeriesLines(names=terms))
        if self._rules:
            self._static("plots/rules", rr.SeriesLines(names=self._rules))

    def _map_rec(self, m) -> None:
        self._static(
            "map",
            rr.AnnotationContext([(0, "free", (235, 235, 235)), (1, "obstacle", (40, 40, 40))]),
        )
        self._static(
            "map/grid",
            rr.SegmentationImage(np.ascontiguousarray(m.grid, dtype=np.uint8)),
            rr.Transform3D(translation=[-0.5, -0.5, 0.0]),
        )

    def _boundary_rec(self, b) -> None:
        self._static("map/boundary_points", rr.Points2D(b.points, radii=0.4, colors=(220, 50, 50)))

    def _markers_rec(self, m) -> None:
        self._static("map/markers/raw", rr.Points2D(m.raw, radii=0.3, colors=(150, 150, 150)))
        self._static("map/markers/kept", rr.Points2D(m.points, radii=0.7, colors=(30, 170, 60)))

    def _graph_rec(self, g) -> None:
        strips = g.nodes[g.edges] if len(g.edges) else np.zeros((0, 2, 2))
        self._static("map/graph", rr.LineStrips2D(strips, radii=0.08, colors=(110, 110, 230)))

    def _guide_rec(self, q) -> None:
        self._static("map/guide", rr.LineStrips2D([q.points], radii=0.25, colors=(255, 200, 0)))
        self._static("map/guide/points", rr.Points2D(q.points, radii=0.6, colors=(255, 150, 0)))

    # -- steps and events ------------------------------------------------------------
    def _step_rec(self, s) -> None:
        self._last_step = max(self._last_step, int(s.step))
        self._path.append((float(s.x), float(s.y)))
        self._rows.append(
            (
                int(s.step),
                float(s.x),
                float(s.y),
                float(s.angle),
                float(s.speed),
                float(s.turn),
                float(s.price),
                float(s.clearance),
                float(s.crisp),
                float(s.target[0]),
                float(s.target[1]),
                s.memberships,
                s.strengths,
                s.aggregated,
            )
        )
        if len(self._rows) >= self.flush_every:
            self._stream()
            self.flush()

    def _event_rec(self, e) -> None:
        self._last_step = max(self._last_step, int(e.step))
        self._events.append((int(e.step), _LEVELS.get(str(e.level).lower(), "INFO"), e.message))

    def _summary_rec(self, p) -> None:
        outcome = "succeeded" if p.success else "failed"
        text = f"plan {outcome}: {p.reason} (steps={p.steps}, path length={p.path_length:.3f})"
        self._events.append((self._last_step, "INFO" if p.success else "ERROR", text))

    def _indexes(self, steps: np.ndarray) -> list:
        return [
            rr.TimeColumn("step", sequence=steps),
            rr.TimeColumn("sim_time", duration=steps.astype(np.float64) * self.dt),
        ]

    def _send_events(self, events: list) -> None:
        rec = self._stream()
        steps = np.array([e[0] for e in events], dtype=np.int64)
        rec.send_columns(
            "events",
            indexes=self._indexes(steps),
            columns=rr.TextLog.columns(text=[e[2] for e in events], level=[e[1] for e in events]),
        )

    def _send_steps(self, rows: list) -> None:
        rec = self._stream()
        n = len(rows)
        cols = list(zip(*rows, strict=True))
        steps = np.asarray(cols[0], dtype=np.int64)
        num = np.array(cols[1:11], dtype=np.float64)  # (10, n)
        x, y, angle, speed, turn, price, clearance, crisp, tx, ty = num
        idx = self._indexes(steps)
        ones = np.ones(n, dtype=np.int64)
        xy = np.column_stack([x, y])
        length, width = self._robot_size
        rec.send_columns(
            "map/robot/footprint",
            indexes=idx,
            columns=rr.LineStrips2D.columns(
                strips=footprint_corners(xy, angle, length, width)
            ).partition(ones),
        )
        heading = np.column_stack([np.sin(angle), np.cos(angle)]) * (0.5 * length)
        rec.send_columns(
            "map/robot/heading",
            indexes=idx,
            columns=rr.Arrows2D.columns(origins=xy, vectors=heading).partition(ones),
        )
        rec.send_columns(
            "map/robot/position",
            indexes=idx,
            columns=rr.Points2D.columns(positions=xy).partition(ones),
        )
        rec.send_columns(
            "map/robot/target",
            indexes=idx,
            columns=rr.Points2D.columns(positions=np.column_stack([tx, ty])).partition(ones),
        )
        for name, values in (
            ("speed", speed),
            ("angle", angle),
            ("turn", turn),
            ("price", price),
            ("clearance", clearance),
            ("crisp", crisp),
        ):
            rec.send_columns(
                f"plots/motion/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=values)
            )
        self._send_matrix(rec, idx, cols[11], self._membership_groups(len(cols[11][0])))
        self._send_matrix(rec, idx, cols[12], [("plots/rules", 0, len(cols[12][0]))])
        agg = np.array(cols[13], dtype=np.float64)  # (n, n_out)
        if agg.ndim == 2 and agg.shape[1] > 0:
            lo, hi = self._universe or (-1.0, 1.0)
            u = np.broadcast_to(np.linspace(lo, hi, agg.shape[1]), agg.shape)
            strips = np.stack([u, -agg], axis=-1)  # (n, n_out, 2)
            rec.send_columns(
                "fuzzy/aggregated",
                indexes=idx,
                columns=rr.LineStrips2D.columns(strips=strips).partition(ones),
            )

    def _membership_groups(self, n_terms: int) -> list[tuple[str, int, int]]:
        groups, start = [], 0
        for name, terms in zip(self._inputs, self._terms, strict=False):
            groups.append((f"plots/memberships/{name}", start, start + len(terms)))
            start += len(terms)
        if start != n_terms:  # no (matching) rule base: one panel of every term
            groups = [("plots/memberships/all", 0, n_terms)]
        return groups

    @staticmethod
    def _send_matrix(rec, idx, arrays, groups) -> None:
        m = np.array(arrays, dtype=np.float64)  # (n, k)
        if m.ndim != 2 or m.shape[1] == 0:
            return
        for entity, a, b in groups:
            block = np.ascontiguousarray(m[:, a:b])
            rec.send_columns(
                entity,
                indexes=idx,
                columns=rr.Scalars.columns(scalars=block.reshape(-1)).partition(
                    np.full(len(block), b - a, dtype=np.int64)
                ),
            )


# -- reading -------------------------------------------------------------------------
def read_rrd(path: str | os.PathLike) -> dict[str, dict[str, list]]:
    """Per-entity data of the first recording in an .rrd file.

    Returns
    -------
    dict
        ``entity_path -> {column -> list}``: the index columns (``step``, ``sim_time``)
        and component columns (``"Points2D:positions"``, ...) as Python lists, one item
        per row, rows of every chunk of the entity concatenated and sorted by ``step``
        when the entity has it. Static entities have no index columns.
    """
    reader = rr.chunk.RrdReader(str(path))
    out: dict[str, dict[str, list]] = {}
    for chunk in reader.stream():
        batch = chunk.to_record_batch()
        ent = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            if name == "rerun.controls.RowId":
                continue
            ent.setdefault(name, []).extend(batch.column(name).to_pylist())
    for ent in out.values():
        if "step" in ent:
            order = np.argsort(np.asarray(ent["step"]), kind="stable")
            for k in list(ent):
                if len(ent[k]) == len(order):
                    ent[k] = [ent[k][i] for i in order]
    return out
