"""The robustness benchmark for real robots on real ROS maps.

    python -m benchmarks.bench_ros_robots [--count N] [--tb3-count N] [--seed S]
        [--maps a,b] [--families a,b] [--rule-base FILE] [--out runs.parquet]
        [--markdown R.md] [--failures DIR] [--failure-list FILE] [--no-progress]
        [--docs [PAGE]]

(``python -m benchmarks.bench_robustness --ros ...`` runs the same.) Fuzzy-GK on the four
map_server maps of ``data/ros-maps`` (turtlebot3_world, nav2_tb3_sandbox and nav2_depot at
5 cm, aws_small_warehouse_002 at 2 cm), each robot family of
``fuzzygk.comparison.robustness.DEFAULT_FAMILIES`` (the TurtleBot3 waffle and burger presets
of ``fuzzygk.units``, a slow long robot, a fast one, a small car-like one that cannot turn
on the spot; ``--families`` may name the F1TENTH preset ``f1tenth`` too) in cells of the map's
resolution with a control step of 0.1 s: from 0.2 to 6 cells a step, 5 to 60 deg a step.
``N`` footprint-feasible cases per map and family (``--tb3-count`` for the two TurtleBot3
families), start and goal drawn from the free space with a seeded generator, the robot at
rest facing a random heading at least 45 deg off its route
(``fuzzygk.comparison.robustness.ros_cases``). Prints the table per map and family (success,
failures by kind, the length ratio, detours, loops, turn chatter, the longest stop, time
per plan), the targets of the MovingAI benchmark over every run, and every failure with its
map, family, start, goal, heading and explanation (``--failure-list`` writes those lines to
a file); writes the runs as Parquet, the report as markdown and a figure of each failure.
``--docs`` writes the table and the targets into block ``robustness-ros`` of
``docs/robustness.md`` (``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from benchmarks import _docs

REPO = Path(__file__).resolve().parents[1]
ROS_MAPS = REPO / "data" / "ros-maps"
#: The four maps, by name (their folder).
MAPS = ("turtlebot3_world", "nav2_tb3_sandbox", "nav2_depot", "aws_small_warehouse_002")
TURTLEBOTS = ("turtlebot3-waffle", "turtlebot3-burger")


def map_file(name: str) -> Path:
    """The map_server YAML of map ``name`` (its folder in ``data/ros-maps``)."""
    found = sorted((ROS_MAPS / name).glob("*.yaml"))
    if len(found) != 1:
        raise SystemExit(f"{ROS_MAPS / name}: expected one map_server .yaml, found {len(found)}")
    return found[0]


def _names(spec: str | None, default, what: str, allowed=None) -> list[str]:
    allowed = default if allowed is None else allowed
    names = list(default) if not spec else [m.strip() for m in spec.split(",") if m.strip()]
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise SystemExit(f"--{what}: {', '.join(bad) or '-'}: choose from {', '.join(allowed)}")
    return names


def parser() -> argparse.ArgumentParser:
    from fuzzygk.comparison.robustness import DEFAULT_FAMILIES, ROBOT_FAMILIES

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10, help="cases per map and family (10)")
    ap.add_argument(
        "--tb3-count",
        type=int,
        default=12,
        help="cases per map for the TurtleBot3 families (12)",
    )
    ap.add_argument("--seed", type=int, default=0, help="starts, goals, headings (0)")
    ap.add_argument("--maps", help=f"comma-separated, of {', '.join(MAPS)} (default: all)")
    ap.add_argument(
        "--families",
        help=f"comma-separated, of {', '.join(ROBOT_FAMILIES)} (default: "
        f"{', '.join(DEFAULT_FAMILIES)})",
    )
    ap.add_argument("--rule-base", type=Path, metavar="FILE")
    ap.add_argument("--out", type=Path, metavar="RUNS.parquet")
    ap.add_argument("--markdown", type=Path, metavar="REPORT.md")
    ap.add_argument("--failures", type=Path, metavar="DIR", help="a figure of each failure")
    ap.add_argument("--failure-list", type=Path, metavar="FILE", help="the failures, one line each")
    ap.add_argument("--no-progress", action="store_true")
    _docs.add_option(ap, _docs.DOCS / "robustness.md", "robustness-ros")
    return ap


def collect(args) -> tuple[list, list[str]]:
    """(cases, notes) of every map and family asked for."""
    from fuzzygk.comparison.robustness import (
        DEFAULT_FAMILIES,
        ROBOT_FAMILIES,
        family_robot,
        ros_cases,
    )
    from fuzzygk.maps import load_map

    maps = _names(args.maps, MAPS, "maps")
    families = _names(args.families, DEFAULT_FAMILIES, "families", tuple(ROBOT_FAMILIES))
    cases, notes = [], []
    for name in maps:
        path = map_file(name)
        gmap = load_map(path)
        for fam in families:
            n = args.tb3_count if fam in TURTLEBOTS else args.count
            sel = ros_cases(path, family=fam, count=n, seed=args.seed, gmap=gmap, name=name)
            r = family_robot(fam, gmap.resolution)
            cases.extend(sel.cases)
            notes.append(
                f"{name} ({gmap.resolution:g} m) {fam} ({r.length:.1f} x {r.width:.1f} cells, "
                f"{r.max_speed:.2f} cells/step, {r.max_acceleration:.2f} per step, "
                f"{r.cruise_floor:.2f} floor, {math.degrees(r.max_rotation):.1f} deg/step, "
                f"goal radius {r.goal_region_radius:.1f}"
                f"{'' if r.turn_in_place else ', no turn on the spot'}): {len(sel.cases)} "
                f"cases from {sel.tried} draws ({sel.unfit} did not hold the robot, "
                f"{sel.unreachable} too close or no footprint-aware path)"
            )
    return cases, notes


def run(args, command: str):
    """Plan every case; print the report; write the outputs. Returns the rows."""
    import polars as pl

    from fuzzygk.cli.robust import _bar, rule_base
    from fuzzygk.comparison import robust_report as rr
    from fuzzygk.comparison.robustness import run_cases, write_parquet_atomically
    from fuzzygk.fuzzy import FuzzySystem
    from fuzzygk.recorders.outputs import write_text

    fis = rule_base(args.rule_base) or FuzzySystem.from_toml()
    t0 = time.perf_counter()
    cases, notes = collect(args)
    notes.append(f"{len(cases)} scenarios chosen in {time.perf_counter() - t0:.1f} s")
    for n in notes:
        print(n)
    if not cases:
        raise SystemExit("no case: no draw fits the robots asked for")
    progress, close = _bar(len(cases), not args.no_progress)
    t0 = time.perf_counter()
    try:
        rows = run_cases(cases, fuzzy=fis, plot_dir=args.failures, progress=progress)
    finally:
        close()
    notes.append(f"{rows.height} plans in {time.perf_counter() - t0:.1f} s")
    print(notes[-1])
    print(rr.format_family_summary(rr.family_summary(rows)))
    print("targets (every run together):")
    print(rr.format_targets(rr.targets(rows)))
    fails = rr.failure_cases(rows)
    print(f"failures ({len(fails)}):" + ("" if fails else " none"))
    for line in fails:
        print("  " + line)
    if args.out:
        write_parquet_atomically(rows, args.out)
        print(f"wrote {rows.height} runs to {args.out}")
    if args.markdown:
        write_text(args.markdown, rr.ros_markdown(rows, notes, command), option="--markdown")
        print(f"wrote {args.markdown}")
    if args.failure_list:
        write_text(args.failure_list, "".join(f + "\n" for f in fails), option="--failure-list")
        print(f"wrote {args.failure_list}")
    return pl.DataFrame(rows)


def docs_body(rows) -> str:
    """The table per map and family and the targets, for the docs page."""
    from fuzzygk.comparison import robust_report as rr

    found = rr.targets(rows)
    lines = [f"- {'met' if t.met else '**not met**'}: {t.name}: {t.value}" for t in found]
    return (
        rr.family_markdown_table(rr.family_summary(rows))
        + "\n\nTargets (every run together):\n\n"
        + "\n".join(lines)
    )


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    command = _docs.command("benchmarks.bench_ros_robots", argv)
    start = _docs.load()
    rows = run(args, command)
    if args.docs:
        _docs.publish(
            args.docs,
            "robustness-ros",
            docs_body(rows),
            "benchmarks.bench_ros_robots",
            start_load=start,
            argv=argv,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
