"""Warm Fuzzy-GK plans on one MovingAI map upscaled to 512 ... 8192 cells a side.

    python -m benchmarks.bench_big_maps [--sizes 512 1024 2048 4096 8192] [--repeat 5]
        [--wall] [--docs [PAGE]]
    python -m benchmarks.bench_big_maps --diagnose 2048   # where the guide search goes

Berlin_1_256 (256 x 256) upscaled ``s = size / 256`` times (each cell an s x s block). The
robot and its speeds scale with the map: at 512 it is the default robot of
:class:`fuzzygk.robot.Robot` (10 x 10 cells, max speed 10, max acceleration 3; as in
``benchmarks.bench_guide``), at ``size`` all four are ``size / 512`` times that; its angles
stay. Start and goal: of the ``.scen`` entries
whose start and goal fit the robot at 512 and lie in one 8-connected piece of free
space for it, the farthest apart; a cell (x, y) becomes ``(x * s + (s - 1) / 2, ...)``
(the centre of its block), as in :mod:`fuzzygk.comparison.movingai`.

Each size runs in a child process of its own (so that its peak memory is its own): one plan
to warm up (numba's cache compiles the kernels once), then ``--repeat`` rounds (1 from 4096
up) of two warm plans: one on a copy of the map (**new map**: a map no plan has seen, its
clearance map computed in the plan's clearance stage), one on the scenario's map (**plan**:
its clearance map, :attr:`fuzzygk.maps.GridMap.clearance`, computed once per map when the
scenario was checked, is reused, as every later plan on a map does, with what the map keeps
from the plans before, :mod:`fuzzygk.memo`). Printed: the medians of each stage of the new-
map plans (``PlanSummary.stage_seconds``: each stage does its whole work), of the guide
stage of the others (**guide, map seen**), and of both totals, the peak of Python-tracked
memory during one plan of each kind (``tracemalloc``, numpy arrays included; arrays numba
allocates are not), the child's peak resident set (``ru_maxrss``, the map, the scenario and
everything), and "ok" when both plans reached the goal with the same step table.

Times are CPU seconds of the child (``time.process_time``; the planner's stage clocks are
pointed at it), steadier than wall time when other processes share the cores and equal to it
on an idle machine (the planner is single-threaded); ``--wall`` times wall-clock instead.

``--docs`` writes the medians into block ``big-maps`` of ``docs/performance.md``
(``benchmarks._docs``).

Target: a warm plan on 2048 x 2048 in at most 100 ms; clearance and boundary
points about linear in cells, the guide search well below linear. ``--diagnose SIZE``
prints the guide search's counts instead (states expanded, segment tests, nodes that were
current), with the segment tests timed again, visible and blocked apart.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

from benchmarks import _docs

ROOT = Path(__file__).resolve().parents[1]
BERLIN = ROOT / "data" / "movingai" / "Berlin_1_256"
STAGE_NAMES = ("clearance", "boundary_points", "markers", "graph", "guide", "follow")


def _endpoints():
    """Start and goal cells of the original map (see the module docstring)."""
    import numpy as np
    from scipy import ndimage

    from fuzzygk.clearance import clearance_map
    from fuzzygk.maps import load_map, load_movingai_scen
    from fuzzygk.search_space import point_clearance

    grid = load_map(BERLIN.with_suffix(".map"), upscale=2).grid
    need = 5.0 * 2**0.5  # the half diagonal of the 10 x 10 robot
    c = clearance_map(grid)
    labels, _ = ndimage.label(c >= need, structure=np.ones((3, 3)))
    best = None
    for s in load_movingai_scen(BERLIN.with_suffix(".scen")):
        a = np.array(s.start, dtype=float) * 2 + 0.5
        b = np.array(s.goal, dtype=float) * 2 + 0.5
        if point_clearance(c, [a, b]).min() < need:
            continue
        if labels[int(a[1]), int(a[0])] != labels[int(b[1]), int(b[0])]:
            continue
        d = float(np.hypot(*(a - b)))
        if best is None or d > best[0]:
            best = (d, tuple(s.start), tuple(s.goal))
    return best[1], best[2]


def _scenario(size: int):
    import math

    from fuzzygk.maps import load_map
    from fuzzygk.robot import Robot
    from fuzzygk.scenario import make_scenario

    s = size // 256
    k = size / 512
    start, goal = _endpoints()
    # 8192 x 8192 is over load_map's default limit (64 M cells): raise it, as --max-cells does
    gmap = load_map(BERLIN.with_suffix(".map"), upscale=s, max_cells=size * size)
    a = (start[0] * s + (s - 1) / 2, start[1] * s + (s - 1) / 2)
    b = (goal[0] * s + (s - 1) / 2, goal[1] * s + (s - 1) / 2)
    robot = Robot(length=10 * k, width=10 * k, max_speed=10 * k, max_acceleration=3 * k)
    heading = math.atan2(b[0] - a[0], b[1] - a[1])
    return make_scenario(gmap, a, b, robot, start_heading=heading, name=f"Berlin-{size}")


def _child(size: int, repeat: int, wall: bool) -> None:
    if not wall:  # before fuzzygk is imported: every stage clock reads CPU time
        time.perf_counter = time.process_time
    from dataclasses import replace

    from fuzzygk.planner import plan
    from fuzzygk.recorder import NULL_RECORDER

    t0 = time.perf_counter()
    scn = _scenario(size)  # checking it computes the map's clearance (GridMap.clearance)
    t_scn = time.perf_counter() - t0

    def new_map():  # the same scenario on a copy of its map: no clearance computed yet
        return replace(scn, map=replace(scn.map))

    res = plan(scn, recorder=NULL_RECORDER)  # warm-up
    peaks = []
    for s in (new_map(), scn):
        tracemalloc.start()
        res = plan(s, recorder=NULL_RECORDER)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    stages = {k: [] for k in (*STAGE_NAMES, "guide_seen", "total", "new_map")}
    for _ in range(repeat):
        fresh = new_map()
        t0 = time.perf_counter()
        first = plan(fresh, recorder=NULL_RECORDER)
        stages["new_map"].append(time.perf_counter() - t0)
        for k in STAGE_NAMES:
            stages[k].append(first.summary.stage_seconds.get(k, 0.0))
        t0 = time.perf_counter()
        res = plan(scn, recorder=NULL_RECORDER)
        stages["total"].append(time.perf_counter() - t0)
        stages["guide_seen"].append(res.summary.stage_seconds.get("guide", 0.0))
    out = {k: statistics.median(v) for k, v in stages.items()}
    out.update(
        scenario=t_scn,
        success=res.success and first.success,
        same=res.table.to_polars().equals(first.table.to_polars()),
        steps=res.steps,
        nodes=len(res.search.graph.nodes) if res.search else 0,
        peak_new_map=peaks[0],
        peak_traced=peaks[1],
        maxrss=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    )
    print(json.dumps(out))


def _diagnose(size: int) -> None:
    """Where the guide search spends its time: its counters, and the segment tests of
    every pair it tested, timed again in one compiled loop (visible and blocked apart)."""
    import numba
    import numpy as np

    from fuzzygk import _lazy_kernels as lz
    from fuzzygk import _visibility_kernels as vk
    from fuzzygk.planner import plan

    @numba.njit
    def tests(grid, clearance, nd, a, b, radius):
        n = 0
        for k in range(a.shape[0]):
            i, j = a[k], b[k]
            n += vk.segment_clear_kernel(
                grid, clearance, nd[i, 0], nd[i, 1], nd[j, 0], nd[j, 1], radius, 0.5
            )
        return n

    scn = _scenario(size)
    sp = plan(scn).search
    g, c, nd = np.ascontiguousarray(scn.map.grid).copy(), sp.clearance, sp.graph.nodes
    rad, h = 0.5 * scn.robot.width, scn.start_heading
    args = (g, c, nd, rad, vk.SAMPLE_SPACING, 0, 1, h, float(scn.robot.min_turning_radius))
    lz.lazy_guide_kernel(*args, lz.DETOUR_BUCKET, True)
    t0 = time.perf_counter()
    *_, vis, st = lz.lazy_guide_kernel(*args, lz.DETOUR_BUCKET, True)
    t_guide = time.perf_counter() - t0
    a, b = np.nonzero(np.triu(vis != 0))
    seen = vis[a, b] == vk.VISIBLE
    names = "expanded pair_tests current_nodes continuations relaxations pushed stale"
    print(f"size {size}: {len(nd)} nodes, guide search {1e3 * t_guide:.1f} ms;")
    print("  " + ", ".join(f"{k} {v}" for k, v in zip(names.split(), st.tolist())))
    lengths = np.hypot(*(nd[a] - nd[b]).T)
    for name, sel in (("visible", seen), ("blocked", ~seen)):
        aa, bb = a[sel].copy(), b[sel].copy()
        tests(g, c, nd, aa[:1], bb[:1], rad)
        t0 = time.perf_counter()
        tests(g, c, nd, aa, bb, rad)
        dt = time.perf_counter() - t0
        print(
            f"  {name}: {sel.sum()} pairs, mean length {lengths[sel].mean():.0f} cells, "
            f"tests {1e3 * dt:.1f} ms ({1e6 * dt / max(sel.sum(), 1):.2f} us each)"
        )


def _row(size: int, d: dict) -> str:
    ms = " ".join(f"{1e3 * d[k]:9.1f}" for k in (*STAGE_NAMES, "guide_seen", "total", "new_map"))
    mb = f"{d['peak_traced'] / 2**20:6.0f} {d['peak_new_map'] / 2**20:6.0f}"
    ok = "ok" if d["success"] and d["same"] else "FAIL"
    return f"{size:5d} {ms} {mb} {d['maxrss'] / 2**20:6.0f} {d['nodes']:6d} {d['steps']:5d} {ok}"


def docs_table(results: dict[int, dict]) -> str:
    """The table of block ``big-maps``: per size, the stages and both plans (ms), memory."""

    def ms(v):
        return f"{1e3 * v:.1f}" if v < 0.1 else f"{1e3 * v:.0f}"

    rows = []
    for size, d in results.items():
        stages = [ms(d[k]) for k in STAGE_NAMES if k != "graph"] + [ms(d["guide_seen"])]
        mb = f"{d['peak_traced'] / 2**20:.0f} / {d['peak_new_map'] / 2**20:.0f} MB"
        ok = "yes" if d["success"] and d["same"] else "NO"
        rss = f"{d['maxrss'] / 2**20:.0f} MB"
        rows.append([size, *stages, ms(d["total"]), ms(d["new_map"]), mb, rss, ok])
    head = ["size", "clearance", "boundary points", "markers", "guide", "follow"]
    head += ["guide, map seen", "plan"]
    head += ["new map", "traced peak: plan / new map", "resident", "goal reached, same steps"]
    return _docs.table(head, rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[512, 1024, 2048, 4096, 8192])
    ap.add_argument("--repeat", type=int, default=5, help="warm plans below 4096 (median)")
    ap.add_argument("--wall", action="store_true", help="wall-clock times, not CPU times")
    ap.add_argument("--diagnose", type=int, metavar="SIZE", help="the guide search's counts")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    _docs.add_option(ap, _docs.DOCS / "performance.md", "big-maps")
    args = ap.parse_args()
    if args.diagnose:
        if not args.wall:
            time.perf_counter = time.process_time
        return _diagnose(args.diagnose)
    if args.child:
        return _child(args.child, args.repeat, args.wall)
    start, results = _docs.load(), {}
    head = " ".join(f"{k[:9]:>9}" for k in (*STAGE_NAMES, "guide seen", "plan", "new map"))
    clock = "wall" if args.wall else "cpu"
    print(f"ms {clock}, medians; traced MB of a plan on the map, on a new map; peak RSS MB")
    print(f" size {head} traced    new    rss  nodes steps")
    for size in args.sizes:
        rep = args.repeat if size < 4096 else 1
        cmd = [sys.executable, "-m", "benchmarks.bench_big_maps", "--child", str(size)]
        cmd += ["--repeat", str(rep)]
        cmd += ["--wall"] if args.wall else []
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if done.returncode != 0:
            print(f"{size:5d} failed:\n{done.stderr[-2000:]}")
            continue
        d = results[size] = json.loads(done.stdout.strip().splitlines()[-1])
        print(_row(size, d), f" scenario {d['scenario']:.1f} s", flush=True)
    if args.docs:
        clock = "wall-clock" if args.wall else "CPU"
        body = docs_table(results) + (
            f"\n\nms of {clock} time, medians of {args.repeat} rounds below 4096 (1 from 4096 up)."
        )
        _docs.publish(args.docs, "big-maps", body, "benchmarks.bench_big_maps", start_load=start)


if __name__ == "__main__":
    main()
