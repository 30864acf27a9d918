"""Open an MCAP recording and rebuild its :mod:`fuzzygk.records` stage records.

Shared by replay, analysis and report. The file is read with
:func:`recorders.mcap_reader.read_recording` (damage-tolerant: every complete chunk is
returned and the damage listed in a report). Rebuilding the records lets the replay hand
them to :class:`recorders.rerun_recorder.RerunRecorder`, so a replayed .rrd has the same
entities and blueprint as a live recording by construction.
"""

from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl

from fuzzygk.errors import InputError
from fuzzygk.records import (
    BoundaryPoints,
    Event,
    GuideSequence,
    MapRecord,
    Markers,
    PlanSummary,
    RunConfig,
    SearchGraph,
    StepRecord,
)

#: Log time per step the MCAP recorder uses unless told otherwise (recorders.mcap_recorder).
DEFAULT_STEP_NS = 100_000_000
#: foxglove.Log level numbers -> fuzzygk.records.Event levels.
_LEVEL_NAMES = {1: "debug", 2: "info", 3: "warning", 4: "error", 5: "error"}
#: Fixed (non rule-base) columns of /planner/steps; the rest are in_*, mu_*, rule_*.
STEP_PREFIXES = ("in_", "mu_", "rule_")


@dataclass
class Loaded:
    """One opened recording.

    Attributes
    ----------
    path : Path
    topics : dict of str -> polars.DataFrame
    config : dict
        The ``fuzzygk.config`` metadata, decoded ({} when the file has none).
    attachments : dict of str -> bytes
    report : recorders.mcap_reader.McapReport
        What was damaged (``report.ok`` for a sound file).
    """

    path: Path
    topics: dict
    config: dict
    attachments: dict
    report: object

    def topic(self, name: str) -> pl.DataFrame | None:
        df = self.topics.get(name)
        return df if df is not None and df.height else None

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
        """Log time per step, from the steps' own log times (the recorder's ``step_ns``)."""
        df = self.topic("/planner/steps")
        if df is not None:
            d = df.filter(pl.col("step") > 0)
            if d.height:
                ns = int(d["log_time"][0]) // int(d["step"][0])
                if ns > 0:
                    return ns
        return DEFAULT_STEP_NS


def open_recording(path: str | os.PathLike, *, on_damage: str = "warn") -> Loaded:
    """Read ``path`` into a :class:`Loaded`.

    Parameters
    ----------
    on_damage : {"warn", "print", "ignore"}
        A damaged file is still read (every complete chunk); this says how to tell:
        a :class:`recorders.mcap_reader.McapDamageWarning`, a ``warning:`` paragraph on
        stderr (the command line), or nothing.

    Raises
    ------
    InputError
        The file is missing or not MCAP; :class:`recorders.mcap_reader.SchemaVersionError`
        (an InputError) when a topic was written with a newer schema version.
    """
    from recorders.mcap_reader import McapDamageWarning, read_recording

    p = Path(path)
    if not p.is_file():
        raise InputError("no such recording file", source=str(p))
    rec = read_recording(p)
    if not rec.report.ok:
        if on_damage == "warn":
            warnings.warn(rec.report.describe(), McapDamageWarning, stacklevel=2)
        elif on_damage == "print":
            print("fuzzygk: warning: " + rec.report.describe(), file=sys.stderr)
    return Loaded(p, rec.topics, rec.config, rec.attachments, rec.report)


# -- rebuilding records --------------------------------------------------------------------
def _xy(xs, ys) -> np.ndarray:
    x = np.asarray(xs if xs is not None else [], dtype=np.float64)
    y = np.asarray(ys if ys is not None else [], dtype=np.float64)
    return np.column_stack([x, y]) if len(x) else np.zeros((0, 2))


def _num(v) -> float:
    return float("nan") if v is None else float(v)


def _row(df: pl.DataFrame | None) -> dict | None:
    return None if df is None else df.row(0, named=True)


