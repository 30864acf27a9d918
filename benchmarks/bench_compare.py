"""Wall times of the whole ``fuzzygk bench`` comparison (fuzzygk.comparison.harness.compare).

    python -m benchmarks.bench_compare [--repeats 3] [--seeds 5] [--planners ...]
        [--movingai den312d --scale 4 --count 10]

Times ``compare()`` end to end (footprint optimum, every planner and seed, the path
measures) over ``repeats`` warm runs and prints the median, then the median time of one
run of each planner. Default: the shipped scenarios maps/*.yaml and the registry's
default planners.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import polars as pl

from fuzzygk.comparison.harness import compare
from fuzzygk.comparison.movingai import movingai_scenarios
from fuzzygk.comparison.registry import check_planners, default_names, get, runs_of
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]

MOVINGAI = REPO / "data" / "movingai"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--planners", default=",".join(default_names()))
    ap.add_argument("--movingai", help="a map name in data/movingai instead of maps/")
    ap.add_argument("--scale", type=int, default=2)
    ap.add_argument("--count", type=int, default=10)
    args = ap.parse_args(argv)
    planners = [p for p in check_planners(args.planners.split(",")) if get(p).available()]
    if args.movingai:
        robot = Robot(length=4, width=4, max_speed=4, max_acceleration=2)
        m = MOVINGAI / f"{args.movingai}.map"
        sel = movingai_scenarios(
            m, m.with_suffix(".scen"), scale=args.scale, robot=robot, count=args.count
        )
        scenarios, what = sel.scenarios, f"{args.movingai} x{args.scale}"
    else:
        scenarios = [load_scenario(f) for f in sorted((REPO / "maps").glob("*.yaml"))]
        what = "maps/*.yaml"
    runs = len(scenarios) * len(runs_of(planners, args.seeds))
    compare(scenarios[:1], planners, 1)  # warm-up: numba kernels, rule base
    times, rows = [], None
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        rows = compare(scenarios, planners, args.seeds, warm_up=False)
        times.append(time.perf_counter() - t0)
    print(
        f"compare() on {what}: {len(scenarios)} scenarios, {runs} runs "
        f"({','.join(planners)}, {args.seeds} seeds): median {statistics.median(times):.2f} s "
        f"over {args.repeats} warm runs (min {min(times):.2f}, max {max(times):.2f})"
    )
    per = (
        rows.group_by("planner", maintain_order=True)
        .agg(
            pl.len().alias("runs"),
            pl.col("seconds").median().alias("median_s"),
            pl.col("seconds").sum().alias("total_s"),
        )
        .sort("total_s", descending=True)
    )
    with pl.Config(tbl_hide_dataframe_shape=True, tbl_hide_column_data_types=True):
        print(per)
    return 0


if __name__ == "__main__":
    sys.exit(main())
