"""Planning time of a TurtleBot3 on the real ROS maps, next to env1.

    python -m benchmarks.bench_ros_speed [--cases N] [--repeat R] [--seed S]
        [--family F] [--maps a,b] [--docs [PAGE]]

In one process, warm (every case planned once, untimed, before the timed runs): on each map
of ``data/ros-maps`` ``N`` cases of robot family ``F`` (default ``turtlebot3-waffle``: 6 x 6
cells, 0.52 cells a step, 10.4 deg a step at 5 cm; drawn as the robustness benchmark's,
``fuzzygk.comparison.robustness.ros_cases``), each planned ``R`` times with
``fuzzygk.planner.plan``; and the shipped scenario ``maps/env1.yaml`` (500 x 500, its own
10 x 10 robot) as it is. Prints per map the median wall time of a plan over all its runs,
its p95, the median steps, and the median of each stage of ``res.summary.stage_seconds``;
then the target: at most 30 ms median on the two 384 x 384 maps (turtlebot3_world,
nav2_tb3_sandbox). ``--docs`` writes the table into block ``ros-speed`` of
``docs/robustness.md`` (``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks import _docs
from benchmarks.bench_ros_robots import MAPS, map_file

REPO = Path(__file__).resolve().parents[1]
ENV1 = REPO / "maps" / "env1.yaml"
#: The maps of the time target, and the target (ms, median plan).
TARGET_MAPS = ("turtlebot3_world", "nav2_tb3_sandbox")
TARGET_MS = 30.0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=5, help="cases per ROS map (5)")
    ap.add_argument("--repeat", type=int, default=5, help="timed plans of each case (5)")
    ap.add_argument("--seed", type=int, default=0, help="the cases' draws (0)")
    ap.add_argument("--family", default="turtlebot3-waffle", help="robot family")
    ap.add_argument("--maps", help=f"comma-separated, of {', '.join(MAPS)}, env1 (default all)")
    _docs.add_option(ap, _docs.DOCS / "robustness.md", "ros-speed")
    return ap


def scenarios(args) -> list[tuple[str, object, list]]:
    """(map name, GridMap, scenarios) of every map asked for, env1 last."""
    from fuzzygk.comparison.robustness import ros_cases
    from fuzzygk.maps import load_map
    from fuzzygk.scenario import load_scenario

    names = list(MAPS) + ["env1"] if not args.maps else args.maps.split(",")
    out = []
    for name in names:
        name = name.strip()
        if name == "env1":
            scn = load_scenario(ENV1)
            out.append(("env1", scn.map, [scn]))
            continue
        if name not in MAPS:
            raise SystemExit(f"--maps: {name}: choose from {', '.join(MAPS)}, env1")
        path = map_file(name)
        gmap = load_map(path)
        sel = ros_cases(
            path, family=args.family, count=args.cases, seed=args.seed, gmap=gmap, name=name
        )
        out.append((name, gmap, [c.scenario for c in sel.cases]))
    return out


def measure(scns, repeat: int, fis) -> dict:
    """Plan each scenario once untimed, then ``repeat`` times; the medians."""
    from fuzzygk.planner import plan

    for scn in scns:
        plan(scn, fuzzy=fis)
    walls, steps, stages, ok = [], [], {}, 0
    for scn in scns:
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = plan(scn, fuzzy=fis)
            walls.append(time.perf_counter() - t0)
            steps.append(len(res.table))
            ok += bool(res.success)
            for k, v in res.summary.stage_seconds.items():
                stages.setdefault(k, []).append(v)
    return {
        "runs": len(walls),
        "success": ok,
        "ms_median": 1e3 * float(np.median(walls)),
        "ms_p95": 1e3 * float(np.quantile(walls, 0.95)),
        "steps": float(np.median(steps)),
        "stages": {k: 1e3 * float(np.median(v)) for k, v in stages.items()},
    }


def main(argv=None) -> int:
    from fuzzygk.fuzzy import FuzzySystem

    args = parser().parse_args(argv)
    start = _docs.load()
    fis = FuzzySystem.from_toml()
    found = []
    for name, gmap, scns in scenarios(args):
        if scns:
            found.append((name, gmap, measure(scns, args.repeat, fis)))
    stage_names = []
    for *_, m in found:
        stage_names += [k for k in m["stages"] if k not in stage_names and k != "total"]
    header = ["map", "cells", "m/cell", "plans (ok)", "steps median", "ms median", "ms p95"]
    header += [f"{k} ms" for k in stage_names]
    rows = []
    for name, gmap, m in found:
        h, w = gmap.grid.shape
        row = [name, f"{w} x {h}", f"{gmap.resolution:g}", f"{m['runs']} ({m['success']})"]
        row += [f"{m['steps']:.0f}", f"{m['ms_median']:.1f}", f"{m['ms_p95']:.1f}"]
        row += [f"{m['stages'].get(k, float('nan')):.1f}" for k in stage_names]
        rows.append(row)
    table = _docs.table(header, rows)
    print(table)
    target = [(n, m["ms_median"]) for n, _, m in found if n in TARGET_MAPS]
    lines = []
    for n, ms in target:
        met = "met" if ms <= TARGET_MS else "NOT met"
        lines.append(f"target {TARGET_MS:g} ms median on {n}: {ms:.1f} ms, {met}")
    print("\n".join(lines))
    if args.docs:
        body = table + "\n\n" + "\n".join(f"- {x}" for x in lines)
        _docs.publish(
            args.docs, "ros-speed", body, "benchmarks.bench_ros_speed", start_load=start, argv=argv
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
