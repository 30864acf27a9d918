"""Sweeps on Dask: speed-up, overhead per task, memory per worker.

    python -m benchmarks.bench_sweep [--repeat 3] [--count 5] [--workers 2] [--maps a,b]
        [--skip command,control,warm,overhead] [--trivial 400] [--docs [PAGE]]

Three measures, each printed as medians over ``--repeat`` runs (the machine's load average
is printed beside them: on a shared machine the figures move with it):

* **command**: the whole ``fuzzygk bench`` command on the MovingAI sweep (the eight maps
  of ``data/movingai`` but orz900d, ``--scale auto``, ``--count`` entries each, the default
  planners and 5 seeds: 13 runs per scenario), serially and with ``--workers N``, each a
  fresh process, alternated; wall time, CPU time (user + system of the process and its
  children) and the speed-up (serial wall / parallel wall). The parallel figure includes
  starting the cluster and each worker's imports and warm-up.
* **warm**: the runs of the same sweep alone (:func:`fuzzygk.comparison.sweep.sweep`), in this
  process (warmed up) and on a LocalCluster of N workers already started and warmed;
  then each worker's resident memory (RSS) after the sweep, and the client's.
* **control**: the same runs without Dask, in one process, then every other run in each
  of two processes at once: what two processes gain on this machine at all (its load, and
  any slowing of one core by the other) apart from Dask.
* **overhead**: ``--trivial`` tasks that return a row at once, through the whole
  machinery (keys, submission, as_completed, the dataset written in batches), on the
  warm cluster; the wall time per task is the machinery's overhead per task.

``--docs`` writes the medians of the measures run into block ``sweep`` of
``docs/performance.md`` (``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks import _docs
from benchmarks.bench_robustness import MAPS as ROBUSTNESS_MAPS
from benchmarks.bench_robustness import MOVINGAI, map_names

REPO = Path(__file__).resolve().parents[1]

#: The robustness benchmark's maps but orz900d.
MAPS = tuple(m for m in ROBUSTNESS_MAPS if m != "orz900d")


def bench_argv(args) -> list[str]:
    argv = ["bench", "--scale", "auto", "--count", str(args.count), "--no-progress"]
    for name in map_names(args.maps, MAPS):
        argv += ["--movingai", str(MOVINGAI / f"{name}.map")]
    return argv


def _load() -> str:
    return "load {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _command(argv: list[str]) -> tuple[float, float]:
    """(wall, cpu) seconds of ``python -m fuzzygk.cli *argv`` in a fresh process."""
    cpu0, t0 = _child_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-m", "fuzzygk.cli", *argv], check=True, capture_output=True)
    return time.perf_counter() - t0, _child_cpu() - cpu0


def command(args) -> list[tuple[str, str]]:
    argv = bench_argv(args)
    print(f"command: fuzzygk {' '.join(argv)} [--workers {args.workers}]")
    serial, par = [], []
    for i in range(args.repeat):
        serial.append(_command(argv))
        par.append(_command([*argv, "--workers", str(args.workers)]))
        print(
            f"  run {i + 1}: serial {serial[-1][0]:.1f} s (cpu {serial[-1][1]:.1f} s), "
            f"{args.workers} workers {par[-1][0]:.1f} s (cpu {par[-1][1]:.1f} s); {_load()}"
        )
    s = statistics.median(w for w, _ in serial)
    p = statistics.median(w for w, _ in par)
    ratios = [a[0] / b[0] for a, b in zip(serial, par)]
    print(
        f"  median wall: serial {s:.1f} s, {args.workers} workers {p:.1f} s: speed-up "
        f"{s / p:.2f} x (per pair: {', '.join(f'{r:.2f}' for r in ratios)})"
    )
    return [
        (
            f"the whole command, serial / `--workers {args.workers}`, wall",
            f"{s:.1f} s / {p:.1f} s: **{s / p:.2f} x** ({min(ratios):.2f}-{max(ratios):.2f})",
        )
    ]


def _tasks(args):
    import math

    from fuzzygk.cli.bench import MOVINGAI_ROBOT
    from fuzzygk.comparison.movingai import movingai_scenarios
    from fuzzygk.comparison.registry import RunOptions, default_names
    from fuzzygk.comparison.scaling import scale_of
    from fuzzygk.comparison.sweep import bench_tasks
    from fuzzygk.fuzzy import FuzzySystem
    from fuzzygk.maps import load_map
    from fuzzygk.robot import Robot

    r = dict(MOVINGAI_ROBOT)
    robot = Robot(max_rotation=math.radians(r.pop("max_rotation_deg")), **r)
    scenarios = []
    for name in map_names(args.maps, MAPS):
        m = MOVINGAI / f"{name}.map"
        k = scale_of("auto", load_map(m).grid, robot)
        sel = movingai_scenarios(m, m.with_suffix(".scen"), scale=k, robot=robot, count=args.count)
        scenarios += sel.scenarios
    options = RunOptions(fuzzy=FuzzySystem.from_toml())
    return bench_tasks(scenarios, default_names(), 5, options)


def _rss() -> int:
    import psutil

    return psutil.Process().memory_info().rss


def _cpu() -> float:
    """User + system CPU seconds of this process so far."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _timed(on, fn, *args, **kwargs) -> tuple[float, float, list[float]]:
    """(wall, this process's CPU, each worker's CPU of ``on``) of ``fn(...)``, s."""
    w0 = on.run(_cpu) if on is not None else {}
    c0, t0 = _cpu(), time.perf_counter()
    fn(*args, **kwargs)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    w1 = on.run(_cpu) if on is not None else {}
    return wall, cpu, [w1[k] - w0[k] for k in w0 if k in w1]


