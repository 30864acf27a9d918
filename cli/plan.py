"""``fuzzygk plan``: the full Fuzzy-GK plan of a scenario, the paper's Table 1, with its
recordings (``--mcap``, ``--rrd``, ``--ros2-bag``), its step table (``--table``) and a
figure (``--plot``)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fuzzygk.checks import check_count
from fuzzygk.errors import InputError
from fuzzygk.jsonout import dumps_strict
from fuzzygk.viewer.formats import TABLE_FORMATS, suffix_format

from ._args import add_failure_args, add_robot_args, add_ros2_args, add_scenario_args
from ._scenario import (
    NO_GUIDE,
    REACTIVE,
    check_scenario_outputs,
    figure_format,
    inputs_of,
    save_figure,
    scenario_and_map,
)

#: The recordings' formats, by the file's suffix (any case).
RECORDING_FORMATS = {"--mcap": ("mcap",), "--rrd": ("rrd",)}
#: The outputs a failed plan writes beside an existing file (see
#: :func:`fuzzygk.recorders.outputs.failed_output`); ``--ros2-bag`` never replaces one.
REPLACEABLE = ("mcap", "rrd", "plot", "table")


def add_arguments(p) -> None:
    add_scenario_args(p)
    add_robot_args(p)
    p.add_argument(
        "--table", type=Path, help="write the step table (.csv or .parquet, by the suffix)"
    )
    p.add_argument("--mcap", type=Path, help="record every stage to an MCAP file")
    p.add_argument("--rrd", type=Path, help="record every stage to a Rerun .rrd file")
    p.add_argument(
        "--no-timings",
        action="store_true",
        help="leave wall-clock timings out of the MCAP (byte-identical reruns)",
    )
    p.add_argument(
        "--reactive", action="store_true", help="the traditional fuzzy planner: no guide sequence"
    )
    p.add_argument("--max-steps", type=int, help="step budget")
    p.add_argument(
        "--rule-base",
        type=Path,
        metavar="FILE",
        help="rule base TOML (default: the packaged fuzzygk/fuzzy/rulebase.toml)",
    )
    p.add_argument("--rows", type=int, default=30, help="table rows to print")
    add_failure_args(p, "--mcap, --rrd, --plot and --table")
    add_ros2_args(p, output=True)


def _summary_dict(res) -> dict:
    s = res.summary
    return {
        "scenario": res.scenario.name,
        "success": s.success,
        "reason": s.reason,
        "steps": s.steps,
        "path_length": s.path_length,
        "guide_cost": s.guide_cost,
        "min_clearance": s.min_clearance,
        "max_abs_turn": s.max_abs_turn,
        "max_abs_turn_deg": math.degrees(s.max_abs_turn),
        "max_abs_speed_change": s.max_abs_speed_change,
        "stage_ms": {k: v * 1e3 for k, v in s.stage_seconds.items()},
        "clearance": float(res.scenario.clearance),
        "clearance_note": res.clearance_note,
    }


TABLE_COLUMNS = (
    ("Step", "step", "{:>5d}"),
    ("X", "x", "{:>10.4f}"),
    ("Y", "y", "{:>10.4f}"),
    ("Angle", "angle", "{:>9.6f}"),
    ("Speed", "speed", "{:>9.6f}"),
    ("Price", "price", "{:>10.4f}"),
    ("turn", "turn", "{:>9.6f}"),
    ("mode", "mode", "{:>8}"),
)


def _table_rows(table, si: dict | None = None) -> list[dict]:
    cols = {name: getattr(table, attr).tolist() for name, attr, _ in TABLE_COLUMNS}
    cols.update({k: v.tolist() for k, v in (si or {}).items()})
    return [dict(zip(cols, vals)) for vals in zip(*cols.values())]


def in_si(scn) -> bool:
    """Whether the outputs carry metres and seconds: the robot or the start and goal came
    in SI units, on a map with a map frame."""
    return scn.units == "si" and scn.map_frame is not None


def si_columns(scn, table) -> dict:
    """The step table in metres and seconds (:mod:`fuzzygk.frames`): ``t_s`` =
    ``(step - 1) * period``, ``x_m``, ``y_m`` in the map frame, ``yaw_rad`` (REP 103) and
    ``speed_mps`` = cells per step * resolution / period."""
    import numpy as np

    from fuzzygk.frames import cells_to_metres, heading_to_yaw

    frame, period = scn.map_frame, scn.robot.period
    xy = cells_to_metres(frame, np.stack([table.x, table.y], axis=-1).reshape(-1, 2))
    return {
        "t_s": (np.asarray(table.step, dtype=np.float64) - 1.0) * period,
        "x_m": xy[:, 0],
        "y_m": xy[:, 1],
        "yaw_rad": np.asarray(heading_to_yaw(frame, np.asarray(table.angle, dtype=np.float64))),
        "speed_mps": np.asarray(table.speed, dtype=np.float64) * frame.resolution / period,
    }


def si_summary(scn, summ: dict, si: dict) -> dict:
    """``path_length_m``, ``min_clearance_m`` and ``duration_s`` of a summary."""
    res = scn.map_frame.resolution
    return {
        "path_length_m": summ["path_length"] * res,
        "min_clearance_m": summ["min_clearance"] * res,
        "duration_s": float(si["t_s"][-1]) if len(si["t_s"]) else 0.0,
    }


def _print_table(table, rows: int) -> None:
    """Table 1 as text: the first and last rows when there are more than ``rows``."""
    n = len(table)
    if rows <= 0:
        return
    idx = (
        list(range(n))
        if n <= rows
        else list(range(rows - rows // 3)) + [-1] + list(range(n - rows // 3, n))
    )
    widths = [len(fmt.format(getattr(table, attr)[0])) for _, attr, fmt in TABLE_COLUMNS]
    print("  ".join(name.rjust(w) for (name, _, _), w in zip(TABLE_COLUMNS, widths)))
    for i in idx:
        if i < 0:
            print("  ".join("...".rjust(w) for w in widths))
            continue
        print(
            "  ".join(fmt.format(getattr(table, attr)[i].item()) for _, attr, fmt in TABLE_COLUMNS)
        )


def _rule_base(path: Path | None):
    """The FuzzySystem of ``--rule-base FILE`` (None: the packaged one), checked against the
    planner's inputs; errors are InputErrors naming the file."""
    if path is None:
        return None
    from fuzzygk.controller import bind_inputs
    from fuzzygk.fuzzy import FuzzySystem

    fis = FuzzySystem.from_toml(path)
    bind_inputs(fis)
    return fis


