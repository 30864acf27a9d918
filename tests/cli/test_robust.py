"""``fuzzygk bench --robustness`` and bench's start-state, scale and rule-base options,
through the ``fuzzygk`` command."""

from __future__ import annotations

import argparse
import math
import os
import shlex
import subprocess
import sys

import numpy as np
import polars as pl
import pytest

from fuzzygk.cli import main
from fuzzygk.cli.robust import start_state
from fuzzygk.comparison.movingai import movingai_scenarios
from fuzzygk.comparison.robustness import ROW_COLUMNS, benchmark_robot
from tests.conftest import REPO

WALLED = """\
name: walled
image: walled.png
resolution: 1.0
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
start: [5, 25]
goal: [31, 8]
start_heading_deg: 0
start_speed: 0
robot: {length: 4, width: 4, max_speed: 4, max_acceleration: 1.5, max_rotation_deg: 60}
"""


def write_walled(directory):
    """A scenario whose goal lies in a closed room: the reach test finds the goal closed off."""
    from PIL import Image

    g = np.zeros((30, 40), np.uint8)
    g[0:16, 24:40] = 1
    g[2:14, 26:38] = 0
    Image.fromarray(np.where(g == 1, 0, 255).astype(np.uint8)).save(directory / "walled.png")
    path = directory / "walled.yaml"
    path.write_text(WALLED, encoding="utf-8")
    return path


def test_robustness_report_parquet_markdown_and_failure_figures(tmp_path, movingai, capsys):
    out, md, figs = tmp_path / "runs.parquet", tmp_path / "report.md", tmp_path / "figs"
    walled = write_walled(tmp_path)
    args = ["bench", "--robustness", "--movingai", str(movingai / "room-32-32-4.map")]
    args += ["--scale", "auto", "--count", "2", "--max-acceleration", "1.5", str(walled)]
    args += ["--out", str(out), "--markdown", str(md), "--failures", str(figs), "--no-progress"]
    assert main([*args, "--command-line", "the command"]) == 0
    rows = pl.read_parquet(out)
    assert rows.columns == list(ROW_COLUMNS) and rows.height == 3
    assert rows["group"].to_list() == ["walled", "room-32-32-4", "room-32-32-4"]
    assert rows["scale"].to_list() == [1, 8, 8] and rows["start_speed"].to_list() == [0.0] * 3
    assert rows["violations"].sum() == 0
    text = capsys.readouterr().out
    assert "room-32-32-4: 2 scenarios (scale 8, 4 x 4 robot)" in text
    assert "[NOT met] success >= 99 %" in text and "score " in text
    assert "walled: goal not reachable at step 1; footprint: no way" in text
    assert (figs / "walled.png").exists() and str(figs / "walled.png") in text
    report = md.read_text()
    assert report.startswith("`the command`\n\n- room-32-32-4: 2 scenarios (scale 8")
    assert "| walled | x1 | 0/1 | 0 / 0 / 1 |" in report
    assert "- walled: goal not reachable at step 1" in report


def test_the_markdown_names_a_fuzzygk_command_line_only(monkeypatch):
    from fuzzygk.cli.robust import command_line

    # an installed script's absolute argv[0], built so that no path literal is in the tests
    script = os.path.join(os.sep, "usr", "bin", "fuzzygk")
    monkeypatch.setattr("sys.argv", [script, "bench", "--robustness"])
    assert command_line() == "fuzzygk bench --robustness"
    monkeypatch.setattr("sys.argv", ["/x/pytest/__main__.py", "-q"])
    assert command_line() is None


def test_robustness_refuses_other_planners(capsys):
    assert main(["bench", "--robustness", "--planners", "astar", "--no-progress"]) == 2
    assert "--robustness runs fuzzygk and reactive only, not astar" in capsys.readouterr().err


def test_bench_scale_auto_and_a_bad_rule_base(tmp_path, movingai, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[system]\nand = 'max'\n", encoding="utf-8")
    den = ["bench", "--movingai", str(movingai / "den312d.map"), "--count", "1"]
    code = main([*den, "--scale", "auto", "--planners", "fuzzygk", "--rule-base", str(bad)])
    assert code == 2 and str(bad) in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([*den, "--scale", "half"])
    assert "must be a positive integer or auto" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([*den, "--start-heading", "up"])
    assert "must be one of random, route, goal or degrees" in capsys.readouterr().err


def test_start_state_of_table_2_scenarios(movingai):
    sel = movingai_scenarios(
        movingai / "den312d.map",
        movingai / "den312d.scen",
        scale=4,
        robot=benchmark_robot(),
        count=2,
    )
    ns = argparse.Namespace(start_heading=None, start_speed=None, heading_seed=0)
    assert start_state(sel.scenarios, ns, "den312d") == sel.scenarios
    ns = argparse.Namespace(start_heading=30.0, start_speed=0.0, heading_seed=0)
    got = start_state(sel.scenarios, ns, "den312d")
    assert [s.start_heading for s in got] == [math.radians(30)] * 2
    assert [s.start_speed for s in got] == [0.0, 0.0]
    ns = argparse.Namespace(start_heading="random", start_speed=None, heading_seed=0)
    a, b = start_state(sel.scenarios, ns, "den312d")
    assert a.start_heading != b.start_heading and a.start_speed == sel.scenarios[0].start_speed


def _benchmark(*argv) -> subprocess.CompletedProcess:
    """``python -m benchmarks.bench_robustness *argv``, run from the repository root as its
    docstring says (tests import no benchmark)."""
    return subprocess.run(
        [sys.executable, "-m", "benchmarks.bench_robustness", *map(str, argv)],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )


def test_the_benchmark_script_runs_one_map(tmp_path):
    md = tmp_path / "r.md"
    argv = ["--maps", "room-32-32-4", "--count", "1", "--no-shipped", "--no-progress"]
    out = _benchmark(*argv, "--markdown", md).stdout
    assert md.read_text().startswith(
        "`python -m benchmarks.bench_robustness --maps room-32-32-4 --count 1 --no-shipped"
    )
    assert "room-32-32-4: 1 scenarios (scale 8, 4 x 4 robot)" in out


def test_the_benchmark_script_defaults_are_the_full_benchmark():
    full = shlex.split(_benchmark("--no-progress", "--print-command").stdout)
    assert full[:3] == ["fuzzygk", "bench", "--robustness"]
    assert full.count("--movingai") == 9 and "--max-acceleration" in full
    assert full[full.index("--max-acceleration") + 1] == "1.5"