def _config_record(rec: Loaded) -> RunConfig | None:
    c = rec.config
    if not c:
        return None
    scenario_text = rule_base_text = None
    scenario_name = os.path.basename(c.get("scenario_path") or "") or "scenario.txt"
    for name, data in rec.attachments.items():
        if name == "rule_base.toml":
            rule_base_text = data.decode("utf-8", "replace")
        elif name == scenario_name:
            scenario_text = data.decode("utf-8", "replace")
    return RunConfig(
        scenario_name=c.get("scenario_name", rec.path.stem),
        scenario_path=c.get("scenario_path"),
        map_path=c.get("map_path"),
        map_sha256=c.get("map_sha256", ""),
        map_shape=tuple(c.get("map_shape", (0, 0))),
        start=tuple(_num(v) for v in c.get("start", (0.0, 0.0))),
        goal=tuple(_num(v) for v in c.get("goal", (0.0, 0.0))),
        start_heading=_num(c.get("start_heading", 0.0)),
        start_speed=_num(c.get("start_speed", 0.0)),
        robot=c.get("robot", {}),
        planner=c.get("planner", {}),
        rule_base=c.get("rule_base", {}),
        software_version=c.get("software_version", ""),
        scenario_text=scenario_text,
        rule_base_text=rule_base_text,
    )


def grid_of(rec: Loaded) -> np.ndarray | None:
    """The (H, W) uint8 occupancy grid from the /map topic (foxglove.Grid), or None."""
    import base64

    m = _row(rec.topic("/map"))
    if m is None:
        return None
    w = int(m["column_count"])
    data = np.frombuffer(base64.b64decode(m["data"]), dtype=np.uint8)
    if w <= 0 or data.size % w:
        raise InputError(
            f"map data of {data.size} bytes is not a whole number of {w}-cell rows",
            source=str(rec.path),
            field="/map",
        )
    return data.reshape(-1, w).copy()


def static_records(rec: Loaded) -> list:
    """RunConfig, MapRecord, BoundaryPoints, Markers, SearchGraph, GuideSequence (those
    present in the file), in the planner's order."""
    out: list = []
    cfg = _config_record(rec)
    if cfg is not None:
        out.append(cfg)
    grid = grid_of(rec)
    if grid is not None:
        out.append(MapRecord(grid=grid))
    b = _row(rec.topic("/planner/boundary_points"))
    if b is not None:
        out.append(BoundaryPoints(points=_xy(b["x"], b["y"])))
    m = _row(rec.topic("/planner/markers"))
    if m is not None:
        out.append(
            Markers(
                raw=_xy(m["raw_x"], m["raw_y"]),
                points=_xy(m["x"], m["y"]),
                source=np.asarray(m["source"] or [], dtype=np.int64),
                merge_radius=_num(m["merge_radius"]),
                dropped_no_fit=int(m["dropped_no_fit"]),
                merged=int(m["merged"]),
            )
        )
    g = _row(rec.topic("/planner/graph"))
    if g is not None:
        edges = np.column_stack(
            [np.asarray(g["edge_i"] or [], np.int64), np.asarray(g["edge_j"] or [], np.int64)]
        ).reshape(-1, 2)
        out.append(
            SearchGraph(
                nodes=_xy(g["node_x"], g["node_y"]),
                edges=edges,
                weights=np.asarray(g["weight"] or [], dtype=np.float64),
                start_index=int(g["start_index"]),
                goal_index=int(g["goal_index"]),
                turning_radius=_num(g["turning_radius"]),
                pruned_edges=int(g["pruned_edges"]),
                complete=bool(g["complete"]) if g.get("complete") is not None else True,
            )
        )
    q = _row(rec.topic("/planner/guide"))
    if q is not None:
        out.append(
            GuideSequence(
                points=_xy(q["x"], q["y"]),
                node_indices=np.asarray(q["node_index"] or [], dtype=np.int64),
                cost=_num(q["cost"]),
                length=_num(q["length"]),
                turning_cost=_num(q["turning_cost"]),
                found=bool(q["found"]),
            )
        )
    return out


def _float_block(df: pl.DataFrame, cols: list[str]) -> np.ndarray:
    if not cols:
        return np.zeros((df.height, 0))
    return df.select(pl.col(cols).cast(pl.Float64).fill_null(float("nan"))).to_numpy()


