"""The examples run (as mcap's do in its CI), so they cannot rot."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_plan_record_analyze_example(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "plan_record_analyze.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    assert "env1: reached goal region" in out.stdout
    assert "R01" in out.stdout
    assert (tmp_path / "env1.mcap").stat().st_size > 0
    assert (tmp_path / "env1.rrd").stat().st_size > 0
    assert list((tmp_path / "parquet").glob("*.parquet"))
