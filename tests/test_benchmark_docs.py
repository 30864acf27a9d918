"""The benchmarks' ``--docs [PAGE]`` (``benchmarks._docs``), run as a user runs them:
``python -m benchmarks.X ... --docs PAGE`` from the repository root, on a page of the test's
own holding the block's markers (tests import no benchmark)."""

from __future__ import annotations

import datetime as dt
import subprocess
import sys

from tests.conftest import REPO

PAGE = """# Figures

Text before.

<!-- begin {name} -->
| old | table |
|---|---|
<!-- end {name} -->

Text after.
"""


def _run(module, *argv) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", module, *map(str, argv)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
    )


def _block(page, name) -> str:
    text = page.read_text(encoding="utf-8")
    head, rest = text.split(f"<!-- begin {name} -->\n", 1)
    block, tail = rest.split(f"<!-- end {name} -->", 1)
    assert head == PAGE.format(name=name).split(f"<!-- begin {name} -->\n", 1)[0]
    assert tail == "\n\nText after.\n"
    assert "| old | table |" not in block
    return block


def _written(block, command) -> None:
    """The block's last line names the command as run, today, this machine; the one above
    it gives the load average."""
    lines = block.strip().splitlines()
    today = dt.datetime.now(dt.UTC).date().isoformat()
    assert lines[-1].startswith(f"Written by `{command}` on {today} (machine: ")
    assert lines[-3].startswith("Load average (1 / 5 / 15 min) at the start: ")


def test_the_robustness_benchmark_writes_its_report_table(tmp_path):
    page = tmp_path / "robustness.md"
    page.write_text(PAGE.format(name="robustness"), encoding="utf-8")
    argv = ["--maps", "room-32-32-4", "--count", "1", "--no-shipped", "--no-progress"]
    res = _run("benchmarks.bench_robustness", *argv, "--docs", page)
    assert res.returncode == 0, res.stderr
    block = _block(page, "robustness")
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert rows[0].startswith("| map | scale | success |") and rows[1].startswith("|---|")
    assert any(r.startswith("| room-32-32-4 | x8 | 1/1 |") for r in rows)
    cmd = " ".join(["python -m benchmarks.bench_robustness", *argv, "--docs", str(page)])
    _written(block, cmd)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robustness.md"]  # nothing aside


def test_a_page_without_the_block_is_an_error_naming_it(tmp_path):
    page = tmp_path / "other.md"
    page.write_text(PAGE.format(name="other"), encoding="utf-8")
    res = _run("benchmarks.bench_big_maps", "--sizes", "512", "--repeat", "1", "--docs", page)
    assert res.returncode != 0
    assert str(page) in res.stderr and "'big-maps'" in res.stderr
    assert page.read_text(encoding="utf-8") == PAGE.format(name="other")


def test_the_ros_robots_benchmark_writes_its_table_per_map_and_family(tmp_path):
    page = tmp_path / "robustness.md"
    page.write_text(PAGE.format(name="robustness-ros"), encoding="utf-8")
    argv = ["--maps", "turtlebot3_world", "--families", "turtlebot3-burger", "--tb3-count", "1"]
    argv += ["--no-progress", "--docs", str(page)]
    res = _run("benchmarks.bench_robustness", "--ros", *argv)  # the same as bench_ros_robots
    assert res.returncode == 0, res.stderr
    assert "turtlebot3_world (0.05 m) turtlebot3-burger (2.8 x 3.6 cells" in res.stdout
    block = _block(page, "robustness-ros")
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert rows[0].startswith("| map | robot family | success | failures |")
    assert rows[2].startswith("| turtlebot3_world | turtlebot3-burger | ")
    assert "Targets (every run together):" in block
    _written(block, " ".join(["python -m benchmarks.bench_ros_robots", *argv]))


def test_the_ros_speed_benchmark_writes_its_table(tmp_path):
    page = tmp_path / "robustness.md"
    page.write_text(PAGE.format(name="ros-speed"), encoding="utf-8")
    argv = ["--maps", "turtlebot3_world", "--cases", "1", "--repeat", "2", "--docs", str(page)]
    res = _run("benchmarks.bench_ros_speed", *argv)
    assert res.returncode == 0, res.stderr
    block = _block(page, "ros-speed")
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert rows[0].startswith("| map | cells | m/cell | plans (ok) | steps median | ms median |")
    assert "| follow ms |" in rows[0] and len(rows) == 3
    assert rows[2].startswith("| turtlebot3_world | 384 x 384 | 0.05 | 2 (")
    assert "target 30 ms median on turtlebot3_world: " in block
    _written(block, " ".join(["python -m benchmarks.bench_ros_speed", *argv]))


def test_the_table2_speed_benchmark_writes_both_planners_times_per_map(tmp_path):
    page = tmp_path / "performance.md"
    page.write_text(PAGE.format(name="table2-speed"), encoding="utf-8")
    out = tmp_path / "runs"
    argv = ["--maps", "random-32-32-10", "--count", "2", "--time-repeats", "1"]
    argv += ["--out", str(out), "--docs", str(page)]
    res = _run("benchmarks.bench_table2_speed", *argv)
    assert res.returncode == 0, res.stderr
    block = _block(page, "table2-speed")
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert rows[0].startswith("| map | scenarios | Fuzzy-GK success | Hybrid A* success |")
    cells = rows[2].split(" | ")
    assert cells[0] == "| random-32-32-10" and cells[1] == "2" and cells[2] == "2/2"
    fg, ha, ratio = float(cells[4]), float(cells[5]), float(cells[6])
    assert abs(ratio - fg / ha) < 0.01 + 0.06 * (1 + fg / ha) / ha and cells[7] in ("yes", "**no**")
    assert float(cells[8]) > 0  # the plan on a map planned on before
    _written(block, " ".join(["python -m benchmarks.bench_table2_speed", *argv]))
    assert sorted(p.name for p in out.iterdir()) == ["random-32-32-10.parquet"]
