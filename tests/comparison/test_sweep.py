"""Sweeps on Dask (fuzzygk.comparison.sweep): keys, the dataset, resume, a worker killed mid-run."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import polars as pl
import pytest

from fuzzygk.cli import main
from fuzzygk.cli.bench import MOVINGAI_ROBOT
from fuzzygk.comparison import sweep
from fuzzygk.comparison.harness import ROW_COLUMNS, compare, row_schema
from fuzzygk.comparison.movingai import movingai_scenarios
from fuzzygk.comparison.registry import RunOptions
from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.robot import Robot
from tests.conftest import MAPS, REPO

PLANNERS = ["fuzzygk", "astar"]


def _robot() -> Robot:
    r = dict(MOVINGAI_ROBOT)
    return Robot(max_rotation=math.radians(r.pop("max_rotation_deg")), **r)


@pytest.fixture(scope="module")
def options():
    return RunOptions(fuzzy=FuzzySystem.from_toml())


@pytest.fixture(scope="module")
def scenarios(movingai):
    """Five MovingAI scenarios on two maps (the bench's 4 x 4 robot, scale 4)."""
    out = []
    for name, count in (("den312d", 3), ("room-32-32-4", 2)):
        m = movingai / f"{name}.map"
        out += movingai_scenarios(
            m, m.with_suffix(".scen"), scale=4, robot=_robot(), count=count
        ).scenarios
    assert len(out) == 5
    return out


@pytest.fixture(scope="module")
def serial_rows(scenarios, options):
    """The serial comparison's rows, times aside (the reference)."""
    return compare(scenarios, PLANNERS, 1, options=options).drop("seconds")


def _runs(rows: pl.DataFrame) -> pl.DataFrame:
    """A dataset's rows as the comparison's, times aside."""
    return rows.select(ROW_COLUMNS).drop("seconds")


def test_task_keys_name_what_a_run_depends_on(scenarios, options):
    scn = scenarios[0]
    key = sweep.task_key(scn, "prm", 1, options)
    assert key == sweep.task_key(scn, "prm", 1, options)
    assert len(key) == 64 and int(key, 16) >= 0
    r = scn.robot
    same_robot = replace(r, length=int(r.length), width=int(r.width))  # 4 and 4.0 alike
    assert sweep.task_key(replace(scn, robot=same_robot), "prm", 1, options) == key
    other_rb = FuzzySystem.from_text(options.fuzzy.toml_text + "\n# changed\n")
    others = {
        sweep.task_key(scn, "prm", 2, options),
        sweep.task_key(scn, "rrt", 1, options),
        sweep.task_key(scenarios[1], "prm", 1, options),
        sweep.task_key(replace(scn, start_speed=scn.start_speed + 0.5), "prm", 1, options),
        sweep.task_key(replace(scn, robot=replace(r, max_speed=5.0)), "prm", 1, options),
        sweep.task_key(scn, "prm", 1, replace(options, fuzzy=other_rb)),
        sweep.task_key(scn, "prm", 1, replace(options, ompl_time=options.ompl_time + 1)),
    }
    assert key not in others and len(others) == 7
    tasks = sweep.bench_tasks(scenarios + scenarios[:1], ["astar", "prm"], 2, options)
    assert len(tasks) == 5 * 3  # the repeated scenario's runs are kept once
    assert [t.index for t in tasks] == list(range(15))
    assert {t.columns["map"] for t in tasks} == {"den312d", "room-32-32-4"}


def test_dataset_writer_batches_atomically_and_reads_back(tmp_path):
    schema = {"planner": pl.String, "value": pl.Float64}
    w = sweep.DatasetWriter(tmp_path, schema, flush_rows=2, flush_seconds=3600)
    rows = [
        {"key": f"k{i}", "map": m, "rule_base": "r", "planner": p, "value": float(i)}
        for i, (m, p) in enumerate([("a", "x"), ("a", "x"), ("a", "y"), ("b/c", "x")])
    ]
    for r in rows[:3]:
        w.add(r)
    assert len(sweep.dataset_files(tmp_path)) == 1  # a, x: two rows, due; a, y waits
    assert sweep.done_keys(tmp_path) == {"k0", "k1"}
    w.add(rows[3])
    w.add(dict(rows[0], value=99.0))  # a key again (two sweeps at once): read back once
    w.flush()
    files = sweep.dataset_files(tmp_path)
    assert [f.parent.relative_to(tmp_path).as_posix() for f in files] == [
        "map=a/planner=x",
        "map=a/planner=x",
        "map=a/planner=y",
        "map=b_c/planner=x",
    ]
    assert not [p for p in tmp_path.rglob("*") if p.is_file() and p not in files]  # no temps
    back = sweep.read_dataset(tmp_path).sort("key")
    assert back.columns == ["key", "map", "rule_base", "planner", "value"]
    assert back["key"].to_list() == ["k0", "k1", "k2", "k3"]
    assert back["value"].to_list()[1:] == [1.0, 2.0, 3.0]
    assert sweep.read_dataset(tmp_path / "none", schema).columns == back.columns


def test_serial_sweep_streams_the_comparison_rows_and_resumes(
    tmp_path, scenarios, options, serial_rows
):
    tasks = sweep.bench_tasks(scenarios, PLANNERS, 1, options)
    res = sweep.sweep(tasks, row_schema(), out=tmp_path, flush_rows=1)
    assert (res.ran, res.skipped) == (10, 0)
    assert _runs(res.rows).equals(serial_rows)
    assert len(sweep.dataset_files(tmp_path)) == 10
    again = sweep.sweep(tasks, row_schema(), out=tmp_path)
    assert (again.ran, again.skipped) == (0, 10)
    assert again.rows.equals(res.rows)
    sweep.dataset_files(tmp_path)[0].unlink()  # a lost batch is planned again, alone
    third = sweep.sweep(tasks, row_schema(), out=tmp_path)
    assert (third.ran, third.skipped) == (1, 9)
    assert _runs(third.rows).equals(serial_rows)


def test_serial_bench_does_not_import_dask(tmp_path):
    args = [str(MAPS / "env1.yaml"), "--planners", "astar", "--no-progress"]
    code = (
        "import sys\n"
        "from fuzzygk.cli import main\n"
        f"args = ['bench', *{args!r}]\n"
        f"assert main(args + ['--out', {str(tmp_path / 'ds')!r}]) == 0\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))\n"
        "assert not bad, bad\n"
        "sys.modules['distributed'] = None  # as if it were not installed\n"
        "assert main(args + ['--workers', '2']) == 2\n"
    )
    path = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])
    env = dict(os.environ, PYTHONPATH=path)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "1 runs in" in done.stdout and len(sweep.dataset_files(tmp_path / "ds")) == 1
    hint = 'need dask.distributed, which is not installed (python -m pip install -e ".[cluster]")'
    assert hint in done.stderr


