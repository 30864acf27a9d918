"""RerunRecorder: a plan as a Rerun .rrd file with a default blueprint; and read_rrd.

Entities (2-D map space, x = column, y = row, y down like the grid image; every kind of
thing has a class of :data:`fuzzygk.recorders.rerun_scene.CLASSES` in the root AnnotationContext,
which gives it its label and colour; sizes are in screen units):

* ``map/grid`` SegmentationImage (classes 0 free, 1 obstacle), shifted by -0.5 so that
  cells are centred on integer coordinates;
* ``map/boundary_points``, ``map/markers/raw``, ``map/markers/kept`` Points2D;
  ``map/graph`` LineStrips2D (one strip per edge); ``map/guide`` LineStrips2D and
  ``map/guide/points`` (numbered); ``map/start_goal`` and ``map/goal_region``;
  ``map/path`` the whole path, faint (written at the end);
* per step: ``map/path_so_far``, ``map/robot/footprint`` (closed rectangle),
  ``map/robot/heading`` (Arrows2D half a length long), ``map/robot/position``,
  ``map/target`` (the temporary target, labelled with the mode), ``map/next_guide_point``;
* ``legend``: one labelled point per class;
* ``plots/motion/{speed,speed_target,price,clearance}`` Scalars (cells, cells/step),
  ``plots/motion/{heading_deg,turn_deg,fuzzy_turn_deg,turn_limit_deg}`` (degrees; the
  heading unwrapped), ``plots/memberships/<input>`` (one series per term),
  ``plots/rules`` (one series per rule; at the end only the rules that fired stay visible);
* ``rules/heatmap``: rule strengths as an image of rules by steps (written at the end),
  ``rules/names``, and per step ``rules/cursor``;
* ``fuzzy/aggregated``: the aggregated output set of each step as a line strip of
  ``(u, -mu)`` over the output universe (drawn upwards), ``fuzzy/crisp`` its centroid;
  ``fuzzy/axis`` and ``fuzzy/terms`` (static) the universe in degrees of turn and the
  output terms;
* ``why`` per step: a Markdown document saying why the step did what it did
  (:func:`fuzzygk.recorders.why.markdown`); ``config``: the run configuration;
* ``events`` TextLog: planner events, a WARN line for each step the governor replaced or
  where no rule fired, the summary, an interrupting exception.

Timelines: ``step`` (sequence) and ``sim_time`` (``step * dt`` seconds). No wall-clock
data: log_time/log_tick are disabled and the recording id is derived from the config, so
two recordings of one plan compare equal with ``rerun rrd compare``. Per-step data is
buffered and sent with ``send_columns`` every ``flush_every`` steps and at close.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import rerun as rr

from fuzzygk.angles import unwrap
from fuzzygk.errors import OutputError

from . import rerun_scene as scene
from ._json import dumps
from .blueprint import default_blueprint
from .codec import Codec, describe_error, sanitize, summary_text
from .codec.base import RunLayout
from .footprint import footprint_corners
from .outputs import (
    check_no_partial,
    commit_partial,
    partial_exists,
    partial_path,
    refuse_special,
    why,
)
from .sink import Sink
from .trail import trail
from .why import explain_step, markdown

__all__ = ["RerunRecorder", "config_hash", "footprint_corners", "read_rrd"]

_LEVELS = {"debug": "DEBUG", "info": "INFO", "warning": "WARN", "error": "ERROR"}
#: StepRecord fields plotted as they are under plots/motion, with their series names.
MOTION = {
    "speed": "speed (cells/step)",
    "speed_target": "speed asked for (cells/step)",
    "price": "path length so far (cells)",
    "clearance": "footprint clearance (cells)",
}
#: Series in degrees under plots/motion, computed from the records.
DEGREES = {
    "heading_deg": "heading (deg, unwrapped)",
    "turn_deg": "turn taken (deg)",
    "fuzzy_turn_deg": "fuzzy turn (deg)",
}


#: Bytes that must be free where a recording starts (a plan's .rrd is about 0.5 MB).
MIN_FREE = 1 << 20
#: Longest wait for a flush to reach the file (one takes milliseconds): after a failed
#: write, Rerun's flush can wait for its writer thread forever.
FLUSH_SECONDS = 10.0


def _abandon(rec: rr.RecordingStream) -> None:
    """Never finish ``rec``, whose file writer died (a full disk): Rerun's exit handler, and
    dropping the stream, wait for that thread for good. The stream is kept alive to the
    end of the process (one reference more that is never released), and the exit handler
    unregistered (each recorder finishes its own streams in close())."""
    import ctypes

    rr.unregister_shutdown()
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(rec.to_native()))


class _Line(NamedTuple):
    """One line of the ``events`` TextLog."""

    step: int
    level: str
    text: str


def config_hash(config) -> str:
    """sha256 hex of a RunConfig's content (deterministic)."""
    if config is None:
        return hashlib.sha256(b"fuzzygk: no config").hexdigest()
    return hashlib.sha256(dumps(_fields(config))).hexdigest()