def _open_recorders(stack, args) -> list:
    """The recorders of ``--mcap`` and ``--rrd``, entered on ``stack``."""
    recs = []
    if args.mcap:
        from fuzzygk.recorders.mcap_recorder import McapRecorder

        rec = McapRecorder(args.mcap, timings=not args.no_timings, option="--mcap")
        recs.append(stack.enter_context(rec))
    if args.rrd:
        from fuzzygk.recorders.rerun_recorder import RerunRecorder

        recs.append(stack.enter_context(RerunRecorder(args.rrd, option="--rrd")))
    return recs


def _tell_kept(recs, exc: BaseException) -> None:
    """After ``exc``: name the partial recordings left by the recorders (those its own
    message does not name already)."""
    for rec in recs:
        kept = getattr(rec, "kept", None)
        if kept is not None and kept.exists() and str(kept) not in str(exc):
            print(
                f"fuzzygk plan: the recording so far is kept in {kept} "
                f"({rec.path} is left as it was)",
                file=sys.stderr,
            )


def check_suffixes(args) -> None:
    """Every output's format by its suffix, before anything is read: ``--mcap`` .mcap,
    ``--rrd`` .rrd, ``--table`` and ``--plot`` theirs, ``--ros2-bag`` a folder's name."""
    for option, formats in RECORDING_FORMATS.items():
        suffix_format(getattr(args, option[2:]), formats, option)
    suffix_format(args.table, TABLE_FORMATS, "--table")
    if args.plot is not None:
        figure_format(args.plot)
    if args.ros2_bag is not None:
        from fuzzygk.recorders.ros2_bag import check_bag_name

        check_bag_name(args.ros2_bag, "--ros2-bag")


def _check_failed_outputs(scn, args) -> None:
    """Before planning: the files a failed plan would write beside existing outputs
    (``run.failed.mcap``) are checked like the outputs, and a recording an earlier run
    kept (``run.mcap.partial``) stops the run instead of being written over."""
    if not any(getattr(args, name) is not None for name in REPLACEABLE):
        return  # no output: the recorders are not loaded
    from fuzzygk.recorders.outputs import check_no_partial, check_outputs, failed_path

    for option in RECORDING_FORMATS:
        path = getattr(args, option[2:])
        if path is not None:
            check_no_partial(path, option)
    if args.overwrite_on_failure:
        return
    aside = {}
    for name in REPLACEABLE:
        path = getattr(args, name)
        if path is not None and (path.exists() or path.is_symlink()):
            aside[f"--{name} (beside the existing file, should the plan fail)"] = failed_path(path)
    check_outputs(aside, inputs_of(scn, args))


