"""Recording overhead on real plans: env1, env2, env3.

    python -m benchmarks.bench_recording_plans [--repeat 7] [--docs [PAGE]]

For each map, the median wall time of the whole plan with: no recorder, the NullRecorder,
a MemoryRecorder (the cost of building the records), MCAP, Rerun, and both together.
Targets: both recorders add under 100 ms to a plan; the NullRecorder under 2%. ``--docs``
writes the medians into block ``recording`` of ``docs/performance.md`` (``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from benchmarks import _docs
from fuzzygk.planner import plan
from fuzzygk.recorder import NULL_RECORDER, MemoryRecorder, TeeRecorder
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import RerunRecorder
from fuzzygk.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def timed(scn, kind, d: Path, i: int) -> float:
    t0 = time.perf_counter()
    if kind == "none":
        plan(scn)
    elif kind == "null":
        plan(scn, recorder=NULL_RECORDER)
    elif kind == "memory":
        plan(scn, recorder=MemoryRecorder())
    elif kind == "mcap":
        with McapRecorder(d / f"{i}.mcap") as m:
            plan(scn, recorder=m)
    elif kind == "rerun":
        with RerunRecorder(d / f"{i}.rrd") as r:
            plan(scn, recorder=r)
    else:
        with McapRecorder(d / f"{i}.mcap") as m, RerunRecorder(d / f"{i}.rrd") as r:
            plan(scn, recorder=TeeRecorder(m, r))
    return time.perf_counter() - t0


def docs_table(medians: dict) -> str:
    """The table of block ``recording``: per map, what the recorders add to a plan."""
    names = list(medians)
    rows = [
        ("plan without a recorder, ms", lambda m: f"{m['none']:.1f}", ""),
        (
            "both recorders (MCAP and Rerun) added to the plan, ms",
            lambda m: f"{m['both'] - m['none']:.1f}",
            "100",
        ),
        ("MCAP alone added, ms", lambda m: f"{m['mcap'] - m['none']:.1f}", ""),
        ("Rerun alone added, ms", lambda m: f"{m['rerun'] - m['none']:.1f}", ""),
        (
            "NullRecorder added",
            lambda m: f"{100 * (m['null'] - m['none']) / m['none']:+.1f} %",
            "2 %",
        ),
    ]
    return _docs.table(
        ["what", *names, "target"],
        [[what, *(cell(medians[n]) for n in names), target] for what, cell, target in rows],
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    _docs.add_option(ap, _docs.DOCS / "performance.md", "recording")
    args = ap.parse_args()
    start, medians = _docs.load(), {}
    kinds = ("none", "null", "memory", "mcap", "rerun", "both")
    print(f"median ms over {args.repeat} warm runs (interleaved)")
    print(
        f"{'map':6} {'steps':>5} " + " ".join(f"{k:>8}" for k in kinds) + "  both-added  null-added"
    )
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for name in ("env1", "env2", "env3"):
            scn = load_scenario(ROOT / "maps" / f"{name}.yaml")
            steps = plan(scn).steps
            for k in kinds:
                timed(scn, k, d, 0)  # warm-up (JIT, caches)
            samples = {k: [] for k in kinds}
            for i in range(args.repeat):  # interleave so load changes hit every kind alike
                for k in kinds:
                    samples[k].append(timed(scn, k, d, i))
            med = medians[name] = {k: statistics.median(v) * 1e3 for k, v in samples.items()}
            print(
                f"{name:6} {steps:5d} "
                + " ".join(f"{med[k]:8.2f}" for k in kinds)
                + f"  {med['both'] - med['none']:8.1f} ms"
                + f"  {100 * (med['null'] - med['none']) / med['none']:+6.1f} %"
            )
    if args.docs:
        body = docs_table(medians)
        body += f"\n\nMedians of {args.repeat} warm plans of each kind, interleaved."
        _docs.publish(
            args.docs, "recording", body, "benchmarks.bench_recording_plans", start_load=start
        )


if __name__ == "__main__":
    main()
