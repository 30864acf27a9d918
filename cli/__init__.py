"""The ``fuzzygk`` command: guide, plan, bench, tune, replay, analyze, report, explain, rules.

The core (``fuzzygk``) computes; this module is where files get written. The recorders,
the viewer and the comparison (``bench``) are imported only by the subcommands that need
them. A subcommand that needs an optional package which is not installed says which and
how to install it (exit 2); any other ImportError is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import math
import sys
from contextlib import contextmanager
from pathlib import Path
from types import MappingProxyType

from fuzzygk.viewer.formats import FIGURE_FORMATS, TABLE_FORMATS, suffix_format

from fuzzygk import exitcodes
from fuzzygk.errors import FuzzyGKError, InputError, OutputError
from fuzzygk.jsonout import dumps_strict

from ._args import add_json_and_plot_args


def _scenario(args):
    return _scenario_and_map(args)[0]


def _scenario_and_map(args):
    """(scenario, the OccupancyMap it came from, or None when not from a rosbag2 bag)."""
    from fuzzygk.scenario import load_scenario

    overrides = {}
    for key in (
        "length",
        "width",
        "max_speed",
        "max_acceleration",
        "max_rotation_deg",
        "turn_at_max_speed",
        "min_speed",
        "goal_radius",
    ):
        val = getattr(args, key, None)
        if val is not None:
            overrides[key] = val
    if _is_rosbag(args.scenario):
        from fuzzygk.recorders.ros2_map import bag_scenario

        return bag_scenario(
            args.scenario,
            args.start,
            args.goal,
            topic=args.map_topic or "/map",
            time=args.map_time,
            units=args.units or "m",
            start_heading_deg=args.start_heading,
            start_speed=args.start_speed,
            robot_overrides=overrides or None,
        )
    _refuse_ros2_flags(args)
    scn = load_scenario(
        args.scenario,
        start=args.start,
        goal=args.goal,
        robot_overrides=overrides or None,
        **({} if args.max_cells is None else {"max_cells": args.max_cells}),
    )
    return scn, None


def _refuse_ros2_flags(args) -> None:
    """The ROS 2 map flags name nothing on a map that is not a bag: say so."""
    given = [
        f
        for f in ("map_topic", "map_time", "start_heading", "start_speed")
        if getattr(args, f, None) is not None
    ]
    if getattr(args, "units", None) == "m":
        given.append("units m")
    if given:
        raise InputError(
            f"--{given[0].replace('_', '-')} applies to a rosbag2 map only (a folder with "
            "metadata.yaml, or an .mcap file)",
            source=args.scenario,
        )


def _add_scenario_args(p):
    p.add_argument(
        "scenario", help="scenario YAML (maps/env1.yaml), or a map file with --start/--goal"
    )
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"))
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"))
    add_json_and_plot_args(p, "a figure")
    p.add_argument("--zoom", action="store_true", help="zoom the --plot map to the path")
    p.add_argument(
        "--max-cells",
        type=_cells_arg,
        metavar="N",
        help="refuse maps of more than N cells (default fuzzygk.maps.MAX_CELLS: "
        "64,000,000, an 8000 x 8000 map)",
    )


def _cells_arg(text: str) -> int:
    """argparse type of ``--max-cells``: a whole number >= 1 (``1e8`` and ``100_000_000``
    allowed)."""
    try:
        v = float(text.replace("_", ""))
    except ValueError:
        v = 0.0
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number of cells >= 1")
    return int(v)


def _add_robot_args(p):
    g = p.add_argument_group("robot overrides")
    g.add_argument("--length", type=float)
    g.add_argument("--width", type=float)
    g.add_argument("--max-speed", dest="max_speed", type=float)
    g.add_argument("--max-acceleration", dest="max_acceleration", type=float)
    g.add_argument("--max-rotation", dest="max_rotation_deg", type=float, metavar="DEG")
    g.add_argument("--turn-at-max-speed", dest="turn_at_max_speed", type=float)
    g.add_argument("--min-speed", dest="min_speed", type=float)
    g.add_argument("--goal-radius", dest="goal_radius", type=float)


def _is_rosbag(path: str) -> bool:
    """A rosbag2 recording as the scenario: a folder, or an .mcap file."""
    return Path(path).is_dir() or Path(path).suffix.lower() == ".mcap"


def _add_ros2_args(p, output: bool = False):
    g = p.add_argument_group("ROS 2 (when the scenario is a rosbag2 folder or an .mcap file)")
    g.add_argument(
        "--map-topic", metavar="TOPIC", help="its nav_msgs/msg/OccupancyGrid topic (default /map)"
    )
    g.add_argument(
        "--map-time",
        type=float,
        metavar="SECONDS",
        help="the last map at or before this time from the bag's start (default: the last)",
    )
    g.add_argument(
        "--units",
        choices=("m", "cells"),
        help="of --start, --goal, --start-heading: metres and map-frame yaw (default), or "
        "cells and the paper's heading; robot limits are always cells and steps",
    )
    g.add_argument("--start-heading", type=float, metavar="DEG", help="default: at the goal")
    g.add_argument(
        "--start-speed", type=float, metavar="CELLS", help="cells per step (default: cruise floor)"
    )
    if output:
        g.add_argument(
            "--ros2-bag",
            type=Path,
            metavar="DIR",
            help="write the plan as a new rosbag2 folder (MCAP) for ros2 bag play, RViz, Foxglove",
        )


_NO_GUIDE = "no guide sequence: the goal cannot be reached with this footprint"
_REACTIVE = "the reactive planner (--reactive) has no guide sequence"


def _fmt_pt(p):
    return f"({p[0]:.1f}, {p[1]:.1f})"


def _save(fig, path: Path):
    from fuzzygk.recorders.outputs import atomic

    with atomic(path, option="--plot") as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format=_figure_format(path))


def _figure_format(path: Path) -> str:
    return suffix_format(path, FIGURE_FORMATS, "--plot")


def _inputs_of(scn, args) -> dict:
    """What a guide or plan run reads, for :func:`fuzzygk.recorders.outputs.check_outputs`."""
    return {
        "the scenario": scn.source,
        "the scenario's map": scn.map.source,
        "the rule base": getattr(args, "rule_base", None),
    }


def _check_outputs(scn, args, options) -> None:
    """Every output of ``options`` (``--plot`` ...) checked before any work (see
    :func:`fuzzygk.recorders.outputs.check_outputs`); formats checked by suffix first."""
    outputs = {f"--{o}": getattr(args, o, None) for o in options}
    if not any(p is not None for p in outputs.values()):
        return
    if args.plot is not None:
        _figure_format(args.plot)
    suffix_format(getattr(args, "table", None), TABLE_FORMATS, "--table")
    from fuzzygk.recorders.outputs import check_outputs

    check_outputs(outputs, _inputs_of(scn, args))


def cmd_guide(args) -> int:
    from fuzzygk.stages import build_search_space

    scn = _scenario(args)
    _check_outputs(scn, args, ("plot",))
    s = build_search_space(
        scn.map.grid,
        scn.robot,
        scn.start,
        scn.goal,
        scn.start_heading,
        full_graph=args.full_graph or args.plot is not None,
    )
    g = s.guide
    out = {
        "scenario": scn.name,
        "boundary_points": int(len(s.boundary.points)),
        "raw_markers": int(len(s.markers.raw)),
        "markers": int(len(s.markers.points)),
        "graph_nodes": int(len(s.graph.nodes)),
        "graph_edges": int(len(s.graph.edges)),
        "pruned_edges": int(s.graph.pruned_edges),
        "complete_graph": bool(s.graph.complete),
        "turning_radius": s.graph.turning_radius,
        "found": bool(g.found),
        "guide_sequence": [[float(a), float(b)] for a, b in g.points],
        "cost": float(g.cost),
        "length": float(g.length),
        "turning_cost": float(g.turning_cost),
        "stage_ms": {k: v * 1e3 for k, v in s.timings.items()},
    }
    if args.json:
        reasons = dict.fromkeys(("cost", "length", "turning_cost"), _NO_GUIDE)
        print(dumps_strict(out, reasons))
    else:
        print(f"scenario        {scn.name}")
        print(f"boundary points {out['boundary_points']}")
        print(f"markers         {out['markers']} kept of {out['raw_markers']} raw")
        print(
            f"graph           {out['graph_nodes']} nodes, {out['graph_edges']} edges "
            + (
                f"({out['pruned_edges']} visible pairs pruned)"
                if s.graph.complete
                else "(the visible pairs the lazy search found; --full-graph for all)"
            )
        )
        if g.found:
            print(
                f"guide sequence  {len(g.points)} points: "
                + " -> ".join(_fmt_pt(p) for p in g.points)
            )
            print(
                f"cost            {g.cost:.2f} (length {g.length:.2f} + turning price "
                f"{g.turning_cost:.2f}, r = {s.graph.turning_radius:.3f})"
            )
        else:
            print("guide sequence  none: the goal cannot be reached with this footprint")
        print("stage times     " + ", ".join(f"{k} {v:.2f} ms" for k, v in out["stage_ms"].items()))
    if args.plot:
        from fuzzygk.viewer.plotting import guide_figure

        _save(guide_figure(scn, s, zoom=args.zoom), args.plot)
    return 0 if g.found else 1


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


def _table_rows(table) -> list[dict]:
    cols = {name: getattr(table, attr).tolist() for name, attr, _ in TABLE_COLUMNS}
    return [dict(zip(cols, vals)) for vals in zip(*cols.values())]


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

        recs.append(stack.enter_context(McapRecorder(args.mcap, timings=not args.no_timings)))
    if args.rrd:
        from fuzzygk.recorders.rerun_recorder import RerunRecorder

        recs.append(stack.enter_context(RerunRecorder(args.rrd)))
    return recs


def _tell_kept(recs) -> None:
    """After an exception: name the partial recordings left by the recorders."""
    for rec in recs:
        if getattr(rec, "kept", None) is not None and rec.kept.exists():
            print(
                f"fuzzygk plan: the recording so far is kept in {rec.kept} "
                f"({rec.path} is left as it was)",
                file=sys.stderr,
            )


def _write_table(table, path: Path) -> None:
    """The step table as CSV or Parquet (by suffix), written atomically."""
    from fuzzygk.recorders.outputs import atomic

    fmt = suffix_format(path, TABLE_FORMATS, "--table")
    df = table.to_polars()  # polars only when a file is asked for (0.4 s import)
    with atomic(path, option="--table") as tmp:
        if fmt == "parquet":
            df.write_parquet(tmp)
        else:
            df.write_csv(tmp)


def cmd_plan(args) -> int:
    from contextlib import ExitStack

    from fuzzygk.planner import PlannerParams, plan
    from fuzzygk.recorder import TeeRecorder

    if args.max_steps is not None and args.max_steps < 1:
        raise InputError(f"{args.max_steps} must be a whole number >= 1", field="--max-steps")
    scn, occupancy = _scenario_and_map(args)
    params = PlannerParams(use_guide=not args.reactive, max_steps=args.max_steps)
    fuzzy = _rule_base(args.rule_base)
    _check_outputs(scn, args, ("plot", "table", "mcap", "rrd"))
    if args.ros2_bag:
        from fuzzygk.recorders.ros2_bag import check_new_bag

        check_new_bag(args.ros2_bag)  # before planning: a bag is never overwritten
    recs = []
    try:
        with ExitStack() as stack:
            recs = _open_recorders(stack, args)
            res = plan(
                scn, params=params, recorder=TeeRecorder(*recs) if recs else None, fuzzy=fuzzy
            )
    except BaseException:
        _tell_kept(recs)
        raise
    if args.ros2_bag:
        from fuzzygk.recorders.ros2_bag import write_plan_bag

        write_plan_bag(args.ros2_bag, res, occupancy=occupancy)
    if args.table:
        _write_table(res.table, args.table)
    summ = _summary_dict(res)
    if args.json:
        summ["table"] = _table_rows(res.table)
        why = _REACTIVE if args.reactive else _NO_GUIDE
        print(dumps_strict(summ, {"guide_cost": why}))
    else:
        _print_table(res.table, args.rows)
        print(("SUCCESS: " if res.success else "FAILURE: ") + res.reason)
        print(
            f"steps {summ['steps']}, path length {summ['path_length']:.2f}, guide cost "
            f"{summ['guide_cost']:.2f}, min clearance {summ['min_clearance']:.2f}, "
            f"max |turn| {summ['max_abs_turn_deg']:.1f} deg, max |dv| "
            f"{summ['max_abs_speed_change']:.3f}"
        )
        print("stage times " + ", ".join(f"{k} {v:.2f} ms" for k, v in summ["stage_ms"].items()))
    if args.plot:
        from fuzzygk.viewer.plotting import plan_figure

        _save(plan_figure(res, zoom=args.zoom), args.plot)
    return 0 if res.success else 1


#: The exit-code table at the end of every command's --help (kept as written).
EPILOG = exitcodes.EPILOG
RAW = argparse.RawDescriptionHelpFormatter

#: Subcommands defined outside the core: name -> (module with ``add_arguments(parser)`` and
#: ``run(args)``, help). Each module is imported only when its subcommand is parsed.
SUBCOMMANDS = MappingProxyType(
    {
        "bench": ("fuzzygk.cli.bench", "compare Fuzzy-GK with A*, PRM, RRT and reactive fuzzy"),
        "tune": ("fuzzygk.cli.tune", "tune the rule base's memberships with Optuna"),
        "replay": ("fuzzygk.cli.replay", "replay an MCAP recording into Rerun"),
        "analyze": ("fuzzygk.cli.analyze", "rule-firing statistics over recordings (Polars)"),
        "report": ("fuzzygk.cli.report", "figures and an HTML page from recordings"),
        "explain": ("fuzzygk.cli.explain", "why one step did what it did (a rule viewer)"),
        "rules": ("fuzzygk.cli.rules", "check a rule base against scikit-fuzzy; show its rules"),
    }
)
#: This project's top-level packages: an ImportError inside them is a bug, not a missing
#: optional package.
OWN_PACKAGES = frozenset({"fuzzygk", "tests"})
#: How to install the packages whose import name is not their pip name, or that come with
#: an extra.
INSTALL_HINTS = MappingProxyType(
    {
        "ompl": 'python -m pip install -e ".[peers]"  (OMPL 2.x)',
        "rerun": "python -m pip install rerun-sdk",
        "PIL": "python -m pip install pillow",
        "yaml": "python -m pip install pyyaml",
        "skfuzzy": "python -m pip install scikit-fuzzy",
        "optuna": 'python -m pip install -e ".[tune]"',
        "rosbags": 'python -m pip install -e ".[ros2]"',
        "mcap_ros2": 'python -m pip install -e ".[ros2]"',
    }
)


class _Subcommand(argparse.ArgumentParser):
    """A subcommand parser; given ``module``, its arguments and its ``run`` come from that
    module, imported the first time the subcommand is parsed (so that ``fuzzygk plan``
    imports neither the viewer nor the comparison). Every subcommand's help ends with the
    exit codes (:data:`EPILOG`) unless it is given another epilog."""

    def __init__(self, *args, module: str | None = None, **kwargs):
        kwargs.setdefault("epilog", EPILOG)
        kwargs.setdefault("formatter_class", RAW)
        super().__init__(*args, **kwargs)
        self._module = module

    def parse_known_args(self, args=None, namespace=None):
        if self._module is not None:
            module = importlib.import_module(self._module)
            self._module = None
            module.add_arguments(self)
            self.set_defaults(func=module.run)
            if EPILOG not in (self.epilog or ""):  # the module set its own epilog
                self.epilog = f"{self.epilog}\n\n{EPILOG}" if self.epilog else EPILOG
                self.formatter_class = argparse.RawDescriptionHelpFormatter
        return super().parse_known_args(args, namespace)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="fuzzygk",
        description=__doc__.splitlines()[0],
        epilog=exitcodes.EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Subcommand)

    p = sub.add_parser("guide", help="search space and Dijkstra guide sequence (paper sec. 3)")
    _add_scenario_args(p)
    p.add_argument(
        "--full-graph",
        action="store_true",
        help="build the whole visibility graph (default: only the pairs the search needs; "
        "--plot implies it)",
    )
    _add_robot_args(p)
    _add_ros2_args(p)
    p.set_defaults(func=cmd_guide)

    p = sub.add_parser("plan", help="the full Fuzzy-GK plan: the paper's Table 1")
    _add_scenario_args(p)
    _add_robot_args(p)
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
    _add_ros2_args(p, output=True)
    p.set_defaults(func=cmd_plan)

    for name, (module, helptext) in SUBCOMMANDS.items():
        sub.add_parser(name, help=helptext, description=helptext, module=module)
    return ap


def _missing_package(exc: ImportError) -> str | None:
    """The optional package whose absence ``exc`` reports, or None when ``exc`` is a bug.

    A :class:`ModuleNotFoundError` whose top-level package cannot be found is a package
    that is not installed (one of ours only when the whole package is missing: an
    installation without it). Anything else is not: a module missing inside one of our
    packages, a name missing from a module, a broken installed package.
    """
    if not isinstance(exc, ModuleNotFoundError) or not exc.name:
        return None
    top = exc.name.partition(".")[0]
    if top in OWN_PACKAGES and exc.name != top:
        return None
    try:
        found = importlib.util.find_spec(top) is not None
    except (ImportError, ValueError):
        found = False
    return None if found else top


def _install_hint(package: str) -> str:
    if package in OWN_PACKAGES:
        return "python -m pip install -e .  (from the fuzzygk checkout: it ships this package)"
    return INSTALL_HINTS.get(package, f"python -m pip install {package}")


def _command(argv) -> str:
    """The subcommand named in ``argv`` (for messages), or ``fuzzygk``."""
    args = sys.argv[1:] if argv is None else argv
    return next((f"fuzzygk {a}" for a in args if a in SUBCOMMANDS), "fuzzygk")


def _interrupt_in(exc: BaseException) -> bool:
    """True when ``exc`` follows a KeyboardInterrupt: Ctrl-C inside a compiled kernel
    surfaces as ``SystemError: ... returned a result with an exception set``, and during a
    kernel's compilation as ``RuntimeError: no compiled object yet ...``, each with the
    KeyboardInterrupt as its context (or cause)."""
    seen = 0
    while exc is not None and seen < 16:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return False


def _interrupted() -> int:
    print("fuzzygk: interrupted", file=sys.stderr)
    return exitcodes.INTERRUPTED


def _is_terminal(stream) -> bool:
    return bool(getattr(stream, "isatty", lambda: False)())


#: The commands that plan, and so run the numba kernels; and about how long the first run of
#: ``fuzzygk plan`` spends compiling them (2 cores, Python 3.11 to 3.13).
_COMPILING = ("plan", "guide", "bench", "tune")
_COMPILE_SECONDS = 30


@contextmanager
def _say_if_compiling():
    """While a command that plans runs, on a terminal: when the package's kernel cache is
    empty (the first run of these kernels on this machine), a line at once saying that they
    compile and where they are cached, then each kernel as numba compiles it (one line,
    rewritten) and a last line with their count and time. With the kernels cached, nothing
    (a kernel that compiles all the same is announced when it starts); nor to a script
    reading stderr."""
    from fuzzygk import _numba

    if not _is_terminal(sys.stderr):
        yield
        return
    import time

    start, count, cold = time.perf_counter(), [0], _numba.cache_is_cold()
    where = _numba.cache_folder() or "numba's cache"

    def say():
        print(
            "fuzzygk: compiling the numba kernels for this machine (first run; about "
            f"{_COMPILE_SECONDS} s); cached in {where}",
            file=sys.stderr,
            flush=True,
        )

    def progress(name):
        if not count[0] and not cold:
            say()
        count[0] += 1
        line = f"\r\x1b[K  [{count[0]}, {time.perf_counter() - start:.0f} s] {name}"
        print(line, end="", file=sys.stderr, flush=True)

    if cold:
        say()
    try:
        with _numba.watch_compiles(progress):
            yield
    finally:
        if count[0]:
            seconds = time.perf_counter() - start
            print(f"\r\x1b[K  {count[0]} kernels compiled in {seconds:.0f} s", file=sys.stderr)


def main(argv=None) -> int:
    """Run one command; the exit code is one of :data:`fuzzygk.exitcodes.EXIT_CODES`."""
    try:
        args = build_parser().parse_args(argv)
        if getattr(args, "command", None) in _COMPILING:
            with _say_if_compiling():
                return int(args.func(args) or 0)
        return int(args.func(args) or 0)
    except OutputError as exc:
        print(f"fuzzygk: error: {exc}", file=sys.stderr)
        return exitcodes.OUTPUT
    except FuzzyGKError as exc:
        print(f"fuzzygk: error: {exc}", file=sys.stderr)
        return exitcodes.USAGE
    except ImportError as exc:
        package = _missing_package(exc)
        if package is None:
            raise  # a real bug: show the traceback
        print(
            f"{_command(argv)}: needs the Python package '{package}', which is not "
            f"installed; install it with: {_install_hint(package)}",
            file=sys.stderr,
        )
        return exitcodes.USAGE
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:  # e.g. `fuzzygk plan ... | head`
        sys.stderr.close()
        return 0
    except Exception as exc:  # Ctrl-C inside numba: a SystemError or RuntimeError after it
        if _interrupt_in(exc):
            return _interrupted()
        raise


if __name__ == "__main__":
    sys.exit(main())