def warm(args, client) -> list[tuple[str, str]]:
    from fuzzygk.comparison.harness import row_schema
    from fuzzygk.comparison.sweep import sweep

    tasks = _tasks(args)
    schema = row_schema()
    print(f"warm: {len(tasks)} runs of the same sweep, cluster and this process warmed up")
    sweep(tasks[:13], schema)  # warms this process up (one scenario's runs)
    sweep(tasks[:26], schema, client=client)  # and every worker
    serial, par = [], []
    for i in range(args.repeat):
        serial.append(_timed(None, sweep, tasks, schema))
        par.append(_timed(client, sweep, tasks, schema, client=client))
        (sw, sc, _), (pw, pc, wc) = serial[-1], par[-1]
        print(
            f"  run {i + 1}: serial {sw:.1f} s (cpu {sc:.1f} s); {args.workers} workers "
            f"{pw:.1f} s (cpu: client {pc:.1f} s, workers "
            f"{' + '.join(f'{c:.1f}' for c in wc)} s); {_load()}"
        )
    s, p = statistics.median(r[0] for r in serial), statistics.median(r[0] for r in par)
    print(
        f"  median wall: serial {s:.1f} s, {args.workers} workers {p:.1f} s: speed-up {s / p:.2f} x"
    )
    sc = statistics.median(r[1] for r in serial)
    pc = statistics.median(r[1] + sum(r[2]) for r in par)
    busiest = statistics.median(max(r[2]) for r in par)
    print(
        f"  median cpu: serial {sc:.1f} s; {args.workers} workers {pc:.1f} s in all (client "
        f"included), busiest worker {busiest:.1f} s: overhead {100 * (pc / sc - 1):.0f} % "
        f"of cpu; speed-up bound on {args.workers} idle cores "
        f"{sc / max(busiest, pc / args.workers):.2f} x"
    )
    rss = client.run(_rss)
    mib = sorted(v / 2**20 for v in rss.values())
    print(
        f"  RSS per worker after the sweeps: {', '.join(f'{m:.0f}' for m in mib)} MiB "
        f"(median {statistics.median(mib):.0f} MiB); client (scheduler inside) "
        f"{_rss() / 2**20:.0f} MiB"
    )
    workers = sorted(sum(r[2]) / len(r[2]) for r in par)
    return [
        (
            f"the {len(tasks)} runs alone, cluster up and warm, serial / {args.workers} workers, "
            "wall",
            f"{s:.1f} s / {p:.1f} s: **{s / p:.2f} x**",
        ),
        (
            "cpu of those runs: serial; workers each; client with the scheduler",
            f"{sc:.1f} s; {statistics.median(workers):.1f} s; "
            f"{statistics.median(r[1] for r in par):.1f} s",
        ),
        (
            "memory (RSS) after the sweeps",
            f"{min(mib):.0f}-{max(mib):.0f} MiB per worker; client {_rss() / 2**20:.0f} MiB",
        ),
    ]


def _half(args, part: int | None) -> subprocess.Popen:
    """A fresh process printing the wall and cpu time of every other task of the sweep
    (``part`` 0 or 1; all: None), without Dask: the control."""
    code = (
        "import sys, time, resource, argparse\n"
        "from benchmarks import bench_sweep as b\n"
        "from fuzzygk.comparison.harness import row_schema\n"
        "from fuzzygk.comparison.sweep import sweep\n"
        f"args = argparse.Namespace(maps={args.maps!r}, count={args.count})\n"
        "tasks = b._tasks(args)\n"
        "sweep(tasks[:13], row_schema())\n"
        f"mine = tasks[{part!r}::2] if {part is not None} else tasks\n"
        "c0, t0 = b._cpu(), time.perf_counter()\n"
        "sweep(mine, row_schema())\n"
        "print(time.perf_counter() - t0, b._cpu() - c0)\n"
    )
    return subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, cwd=REPO
    )


