"""First run and warm run of ``fuzzygk plan maps/env1.yaml`` as a whole process.

    python benchmarks/bench_first_run.py [--repeat 5] [--breakdown] [--host]

(i) the first runs with ``NUMBA_CACHE_DIR`` pointed at an empty folder (the shipped
pre-compiled kernels are unpacked into it, ``fuzzygk/_numba.py``; what they do not cover
compiles), (ii) the warm run with that cache filled, both as wall time and as CPU time (user
+ system; steadier than wall time when other processes share the cores), medians of
``--repeat`` runs. ``--host`` sets ``FUZZYGK_NUMBA_CPU=host``: code for this machine's CPU,
the shipped kernels not used, so the first run compiles every kernel (one first run only:
it takes some 20 s). With ``--breakdown``, instead: the compile time of each kernel (numba's
compile events, exclusive of the kernels it calls), the kernels called from Python, and
each stage's time in a first-run process.

Targets (issue 14): first run <= 5 s, warm run <= 0.7 s.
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

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "maps" / "env1.yaml"
CMD = [sys.executable, "-m", "fuzzygk.cli", "plan", str(SCENARIO), "--rows", "0"]


def _env(cache_dir, host=False):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    # Python's own cache too, as on a user's machine: the first run writes the modules'
    # bytecode, the warm runs read it (PYTHONDONTWRITEBYTECODE, set in some sandboxes, would
    # have every run compile the changed modules from source)
    for name in (
        "FUZZYGK_NUMBA_CPU",
        "FUZZYGK_NUMBA_CACHE",
        "NUMBA_CPU_NAME",
        "PYTHONDONTWRITEBYTECODE",
    ):
        env.pop(name, None)
    if host:
        env["FUZZYGK_NUMBA_CPU"] = "host"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


def _run(cmd, env):
    """Wall seconds and CPU seconds (user + system) of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def _breakdown_child() -> None:
    """In a child with an empty cache: per-kernel compile seconds and per-stage seconds."""
    from numba.core import event

    sys.path.insert(0, str(ROOT))
    t0 = time.perf_counter()
    with event.install_recorder("numba:compile") as rec:
        from fuzzygk.planner import plan
        from fuzzygk.scenario import load_scenario

        t_import = time.perf_counter() - t0
        res = plan(load_scenario(SCENARIO))
    total = time.perf_counter() - t0
    from fuzzygk import _numba

    stack, own, top = [], {}, set()
    for ts, ev in rec.buffer:
        name = ev.data["dispatcher"].py_func.__module__.rsplit(".", 1)[-1]
        name += "." + ev.data["dispatcher"].py_func.__name__
        if ev.is_start:
            if not stack:
                top.add(name)
            stack.append([name, ts, 0.0])
        else:
            nm, start, inner = stack.pop()
            span = ts - start
            own[nm] = own.get(nm, 0.0) + span - inner
            if stack:
                stack[-1][2] += span
    out = {
        "import": t_import,
        "total": total,
        "stages": dict(res.summary.stage_seconds),
        "compile": own,
        "entry": sorted(top),
        "cpu": _numba.numba.config.CPU_NAME or "host",
        "compiling": _numba.CACHE_IS_NEW,
    }
    print(json.dumps(out))


def _breakdown(host: bool) -> None:
    with tempfile.TemporaryDirectory() as cache:
        cmd = [sys.executable, __file__, "--child"]
        wall, cpu, out = _run(cmd, _env(cache, host))
    data = json.loads(out.strip().splitlines()[-1])
    print(f"first-run process (in-process breakdown): wall {wall:.2f} s, cpu {cpu:.2f} s")
    print(f"  imports {data['import']:.2f} s, import + plan {data['total']:.2f} s")
    shipped = "not used (compiling)" if data["compiling"] else "unpacked"
    print(f"  code for CPU {data['cpu']}, shipped kernels {shipped}")
    stages = ", ".join(f"{k} {v:.2f}" for k, v in data["stages"].items())
    print(f"  stages (s, compile included): {stages}")
    comp = sorted(data["compile"].items(), key=lambda kv: -kv[1])
    print(f"  compile (s, own time, {len(comp)} kernels, sum {sum(v for _, v in comp):.2f}):")
    for name, sec in comp:
        if sec >= 0.05:
            print(f"    {sec:6.2f}  {name}")
    print(f"  called from Python ({len(data['entry'])}): {', '.join(data['entry'])}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--breakdown", action="store_true", help="instead: per-kernel compile and stage times"
    )
    ap.add_argument(
        "--host", action="store_true", help="code for this CPU, no shipped kernels (all compile)"
    )
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return _breakdown_child()
    if args.breakdown:
        return _breakdown(args.host)
    first, warm = [], []
    for _ in range(1 if args.host else args.repeat):
        with tempfile.TemporaryDirectory() as cache:
            first.append(_run(CMD, _env(cache, args.host))[:2])
            if not warm:
                warm = [_run(CMD, _env(cache, args.host))[:2] for _ in range(args.repeat)]
    what = "every kernel compiles" if args.host else "shipped kernels"
    _report(f"first run (empty NUMBA_CACHE_DIR, {what})", first)
    _report("warm run", warm)


def _report(label, runs) -> None:
    walls, cpus = zip(*runs)
    print(
        f"{label}: median wall {statistics.median(walls):.2f} s (min {min(walls):.2f}), "
        f"median cpu {statistics.median(cpus):.2f} s over {len(runs)} runs"
    )


if __name__ == "__main__":
    main()
