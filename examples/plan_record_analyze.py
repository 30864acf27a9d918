"""Plan env1, record it to MCAP and Rerun, read it back with Polars, see which rules fired.

    python examples/plan_record_analyze.py [OUT_DIR]

Run by tests/test_examples.py, so it cannot rot.
"""

from __future__ import annotations

import sys
from pathlib import Path

from fuzzygk.planner import plan
from fuzzygk.recorder import TeeRecorder
from fuzzygk.recorders.mcap_reader import read_topic
from fuzzygk.recorders.mcap_recorder import McapRecorder
from fuzzygk.recorders.rerun_recorder import RerunRecorder
from fuzzygk.viewer.analysis import analyze, export_parquet, scan

ROOT = Path(__file__).resolve().parents[1]


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with McapRecorder(out / "env1.mcap") as mcap, RerunRecorder(out / "env1.rrd") as rrd:
        result = plan(ROOT / "maps" / "env1.yaml", recorder=TeeRecorder(mcap, rrd))
    print(
        f"{result.scenario.name}: {result.reason}, {result.steps} steps, "
        f"length {result.path_length:.1f}"
    )

    steps = read_topic(out / "env1.mcap", "/planner/steps")
    print(steps.select("step", "x", "y", "speed", "turn", "mode").head(5))

    export_parquet([out / "env1.mcap"], out / "parquet")
    tables = analyze(scan(out / "parquet"), threshold=0.05)
    top = tables["rules"].sort("fires", descending=True).head(5)
    print(top.select("rule", "fires", "mean_strength", "dominant"))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out"))