def _where(path: Path | None, res, args) -> Path | None:
    """Where ``path`` is written: beside an existing file when the plan failed."""
    if path is None or res.success:
        return path
    from fuzzygk.recorders.outputs import failed_output

    where = failed_output(path, overwrite=args.overwrite_on_failure)
    if where != path:
        print(
            f"fuzzygk plan: the plan failed, so {path} is left as it was; this run's is "
            f"{where} (--overwrite-on-failure replaces {path})",
            file=sys.stderr,
        )
    return where


def _write_table(table, path: Path, si: dict | None = None) -> None:
    """The step table as CSV or Parquet (by suffix), written atomically; with ``si``, its
    metres-and-seconds columns after the paper's."""
    from fuzzygk.recorders.outputs import atomic

    fmt = suffix_format(path, TABLE_FORMATS, "--table")
    df = table.to_polars()  # polars only when a file is asked for (0.4 s import)
    if si:
        import polars as pl

        df = df.with_columns(pl.Series(k, v) for k, v in si.items())
    with atomic(path, option="--table") as tmp:
        if fmt == "parquet":
            df.write_parquet(tmp)
        else:
            df.write_csv(tmp)


def run(args) -> int:
    from contextlib import ExitStack

    from fuzzygk.planner import PlannerParams, plan
    from fuzzygk.recorder import TeeRecorder

    if args.max_steps is not None and args.max_steps < 1:
        raise InputError(f"{args.max_steps} must be a whole number >= 1", field="--max-steps")
    check_suffixes(args)
    check_count(args.rows, "--rows", minimum=0)
    scn, occupancy = scenario_and_map(args)
    params = PlannerParams(use_guide=not args.reactive, max_steps=args.max_steps)
    fuzzy = _rule_base(args.rule_base)
    check_scenario_outputs(scn, args, ("plot", "table", "mcap", "rrd", "ros2_bag"))
    bag = {}
    bag_flags = ("map_frame", "odom_frame", "base_frame", "bag_start_time")
    if args.ros2_bag or any(getattr(args, f, None) is not None for f in bag_flags):
        from fuzzygk.recorders.ros2_bag import bag_options

        bag = bag_options(args)  # frames and start time, checked before planning
    if args.ros2_bag:
        from fuzzygk.recorders.ros2_bag import check_new_bag

        check_new_bag(args.ros2_bag)  # before planning: a bag is never overwritten
    _check_failed_outputs(scn, args)
    recs = []
    try:
        with ExitStack() as stack:
            recs = _open_recorders(stack, args)
            res = plan(
                scn, params=params, recorder=TeeRecorder(*recs) if recs else None, fuzzy=fuzzy
            )
            for rec in recs:  # renamed there when the recorders close
                rec.target = _where(rec.path, res, args)
    except BaseException as exc:
        _tell_kept(recs, exc)
        raise
    if args.ros2_bag:
        from fuzzygk.recorders.ros2_bag import write_plan_bag

        write_plan_bag(args.ros2_bag, res, occupancy=occupancy, option="--ros2-bag", **bag)
    si = si_columns(scn, res.table) if in_si(scn) else None
    if args.table:
        _write_table(res.table, _where(args.table, res, args), si)
    summ = _summary_dict(res)
    if si is not None:
        summ.update(si_summary(scn, summ, si))
        summ["period_s"] = scn.robot.period
        summ["resolution_m"] = scn.map_frame.resolution
    if args.json:
        summ["table"] = _table_rows(res.table, si)
        # no guide cost: the reactive planner has none, else the guide search found none
        why = REACTIVE if args.reactive else (res.reason if not res.success else NO_GUIDE)
        print(dumps_strict(summ, {"guide_cost": why}))
    else:
        _print_table(res.table, args.rows)
        print(("SUCCESS: " if res.success else "FAILURE: ") + res.reason)
        if res.clearance_note:
            print("NOTE: " + res.clearance_note)
        print(
            f"steps {summ['steps']}, path length {summ['path_length']:.2f}, guide cost "
            f"{summ['guide_cost']:.2f}, min clearance {summ['min_clearance']:.2f}, "
            f"max |turn| {summ['max_abs_turn_deg']:.1f} deg, max |dv| "
            f"{summ['max_abs_speed_change']:.3f}"
        )
        if si is not None:
            print(
                f"in SI: path length {summ['path_length_m']:.3f} m, min clearance "
                f"{summ['min_clearance_m']:.3f} m, duration {summ['duration_s']:.1f} s "
                f"({summ['resolution_m']:g} m a cell, {summ['period_s']:g} s a step)"
            )
        print("stage times " + ", ".join(f"{k} {v:.2f} ms" for k, v in summ["stage_ms"].items()))
    if args.plot:
        from fuzzygk.viewer.plotting import plan_figure

        save_figure(plan_figure(res, zoom=args.zoom), _where(args.plot, res, args))
    return 0 if res.success else 1
