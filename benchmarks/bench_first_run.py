"""First run and warm run of ``fuzzygk plan maps/env1.yaml --rows 0`` as a whole process.

    python -m benchmarks.bench_first_run [--cold 2] [--warm 3] [--python EXE ...]
        [--markdown FILE] [--docs [PAGE]] [--breakdown]

The first run starts with an empty numba cache (``NUMBA_CACHE_DIR`` pointed at a new
temporary folder, so every kernel compiles); the warm run finds that folder filled. Each is
timed as wall seconds and as CPU seconds (user + system; steadier than wall time when other
processes share the cores), medians of ``--cold`` and ``--warm`` runs, with the load average
before and after, for this Python or each ``--python`` given (an interpreter with the
package installed). ``--markdown FILE`` also writes the table for ``python -m
tools.docs_table``; ``--docs`` writes it into its block of ``docs/performance.md``
(``benchmarks._docs``).

With ``--breakdown``, instead: in one first-run process, each kernel's compile seconds
(numba's compile events, exclusive of the kernels it calls) and each stage's seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks import _docs

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "maps" / "env1.yaml"
CMD = [sys.executable, "-m", "fuzzygk.cli", "plan", str(SCENARIO), "--rows", "0"]


def _env(cache_dir) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    # Python's own cache too, as on a user's machine: the first run writes the modules'
    # bytecode, the warm runs read it
    for name in ("FUZZYGK_NUMBA_CACHE", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"):
        env.pop(name, None)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _run(cmd, env, cwd) -> tuple[float, float, str]:
    """Wall seconds, CPU seconds (user + system) and stdout of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def _breakdown_child() -> None:
    """In a child with an empty cache: per-kernel compile seconds and per-stage seconds."""
    from numba.core import event

    t0 = time.perf_counter()
    with event.install_recorder("numba:compile") as rec:
        from fuzzygk.planner import plan
        from fuzzygk.scenario import load_scenario

        t_import = time.perf_counter() - t0
        res = plan(load_scenario(SCENARIO))
    stack, own = [], {}
    for ts, ev in rec.buffer:
        func = ev.data["dispatcher"].py_func
        name = f"{func.__module__.removeprefix('fuzzygk.')}.{func.__qualname__}"
        if ev.is_start:
            stack.append([name, ts, 0.0])
            continue
        name, start, inner = stack.pop()
        own[name] = own.get(name, 0.0) + (ts - start) - inner
        if stack:
            stack[-1][2] += ts - start
    stages = dict(res.summary.stage_seconds)
    total = time.perf_counter() - t0
    print(json.dumps({"import": t_import, "total": total, "stages": stages, "compile": own}))


def _breakdown() -> None:
    with tempfile.TemporaryDirectory() as cache:
        cmd = [sys.executable, "-m", "benchmarks.bench_first_run", "--child"]
        wall, cpu, out = _run(cmd, _env(cache), ROOT)
    data = json.loads(out.strip().splitlines()[-1])
    print(f"first-run process: wall {wall:.2f} s, cpu {cpu:.2f} s")
    print(f"  imports {data['import']:.2f} s, import + plan {data['total']:.2f} s")
    stages = ", ".join(f"{k} {v:.2f}" for k, v in data["stages"].items())
    print(f"  stages (s, compiling included): {stages}")
    comp = sorted(data["compile"].items(), key=lambda kv: -kv[1])
    print(f"  compile (s, own time, {len(comp)} functions, sum {sum(v for _, v in comp):.2f}):")
    for name, sec in comp[:20]:
        print(f"    {sec:6.2f}  {name}")


def _load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def _measure(python: str, n_cold: int, n_warm: int) -> dict:
    """The first and warm runs of ``fuzzygk plan`` under interpreter ``python``."""
    cmd = [python, *CMD[1:]]
    about = [
        python,
        "-c",
        "import platform, numba; print(platform.python_version(), numba.__version__)",
    ]
    version, numba_version = subprocess.run(about, capture_output=True, text=True).stdout.split()
    load = [_load()]
    with tempfile.TemporaryDirectory() as tmp:  # also the runs' folder: the package as installed
        cold = [_run(cmd, _env(Path(tmp) / f"cache{k}"), tmp)[:2] for k in range(n_cold)]
        warm = [_run(cmd, _env(Path(tmp) / "cache0"), tmp)[:2] for _ in range(n_warm)]
    load.append(_load())
    return {"python": version, "numba": numba_version, "cold": cold, "warm": warm, "load": load}


def _median(runs, k=0) -> float:
    return statistics.median(r[k] for r in runs)


def _markdown(results) -> str:
    rows = [
        "| Python | numba | first run (empty cache: every kernel compiles) | warm run "
        "| load average (1/5/15 min) before, after |",
        "|---|---|---|---|---|",
    ]
    for r in results:
        cold, warm = r["cold"], r["warm"]
        rows.append(
            f"| {r['python']} | {r['numba']} | {_median(cold):.1f} s ({_median(cold, 1):.1f} s "
            f"cpu; median of {len(cold)}) | {_median(warm):.2f} s ({_median(warm, 1):.2f} s cpu; "
            f"median of {len(warm)}) | {r['load'][0]}, {r['load'][1]} |"
        )
    return "\n".join(rows) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cold", type=int, default=2, help="first runs, each with an empty cache")
    ap.add_argument("--warm", type=int, default=3, help="warm runs")
    ap.add_argument(
        "--python", action="append", help="the interpreter to measure (repeatable; this one)"
    )
    ap.add_argument("--markdown", type=Path, help="also write the table (tools.docs_table)")
    _docs.add_option(ap, _docs.DOCS / "performance.md", "first-run")
    ap.add_argument("--breakdown", action="store_true", help="instead: per-kernel compile times")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return _breakdown_child()
    if args.breakdown:
        return _breakdown()
    results, start = [], _docs.load()
    for python in args.python or [sys.executable]:
        results.append(r := _measure(python, max(1, args.cold), args.warm))
        print(f"Python {r['python']}, numba {r['numba']}, {os.cpu_count()} CPUs")
        _report("  first run (empty NUMBA_CACHE_DIR: every kernel compiles)", r["cold"])
        _report("  warm run (kernels cached)", r["warm"])
        print(f"  load average (1/5/15 min) before, after: {r['load'][0]}, {r['load'][1]}")
    if args.markdown:
        args.markdown.write_text(_markdown(results))
    if args.docs:
        _docs.publish(
            args.docs,
            "first-run",
            _markdown(results),
            "benchmarks.bench_first_run",
            start_load=start,
        )


def _report(label, runs) -> None:
    walls, cpus = zip(*runs)
    print(
        f"{label}: median wall {statistics.median(walls):.2f} s (min {min(walls):.2f}, max "
        f"{max(walls):.2f}), median cpu {statistics.median(cpus):.2f} s over {len(runs)} runs"
    )


if __name__ == "__main__":
    main()
