"""``benchmarks.bench_scaling --quick`` on one map and one size, run as a user runs it, into a
page and a figure of the test's own (the helpers of tests/test_benchmark_docs.py)."""

from __future__ import annotations

from tests.test_benchmark_docs import PAGE, _block, _run, _written


def test_the_scaling_benchmark_writes_its_table_and_its_figure(tmp_path):
    page = tmp_path / "performance.md"
    page.write_text(PAGE.format(name="scaling"), encoding="utf-8")
    fig = tmp_path / "figs" / "scaling.png"
    argv = ["--quick", "--maps", "den312d", "--sizes", "256", "--repeat", "1"]
    argv += ["--docs", str(page), "--figure", str(fig)]
    res = _run("benchmarks.bench_scaling", *argv)
    assert res.returncode == 0, res.stderr
    assert "den312d " in res.stdout and " ok\n" in res.stdout
    block = _block(page, "scaling")
    assert block.startswith("![stage times against map cells, log-log](figs/scaling.png)\n")
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert rows[0].startswith("| map | size (x upscaled) | cells | robot, .scen entry (0-based) |")
    assert "| guide | follow | plan | new map |" in rows[0]
    assert len(rows) == 3  # the header, its rule, one row: den312d 65 x 81 upscaled 3 times
    assert rows[2].startswith("| den312d | 195 x 243 (x3) | 0.05 M | 2.4 cells, ")
    assert rows[2].endswith(" | yes |")
    _written(block, " ".join(["python -m benchmarks.bench_scaling", *argv]))
    png = fig.read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert sorted(p.name for p in fig.parent.iterdir()) == ["scaling.png"]  # nothing aside
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs", "performance.md"]