def control(args) -> list[tuple[str, str]]:
    """The same runs in one plain process, then split over two at once (no Dask)."""
    print("control: the warm sweep's runs in one process, then half each in two at once")
    ones, twos = [], []
    for i in range(args.repeat):
        one = _half(args, None).communicate()[0].split()
        procs = [_half(args, 0), _half(args, 1)]
        two = [p.communicate()[0].split() for p in procs]
        w1, c1 = map(float, one)
        w2 = max(float(t[0]) for t in two)
        c2 = sum(float(t[1]) for t in two)
        print(
            f"  run {i + 1}: one process {w1:.1f} s (cpu {c1:.1f} s); two at once {w2:.1f} s "
            f"(cpu {c2:.1f} s in all, {100 * (c2 / c1 - 1):+.0f} %): {w1 / w2:.2f} x; {_load()}"
        )
        ones.append(w1)
        twos.append(w2)
    w1, w2 = statistics.median(ones), statistics.median(twos)
    ratios = [a / b for a, b in zip(ones, twos)]
    return [
        (
            "control, no Dask: the runs in one process, then half in each of two at once",
            f"{w1:.1f} s / {w2:.1f} s: {w1 / w2:.2f} x ({min(ratios):.2f}-{max(ratios):.2f})",
        )
    ]


def trivial_row(i: int) -> dict:
    """A task that does nothing but return its row."""
    return {"planner": "none", "value": float(i)}


def overhead(args, client) -> list[tuple[str, str]]:
    import polars as pl

    from fuzzygk.comparison.sweep import Task, digest, sweep

    schema = {"planner": pl.String, "value": pl.Float64}
    n = args.trivial
    print(f"overhead: {n} trivial tasks through the whole machinery, dataset written")
    walls, cpus, serial = [], [], []
    for rep in range(args.repeat):
        tasks = [
            Task(digest(["trivial", rep, i]), i, trivial_row, (i,), {"map": "-", "rule_base": "-"})
            for i in range(n)
        ]
        for where in ("serial", "dask"):
            with tempfile.TemporaryDirectory() as out:
                c = client if where == "dask" else None
                wall, cpu, wc = _timed(c, sweep, tasks, schema, out=out, client=c)
            if where == "serial":
                serial.append(wall / n)
                continue
            walls.append(wall / n)
            cpus.append((cpu + sum(wc)) / n)
        print(
            f"  run {rep + 1}: {args.workers} workers {1e3 * walls[-1]:.2f} ms wall and "
            f"{1e3 * cpus[-1]:.2f} ms cpu (client and workers) per task; serially "
            f"{1e3 * serial[-1]:.2f} ms; {_load()}"
        )
    print(
        f"  median per task: {1e3 * statistics.median(walls):.2f} ms wall, "
        f"{1e3 * statistics.median(cpus):.2f} ms cpu on {args.workers} workers; "
        f"{1e3 * statistics.median(serial):.2f} ms serially"
    )
    return [
        (
            f"overhead per task: {n} trivial tasks, dataset written, wall / cpu (client, "
            "scheduler, workers)",
            f"{1e3 * statistics.median(walls):.2f} ms / {1e3 * statistics.median(cpus):.2f} ms",
        )
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--count", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--maps", help="comma-separated map names (default: the eight)")
    ap.add_argument("--skip", default="", help="comma-separated: command, control, warm, overhead")
    ap.add_argument("--trivial", type=int, default=400)
    _docs.add_option(ap, _docs.DOCS / "performance.md", "sweep")
    args = ap.parse_args()
    skip = {s.strip() for s in args.skip.split(",") if s.strip()}
    start, rows = _docs.load(), []
    print(f"{os.cpu_count()} cores; {_load()} at the start")
    if "command" not in skip:
        rows += command(args)
    if "control" not in skip:
        rows += control(args)
    if {"warm", "overhead"} - skip:
        from fuzzygk.comparison._sweep_dask import open_client

        with open_client(args.workers) as client:
            if "warm" not in skip:
                rows += warm(args, client)
            if "overhead" not in skip:
                rows += overhead(args, client)
    if args.docs:
        body = _docs.table(["measure", "medians"], rows)
        body += f"\n\nMedians of {args.repeat} rounds of each measure."
        _docs.publish(args.docs, "sweep", body, "benchmarks.bench_sweep", start_load=start)


if __name__ == "__main__":
    main()
