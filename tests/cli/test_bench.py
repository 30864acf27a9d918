"""``fuzzygk bench`` (fuzzygk.cli.bench) through the ``fuzzygk`` command."""

from __future__ import annotations

import sys

import polars as pl
import pytest

from fuzzygk.cli import main
from fuzzygk.comparison.harness import ROW_COLUMNS
from tests.comparison.test_registry import ALL_PLANNERS
from tests.conftest import MAPS


def test_cli_bench_on_a_shipped_map_writes_parquet_and_markdown(tmp_path, capsys):
    out, md = tmp_path / "results.parquet", tmp_path / "table.md"
    args = ["bench", str(MAPS / "env1.yaml"), "--planners", "astar,fuzzygk"]
    code = main(args + ["--out", str(out), "--markdown", str(md), "--no-progress"])
    assert code == 0
    df = pl.read_parquet(out)
    assert df.columns == list(ROW_COLUMNS)
    assert df["planner"].to_list() == ["astar", "fuzzygk"]
    assert df["success"].all()
    text = capsys.readouterr().out
    assert "| env1" in text and "fuzzygk" in text and "success_rate" in text
    table = md.read_text()
    # Table 2 (registry order: fuzzygk first), the summary, then the planners' legend
    assert table.index("| env1     | fuzzygk") < table.index("| env1     | astar")
    legend = table[table.index("| planner | kind        | plans_for") :]
    assert legend.count("\n") == 2 + 2  # header, rule, the two planners that ran
    kinematic = "footprint, speed_limit, acceleration_limit, turn_limit"
    assert f"| fuzzygk | kinodynamic | rectangle | no     | {kinematic}" in legend
    assert "| astar   | geometric   | disc      | no     | footprint " in legend
    # every row of Table 2 measures the same steps: both planners' rows are drivable
    assert df["drivable"].all() and (df["turns_over_limit"] == 0).all()


def test_cli_bench_movingai_count_2(tmp_path, movingai, capsys):
    out = tmp_path / "m.parquet"
    code = main(
        [
            "bench",
            "--movingai",
            str(movingai / "den312d.map"),
            "--scale",
            "4",
            "--count",
            "2",
            "--planners",
            "astar,fuzzygk",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    df = pl.read_parquet(out)
    assert df.height == 4
    assert df["scenario"].n_unique() == 2
    assert df["scenario"].str.starts_with("den312d-b").all()
    assert df.filter(pl.col("planner") == "astar")["success"].all()
    assert "entries tried were invalid for this footprint" in capsys.readouterr().out


def test_unknown_planner_is_an_input_error(capsys):
    assert main(["bench", "--planners", "dstar"]) == 2
    assert "unknown planner 'dstar'; choose from fuzzygk, reactive" in capsys.readouterr().err


def test_bench_help_and_planner_list_come_from_the_registry(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "1000")  # argparse wraps at the terminal's width
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    names = ",".join(ALL_PLANNERS)
    assert f"from {names};" in text
    assert "(default: fuzzygk,reactive,hybrid-astar,mk-fuzzy-prm,astar,prm,rrt)" in text
    assert main(["bench", "--list-planners"]) == 0
    listing = capsys.readouterr().out
    assert listing.count("\n") == 2 + len(ALL_PLANNERS)  # header, rule, one line each
    assert "| ompl-prm " in listing and "| peers " in listing


def test_bench_skips_a_planner_whose_package_is_missing(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ompl.base", None)  # as if OMPL were not installed
    out = tmp_path / "r.parquet"
    args = ["bench", str(MAPS / "env1.yaml"), "--planners", "astar,ompl-prm", "--seeds", "1"]
    assert main(args + ["--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert 'skipping ompl-prm: ompl not installed (python -m pip install -e ".[peers]")' in err
    assert pl.read_parquet(out)["planner"].to_list() == ["astar"]
    assert main(["bench", "--planners", "ompl-prm", "--no-progress"]) == 2
    assert "no planner left to run" in capsys.readouterr().err


def test_the_kinodynamic_rows_without_the_extra(monkeypatch, tmp_path, capsys):
    """The command runs without OMPL and no Hybrid A* step turns
    over the limit."""
    monkeypatch.setitem(sys.modules, "ompl.base", None)  # as if OMPL were not installed
    out = tmp_path / "k.parquet"
    maps = [str(MAPS / f"{m}.yaml") for m in ("env1", "env3", "mk")]
    planners = "fuzzygk,hybrid-astar,mk-fuzzy-prm,ompl-control-rrt"
    args = ["bench", *maps, "--planners", planners, "--seeds", "2"]
    assert main(args + ["--out", str(out), "--no-progress"]) == 0
    assert "skipping ompl-control-rrt: ompl not installed" in capsys.readouterr().err
    df = pl.read_parquet(out)
    assert df["planner"].unique(maintain_order=True).to_list() == planners.split(",")[:3]
    hybrid = df.filter(pl.col("planner") == "hybrid-astar")
    assert hybrid.height == 3 and hybrid["success"].all()
    assert (hybrid["turns_over_limit"] == 0).all() and hybrid["drivable"].all()
    assert (hybrid["kind"] == "kinodynamic").all()
    assert df.filter(pl.col("planner") == "mk-fuzzy-prm").height == 6  # seeded: 3 maps x 2


def test_bench_on_dask_chooses_its_scenarios_while_the_cluster_starts(monkeypatch, capsys):
    """--workers N: the scenarios are chosen on a thread while the cluster starts (its
    workers start in processes of their own); an error in the choice still ends the
    command with its message and exit code, and the cluster is closed."""
    import contextlib
    import threading
    import time

    from fuzzygk.cli import bench as bench_cli
    from fuzzygk.comparison import sweep

    seen = {}

    @contextlib.contextmanager
    def slow_cluster(workers, scheduler):
        seen["cluster_started"] = time.perf_counter()
        time.sleep(0.3)  # the workers starting
        seen["cluster_up"] = time.perf_counter()
        try:
            yield "client"
        finally:
            seen["cluster_closed"] = True

    def choose(args):
        seen["thread"] = threading.current_thread() is not threading.main_thread()
        seen["chosen"] = time.perf_counter()
        return [], ["a note"]

    monkeypatch.setattr(sweep, "open_client", slow_cluster)
    monkeypatch.setattr(sweep, "warm_up_workers", lambda client, warm_ups: [])
    monkeypatch.setattr(bench_cli, "_collect", choose)
    assert main(["bench", "--workers", "2", "--no-progress"]) == 2
    assert seen["thread"] and seen["chosen"] < seen["cluster_up"]
    assert seen["cluster_closed"]
    assert "no usable scenario" in capsys.readouterr().err
