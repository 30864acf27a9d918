"""Cost per step of the follow stage (the fuzzy controller's step loop), warm.

Run: ``python -m benchmarks.bench_follow [--repeats 5] [--count 10] [--maps den312d,env1]``

The plans: ten scenarios of each MovingAI map (den312d x4, Berlin_1_256 x2, arena2 x2,
room-64-64-8 x8; :func:`fuzzygk.comparison.movingai.movingai_scenarios`, the CLI's default
4 x 4 robot) and ``maps/env1.yaml``. Each is planned once to warm numba and the caches,
then ``--repeats`` times; a plan's follow time is the least over its repeats of
``summary.stage_seconds["follow"]``, read on the process's CPU clock
(``time.process_time``: the planner's stage clock is pointed at it while this runs, so
other work on the machine counts less). Printed, per map: the median over its scenarios
of follow time / steps taken (us per step; a plan's steps taken are its rows less the
start row, and a plan with none, failed before its first step, is left out of the
median), the least and the most of them, the rows of all its plans and their follow time
in all (ms), and the load average at the start and end. ``--each`` also prints every
plan's rows, follow time and us per step.

The first plan of a process pays numba's loading of the step loop's kernels from its
cache (several ms each); the warm-up plans keep that out of the figures, and the last
lines print the follow time of the process's very first plan.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
import types
from pathlib import Path

import fuzzygk
from fuzzygk import planner
from fuzzygk.planner import plan
from fuzzygk.scenario import load_scenario

ROOT = Path(fuzzygk.__file__).resolve().parents[1]  # the maps of the fuzzygk imported
MOVINGAI = ROOT / "data" / "movingai"
#: (name, upscale) of the MovingAI maps; "env1" is maps/env1.yaml.
MAPS = (("den312d", 4), ("Berlin_1_256", 2), ("arena2", 2), ("room-64-64-8", 8), ("env1", 0))


def scenarios(name: str, scale: int, count: int) -> list:
    """The scenarios of one map of :data:`MAPS`."""
    if name == "env1":
        return [load_scenario(ROOT / "maps" / "env1.yaml")]
    from fuzzygk.comparison.movingai import movingai_scenarios

    sel = movingai_scenarios(
        MOVINGAI / f"{name}.map", MOVINGAI / f"{name}.scen", scale=scale, count=count
    )
    return list(sel.scenarios)


#: (scenario, rows, follow seconds) of the process's first plan, numba's loads and all.
FIRST: list[tuple[str, int, float]] = []


def follow_times(scns: list, repeats: int) -> list[tuple[str, int, float]]:
    """(name, rows, least follow seconds over ``repeats``) per scenario, warm."""
    out = []
    for scn in scns:
        res = plan(scn)  # warm: numba, the rule base, the map's clearance
        if not FIRST:
            FIRST.append((scn.name, res.steps, res.summary.stage_seconds["follow"]))
        best = min(plan(scn).summary.stage_seconds["follow"] for _ in range(repeats))
        out.append((scn.name, res.steps, best))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--count", type=int, default=10, help="scenarios per MovingAI map")
    ap.add_argument("--maps", default="", help="comma-separated names (default: all)")
    ap.add_argument("--each", action="store_true", help="also print every scenario")
    args = ap.parse_args(argv)
    wanted = set(filter(None, args.maps.split(",")))
    clock = planner.time
    planner.time = types.SimpleNamespace(perf_counter=time.process_time)
    load0 = os.getloadavg()[0]
    try:
        print(f"{'map':<16}{'plans':>6}{'rows':>8}{'follow ms':>11}"
              f"{'us/step med':>13}{'min':>8}{'max':>8}")  # fmt: skip
        for name, scale in MAPS:
            if wanted and name not in wanted:
                continue
            rows = follow_times(scenarios(name, scale, args.count), args.repeats)
            per = [1e6 * t / (n - 1) for _, n, t in rows if n > 1] or [math.nan]
            label = f"{name} x{scale}" if scale else name
            print(
                f"{label:<16}{len(rows):>6}{sum(n for _, n, _ in rows):>8}"
                f"{1e3 * sum(t for *_, t in rows):>11.2f}{statistics.median(per):>13.1f}"
                f"{min(per):>8.1f}{max(per):>8.1f}",
                flush=True,
            )
            if args.each:
                for scn, n, t in rows:
                    u = 1e6 * t / (n - 1) if n > 1 else math.nan
                    print(f"    {scn:<34}{n:>6} rows {1e3 * t:>9.2f} ms {u:>7.1f} us/step")
    finally:
        planner.time = clock
    if FIRST:
        name, n, t = FIRST[0]
        print(f"first plan of the process ({name}, {n} rows, cold): follow {1e3 * t:.1f} ms")
    print(f"load average {load0:.2f} -> {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
