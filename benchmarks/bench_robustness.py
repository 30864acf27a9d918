"""The robustness benchmark: Fuzzy-GK on every MovingAI map from any start.

    python -m benchmarks.bench_robustness [--count N] [--seed S] [--rule-base FILE]
        [--out runs.parquet] [--markdown T.md] [--failures DIR] [--maps a,b] [--no-shipped]
        [--docs [PAGE]]

Runs ``fuzzygk bench --robustness`` on the nine maps of ``data/movingai`` (each upscaled by
``--scale auto``: narrow passages twice the robot's width, ``fuzzygk.comparison.scaling``), ``N``
footprint-feasible entries of each map's ``.scen`` in a seeded random order, the
benchmark's robot (4 x 4, max speed 4, max acceleration 1.5, 60 deg) starting at speed 0
with a random heading (seeded per map and entry), plus the shipped scenarios ``maps/*.yaml`` as
they are. Prints the table per map and in total, the targets (met or not), the
score ``fuzzygk tune`` minimises, and every failure with its explanation; writes the runs
as Parquet, the report as markdown and a figure of each failure. ``--docs`` writes the
report's table into block ``robustness`` of ``docs/robustness.md`` (``benchmarks._docs``).

The default ``N = 25`` takes about four minutes on the 2-core development machine (the
scenario choice and the optimum about a minute of it, mostly orz900d's); ``--count 5``
about a minute.

``--ros`` runs the benchmark of real robots on the ROS maps instead
(``benchmarks.bench_ros_robots``, whose options follow ``--ros``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
import tempfile
from pathlib import Path

from benchmarks import _docs
from fuzzygk.cli import main as fuzzygk_main
from fuzzygk.comparison.robustness import ISSUE_ROBOT

REPO = Path(__file__).resolve().parents[1]

MOVINGAI = REPO / "data" / "movingai"
#: The nine maps, in the order of data/movingai/README.md.
MAPS = (
    "Berlin_1_256",
    "arena2",
    "den312d",
    "room-64-64-8",
    "maze-128-128-2",
    "room-32-32-4",
    "warehouse-10-20-10-2-1",
    "random-32-32-10",
    "orz900d",
)


def map_names(spec: str | None, default=MAPS) -> list[str]:
    """The map names of a ``--maps a,b`` (``default`` without one)."""
    return list(default) if not spec else [m.strip() for m in spec.split(",") if m.strip()]


def bench_argv(args) -> list[str]:
    """The ``fuzzygk bench`` arguments of this benchmark."""
    names = map_names(args.maps)
    argv = ["bench", "--robustness", "--scale", "auto", "--count", str(args.count)]
    argv += ["--start-heading", "random", "--start-speed", "0"]
    argv += ["--heading-seed", str(args.seed)]
    for name in names:
        argv += ["--movingai", str(MOVINGAI / f"{name}.map")]
    argv += [
        "--robot-length",
        str(ISSUE_ROBOT["length"]),
        "--robot-width",
        str(ISSUE_ROBOT["width"]),
        "--max-speed",
        str(ISSUE_ROBOT["max_speed"]),
        "--max-acceleration",
        str(ISSUE_ROBOT["max_acceleration"]),
        "--max-rotation",
        str(ISSUE_ROBOT["max_rotation_deg"]),
    ]
    if not args.no_shipped:
        argv += [str(p) for p in sorted((REPO / "maps").glob("*.yaml"))]
    for flag in ("rule_base", "out", "markdown", "failures"):
        value = getattr(args, flag)
        if value is not None:
            argv += ["--" + flag.replace("_", "-"), str(value)]
    if args.no_progress:
        argv.append("--no-progress")
    return argv


def parser() -> argparse.ArgumentParser:
    """The script's command line (its defaults: the full benchmark)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=40, help="scenarios per map (default 40)")
    ap.add_argument("--seed", type=int, default=0, help="entry order and headings (default 0)")
    ap.add_argument("--maps", help="comma-separated names from data/movingai (default: all nine)")
    ap.add_argument("--no-shipped", action="store_true", help="leave maps/*.yaml out")
    ap.add_argument(
        "--ros",
        action="store_true",
        help="the real robots on the ROS maps instead (python -m benchmarks.bench_ros_robots "
        "--help: the options after it)",
    )
    ap.add_argument("--rule-base", type=Path, metavar="FILE")
    ap.add_argument("--out", type=Path, metavar="RUNS.parquet")
    ap.add_argument("--markdown", type=Path, metavar="REPORT.md")
    ap.add_argument("--failures", type=Path, metavar="DIR", help="a figure of each failure")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--print-command", action="store_true", help="print the fuzzygk command and exit"
    )
    _docs.add_option(ap, _docs.DOCS / "robustness.md", "robustness")
    return ap


def report_table(report: str) -> str:
    """The table per map of a report written by ``--markdown``: its lines from the header
    ``| map |`` to the first line that is not a table row."""
    lines = report.splitlines()
    first = next((i for i, line in enumerate(lines) if line.startswith("| map |")), None)
    if first is None:
        raise SystemExit("the robustness report holds no table per map (a line '| map | ...')")
    rows = []
    for line in lines[first:]:
        if not line.startswith("|"):
            break
        rows.append(line)
    return "\n".join(rows)


def main(argv=None) -> int:
    given = sys.argv[1:] if argv is None else list(argv)
    if "--ros" in given:  # the real robots on the ROS maps: that script's options
        from benchmarks import bench_ros_robots

        return bench_ros_robots.main([a for a in given if a != "--ros"])
    args = parser().parse_args(argv)
    if args.print_command:
        print(shlex.join(["fuzzygk", *bench_argv(args)]))
        return 0
    command = _docs.command("benchmarks.bench_robustness", argv)
    if not args.docs:
        return fuzzygk_main(bench_argv(args) + ["--command-line", command])
    start = _docs.load()
    with tempfile.TemporaryDirectory() as tmp:
        if args.markdown is None:  # the table comes from the report
            args.markdown = Path(tmp) / "report.md"
        code = fuzzygk_main(bench_argv(args) + ["--command-line", command])
        if code == 0:
            body = report_table(args.markdown.read_text(encoding="utf-8"))
            _docs.publish(
                args.docs,
                "robustness",
                body,
                "benchmarks.bench_robustness",
                start_load=start,
                argv=argv,
            )
    return code


if __name__ == "__main__":
    sys.exit(main())
