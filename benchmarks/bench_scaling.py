"""How each stage of a Fuzzy-GK plan grows with the map: real maps upscaled to 256 ... 8192
cells a side, the robot scaled with them.

    python -m benchmarks.bench_scaling [--maps NAME ...] [--sizes 256 512 ...] [--repeat 5]
        [--quick] [--wall] [--docs [PAGE]] [--figure PATH]

Maps: MovingAI maps of ``data/movingai`` (default: Berlin_1_256, den312d, room-64-64-8,
warehouse-10-20-10-2-1, maze-128-128-2). Each is upscaled by the integer factor that brings
its longer side nearest each of ``--sizes`` (den312d, 65 x 81: factors 3, 6, 13, 25, 51,
101 for 256 ... 8192), each cell an ``s x s`` block. A size whose run would need more than
:data:`MEMORY_LIMIT` (estimated from the cells: :data:`BYTES_PER_CELL` and
:data:`BASE_BYTES`, from the 8192 x 8192 Berlin run of ``benchmarks.bench_big_maps``) is
skipped, and so is a factor another size of the map already gave.

The robot scales with the map as in ``benchmarks.bench_big_maps``: square, ``w`` original
cells wide (:data:`ROBOT_CELLS`: 5 on Berlin_1_256, bench_big_maps' robot, 10 x 10 cells at
512; on the others :data:`PASSAGE_SHARE` of the map's narrowest passage,
:func:`fuzzygk.comparison.scaling.narrowest_passage`), so ``w * s`` cells on the map
upscaled ``s`` times, with a maximum speed of ``w * s`` cells a step and a maximum
acceleration of ``0.3 w s``; its angles stay those of :class:`fuzzygk.robot.Robot`. Start
and goal: of the map's ``.scen`` entries whose start and goal hold the robot's disc and lie
in one 8-connected piece of the space that holds it on the map upscaled for 256, 512 and
1024 (:data:`CHECK_SIDES`), the longest (its optimal length); a cell (x, y) becomes the
centre of its block, ``(x s + (s - 1) / 2, y s + (s - 1) / 2)``; the start heading points
at the goal. The same entry on every size of a map, unless it does not fit there (the next
is taken; the table gives the entry).

Each (map, size) runs in a child process of its own, as bench_big_maps does: one plan to
warm up (numba's cache loads the kernels), then ``--repeat`` rounds (1 from 4096 up) of a
plan on a copy of the map (**new map**: a map no plan has seen, so each stage does its
whole work, the clearance map computed in the clearance stage) and a plan on the
scenario's map (**plan**: what the map keeps from earlier plans, such as its clearance map
:attr:`fuzzygk.maps.GridMap.clearance` computed when the scenario was checked, reused).
Printed per (map, size): the medians of each stage of the new-map plans
(``PlanSummary.stage_seconds``) and of both plans' totals, the counts of the new-map
plan's boundary points and markers, its guide search's segment tests and states expanded
(:func:`fuzzygk.guide.lazy_guide`'s stats, the search run again on the plan's nodes), the
steps, the child's peak resident set, and whether both plans reached the goal with the
same step table. The stage medians of the plans on the seen map are in the child's JSON
(``seen``), not printed.

Times are CPU seconds of the child (``time.process_time``, every thread of it: the
distance transform runs on up to 4 threads from 1 M cells); ``--wall`` times wall-clock.

``--docs [PAGE]`` writes the table into block ``scaling`` of ``docs/performance.md``
(``benchmarks._docs``) and draws the figure (``--figure``, default ``docs/scaling.png``):
log-log, seconds against cells, one panel per map with a line per stage and both plans,
a dotted line of slope 1 (time linear in cells), and a panel of the guide stage's time
against the markers, with lines of slope 1 and 2. ``--quick``: sizes 256, 512, 1024 and 2
rounds (a check that the script runs; the test suite calls it on one map and one size).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from benchmarks import _docs

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "data" / "movingai"
MAPS = ("Berlin_1_256", "den312d", "room-64-64-8", "warehouse-10-20-10-2-1", "maze-128-128-2")
SIZES = (256, 512, 1024, 2048, 4096, 8192)
QUICK_SIZES = (256, 512, 1024)
STAGE_NAMES = ("clearance", "boundary_points", "markers", "graph", "guide", "follow")
#: The stages drawn and tabled (graph is only the node array: microseconds).
SHOWN = ("clearance", "boundary_points", "markers", "guide", "follow")
#: Robot width in cells of the original map, where it is not :data:`PASSAGE_SHARE` of the
#: narrowest passage.
ROBOT_CELLS = {"Berlin_1_256": 5.0}
#: The robot's width as a share of the map's narrowest passage: a little under the half of
#: ``--scale auto``, so that the one-cell doors of room-64-64-8, 4 cells wide at 256, still
#: pass the robot's disc there.
PASSAGE_SHARE = 0.4
#: A size is skipped when its estimated peak resident set passes this.
MEMORY_LIMIT = 2 * 2**30
#: The estimate: the interpreter and the kernels, then bytes per cell of the upscaled map
#: (the 8192 x 8192 Berlin run peaks at 1444 MB resident: ~20 bytes a cell).
BASE_BYTES = 250 * 2**20
BYTES_PER_CELL = 22
#: A child that runs longer than this is stopped and its size reported as failed.
CHILD_TIMEOUT = 1800
#: The sides at which the start and goal are checked (the larger ones follow: the
#: clearance grows with the factor as the robot does).
CHECK_SIDES = (256, 512, 1024)


def factor(shape: tuple[int, int], side: int) -> int:
    """The upscale factor that brings the longer side of ``shape`` nearest ``side``."""
    return max(1, round(side / max(shape)))


def map_shape(name: str) -> tuple[int, int]:
    """(height, width) of a MovingAI map, from its header."""
    with open(MOVINGAI / f"{name}.map", encoding="utf-8") as f:
        head = dict(line.split() for line in (next(f), next(f), next(f)))
    return int(head["height"]), int(head["width"])


def estimated_bytes(cells: int) -> int:
    return BASE_BYTES + BYTES_PER_CELL * cells


def robot_cells(name: str) -> float:
    """Robot width in original cells (:data:`ROBOT_CELLS`, else :data:`PASSAGE_SHARE` of the
    narrowest passage)."""
    if name in ROBOT_CELLS:
        return ROBOT_CELLS[name]
    from fuzzygk.comparison.scaling import narrowest_passage
    from fuzzygk.maps import load_map

    return PASSAGE_SHARE * narrowest_passage(load_map(MOVINGAI / f"{name}.map").grid)


def _robot(w: float, s: int):
    from fuzzygk.robot import Robot

    k = w * s
    return Robot(length=k, width=k, max_speed=k, max_acceleration=0.3 * k)


def _candidates(name: str, w: float) -> list[int]:
    """Indices of the map's ``.scen`` entries whose start and goal hold the robot's disc and
    lie in one 8-connected piece of the space that holds it, on the map upscaled for the
    sides of :data:`CHECK_SIDES`; the longest (the entry's optimal length) first, file order
    among equals."""
    import numpy as np
    from scipy import ndimage

    from fuzzygk.clearance import clearance_map
    from fuzzygk.maps import load_map, load_movingai_scen
    from fuzzygk.search_space import point_clearance

    entries = load_movingai_scen(MOVINGAI / f"{name}.scen")
    ok = np.ones(len(entries), dtype=bool)
    for s in sorted({factor(map_shape(name), side) for side in CHECK_SIDES}):
        grid = load_map(MOVINGAI / f"{name}.map", upscale=s).grid
        need = _robot(w, s).half_diagonal
        c = clearance_map(grid)
        labels, _ = ndimage.label(c >= need, structure=np.ones((3, 3)))
        a = np.array([e.start for e in entries], dtype=float) * s + (s - 1) / 2
        b = np.array([e.goal for e in entries], dtype=float) * s + (s - 1) / 2
        ok &= (point_clearance(c, a) >= need) & (point_clearance(c, b) >= need)
        la = labels[a[:, 1].astype(int), a[:, 0].astype(int)]
        lb = labels[b[:, 1].astype(int), b[:, 0].astype(int)]
        ok &= (la == lb) & (la > 0)
    d = [e.optimal_length for e in entries]
    order = sorted(np.flatnonzero(ok).tolist(), key=lambda i: (-d[i], i))
    if not order:
        raise SystemExit(f"{name}: no .scen entry holds a robot {w:g} cells wide")
    return order


def _scenario(name: str, side: int):
    """The scenario of ``name`` upscaled for ``side``: (scenario, factor, robot width in
    original cells, index of its ``.scen`` entry)."""
    from fuzzygk.errors import ScenarioError
    from fuzzygk.maps import load_map, load_movingai_scen
    from fuzzygk.scenario import make_scenario

    w = robot_cells(name)
    h, wd = map_shape(name)
    s = factor((h, wd), side)
    entries = load_movingai_scen(MOVINGAI / f"{name}.scen")
    gmap = load_map(MOVINGAI / f"{name}.map", upscale=s, max_cells=h * wd * s * s)
    for i in _candidates(name, w):  # the first; the next only where it does not fit at s
        a = tuple(x * s + (s - 1) / 2 for x in entries[i].start)
        b = tuple(x * s + (s - 1) / 2 for x in entries[i].goal)
        heading = math.atan2(b[0] - a[0], b[1] - a[1])
        try:
            scn = make_scenario(
                gmap, a, b, _robot(w, s), start_heading=heading, name=f"{name}-x{s}"
            )
        except ScenarioError:
            continue
        return scn, s, w, i
    raise SystemExit(f"{name} x{s}: no .scen entry holds a robot {w * s:g} cells wide")


def _child(name: str, side: int, repeat: int, wall: bool) -> None:
    if not wall:  # before fuzzygk is imported: every stage clock reads CPU time
        time.perf_counter = time.process_time
    from dataclasses import replace

    from fuzzygk.guide import lazy_guide
    from fuzzygk.planner import _guide_start_heading, plan
    from fuzzygk.recorder import NULL_RECORDER

    t0 = time.perf_counter()
    scn, s, w, entry = _scenario(name, side)  # checking it computes the map's clearance
    t_scn = time.perf_counter() - t0

    def new_map():  # the same scenario on a copy of its map: nothing computed on it yet
        return replace(scn, map=replace(scn.map))

    plan(scn, recorder=NULL_RECORDER)  # warm-up
    times = {k: [] for k in (*STAGE_NAMES, "plan", "new_map")}
    seen = {k: [] for k in STAGE_NAMES}
    for _ in range(repeat):
        fresh = new_map()
        t0 = time.perf_counter()
        first = plan(fresh, recorder=NULL_RECORDER)
        times["new_map"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        res = plan(scn, recorder=NULL_RECORDER)
        times["plan"].append(time.perf_counter() - t0)
        for k in STAGE_NAMES:
            times[k].append(first.summary.stage_seconds.get(k, 0.0))
            seen[k].append(res.summary.stage_seconds.get(k, 0.0))
    out = {k: statistics.median(v) for k, v in times.items()}
    out["seen"] = {k: statistics.median(v) for k, v in seen.items()}
    sp = first.search
    stats = {"pair_tests": 0, "expanded": 0}
    if sp is not None:  # the new-map plan's guide search again, for its counters
        heading = _guide_start_heading(scn)
        _, _, stats = lazy_guide(
            sp.clearance, scn.robot, sp.graph.nodes, heading, grid=scn.map.grid
        )
    h, wd = scn.map.grid.shape
    out.update(
        map=name,
        side=side,
        factor=s,
        robot=w * s,
        entry=entry,
        width=wd,
        height=h,
        cells=h * wd,
        repeat=repeat,
        scenario=t_scn,
        success=bool(res.success and first.success),
        same=res.table.to_polars().equals(first.table.to_polars()),
        steps=res.steps,
        n_boundary=len(sp.boundary.points) if sp else 0,
        n_markers=len(sp.markers.points) if sp else 0,
        pair_tests=stats["pair_tests"],
        expanded=stats["expanded"],
        maxrss=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    )
    print(json.dumps(out))


def _ms(v: float) -> str:
    return f"{1e3 * v:.2f}" if v < 0.01 else f"{1e3 * v:.1f}" if v < 0.1 else f"{1e3 * v:.0f}"


HEAD = (
    f"{'map':24s} {'W x H':>11s} {'cells':>9s} "
    + " ".join(f"{k[:9]:>9s}" for k in (*SHOWN, "plan", "new map"))
    + f" {'boundary':>8s} {'markers':>7s} {'tests':>8s} {'expanded':>8s} {'steps':>5s}"
    + f" {'rss MB':>6s}"
)


def _row(d: dict) -> str:
    ms = " ".join(f"{1e3 * d[k]:9.1f}" for k in (*SHOWN, "plan", "new_map"))
    ok = "ok" if d["success"] and d["same"] else "FAIL"
    return (
        f"{d['map']:24s} {d['width']:>5d}x{d['height']:<5d} {d['cells']:9d} {ms}"
        f" {d['n_boundary']:8d} {d['n_markers']:7d} {d['pair_tests']:8d} {d['expanded']:8d}"
        f" {d['steps']:5d} {d['maxrss'] / 2**20:6.0f} {ok}"
    )


def docs_table(results: list[dict]) -> str:
    """The table of block ``scaling``: one row per map and size."""
    head = ["map", "size (x upscaled)", "cells", "robot, .scen entry (0-based)"]
    head += ["clearance", "boundary points", "markers"]
    head += ["guide", "follow", "plan", "new map", "boundary points (n)", "markers (n)"]
    head += ["pair tests", "states expanded", "steps", "goal reached, same steps"]
    rows = []
    for d in results:
        rows.append(
            [
                d["map"],
                f"{d['width']} x {d['height']} (x{d['factor']})",
                f"{d['cells'] / 1e6:.2f} M",
                f"{d['robot']:g} cells, {d['entry']}",
                *(_ms(d[k]) for k in SHOWN),
                _ms(d["plan"]),
                _ms(d["new_map"]),
                f"{d['n_boundary']:,}",
                f"{d['n_markers']:,}",
                f"{d['pair_tests']:,}",
                f"{d['expanded']:,}",
                d["steps"],
                "yes" if d["success"] and d["same"] else "NO",
            ]
        )
    return _docs.table(head, rows)


#: Colour and label of each line of the figure.
STYLE = {
    "clearance": ("tab:blue", "clearance"),
    "boundary_points": ("tab:orange", "boundary points"),
    "markers": ("tab:green", "markers"),
    "guide": ("tab:red", "guide (search + pull)"),
    "follow": ("tab:purple", "follow"),
    "plan": ("black", "plan, seen map"),
    "new_map": ("tab:gray", "plan, new map"),
}


def figure(results: list[dict], path: Path, clock: str = "CPU") -> None:
    """Draw the log-log figure of ``results`` into ``path`` (written aside, renamed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    from fuzzygk.recorders.outputs import atomic

    maps = list(dict.fromkeys(d["map"] for d in results))
    n = len(maps) + 1
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    fig = plt.figure(figsize=(4.6 * ncols, 3.9 * nrows + 0.6), layout="constrained")
    first = None
    cells = [d["cells"] for d in results]
    xlim = (min(cells) / 1.6, max(cells) * 1.6)
    for i, name in enumerate(maps):
        ax = fig.add_subplot(nrows, ncols, i + 1, sharex=first, sharey=first)
        first = first or ax
        rows = sorted((d for d in results if d["map"] == name), key=lambda d: d["cells"])
        x = [d["cells"] for d in rows]
        for key, (colour, label) in STYLE.items():
            y = [max(d[key], 1e-6) for d in rows]
            dashed = key == "new_map"
            ax.plot(
                x, y, "--" if dashed else "-", marker="o", ms=3.5, color=colour, label=label,
                lw=2.2 if key == "plan" else 1.4,
            )  # fmt: skip
        # slope 1 through the new-map plan's largest size: time linear in cells
        x0, y0 = rows[-1]["cells"], rows[-1]["new_map"]
        ax.plot(xlim, [y0 * xlim[0] / x0, y0 * xlim[1] / x0], ":", color="0.55", lw=1.2,
                label="linear in cells (slope 1)")  # fmt: skip
        r = rows[0]
        w = r["robot"] / r["factor"]
        ax.set_title(f"{name} (robot {w:g} original cells wide)", fontsize=9.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="major", alpha=0.3)
        ax.set_xlabel("map cells (upscaled)")
        ax.set_ylabel(f"{clock} seconds (median)")
    ax.set_xlim(*xlim)
    ys = [max(d[k], 1e-6) for d in results for k in STYLE]
    ax.set_ylim(min(ys) / 2, max(ys) * 2)
    handles, labels = first.get_legend_handles_labels()
    ax = fig.add_subplot(nrows, ncols, len(maps) + 1)
    sides = sorted({d["side"] for d in results})
    palette = plt.get_cmap("Dark2").colors  # not the stages' colours
    for name, colour in zip(maps, palette * (len(maps) // len(palette) + 1)):
        rows = sorted((d for d in results if d["map"] == name), key=lambda d: d["cells"])
        x = [d["n_markers"] for d in rows]
        y = [max(d["guide"], 1e-6) for d in rows]
        ax.plot(x, y, "-", color=colour, lw=0.8, alpha=0.6)
        size = [12 + 70 * sides.index(d["side"]) / max(len(sides) - 1, 1) for d in rows]
        ax.scatter(x, y, s=size, color=colour, label=name, alpha=0.8, edgecolors="none")
    mk = [d for d in results if d["n_markers"] > 0]
    if mk:
        lo = min(d["n_markers"] for d in mk) / 1.5
        hi = max(d["n_markers"] for d in mk) * 1.5
        # through the points' centre (means of the logarithms)
        x0 = math.exp(statistics.fmean(math.log(d["n_markers"]) for d in mk))
        y0 = math.exp(statistics.fmean(math.log(max(d["guide"], 1e-6)) for d in mk))
        for p, style in ((1, ":"), (2, "-.")):
            ys = [y0 * (lo / x0) ** p, y0 * (hi / x0) ** p]
            ax.plot([lo, hi], ys, style, color="0.55", lw=1.2, label=f"slope {p}")
        ax.set_xlim(lo, hi)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="major", alpha=0.3)
    ax.set_title(
        f"guide against markers (dot size: side, {sides[0]} ... {sides[-1]})", fontsize=9.5
    )
    ax.set_xlabel("markers (graph nodes - 2)")
    ax.set_ylabel(f"guide {clock} seconds (median)")
    ax.legend(fontsize=7.5, loc="upper left")
    fig.legend(handles, labels, loc="outside upper center", ncols=len(labels), fontsize=8.5)
    with atomic(path, option="--figure") as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--maps", nargs="+", default=list(MAPS), metavar="NAME")
    ap.add_argument("--sizes", type=int, nargs="+", metavar="SIDE")
    ap.add_argument("--repeat", type=int, help="rounds below 4096 (median); default 5, 2 --quick")
    ap.add_argument("--quick", action="store_true", help="sizes 256, 512, 1024, 2 rounds")
    ap.add_argument("--wall", action="store_true", help="wall-clock times, not CPU times")
    ap.add_argument(
        "--figure",
        type=Path,
        metavar="PATH",
        help="draw the figure into PATH (default docs/scaling.png with --docs)",
    )
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    _docs.add_option(ap, _docs.DOCS / "performance.md", "scaling")
    args = ap.parse_args()
    repeat = args.repeat if args.repeat is not None else (2 if args.quick else 5)
    if repeat < 1:
        ap.error(f"--repeat: {repeat} must be at least 1")
    if args.child:
        return _child(args.child[0], int(args.child[1]), repeat, args.wall)
    for name in args.maps:
        for ext in (".map", ".scen"):
            if not (MOVINGAI / f"{name}{ext}").is_file():
                ap.error(f"--maps: {MOVINGAI / (name + ext)} does not exist")
    sizes = args.sizes or (QUICK_SIZES if args.quick else SIZES)
    if min(sizes) < 1:
        ap.error(f"--sizes: {min(sizes)} is not a positive side")
    fig_path = args.figure or (_docs.DOCS / "scaling.png" if args.docs else None)
    start, results, missing, t_run = _docs.load(), [], [], time.monotonic()
    clock = "wall" if args.wall else "CPU"
    print(f"ms {clock}, medians; stages and counts of the new-map plans")
    print(HEAD, flush=True)
    for name in args.maps:
        shape, done_factors = map_shape(name), set()
        for side in sizes:
            s = factor(shape, side)
            cells = shape[0] * shape[1] * s * s
            if s in done_factors:
                continue
            done_factors.add(s)
            if estimated_bytes(cells) > MEMORY_LIMIT:
                need = estimated_bytes(cells) / 2**30
                print(f"{name:24s} {side}: skipped ({cells:,} cells, ~{need:.1f} GB)")
                missing.append(f"{name} {side} skipped (~{need:.1f} GB)")
                continue
            rep = repeat if side < 4096 else 1
            cmd = [sys.executable, "-m", "benchmarks.bench_scaling", "--child", name, str(side)]
            cmd += ["--repeat", str(rep)] + (["--wall"] if args.wall else [])
            try:
                done = subprocess.run(
                    cmd, capture_output=True, text=True, cwd=ROOT, timeout=CHILD_TIMEOUT
                )
            except subprocess.TimeoutExpired:
                print(f"{name:24s} {side}: stopped after {CHILD_TIMEOUT} s")
                missing.append(f"{name} {side} stopped after {CHILD_TIMEOUT} s")
                continue
            if done.returncode != 0:
                print(f"{name:24s} {side}: failed:\n{done.stderr[-2000:]}")
                why = (done.stderr.strip().splitlines() or ["no message"])[-1]
                missing.append(f"{name} {side} failed ({why[:200]})")
                continue
            d = json.loads(done.stdout.strip().splitlines()[-1])
            results.append(d)
            print(_row(d), flush=True)
    print(f"run time {time.monotonic() - t_run:.0f} s wall; load average {os.getloadavg()}")
    if not results:
        raise SystemExit("no size was measured")
    if fig_path is not None:
        figure(results, fig_path, clock)
    if args.docs:
        clock_words = "wall-clock" if args.wall else "CPU"
        body = docs_table(results)
        if fig_path is not None:
            rel = os.path.relpath(Path(fig_path).resolve(), Path(args.docs).resolve().parent)
            body = f"![stage times against map cells, log-log]({Path(rel).as_posix()})\n\n" + body
        body += (
            f"\n\nms of {clock_words} time, medians of {repeat} rounds below 4096 "
            "(1 from 4096 up); stages and counts of the plans on a new map."
        )
        if missing:
            body += " Not measured: " + "; ".join(missing) + "."
        _docs.publish(args.docs, "scaling", body, "benchmarks.bench_scaling", start_load=start)


if __name__ == "__main__":
    main()
