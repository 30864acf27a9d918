"""The examples run (as mcap's do in its CI), so they cannot rot."""

import subprocess
import sys
from pathlib import Path

import polars as pl

from fuzzygk.planner import plan
from fuzzygk.recorders.mcap_reader import read_topic
from fuzzygk.recorders.rerun_recorder import read_rrd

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
    assert "env1: reached goal region, 70 steps, length 675.6" in out.stdout
    assert "R01" in out.stdout
    # what it wrote is the plan: 70 steps in the MCAP file, the Rerun file and the export
    want = plan(ROOT / "maps" / "env1.yaml").table
    steps = read_topic(tmp_path / "env1.mcap", "/planner/steps")
    assert steps["x"].to_list() == want.x.tolist()
    assert read_rrd(tmp_path / "env1.rrd")["/map/robot/position"]["step"] == list(range(1, 71))
    (export,) = (tmp_path / "parquet").glob("*.parquet")
    frame = pl.read_parquet(export)
    assert export.name == "env1.parquet" and frame["run"].unique().to_list() == ["env1"]
    assert frame["speed"].to_list() == want.speed.tolist()


def test_the_readme_python_example_runs(tmp_path):
    """README's Python section, as a user would paste it (its output file in ``tmp_path``)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    code = text.split("## Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    assert 'McapRecorder("out/run.mcap")' in code
    code = code.replace('"out/run.mcap"', repr(str(tmp_path / "run.mcap")))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert out.returncode == 0, out.stderr
    *words, length = out.stdout.split()
    assert words == ["True", "reached", "goal", "region", "70"]
    assert abs(float(length) - 675.597) < 1e-3
    assert read_topic(tmp_path / "run.mcap", "/planner/steps").height == 70


def test_the_readme_turtlebot3_example_prints_what_it_shows(tmp_path, capsys):
    """README's TurtleBot3 example in metres, its outputs in ``tmp_path``: the three summary
    lines it shows are what the command prints, and the bag's RViz config is where it says."""
    import shlex

    from fuzzygk import cli

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## A TurtleBot3 on a ROS map, in metres", 1)[1]
    command, shown = (b.split("```", 1)[0] for b in section.split("```\n")[1:4:2])
    argv = shlex.split(command.replace("\\\n", " "))
    assert argv[:2] == ["fuzzygk", "plan"]
    argv = [a.replace("out/", f"{tmp_path}/") for a in argv[1:]]
    assert cli.main(argv) == 0
    printed = capsys.readouterr().out.splitlines()
    assert [line for line in printed if not line.startswith("stage times")] == shown.splitlines()
    assert (tmp_path / "tb3" / "tb3.rviz").is_file() and (tmp_path / "tb3.mcap").is_file()
