"""Recorder overhead per plan, and MCAP read-back speed into Polars.

Run: ``python -m benchmarks.bench_recorders [--repeat 5]``

1. The real plan of maps/env2.yaml with its steps repeated to 100, 300 and 1000 steps
   (:func:`tests.plans.stretched`), recorded by McapRecorder, RerunRecorder and both through
   TeeRecorder: median wall time of ``repeat`` warm runs (records are built beforehand, so
   this is the recorders' cost only). Target: both together < 100 ms per plan.
2. An MCAP file of 100,000 such steps (>= 100,000 small messages) read back with
   read_topics: messages per second (median). Target: >= 100,000 msg/s.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from fuzzygk.recorder import TeeRecorder
from fuzzygk.recorders._json import BACKEND
from fuzzygk.recorders.mcap_reader import read_topic, read_topics
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import RerunRecorder
from tests.plans import records_of, stretched

ENV2 = Path(__file__).resolve().parents[1] / "maps" / "env2.yaml"


def _run(kind: str, records, d: Path, i: int) -> float:
    t0 = time.perf_counter()
    if kind == "mcap":
        with McapRecorder(d / f"{i}.mcap", timings=False) as rec:
            for r in records:
                rec.record(r)
    elif kind == "rerun":
        with RerunRecorder(d / f"{i}.rrd") as rec:
            for r in records:
                rec.record(r)
    else:
        with McapRecorder(d / f"{i}.mcap", timings=False) as m, RerunRecorder(d / f"{i}.rrd") as r:
            tee = TeeRecorder(m, r)
            for rec in records:
                tee.record(rec)
    return time.perf_counter() - t0


def bench_overhead(repeat: int, plan: list) -> None:
    print(f"recorder overhead per plan (median of {repeat} warm runs; JSON via {BACKEND})")
    print(f"{'steps':>6} {'mcap ms':>9} {'rerun ms':>9} {'both ms':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for n in (100, 300, 1000):
            records = list(stretched(plan, n))
            row = []
            for kind in ("mcap", "rerun", "both"):
                _run(kind, records, d, 0)  # warm-up
                row.append(statistics.median(_run(kind, records, d, i) for i in range(repeat)))
            print(f"{n:>6} " + " ".join(f"{1000 * t:>9.1f}" for t in row))


def bench_read(repeat: int, plan: list) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.mcap"
        with McapRecorder(path, timings=False, chunk_size=1024 * 1024) as rec:
            for r in stretched(plan, 100_000):
                rec.record(r)
        times, n_all, n_steps = [], 0, 0
        for _ in range(repeat):
            t0 = time.perf_counter()
            topics = read_topics(path)
            times.append(time.perf_counter() - t0)
            n_all = sum(df.height for df in topics.values())
        t_steps = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            n_steps = read_topic(path, "/planner/steps").height
            t_steps.append(time.perf_counter() - t0)
        size = path.stat().st_size / 1e6
        print(f"\nMCAP read-back into Polars ({size:.1f} MB file)")
        t = statistics.median(times)
        print(f"  read_topics: {n_all} messages in {t:.2f} s -> {n_all / t:,.0f} msg/s")
        t = statistics.median(t_steps)
        print(
            f"  read_topic('/planner/steps'): {n_steps} rows in {t:.2f} s "
            f"-> {n_steps / t:,.0f} msg/s"
        )


def bench_read_small(repeat: int) -> None:
    from fuzzygk.records import Event, StageTiming

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "small.mcap"
        with McapRecorder(path, timings=True, chunk_size=1024 * 1024) as rec:
            for k in range(60_000):  # two small messages per step: an event, a timing
                rec.record(Event(step=k, level="info", message=f"guide switch {k}"))
                rec.record(StageTiming(stage="control", seconds=1e-4 * k))
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            n = sum(df.height for df in read_topics(path).values())
            times.append(time.perf_counter() - t0)
        t = statistics.median(times)
        print(
            f"  small messages (foxglove.Log + planner.Timing): {n} in {t:.2f} s "
            f"-> {n / t:,.0f} msg/s"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    plan = records_of(ENV2)
    bench_overhead(args.repeat, plan)
    bench_read(max(1, args.repeat // 2), plan)
    bench_read_small(args.repeat)


if __name__ == "__main__":
    main()
