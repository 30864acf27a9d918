"""Full Fuzzy-GK plan: warm median per shipped map, and the whole-process wall time of
``fuzzygk plan maps/env1.yaml`` once numba's cache is warm.

    python -m benchmarks.bench_plan [--repeat 15] [--docs [PAGE]]

Targets: 20 ms on env1, 100 ms on env2 and env3; 2 s for the whole process. ``--docs``
writes the medians into block ``plan`` of ``docs/performance.md`` (``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from benchmarks import _docs
from fuzzygk.planner import plan
from fuzzygk.recorder import NULL_RECORDER
from fuzzygk.scenario import load_scenario
from fuzzygk.stages import STAGES

ROOT = Path(__file__).resolve().parents[1]
#: Targets per map, ms: the search stages, the full plan.
TARGETS = {"search": "10 / 50 / 50 / -", "plan": "20 / 100 / 100 / -"}


def docs_table(medians: dict, searches: dict, wall: float) -> str:
    """The table of block ``plan``: per map, the search stages and the full plan (ms)."""
    names = list(medians)
    return _docs.table(
        ["what", *names, "target (env1 / env2 / env3 / mk)"],
        [
            [
                "search stages (clearance map reused + boundary + markers + graph + guide), ms",
                *(f"{searches[n]:.1f}" for n in names),
                TARGETS["search"],
            ],
            ["full plan, ms", *(f"{medians[n]:.1f}" for n in names), TARGETS["plan"]],
            [
                "whole process `fuzzygk plan maps/env1.yaml`, numba's cache warm, s",
                f"{wall:.2f}",
                *([""] * (len(names) - 1)),
                "2 s",
            ],
        ],
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=15)
    _docs.add_option(ap, _docs.DOCS / "performance.md", "plan")
    args = ap.parse_args()
    start, medians, searches = _docs.load(), {}, {}
    print(
        f"{'map':6} {'steps':>5} {'length':>8} {'median ms':>10} {'min ms':>8}  stages (median ms)"
    )
    for path in sorted((ROOT / "maps").glob("*.yaml")):
        scn = load_scenario(path)
        plan(scn)  # JIT / cache warm-up
        times, stages = [], {}
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            res = plan(scn, recorder=NULL_RECORDER)
            times.append(time.perf_counter() - t0)
            for k, v in res.summary.stage_seconds.items():
                stages.setdefault(k, []).append(v)
        st = ", ".join(
            f"{k} {statistics.median(v) * 1e3:.2f}" for k, v in stages.items() if k != "total"
        )
        medians[scn.name] = statistics.median(times) * 1e3
        searches[scn.name] = sum(statistics.median(stages.get(k, [0.0])) for k in STAGES) * 1e3
        print(
            f"{scn.name:6} {res.steps:5d} {res.path_length:8.1f} "
            f"{statistics.median(times) * 1e3:10.2f} {min(times) * 1e3:8.2f}  {st}"
        )
    cmd = [
        sys.executable,
        "-m",
        "fuzzygk.cli",
        "plan",
        str(ROOT / "maps" / "env1.yaml"),
        "--rows",
        "0",
    ]
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)  # warm numba's cache
    walls = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        walls.append(time.perf_counter() - t0)
    print(
        f"whole process `fuzzygk plan maps/env1.yaml`: median {statistics.median(walls):.2f} s "
        f"(min {min(walls):.2f} s) over {len(walls)} runs, numba cache warm"
    )
    if args.docs:
        body = docs_table(medians, searches, statistics.median(walls))
        body += (
            f"\n\nMedians of {args.repeat} warm plans per map on its scenario (whose map keeps its "
            f"clearance map), and of {len(walls)} runs of the whole process."
        )
        _docs.publish(args.docs, "plan", body, "benchmarks.bench_plan", start_load=start)


if __name__ == "__main__":
    main()