def _fields(record) -> dict:
    return {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}


class RerunRecorder(Sink):
    """Write the records of one plan to a Rerun .rrd file.

    Parameters
    ----------
    path : str or Path
        The .rrd file to write. It is streamed into ``<path>.partial`` and renamed when
        the recorder closes; after an exception the partial file stays (:attr:`kept`),
        ``path`` is left as it was, and a failed write's OutputError names the partial
        file. An existing ``<path>.partial`` (a kept recording) is refused, never written
        over.
    option : str, optional
        The command-line option that named ``path`` (``--rrd``), for error messages.
    application_id : str
    recording_id : str, optional
        Default: ``"fuzzygk-"`` + the first 32 hex digits of the config's hash.
    dt : float
        Seconds of ``sim_time`` per step.
    flush_every : int
        Send buffered step data every this many steps (an interrupted run keeps them).

    Attributes
    ----------
    target : Path
        Where the complete recording is renamed when the recorder closes (default
        ``path``); set it before then to put the recording elsewhere.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        option: str | None = None,
        application_id: str = "fuzzygk",
        recording_id: str | None = None,
        dt: float = 0.1,
        flush_every: int = 250,
    ) -> None:
        self.path = Path(path)
        self.target = self.path
        self.option = option
        # before the plan, not at its first step
        refuse_special(partial_path(self.path), option)
        check_no_partial(self.path, option)
        self.application_id = application_id
        self.recording_id = recording_id
        self.dt = float(dt)
        self.flush_every = max(1, int(flush_every))
        self._rec: rr.RecordingStream | None = None
        self._config = None
        self._layout = RunLayout()
        self._guide = np.zeros((0, 2))
        self._steps: list = []  # StepRecords not sent yet
        self._path: list[tuple[float, float]] = []  # every step's (x, y), for map/path
        self._angles: list[float] = []  # every step's heading, to unwrap
        self._strengths: list[tuple[int, np.ndarray]] = []  # for the heatmap, at close
        self._events: list[_Line] = []
        self._last_step = 0
        self._closed = False
        self._failed = False
        self._dead: str | None = None  # why Rerun's file writer stopped
        self.kept: Path | None = None  # the .partial recording left by an exception

    # -- lifecycle -------------------------------------------------------------------
    def _stream(self) -> rr.RecordingStream:
        if self._rec is None:
            if self._closed:
                raise RuntimeError(f"{self.path}: recorder already closed")
            rid = self.recording_id or f"fuzzygk-{config_hash(self._config)[:32]}"
            rec = rr.RecordingStream(self.application_id, recording_id=rid, send_properties=False)
            rec.set_log_time_enabled(False)
            rec.set_log_tick_enabled(False)
            inputs = [sanitize(i) for i in self._layout.inputs]
            partial = partial_path(self.path)
            refuse_special(partial, self.option)  # a FIFO would block, and then be renamed
            try:  # made here, exclusively: a partial file there is a kept recording
                partial.parent.mkdir(parents=True, exist_ok=True)
                os.close(os.open(partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            except FileExistsError:
                raise OutputError(self.path, partial_exists(partial), option=self.option) from None
            except OSError as exc:
                raise OutputError(self.path, why(exc, partial.parent), option=self.option) from None
            self._refuse_full_disk(partial)
            rec.save(partial, default_blueprint=default_blueprint(inputs))
            self._rec = rec
            self._static("/", scene.annotation_context())
            self._static("legend", scene.legend())
            for entity, style in scene.styles().items():
                self._static(entity, style)
        return self._rec

    def __enter__(self) -> RerunRecorder:
        return self

    def record_error(self, exc: BaseException) -> None:
        """Log an error naming ``exc`` on ``events`` (at the last step)."""
        text = f"recording interrupted by {describe_error(exc)}"
        self._failed = True
        self._events.append(_Line(self._last_step, "ERROR", text))

    def flush(self) -> None:
        """Send buffered steps and events."""
        if self._steps:
            self._send_steps(self._steps)
            self._steps = []
        if self._events:
            self._send_events(self._events)
            self._events = []

    def close(self) -> None:
        """Send what is buffered and the views of the whole run; finish the file. Safe to
        call twice."""
        if self._closed:
            return
        try:
            if self._rec is not None or self._steps or self._events:
                self._stream()
                self.flush()
            if self._path:
                self._send_whole_run()
        except BaseException:
            self._failed = True
            raise
        finally:
            self._closed = True
            if self._rec is not None:
                rec, self._rec = self._rec, None
                try:
                    self._flush(rec)
                    rec.disconnect()  # after a failed write it can wait forever: not then
                finally:
                    if self._failed:
                        self.kept = partial_path(self.path)
        if partial_path(self.path).exists() and not self._failed:
            commit_partial(self.path, self.target, option=self.option)

    def _refuse_full_disk(self, partial: Path) -> None:
        """Refuse to start a recording on a device with less than :data:`MIN_FREE` bytes
        free: Rerun's save can block for good when its first writes fail."""
        try:
            st = os.statvfs(partial.parent)
        except OSError:
            return
        free = st.f_bavail * st.f_frsize
        if free < MIN_FREE:
            partial.unlink(missing_ok=True)
            raise OutputError(
                self.path,
                f"no space left on the device ({free} bytes free in {partial.parent})",
                option=self.option,
            )

    def _flush(self, rec: rr.RecordingStream) -> None:
        """``rec.flush()``; Rerun's file writer gone (a full disk: it logs why and stops)
        is an OutputError naming the partial file that stays."""
        if self._dead is None:
            try:
                rec.flush(timeout_sec=FLUSH_SECONDS)  # a writer that died can leave it waiting
            except RuntimeError as exc:
                self._failed = True
                _abandon(rec)
                partial = partial_path(self.path)
                reason = f"Rerun's file writer stopped ({exc})"
                with contextlib.suppress(OSError):
                    if os.statvfs(partial.parent).f_bavail == 0:
                        reason = "no space left on the device"
                self._dead = f"{reason}; the recording so far stays in {partial}"
        if self._dead is not None:
            raise OutputError(self.path, self._dead, option=self.option)

    def _send_whole_run(self) -> None:
        """The whole path (faint, as in the paper's fig. 5), the rule heatmap, and only
        the rules that fired left visible in plots/rules."""
        whole = scene.COLOR["whole path"]
        radius, order = scene.RADIUS["whole path"], scene.DRAW_ORDER["whole path"]
        path = rr.LineStrips2D(
            [np.asarray(self._path)], colors=[whole], radii=radius, draw_order=order
        )
        self._static("map/path", path, rr.LineStrips2D.from_fields(show_labels=False))
        steps = np.array([s for s, _ in self._strengths], dtype=np.int64)
        w = np.array([a for _, a in self._strengths], dtype=np.float64)
        if w.ndim != 2 or w.shape[1] == 0:
            return
        rules = self._layout.rules if len(self._layout.rules) == w.shape[1] else None
        names = rules or tuple(f"rule {i}" for i in range(w.shape[1]))
        for entity, archetypes in scene.heatmap(steps, w, names).items():
            self._static(entity, *(archetypes if isinstance(archetypes, list) else [archetypes]))
        span = int(steps.max() - steps.min() + 1)
        self._send_cursor(steps, w.shape[1] * scene.row_height(span, w.shape[1]))
        if rules:
            fired = (np.nan_to_num(w) > 0).any(axis=0).tolist()
            self._static("plots/rules", self._rule_series(fired))

    def _rule_series(self, visible=None) -> rr.SeriesLines:
        n = len(self._layout.rules)
        colors = scene.series_colors(n)
        return rr.SeriesLines(names=self._layout.rules, colors=colors, visible_series=visible)

    # -- protocol (Sink.record) ------------------------------------------------------
    def take(self, codec: Codec, record) -> None:
        """Hand ``record`` to this recorder's method for its kind (``_on_<kind>``)."""
        getattr(self, f"_on_{codec.kind}")(record)

    # -- static stages ---------------------------------------------------------------
    def _static(self, entity: str, *archetypes) -> None:
        rec = self._stream()
        rec.log(entity, *archetypes, static=True)
        # Rerun's batcher writes the entities it holds in no fixed order: hand it one at a
        # time, so that two recordings of one plan have their chunks in the same order
        self._flush(rec)

    def _points(self, entity, pts, kind: str, **kw) -> None:
        """Points of class ``kind`` with its size and draw order."""
        r = kw.pop("radii", scene.RADIUS[kind])
        kw.setdefault("show_labels", False)
        order = scene.DRAW_ORDER[kind]
        self._static(
            entity,
            rr.Points2D(pts, class_ids=scene.CLASS[kind], radii=r, draw_order=order, **kw),
        )

    def _on_config(self, c) -> None:
        self._config = c
        self._layout = layout = RunLayout.of(c)
        rec = self._stream()
        rec.send_recording_name(c.scenario_name)
        self._flush(rec)
        doc = rr.TextDocument(scene.config_markdown(c), media_type="text/markdown")
        self._static("config", doc)
        self._static_start_goal(c)
        for name, terms in zip(layout.inputs, layout.terms, strict=True):
            self._static(f"plots/memberships/{sanitize(name)}", rr.SeriesLines(names=terms))
        if layout.rules:
            self._static("plots/rules", self._rule_series())
        self._static_motion_names()
        output = (c.rule_base or {}).get("output")
        if output:
            rot = math.degrees(float((c.robot or {}).get("max_rotation", 1.0)))
            for entity, arch in scene.output_axis(output, rot).items():
                self._static(entity, arch)

    def _static_start_goal(self, c) -> None:
        sg = np.array([c.start, c.goal], dtype=np.float64)
        ids = [scene.CLASS["start"], scene.CLASS["goal and goal region"]]
        self._static(
            "map/start_goal",
            rr.Points2D(
                sg,
                class_ids=ids,
                radii=scene.RADIUS["start"],
                labels=["start", "goal"],
                show_labels=True,
                draw_order=scene.DRAW_ORDER["start"],
            ),
        )
        r = (c.robot or {}).get("goal_region_radius")
        if isinstance(r, (int, float)) and r > 0:
            ring = scene.circle(c.goal, float(r))
            cid = scene.CLASS["goal and goal region"]
            self._static(
                "map/goal_region",
                rr.LineStrips2D([ring], class_ids=cid, radii=-1.2, show_labels=False),
            )

    def _static_motion_names(self) -> None:
        for name, label in {**MOTION, **DEGREES}.items():
            self._static(f"plots/motion/{name}", rr.SeriesLines(names=label))
        names = ["+ turn limit (deg)", "- turn limit (deg)"]
        limit = rr.SeriesLines(names=names, colors=[(150, 150, 150)] * 2)
        self._static("plots/motion/turn_limit_deg", limit)

    def _on_map(self, m) -> None:
        self._static(
            "map/grid",
            rr.SegmentationImage(np.ascontiguousarray(m.grid, dtype=np.uint8), draw_order=0.0),
            rr.Transform3D(translation=[-0.5, -0.5, 0.0]),
        )

    def _on_boundary_points(self, b) -> None:
        self._points("map/boundary_points", b.points, "boundary point")

    def _on_markers(self, m) -> None:
        self._points("map/markers/raw", m.raw, "raw marker")
        self._points("map/markers/kept", m.points, "marker")

    def _on_graph(self, g) -> None:
        strips = g.nodes[g.edges] if len(g.edges) else np.zeros((0, 2, 2))
        cid, order = scene.CLASS["graph edge"], scene.DRAW_ORDER["graph edge"]
        radius = scene.RADIUS["graph edge"]
        self._static(
            "map/graph",
            rr.LineStrips2D(
                strips, class_ids=cid, radii=radius, draw_order=order, show_labels=False
            ),
        )

    def _on_guide(self, q) -> None:
        self._guide = np.asarray(q.points, dtype=np.float64).reshape(-1, 2)
        cid = scene.CLASS["guide sequence"]
        radius, order = scene.RADIUS["guide sequence"], scene.DRAW_ORDER["guide sequence"]
        self._static(
            "map/guide",
            rr.LineStrips2D(
                [q.points], class_ids=cid, radii=radius, draw_order=order, show_labels=False
            ),
        )
        labels = [str(i) for i in range(len(q.points))]
        self._points(
            "map/guide/points",
            q.points,
            "guide sequence",
            radii=scene.RADIUS["guide point"],
            labels=labels,
            show_labels=True,
        )

    def _on_timing(self, t) -> None:
        """Wall clock: not in the deterministic .rrd."""

    # -- steps and events ------------------------------------------------------------
    def _on_step(self, s) -> None:
        step = int(s.step)
        self._last_step = max(self._last_step, step)
        self._path.append((float(s.x), float(s.y)))
        self._angles.append(float(s.angle))
        self._strengths.append((step, np.asarray(s.strengths, dtype=np.float64)))
        if s.fallback:
            self._events.append(_Line(step, "WARN", f"step {step}: {s.fallback}"))
        self._steps.append(s)
        if len(self._steps) >= self.flush_every:
            self._stream()
            self.flush()

    def _on_event(self, e) -> None:
        self._last_step = max(self._last_step, int(e.step))
        level = _LEVELS.get(str(e.level).lower(), "INFO")
        self._events.append(_Line(int(e.step), level, e.message))

    def _on_summary(self, p) -> None:
        level = "INFO" if p.success else "ERROR"
        self._events.append(_Line(self._last_step, level, summary_text(p)))

    def _indexes(self, steps: np.ndarray) -> list:
        return [
            rr.TimeColumn("step", sequence=steps),
            rr.TimeColumn("sim_time", duration=steps.astype(np.float64) * self.dt),
        ]

    def _send_events(self, events: list[_Line]) -> None:
        steps = np.array([e.step for e in events], dtype=np.int64)
        self._stream().send_columns(
            "events",
            indexes=self._indexes(steps),
            columns=rr.TextLog.columns(
                text=[e.text for e in events], level=[e.level for e in events]
            ),
        )

    def _send_steps(self, steps: list) -> None:
        """One column per entity for the buffered StepRecords ``steps``."""
        rec = self._stream()
        idx = self._indexes(np.array([int(s.step) for s in steps], dtype=np.int64))
        ones = np.ones(len(steps), dtype=np.int64)
        self._send_map(rec, idx, ones, steps)
        self._send_motion(rec, idx, steps)
        memberships = [s.memberships for s in steps]
        self._send_matrix(rec, idx, memberships, self._membership_groups(len(memberships[0])))
        strengths = [s.strengths for s in steps]
        self._send_matrix(rec, idx, strengths, [("plots/rules", 0, len(strengths[0]))])
        self._send_fuzzy(rec, idx, ones, steps)

    def _send_map(self, rec, idx, ones, steps) -> None:
        """The robot, the path so far, the temporary target, the guide point followed."""
        xy = np.array([[float(s.x), float(s.y)] for s in steps], dtype=np.float64)
        angle = np.array([float(s.angle) for s in steps], dtype=np.float64)
        length, width = self._layout.robot_size
        strips = footprint_corners(xy, angle, length, width)
        heading = np.column_stack([np.sin(angle), np.cos(angle)]) * (0.5 * length)
        columns = {
            "map/robot/footprint": rr.LineStrips2D.columns(strips=strips),
            "map/robot/heading": rr.Arrows2D.columns(origins=xy, vectors=heading),
            "map/robot/position": rr.Points2D.columns(positions=xy),
        }
        for entity, cols in columns.items():
            rec.send_columns(entity, indexes=idx, columns=cols.partition(ones))
        self._send_path_so_far(rec, idx, len(steps))
        self._send_targets(rec, idx, ones, steps)

    def _send_path_so_far(self, rec, idx, n: int) -> None:
        path = np.asarray(self._path, dtype=np.float64)
        # the buffered steps are the last n of the path
        strips = [trail(path[: len(path) - n + i + 1]) for i in range(n)]
        rec.send_columns(
            "map/path_so_far",
            indexes=idx,
            columns=rr.LineStrips2D.columns(strips=strips).partition(np.ones(n, dtype=np.int64)),
        )

    def _send_targets(self, rec, idx, ones, steps) -> None:
        target = np.array([[float(v) for v in s.target] for s in steps], dtype=np.float64)
        labels = [f"target ({s.mode})" for s in steps]
        rec.send_columns(
            "map/target",
            indexes=idx,
            columns=rr.Points2D.columns(positions=target, labels=labels).partition(ones),
        )
        g = self._guide
        gi = np.array([int(s.guide_index) for s in steps], dtype=np.int64)
        ok = (gi >= 0) & (gi < len(g)) & np.array([s.mode != "start" for s in steps])
        if not ok.any():
            return
        labels = [f"next guide point {i}" for i in gi[ok].tolist()]
        at = np.array([int(s.step) for s in steps], dtype=np.int64)[ok]
        rec.send_columns(
            "map/next_guide_point",
            indexes=self._indexes(at),
            columns=rr.Points2D.columns(positions=g[gi[ok]], labels=labels).partition(ones[ok]),
        )

    def _send_motion(self, rec, idx, steps) -> None:
        """plots/motion: the record's own fields, and the angles in degrees."""
        col = {
            name: np.array([float(getattr(s, name)) for s in steps], dtype=np.float64)
            for name in (*MOTION, "turn", "crisp")
        }
        heading = np.degrees(unwrap(np.asarray(self._angles)))[-len(steps) :]
        robot = (self._config.robot if self._config is not None else None) or {}
        rot = _robot_number(self._config, "max_rotation")
        col["heading_deg"] = heading
        col["turn_deg"] = np.degrees(col.pop("turn"))
        col["fuzzy_turn_deg"] = np.degrees(col.pop("crisp") * rot)
        for name, values in col.items():
            scalars = rr.Scalars.columns(scalars=values)
            rec.send_columns(f"plots/motion/{name}", indexes=idx, columns=scalars)
        lim = np.degrees(_turn_limit(robot, col["speed"]))
        both = np.column_stack([lim, -lim]).reshape(-1)
        cols = rr.Scalars.columns(scalars=both).partition(np.full(len(steps), 2, dtype=np.int64))
        rec.send_columns("plots/motion/turn_limit_deg", indexes=idx, columns=cols)

    def _send_fuzzy(self, rec, idx, ones, steps) -> None:
        """Each step's aggregated output set as a strip of (u, -mu) over the universe, its
        centroid, the rule-heatmap cursor and the step's explanation."""
        agg = np.array([s.aggregated for s in steps], dtype=np.float64)  # (n, n_out)
        lo, hi = self._layout.universe or (-1.0, 1.0)
        if agg.ndim == 2 and agg.shape[1]:
            u = np.broadcast_to(np.linspace(lo, hi, agg.shape[1]), agg.shape)
            strips = np.stack([u, -agg], axis=-1)  # (n, n_out, 2)
            cols = rr.LineStrips2D.columns(strips=strips).partition(ones)
            rec.send_columns("fuzzy/aggregated", indexes=idx, columns=cols)
        crisp = np.array([float(s.crisp) for s in steps])
        marks = np.stack(
            [
                np.column_stack([crisp, np.zeros_like(crisp)]),
                np.column_stack([crisp, -np.ones_like(crisp)]),
            ],
            axis=1,
        )
        rot = math.degrees(_robot_number(self._config, "max_rotation"))
        labels = [f"centroid {c:+.3f} = {c * rot:+.1f} deg" for c in crisp]
        cols = rr.LineStrips2D.columns(strips=marks, labels=labels).partition(ones)
        rec.send_columns("fuzzy/crisp", indexes=idx, columns=cols)
        self._send_why(rec, idx, steps)

    def _send_cursor(self, steps: np.ndarray, height: float) -> None:
        """``rules/cursor``: a vertical line over the heatmap at each step (sent at the
        end, when the heatmap's height is known)."""
        x = steps.astype(np.float64)
        strips = np.stack(
            [np.column_stack([x, np.zeros_like(x)]), np.column_stack([x, np.full_like(x, height)])],
            axis=1,
        )
        cols = rr.LineStrips2D.columns(strips=strips).partition(np.ones(len(x), dtype=np.int64))
        self._stream().send_columns("rules/cursor", indexes=self._indexes(steps), columns=cols)

    def _send_why(self, rec, idx, steps) -> None:
        if self._config is None:
            return
        rb, robot = self._config.rule_base or {}, self._config.robot or {}
        before = [None, *(float(s.speed) for s in steps[:-1])]
        texts = [
            markdown(explain_step(s, rb, robot, previous_speed=v)) for s, v in zip(steps, before)
        ]
        cols = rr.TextDocument.columns(text=texts, media_type=["text/markdown"] * len(texts))
        rec.send_columns("why", indexes=idx, columns=cols)

    def _membership_groups(self, n_terms: int) -> list[tuple[str, int, int]]:
        groups, start = [], 0
        for name, terms in zip(self._layout.inputs, self._layout.terms, strict=True):
            groups.append((f"plots/memberships/{sanitize(name)}", start, start + len(terms)))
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


def _robot_number(config, key: str) -> float:
    """A number of the recorded robot (NaN when there is none)."""
    robot = (config.robot if config is not None else None) or {}
    v = robot.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _turn_limit(robot: dict, speed: np.ndarray) -> np.ndarray:
    """:meth:`fuzzygk.robot.Robot.turn_limit` from the recorded robot (NaN without it)."""
    try:
        rot, vmax = float(robot["max_rotation"]), float(robot["max_speed"])
        k = 1.0 - float(robot["turn_at_max_speed"])
    except (KeyError, TypeError, ValueError):
        return np.full(len(speed), math.nan)
    return rot * (1.0 - k * np.clip(speed / vmax, 0.0, 1.0))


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
