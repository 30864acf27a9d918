"""``fuzzygk bench``'s options for the start state, the rule base and the robustness
benchmark (``--robustness``), and the command-line glue of the latter.

:func:`add_arguments` is called by :func:`fuzzygk.cli.bench.add_arguments`; ``bench
--robustness`` runs :func:`run` instead of Table 2. Without ``--robustness``,
``--start-heading``, ``--start-speed`` and ``--heading-seed`` change the MovingAI scenarios
of Table 2 (:func:`start_state`) and ``--rule-base`` the fuzzy planners' rule base.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import replace
from pathlib import Path

from fuzzygk.comparison.robustness import HEADINGS, check_heading
from fuzzygk.errors import InputError


def heading_arg(text: str):
    """argparse type of ``--start-heading``."""
    try:
        return check_heading(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(exc.problem) from None


#: The largest --scale: each cell becomes K x K cells (the map cap bounds the rest).
MAX_SCALE = 64


def scale_arg(text: str):
    """argparse type of ``--scale``: a positive integer or ``auto``."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        k = int(text)
    except ValueError:
        k = 0
    if not 1 <= k <= MAX_SCALE:
        raise argparse.ArgumentTypeError(
            f"{text!r} must be a positive integer or auto (integers up to {MAX_SCALE})"
        )
    return k


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The start-state, rule-base and robustness options of ``bench``."""
    p.add_argument(
        "--rule-base",
        type=Path,
        metavar="FILE",
        help="rule base TOML of the fuzzy planners (default: the packaged one)",
    )
    s = p.add_argument_group("start state of the MovingAI scenarios (the YAML ones keep theirs)")
    s.add_argument(
        "--start-heading",
        type=heading_arg,
        metavar="|".join(HEADINGS) + "|DEG",
        help="random (seeded per map and entry), along the route (the optimum's first "
        "segment), at the goal, or degrees (default: route; random with --robustness)",
    )
    s.add_argument(
        "--start-speed",
        type=float,
        metavar="V",
        help="default: the robot's cruise floor; 0 with --robustness",
    )
    s.add_argument("--heading-seed", type=int, default=0, metavar="N", help="(default 0)")
    r = p.add_argument_group("robustness benchmark")
    r.add_argument(
        "--robustness",
        action="store_true",
        help="Fuzzy-GK from any start: success, failure reasons, ratio, detours, loops, "
        "chatter, limits, targets; MovingAI entries sampled at random (seeded) among the "
        "footprint-feasible ones",
    )
    r.add_argument(
        "--split",
        choices=("train", "validation"),
        help="only the MovingAI entries of this split (that of fuzzygk tune)",
    )
    r.add_argument(
        "--failures", type=Path, metavar="DIR", help="write a figure of each failed plan here"
    )
    r.add_argument("--command-line", help=argparse.SUPPRESS)  # the markdown's command


def rule_base(path: Path | None):
    """The FuzzySystem of ``--rule-base`` (None without it), checked against the planner's
    inputs; InputError naming the file otherwise."""
    if path is None:
        return None
    from fuzzygk.controller import bind_inputs
    from fuzzygk.fuzzy import FuzzySystem

    fis = FuzzySystem.from_toml(path)
    bind_inputs(fis)
    return fis


def start_state(scenarios, args, map_name: str) -> list:
    """Table 2's MovingAI scenarios with ``--start-heading`` / ``--start-speed`` applied
    (unchanged without them). Their names end in the entry's index."""
    from fuzzygk.comparison.optimum import footprint_optimum
    from fuzzygk.comparison.robustness import start_heading

    if args.start_heading is None and args.start_speed is None:
        return list(scenarios)
    out = []
    for scn in scenarios:
        if args.start_speed is not None:
            scn = replace(scn, start_speed=float(args.start_speed))
        if args.start_heading not in (None, "route"):  # route: movingai_scenarios' own
            entry = int(scn.name.rsplit("-", 1)[1])
            opt = footprint_optimum(scn)
            h = start_heading(args.start_heading, scn, opt, args.heading_seed, map_name, entry)
            scn = replace(scn, start_heading=h)
        out.append(scn)
    return out


def _planners(text: str, default: str) -> list[str]:
    """The planners of a robustness run: fuzzygk unless ``--planners`` names others."""
    from fuzzygk.comparison.robustness import PLANNERS

    if text == default:
        return ["fuzzygk"]
    names = [n.strip().lower() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in PLANNERS]
    if bad or not names:
        raise InputError(
            f"--robustness runs {' and '.join(PLANNERS)} only, not {', '.join(bad) or '-'}",
            field="--planners",
        )
    return list(dict.fromkeys(names))