# -- on Dask ------------------------------------------------------------------------------------
def kill_my_worker_once(marker: str, fn, *args):
    """A task that kills its worker's process (SIGKILL) the first time it runs."""
    if not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return fn(*args)


@pytest.fixture(scope="module")
def client():
    import distributed

    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address="127.0.0.1:0",
            silence_logs=50,
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


def test_a_killed_worker_loses_no_run_and_counts_none_twice(
    tmp_path, client, scenarios, options, serial_rows
):
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2
    marker = tmp_path / "killed"
    tasks = sweep.bench_tasks(scenarios, PLANNERS, 1, options)
    victim = tasks[4]  # mid-run: its worker dies while running it
    tasks[4] = replace(victim, fn=kill_my_worker_once, args=(str(marker), victim.fn, *victim.args))
    out = tmp_path / "ds"
    res = sweep.sweep(tasks, row_schema(), out=out, client=client, flush_rows=1)
    assert int(marker.read_text()) in pids  # a worker process was killed
    assert int(marker.read_text()) not in set(client.run(os.getpid).values())
    assert (res.ran, res.skipped) == (10, 0)
    assert _runs(res.rows).equals(serial_rows)
    keys = pl.read_parquet(sweep.dataset_files(out))["key"]
    assert keys.len() == 10 and keys.n_unique() == 10  # written once each
    assert set(keys) == {t.key for t in tasks}


def test_bench_on_a_scheduler_resumes_from_its_dataset(tmp_path, client, movingai, capsys):
    out = tmp_path / "ds"
    args = ["bench", "--movingai", str(movingai / "den312d.map"), "--scale", "4"]
    args += ["--count", "2", "--planners", "astar,fuzzygk", "--out", str(out), "--no-progress"]
    assert main(args + ["--scheduler", client.scheduler.address]) == 0
    text = capsys.readouterr().out
    assert "4 runs in" in text and "0 found done" in text and "| den312d-b" in text
    assert sweep.read_dataset(out).height == 4
    assert main(args) == 0  # again, serially: nothing left to plan
    text = capsys.readouterr().out
    assert "0 runs in" in text and "4 found done" in text and "| den312d-b" in text
    assert main(args + ["--workers", "0"]) == 2


