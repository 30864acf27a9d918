"""Median wall times of the viewer: replay into Rerun, and the lazy analysis of many runs.

    python -m benchmarks.bench_viewer [--repeats 5] [--steps 1000] [--runs 100]

* replay: a ``--steps``-step recording (the real plan of maps/env2.yaml with its steps
  repeated, :func:`tests.plans.stretched`, fed through McapRecorder) replayed to an .rrd
  with :func:`fuzzygk.viewer.replay.replay` (read the MCAP, rebuild the records, RerunRecorder).
  Target: < 1 s for 1000 steps.
* analysis: ``--runs`` recordings (real plans of every ``maps/*.yaml`` scenario, copied
  round-robin under distinct names) exported to Parquet once with
  :func:`fuzzygk.viewer.analysis.export_parquet`, then every table of
  :func:`fuzzygk.viewer.analysis.analyze` over ``pl.scan_parquet(glob)``. Target: < 5 s.

Each figure is the median of ``--repeats`` warm runs (one untimed run first).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
import warnings
from pathlib import Path

import polars as pl

from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.viewer import analysis
from fuzzygk.viewer.replay import replay

REPO = Path(__file__).resolve().parents[1]


def median_time(fn, repeats: int) -> float:
    fn()  # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_replay(d: Path, n_steps: int, repeats: int) -> None:
    from tests.plans import records_of, stretched

    mcap = d / f"env2-{n_steps}.mcap"
    with McapRecorder(mcap, timings=False) as rec:
        for r in stretched(records_of(REPO / "maps" / "env2.yaml"), n_steps):
            rec.record(r)
    out = d / "replay.rrd"
    t = median_time(lambda: replay(mcap, out), repeats)
    size = mcap.stat().st_size / 1e6
    print(f"replay  {n_steps} steps ({size:.1f} MB MCAP -> {out.stat().st_size / 1e6:.1f} MB rrd)")
    print(f"        median {t:.3f} s over {repeats} warm runs  (target < 1 s)")


def bench_analysis(d: Path, n_runs: int, repeats: int) -> None:
    from fuzzygk.planner import plan  # the benchmark makes its recordings

    real = []
    for scn in sorted((REPO / "maps").glob("*.yaml")):
        path = d / "real" / f"{scn.stem}.mcap"
        path.parent.mkdir(parents=True, exist_ok=True)
        with McapRecorder(path, timings=False) as rec:
            plan(scn, recorder=rec)
        real.append(path)
    copies = []
    for i in range(n_runs):
        src = real[i % len(real)]
        dst = d / "runs" / f"{src.stem}_{i:03d}.mcap"
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
        copies.append(dst)
    exports = d / "exports"
    t = time.perf_counter()
    analysis.export_parquet(copies, exports)
    t_export = time.perf_counter() - t
    glob = str(exports / "*.parquet")
    n_steps = pl.scan_parquet(glob).select(pl.len()).collect().item()

    def lazy():
        return analysis.analyze(pl.scan_parquet(glob))

    t_an = median_time(lazy, repeats)
    print(f"analyze {n_runs} recordings ({', '.join(p.stem for p in real)}), {n_steps} steps")
    print(f"        export to Parquet (once) {t_export:.2f} s")
    print(f"        lazy analysis median {t_an:.3f} s over {repeats} warm runs  (target < 5 s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=100)
    args = ap.parse_args()
    warnings.simplefilter("error")
    with tempfile.TemporaryDirectory(prefix="bench-viewer-") as tmp:
        d = Path(tmp)
        bench_replay(d, args.steps, args.repeats)
        bench_analysis(d, args.runs, args.repeats)


if __name__ == "__main__":
    main()
