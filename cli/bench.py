"""``fuzzygk bench``: the paper's Table 2 comparison on shipped scenarios and MovingAI maps.

Command-line glue over :mod:`fuzzygk.comparison.harness` (which computes); this module prints
tables, shows a progress bar on stderr and writes the per-run rows as Parquet; with
``--workers``, ``--scheduler`` or a dataset folder as ``--out`` the runs go through
:mod:`fuzzygk.comparison.sweep` (Dask, streamed, resumable). The planners
it knows, their defaults and their help come from :mod:`fuzzygk.comparison.registry`. ``fuzzygk``
(:mod:`fuzzygk.cli`) imports this module only when ``bench`` runs.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
import threading
from dataclasses import replace
from pathlib import Path

from fuzzygk.cli import robust as robust_cli
from fuzzygk.comparison import registry
from fuzzygk.comparison.peers import OMPL_TIME_LIMIT
from fuzzygk.comparison.registry import RunOptions, check_planners, default_names, get, runs_of
from fuzzygk.errors import InputError

#: MovingAI defaults: a 4 x 4 robot on the map upscaled by 2 (2 x 2 original cells).
MOVINGAI_ROBOT = {
    "length": 4.0,
    "width": 4.0,
    "max_speed": 4.0,
    "max_acceleration": 2.0,
    "max_rotation_deg": 60.0,
}


#: The most ``--seeds``, ``--time-repeats`` and ``--count`` (a MovingAI ``.scen`` file has
#: a few thousand entries), and the longest ``--ompl-time`` (seconds) of a bench.
MAX_SEEDS = 1000
MAX_TIME_REPEATS = 100
MAX_COUNT = 100_000
MAX_OMPL_TIME = 3600.0


def _default_scenarios() -> list[Path]:
    """The shipped scenarios maps/*.yaml (beside the package in a checkout)."""
    root = Path(__file__).resolve().parents[1] / "maps"
    return sorted(root.glob("*.yaml"))


def _planners_help() -> str:
    planners = registry.PLANNERS.values()
    seeded = [p.name for p in planners if p.seeded]
    extras = [f"{p.name} ({p.extra})" for p in planners if p.extra]
    return (
        f"comma-separated, from {','.join(registry.PLANNERS)}; seeded: {','.join(seeded)}; "
        f"needing an extra: {', '.join(extras)}; --list-planners for more "
        "(default: %(default)s)"
    )


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``bench`` subcommand's arguments."""
    p.add_argument(
        "scenarios",
        nargs="*",
        type=Path,
        metavar="SCENARIO.yaml",
        help="scenario files (default: the shipped maps/*.yaml, unless --movingai is given)",
    )
    m = p.add_argument_group("MovingAI maps")
    m.add_argument("--movingai", type=Path, metavar="MAP.map", action="append", default=[])
    m.add_argument(
        "--scen",
        type=Path,
        metavar="MAP.scen",
        action="append",
        default=[],
        help="one per --movingai (default: the .map's name with .scen)",
    )
    m.add_argument(
        "--scale",
        type=robust_cli.scale_arg,
        default=2,
        help="upscale factor K, or auto (passages 2 robot widths; default 2)",
    )
    m.add_argument("--count", type=int, default=10, help="scenarios per map (default 10)")
    m.add_argument("--robot-length", type=float, default=MOVINGAI_ROBOT["length"])
    m.add_argument("--robot-width", type=float, default=MOVINGAI_ROBOT["width"])
    m.add_argument("--max-speed", type=float, default=MOVINGAI_ROBOT["max_speed"])
    m.add_argument("--max-acceleration", type=float, default=MOVINGAI_ROBOT["max_acceleration"])
    m.add_argument(
        "--max-rotation", type=float, default=MOVINGAI_ROBOT["max_rotation_deg"], metavar="DEG"
    )
    p.add_argument("--planners", default=",".join(default_names()), help=_planners_help())
    p.add_argument("--list-planners", action="store_true", help="print the planners and exit")
    p.add_argument("--seeds", type=int, default=5, help="runs of each seeded planner")
    p.add_argument(
        "--time-repeats",
        type=int,
        default=1,
        metavar="N",
        help="plans of each deterministic planner; the row keeps the least time (default 1)",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="RESULTS.parquet|RESULTS.csv|DIR",
        help="write the per-run rows: a .parquet or .csv file (by the suffix) at the end, or "
        "a path without a suffix: a Parquet dataset folder the rows stream into as runs "
        "complete; running again skips the runs already there (fuzzygk.comparison.sweep)",
    )
    p.add_argument("--markdown", type=Path, metavar="TABLE.md", help="write the tables as markdown")
    p.add_argument("--ompl-time", type=float, default=OMPL_TIME_LIMIT, help="OMPL budget (s)")
    p.add_argument("--ompl-simplify", action="store_true", help="simplify OMPL's paths")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    c = p.add_argument_group("parallel sweeps (Dask, the cluster extra)")
    c.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="N",
        help="run on a local Dask cluster of N processes (default 1: here, without Dask)",
    )
    c.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster of this scheduler, e.g. tcp://host:8786",
    )
    c.add_argument(
        "--progress",
        action="store_true",
        help="count a sweep's completed runs on stderr even when it is not a terminal",
    )
    robust_cli.add_arguments(p)


def _robot(args):
    from fuzzygk.robot import Robot

    try:
        return Robot(
            length=args.robot_length,
            width=args.robot_width,
            max_speed=args.max_speed,
            max_acceleration=args.max_acceleration,
            max_rotation=math.radians(args.max_rotation),
        )
    except InputError as exc:
        raise InputError(exc.problem, source="command line", field=exc.field) from None


def _collect(args):
    """(scenarios, notes): the scenarios to run and one line per MovingAI map."""
    from fuzzygk.comparison.movingai import movingai_scenarios
    from fuzzygk.comparison.scaling import scale_of
    from fuzzygk.maps import load_map
    from fuzzygk.scenario import load_scenario

    files = list(args.scenarios) or ([] if args.movingai else _default_scenarios())
    if not files and not args.movingai:
        raise InputError("no scenarios given and no maps/*.yaml found", field="scenarios")
    scenarios = [load_scenario(f) for f in files]
    if args.scen and len(args.scen) != len(args.movingai):
        raise InputError(
            f"{len(args.movingai)} --movingai maps but {len(args.scen)} --scen files",
            field="--scen",
        )
    robot = _robot(args) if args.movingai else None
    notes = []
    for i, mp in enumerate(args.movingai):
        scen = args.scen[i] if args.scen else mp.with_suffix(".scen")
        scale = scale_of(args.scale, load_map(mp).grid, robot)
        sel = movingai_scenarios(mp, scen, scale=scale, robot=robot, count=args.count)
        scenarios.extend(robust_cli.start_state(sel.scenarios, args, mp.stem))
        notes.append(
            f"{mp.stem}: {len(sel.scenarios)} scenarios (scale {scale}, "
            f"{robot.length:g} x {robot.width:g} robot); {len(sel.invalid)} of "
            f"{sel.tried} entries tried were invalid for this footprint"
            + (f" (e.g. {sel.invalid[0]['problem']})" if sel.invalid else "")
        )
    return scenarios, notes


def _available_planners(text: str) -> list[str]:
    """The planners of ``--planners``, checked; those not installed are skipped with a
    message on stderr."""
    planners = check_planners([p for p in text.split(",") if p.strip()])
    out = []
    for name in planners:
        spec = get(name)
        if spec.available():
            out.append(name)
            continue
        print(
            f"fuzzygk bench: skipping {name}: {', '.join(spec.packages)} not installed "
            f"({spec.install_hint()})",
            file=sys.stderr,
        )
    if not out:
        raise InputError("no planner left to run", field="--planners")
    return out


def _progress_bar(total: int, enabled: bool):
    """(callback, close): a tqdm bar on stderr, or nothing."""
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, file=sys.stderr, unit="run", desc="bench")

    def progress(scn, planner):
        bar.set_postfix_str(f"{scn} {planner}", refresh=False)
        bar.update(1)

    return progress, bar.close


def run(args) -> int:
    """Run the comparison; 0 when every run could be made (plans may fail: that is data)."""
    from fuzzygk.comparison import tables
    from fuzzygk.comparison.harness import compare

    if args.list_planners:
        print(tables.format_table(tables.planners_table(), str_lengths=200))
        return 0
    _check_numbers(args)
    _check_outputs(args)
    if args.robustness:
        if args.out is not None and args.out.suffix.lower() != ".parquet":
            raise InputError(f"{args.out}: --robustness writes Parquet only", field="--out")
        if args.workers != 1 or args.scheduler:
            raise InputError("--robustness runs here only, not on Dask", field="--workers")
        files = list(args.scenarios) or ([] if args.movingai else _default_scenarios())
        robot = _robot(args)
        return robust_cli.run(args, robot, files, ",".join(default_names()))
    planners = _available_planners(args.planners)
    options = RunOptions(
        fuzzy=robust_cli.rule_base(args.rule_base),
        ompl_time=args.ompl_time,
        ompl_simplify=args.ompl_simplify,
    )
    parallel = _is_sweep(args)
    if parallel and options.fuzzy is None:
        from fuzzygk.fuzzy import FuzzySystem

        options = replace(options, fuzzy=FuzzySystem.from_toml())
    with (
        _dataset_lock(args),
        _cluster_and_scenarios(args, planners, options) as (client, scenarios, notes),
    ):
        for n in notes:
            print(n)
        if not scenarios:
            raise InputError(
                "no usable scenario: every MovingAI entry tried was invalid for this "
                "footprint (see above)",
                field="scenarios",
            )
        if parallel:
            rows = _sweep(args, scenarios, planners, options, client)
        else:
            total = len(scenarios) * len(runs_of(planners, args.seeds))
            progress, close = _progress_bar(total, not args.no_progress)
            try:
                rows = compare(
                    scenarios,
                    planners,
                    args.seeds,
                    options=options,
                    progress=progress,
                    time_repeats=args.time_repeats,
                )
            finally:
                close()
    print(tables.format_table(tables.aggregate(rows)))
    print()
    print(tables.format_table(tables.summary_by_planner(rows)))
    _write_results(args, rows, tables.markdown(rows, notes))
    return 0


def _is_file(out: Path) -> bool:
    """``--out`` names one file (a suffix; its format by :data:`OUT_FORMATS`), else a
    dataset folder."""
    return bool(out.suffix) and not out.is_dir()


def _check_numbers(args) -> None:
    """The counts, seeds and numbers of the command line checked before any work:
    ``--seeds``, ``--time-repeats`` and ``--count`` from 1 to their maximum, ``--heading-seed``
    >= 0, ``--ompl-time`` in (0, :data:`MAX_OMPL_TIME`], ``--start-speed`` within the
    robot's speeds, and ``--workers`` / ``--scheduler``
    (:func:`fuzzygk.comparison.sweep.check_cluster`; the address written in full)."""
    from fuzzygk.checks import check_count
    from fuzzygk.comparison.robustness import check_start_speed
    from fuzzygk.comparison.sweep import check_cluster

    for name, top in (("seeds", MAX_SEEDS), ("time_repeats", MAX_TIME_REPEATS)):
        _in_range(getattr(args, name), "--" + name.replace("_", "-"), 1, top)
    _in_range(args.count, "--count", 1, MAX_COUNT)
    try:
        check_count(args.heading_seed, "--heading-seed", minimum=0)
    except InputError as exc:
        raise InputError(exc.problem, source="command line", field="--heading-seed") from None
    t = args.ompl_time
    if not (math.isfinite(t) and 0 < t <= MAX_OMPL_TIME):
        raise InputError(
            f"--ompl-time {t:g} must be a number of seconds in (0, {MAX_OMPL_TIME:g}]",
            source="command line",
            field="--ompl-time",
        )
    if args.start_speed is not None:
        check_start_speed(args.start_speed, _robot(args), field="--start-speed")
    args.workers, args.scheduler = check_cluster(args.workers, args.scheduler)


def _in_range(value: int, option: str, low: int, high: int) -> None:
    if not low <= value <= high:
        raise InputError(
            f"{option} {value} must be from {low} to {high:,}", source="command line", field=option
        )


def _dataset_lock(args):
    """The lock of the ``--out`` dataset folder (:func:`fuzzygk.comparison.sweep.dataset_lock`),
    taken before the cluster starts; a null context for another ``--out``."""
    if args.out is None or _is_file(args.out):
        return contextlib.nullcontext()
    from fuzzygk.comparison.sweep import dataset_lock

    return dataset_lock(args.out)


def _is_sweep(args) -> bool:
    """Run through :mod:`fuzzygk.comparison.sweep`: on Dask, or into a dataset folder."""
    sweep = args.workers > 1 or bool(args.scheduler) or bool(args.out and not _is_file(args.out))
    if sweep and args.time_repeats > 1:
        raise InputError(
            "--time-repeats is for a serial run into one file, not a sweep (Dask or a dataset "
            "folder)",
            field="--time-repeats",
        )
    return sweep


@contextlib.contextmanager
def _cluster_and_scenarios(args, planners, options):
    """``(client, scenarios, notes)``: :func:`_cluster` and :func:`_collect`. With Dask the
    scenarios are chosen on a thread while the cluster starts: the workers start in
    processes of their own, and this process mostly waits for them."""
    if args.workers == 1 and not args.scheduler:
        with _cluster(args, planners, options) as client:
            yield (client, *_collect(args))
        return
    choosing = _Background(_collect, args)
    with _cluster(args, planners, options) as client:
        yield (client, *choosing.result())


class _Background:
    """``fn(*args)`` on a daemon thread: Ctrl-C here does not wait for it to end."""

    def __init__(self, fn, *args):
        self._box: dict = {}
        self._thread = threading.Thread(target=self._run, args=(fn, args), daemon=True)
        self._thread.start()

    def _run(self, fn, args) -> None:
        try:
            self._box["value"] = fn(*args)
        except BaseException as exc:  # noqa: BLE001 - raised again by result()
            self._box["error"] = exc

    def result(self):
        self._thread.join()
        if "error" in self._box:
            raise self._box["error"]
        return self._box["value"]


@contextlib.contextmanager
def _cluster(args, planners, options):
    """The Dask client of ``--workers`` / ``--scheduler`` (None without them); its workers
    warm their planners up while the scenarios are chosen."""
    if args.workers == 1 and not args.scheduler:
        yield None
        return
    from fuzzygk.comparison import sweep

    with sweep.open_client(args.workers, args.scheduler) as client:
        warming = sweep.warm_up_workers(client, sweep.bench_warm_ups(planners, options))
        yield client
        del warming


def _sweep(args, scenarios, planners, options, client):
    """The rows of Table 2's runs through :mod:`fuzzygk.comparison.sweep` (see :func:`run`)."""
    from fuzzygk.comparison import sweep
    from fuzzygk.comparison.harness import ROW_COLUMNS, row_schema

    tasks = sweep.bench_tasks(scenarios, planners, args.seeds, options)
    dataset = None if args.out is None or _is_file(args.out) else args.out
    show = args.progress or (not args.no_progress and sys.stderr.isatty())
    res = sweep.sweep(
        tasks,
        row_schema(),
        out=dataset,
        client=client,
        progress=show,
    )
    where = args.scheduler or (f"{args.workers} workers" if args.workers > 1 else "this process")
    print(
        f"{res.ran} runs in {res.seconds:.1f} s on {where}"
        + (f"; {res.skipped} found done in {dataset}" if dataset else "")
    )
    if dataset:
        print(f"dataset {dataset}: {res.rows.height} runs of this sweep")
    return res.rows.select(ROW_COLUMNS)


#: Formats of ``--out`` by suffix (any case), and of ``--markdown``.
OUT_FORMATS = ("parquet", "csv")
MARKDOWN_FORMATS = ("md", "markdown")


def _check_outputs(args) -> None:
    """``--out`` and ``--markdown`` checked (format by suffix, folder, not an input)
    before any run is made: a bench is not lost to an output that cannot be written."""
    from fuzzygk.recorders.outputs import check_outputs
    from fuzzygk.viewer.formats import suffix_format

    dataset = args.out is not None and not _is_file(args.out)
    suffix_format(None if dataset else args.out, OUT_FORMATS, "--out")
    suffix_format(args.markdown, MARKDOWN_FORMATS, "--markdown")
    inputs = {f"the scenario {p}": p for p in args.scenarios}
    inputs |= {f"the map {p}": p for p in args.movingai}
    inputs |= {f"the .scen {p}": p for p in args.scen}
    inputs["the rule base"] = getattr(args, "rule_base", None)
    outputs = {"--out": args.out, "--markdown": args.markdown}
    outputs["--failures"] = getattr(args, "failures", None)
    check_outputs(outputs, inputs, folders={"--failures", *(["--out"] if dataset else [])})


def _write_results(args, rows, markdown: str) -> None:
    from fuzzygk.recorders.outputs import atomic, write_text
    from fuzzygk.viewer.formats import suffix_format

    if args.out and _is_file(args.out):
        with atomic(args.out, option="--out") as tmp:
            if suffix_format(args.out, OUT_FORMATS, "--out") == "csv":
                rows.write_csv(tmp)
            else:
                rows.write_parquet(tmp)
        print(f"wrote {len(rows)} runs to {args.out}")
    if args.markdown:
        write_text(args.markdown, markdown, option="--markdown")