def test_tune_on_dask_plans_the_same_rows_and_scores(client, movingai, options):
    from fuzzygk.comparison import robustness as rb
    from fuzzygk.comparison.robustness import (
        benchmark_robot,
        movingai_cases,
        run_cases,
        shipped_cases,
    )
    from fuzzygk.comparison.tune import tune
    from tests.comparison.conftest import small_scenario

    sel = movingai_cases(movingai / "room-32-32-4.map", robot=benchmark_robot(), count=2, scale=4)
    cases = shipped_cases([small_scenario()]) + sel.cases
    tasks = sweep.robust_tasks(cases, options.fuzzy)
    rows = sweep.sweep(tasks, rb.row_schema(), client=client).rows
    serial = run_cases(cases, fuzzy=options.fuzzy, warm_up=False)
    assert rows.select(serial.columns).drop("seconds").equals(serial.drop("seconds"))
    kw = {"trials": 2, "seed": 3}
    here, there = tune(cases, cases[:1], **kw), tune(cases, cases[:1], client=client, **kw)
    assert there.values == here.values and there.text == here.text
    assert (there.train_score, there.validation_score) == (here.train_score, here.validation_score)
    args = ["tune", "--movingai", str(movingai / "room-32-32-4.map"), "--count", "1"]
    args += ["--validation-count", "1", "--no-shipped", "--trials", "1", "--no-progress"]
    assert main(args + ["--scheduler", client.scheduler.address]) == 0


def group_value(g: int) -> list:
    return [g] * 1000


def group_row(value: list, i: int) -> dict:
    return {"group": value[0], "i": i}


def test_shared_values_are_released_once_their_last_run_is_done(client):
    """Forty groups of three runs, each group sharing one value: the client holds the
    values of the runs in flight and ahead (window and look-ahead), not all forty, and
    every run gets its own group's value."""
    from fuzzygk.comparison import _sweep_dask

    groups, per = 40, 3
    tasks = []
    for g in range(groups):
        value = sweep.Shared(f"grp-{g}", group_value, (g,))
        for i in range(per):
            n = len(tasks)
            tasks.append(sweep.Task(f"run-{n}", n, group_row, (value, i), {}))
    held, rows = [], {}

    def on_row(task, row):
        rows[task.key] = row
        held.append(sum(1 for k in client.futures if str(k).startswith("grp-")))

    _sweep_dask.run_dask(client, tasks, on_row)
    assert rows == {t.key: {"group": t.index // per, "i": t.index % per} for t in tasks}
    ahead = _sweep_dask._window(client) + _sweep_dask.LOOKAHEAD
    # a group stays held until its last run is in, which may come after later groups'
    assert max(held) <= ahead // per + 4 < groups
    assert not any(str(k).startswith("grp-") for k in client.futures)


def _threads_env():
    return os.environ.get("FUZZYGK_THREADS")


def _stealing_ms(dask_scheduler):
    return dask_scheduler.periodic_callbacks["stealing"].callback_time


def test_local_cluster_workers_plan_on_one_thread_each():
    """--workers N: each worker's distance transforms use one thread (the N workers fill
    the cores), and the scheduler steals work every 20 ms (a scenario's runs become ready
    together on the worker that computed its context)."""
    from fuzzygk.comparison import _sweep_dask

    with _sweep_dask.open_client(2) as c:
        assert set(c.run(_threads_env).values()) == {"1"}
        assert c.run_on_scheduler(_stealing_ms) == 20.0
    assert _threads_env() is None  # not left set in this process


def test_runs_share_one_task_prefix_so_the_scheduler_learns_their_length(client):
    """Dask learns a task's length per key prefix (``key_split``): the runs' keys (hex
    digests, each its own prefix) are submitted under one, ``run``, so the scheduler
    neither takes each for one of unknown length nor keeps a prefix per run."""
    from fuzzygk.comparison import _sweep_dask

    tasks = [sweep.Task(sweep.digest(["prefix", i]), i, group_row, ([i], i), {}) for i in range(30)]
    rows = {}
    _sweep_dask.run_dask(client, tasks, lambda task, row: rows.setdefault(task.key, row))
    assert rows == {t.key: {"group": t.index, "i": t.index} for t in tasks}
    prefixes = client.run_on_scheduler(lambda dask_scheduler: set(dask_scheduler.task_prefixes))
    assert "run" in prefixes
    assert not any(t.key in prefixes for t in tasks)