def collect_cases(args, robot, shipped_paths) -> tuple[list, list[str]]:
    """(cases, notes): the shipped scenarios as they are, then the MovingAI cases."""
    from fuzzygk.comparison.robustness import movingai_cases, shipped_cases

    if args.count < 1:
        raise InputError(f"--count {args.count} must be >= 1", field="--count")
    cases, notes = shipped_cases(shipped_paths), []
    if args.scen and len(args.scen) != len(args.movingai):
        raise InputError(
            f"{len(args.movingai)} --movingai maps but {len(args.scen)} --scen files",
            field="--scen",
        )
    heading = "random" if args.start_heading is None else args.start_heading
    speed = 0.0 if args.start_speed is None else args.start_speed
    for i, mp in enumerate(args.movingai):
        sel = movingai_cases(
            mp,
            robot=robot,
            count=args.count,
            scale=args.scale,
            heading=heading,
            start_speed=speed,
            seed=args.heading_seed,
            split=args.split,
            scen_path=args.scen[i] if args.scen else None,
        )
        cases.extend(sel.cases)
        notes.append(sel.note(Path(mp).stem, robot))
    return cases, notes


def _bar(total: int, enabled: bool):
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, file=sys.stderr, unit="plan", desc="robustness")

    def progress(name):
        bar.set_postfix_str(name, refresh=False)
        bar.update(1)

    return progress, bar.close


def run(args, robot, shipped_paths, default_planners: str) -> int:
    """``bench --robustness``: run, print the summary, the targets, the score and the
    failures; write ``--out`` (Parquet, atomically) and ``--markdown``."""
    import time

    import polars as pl

    from fuzzygk.comparison import robust_report as rr
    from fuzzygk.comparison.robustness import run_cases, write_parquet_atomically
    from fuzzygk.fuzzy import FuzzySystem

    planners = _planners(args.planners, default_planners)
    fis = rule_base(args.rule_base) or FuzzySystem.from_toml()
    t0 = time.perf_counter()
    cases, notes = collect_cases(args, robot, shipped_paths)
    notes.append(f"scenarios chosen in {time.perf_counter() - t0:.1f} s")
    for n in notes:
        print(n)
    if not cases:
        raise InputError(
            "no case to plan: no scenario given and no MovingAI entry tried fits the robot "
            "with a footprint-aware path (see above); nothing was scored",
            field="scenarios",
        )
    progress, close = _bar(len(cases) * len(planners), not args.no_progress)
    t0 = time.perf_counter()
    try:
        parts = [
            run_cases(cases, fuzzy=fis, planner=p, plot_dir=args.failures, progress=progress)
            for p in planners
        ]
    finally:
        close()
    rows = pl.concat(parts)
    notes.append(
        f"{rows.height} plans in {time.perf_counter() - t0:.1f} s; rule base {_shown(fis.source)}"
    )
    _print_report(rows, planners, notes[-1])
    if args.out:
        write_parquet_atomically(rows, args.out)
        print(f"wrote {rows.height} runs to {args.out}")
    if args.markdown:
        from fuzzygk.recorders.outputs import write_text

        command = args.command_line or command_line()
        write_text(args.markdown, rr.markdown(rows, notes, command), option="--markdown")
        print(f"wrote {args.markdown}")
    return 0


def command_line() -> str | None:
    """This process's command line when it is ``fuzzygk ...`` (else None: a caller of
    :func:`fuzzygk.cli.main` passes ``--command-line``)."""
    if Path(sys.argv[0]).name not in ("fuzzygk", "cli.py"):
        return None
    return shlex.join(["fuzzygk", *sys.argv[1:]])


def _shown(path: str) -> str:
    """``path`` relative to the working directory when it lies inside it."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd()))
    except ValueError:
        return path


def _print_report(rows, planners, note: str) -> None:
    import polars as pl

    from fuzzygk.comparison import robust_report as rr

    print(note)
    for p in planners:
        mine = rows.filter(pl.col("planner") == p)
        print(f"\n{p}:")
        print(rr.format_summary(rr.summarize(mine)))
        print("targets (every run together):")
        print(rr.format_targets(rr.targets(mine)))
        print(f"score {rr.score(mine):.3f} (lower is better)")
        fails = rr.failure_lines(mine)
        print(f"failures ({len(fails)}):" + ("" if fails else " none"))
        for line in fails:
            print("  " + line)


__all__ = ["add_arguments", "heading_arg", "rule_base", "run", "scale_arg", "start_state"]