def step_records(rec: Loaded, steps: range | None = None) -> list[StepRecord]:
    """The StepRecords of the file, sorted by step; only those in ``steps`` if given.

    A step of a damaged file whose /planner/fuzzy_output message was lost is left out
    (its record would be incomplete).
    """
    df = rec.steps
    if not df.height:
        return []
    if steps is not None:
        df = df.filter(pl.col("step").is_between(steps.start, steps.stop - 1))
    in_c, mu_c, rule_c = rec.step_columns()
    fixed = ["x", "y", "angle", "speed", "price", "turn", "target_x", "target_y"]
    fixed += ["clearance", "crisp", "speed_target"]
    num = _float_block(df, fixed)
    ins, mus, rules = (_float_block(df, c) for c in (in_c, mu_c, rule_c))
    agg: dict[int, np.ndarray] = {}
    fo = rec.topic("/planner/fuzzy_output")
    if fo is not None:
        for s, a in zip(fo["step"].to_list(), fo["aggregated"].to_list(), strict=True):
            agg[int(s)] = np.array(a if a is not None else [], dtype=np.float64)
    empty = np.zeros(0)
    out = []
    cols = zip(
        df["step"].to_list(),
        df["mode"].to_list(),
        df["guide_index"].to_list(),
        df["fired"].to_list(),
        df["fallback"].to_list(),
        strict=True,
    )
    for i, (step, mode, gi, fired, fallback) in enumerate(cols):
        if fo is not None and int(step) not in agg:
            continue  # a step whose messages were cut off half way (damaged file)
        x, y, angle, speed, price, turn, tx, ty, clearance, crisp, speed_target = num[i].tolist()
        out.append(
            StepRecord(
                step=int(step),
                x=x,
                y=y,
                angle=angle,
                speed=speed,
                price=price,
                turn=turn,
                target=(tx, ty),
                mode=str(mode),
                guide_index=int(gi),
                clearance=clearance,
                inputs=ins[i].copy(),
                memberships=mus[i].copy(),
                strengths=rules[i].copy(),
                aggregated=agg.get(int(step), empty),
                crisp=crisp,
                fired=bool(fired),
                fallback=str(fallback or ""),
                speed_target=speed_target,
            )
        )
    return out


def event_records(rec: Loaded, steps: range | None = None) -> list[Event]:
    """Planner events (and an interrupting error) from /events; the summary's own log
    line is left out: it is rebuilt from the PlanSummary."""
    ev = rec.topic("/events")
    if ev is None:
        return []
    ns = rec.step_ns
    out = []
    for t, level, message, name in ev.select("log_time", "level", "message", "name").iter_rows():
        if name == "fuzzygk.summary":
            continue
        step = int(t) // ns
        if steps is not None and step not in steps:
            continue
        out.append(Event(step=step, level=_LEVEL_NAMES.get(int(level), "info"), message=message))
    return out


def summary_record(rec: Loaded) -> PlanSummary | None:
    s = _row(rec.topic("/planner/summary"))
    if s is None:
        return None
    return PlanSummary(
        success=bool(s["success"]),
        reason=str(s["reason"]),
        steps=int(s["steps"]),
        path_length=_num(s["path_length"]),
        stage_seconds={k: _num(v) for k, v in (s.get("stage_seconds") or {}).items()},
        min_clearance=_num(s["min_clearance"]),
        max_abs_turn=_num(s["max_abs_turn"]),
        max_abs_speed_change=_num(s["max_abs_speed_change"]),
        guide_cost=_num(s["guide_cost"]),
    )


def all_records(rec: Loaded, steps: range | None = None) -> list:
    """Every record rebuilt, in the planner's order: static stages, then steps with their
    events interleaved by step, then the summary."""
    out = static_records(rec)
    events = event_records(rec, steps)
    ei = 0
    for s in step_records(rec, steps):
        while ei < len(events) and events[ei].step < s.step:
            out.append(events[ei])
            ei += 1
        out.append(s)
    out.extend(events[ei:])
    summ = summary_record(rec)
    if summ is not None:
        out.append(summ)
    return out
