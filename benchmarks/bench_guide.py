"""Per-stage times of the search space (paper section 3) on every scenario in maps/ and on
Berlin_1_256 upscaled 2x.

Run from the repo root::

    python -m benchmarks.bench_guide [--repeat 15] [--full-graph] [--docs [PAGE]]

Each case is run once to compile the kernels (numba caches them on disk), then
``--repeat`` warm runs; the medians of each stage are printed with the counts of boundary
points, raw markers, kept markers and edges. By default the guide search tests visibility
lazily: ``graph`` is then only the node array, ``guide`` the whole search with its segment
tests, and ``edges`` the visible pairs it found (``complete=False``), with the number of
segment tests it made (``tests``). ``--full-graph`` times the complete visibility graph
and the search over it instead. Visibility and the markers' fit are exact (the occupancy
grid is passed: :func:`fuzzygk.search_space.segment_clear`). ``--docs`` writes the medians
and counts into block ``search-space`` of ``docs/performance.md`` (``benchmarks._docs``).

Berlin 512 x 512: the MovingAI map upscaled 2x (each cell a 2 x 2 block), robot 10 x 10.
Start and goal: from the ``.scen`` entries, cell (x, y) becomes cell (2x, 2y); of the
entries whose start and goal both have clearance >= the robot's half diagonal and lie in
the same 8-connected component of {clearance >= half diagonal}, the one with the farthest
apart start and goal (straight-line distance).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from benchmarks import _docs
from fuzzygk.clearance import clearance_map
from fuzzygk.guide import lazy_guide
from fuzzygk.maps import load_map, load_movingai_scen
from fuzzygk.robot import Robot
from fuzzygk.search_space import point_clearance
from fuzzygk.stages import STAGES, build_search_space

ROOT = Path(__file__).resolve().parents[1]

BERLIN = Path(__file__).resolve().parents[1] / "data" / "movingai" / "Berlin_1_256"


def berlin_case():
    grid = load_map(BERLIN.with_suffix(".map"), upscale=2).grid
    robot = Robot(length=10, width=10)
    c = clearance_map(grid)
    labels, _ = ndimage.label(c >= robot.half_diagonal, structure=np.ones((3, 3)))
    best = None
    for s in load_movingai_scen(BERLIN.with_suffix(".scen")):
        a = np.array(s.start, dtype=float) * 2
        b = np.array(s.goal, dtype=float) * 2
        if point_clearance(c, [a, b]).min() < robot.half_diagonal:
            continue
        la, lb = labels[int(a[1]), int(a[0])], labels[int(b[1]), int(b[0])]
        if la != lb:
            continue
        d = float(np.hypot(*(a - b)))
        if best is None or d > best[0]:
            best = (d, tuple(a), tuple(b))
    _, start, goal = best
    heading = float(np.arctan2(goal[0] - start[0], goal[1] - start[1]))
    return "Berlin_1_256 x2", grid, robot, start, goal, heading


def scenario_cases():
    try:
        from fuzzygk.scenario import load_scenario
    except ImportError:
        return []
    out = []
    for path in sorted((ROOT / "maps").glob("*.yaml")):
        s = load_scenario(path)
        out.append((s.name, np.asarray(s.map.grid), s.robot, s.start, s.goal, s.start_heading))
    return out


def run(case, repeat: int, full_graph: bool) -> dict:
    name, grid, robot, start, goal, heading = case
    build_search_space(grid, robot, start, goal, heading, full_graph=full_graph)  # warm up
    times = {k: [] for k in (*STAGES, "total")}
    for _ in range(repeat):
        t0 = time.perf_counter()
        space = build_search_space(grid, robot, start, goal, heading, full_graph=full_graph)
        times["total"].append(time.perf_counter() - t0)
        for k in STAGES:
            times[k].append(space.timings[k])
    med = {k: 1e3 * statistics.median(v) for k, v in times.items()}
    g = space.guide
    if space.graph.complete:
        tests = f"{len(space.graph.nodes) * (len(space.graph.nodes) - 1) // 2}"
    else:
        _, _, stats = lazy_guide(space.clearance, robot, space.graph.nodes, heading, grid=grid)
        tests = f"{stats['pair_tests']}"
    print(
        f"{name:16s} {grid.shape[1]}x{grid.shape[0]} "
        + " ".join(f"{k}={med[k]:.2f}" for k in STAGES)
        + f" | total={med['total']:.2f} ms"
        + f" | boundary={len(space.boundary.points)} raw={len(space.markers.raw)}"
        + f" kept={len(space.markers.points)} edges={len(space.graph.edges)}"
        + f" complete={space.graph.complete} tests={tests} pruned={space.graph.pruned_edges}"
        + f" | guide found={g.found} points={len(g.points)} cost={g.cost:.1f}"
        + f" start={tuple(map(float, start))} goal={tuple(map(float, goal))}"
    )
    return {
        "name": name,
        "ms": med["total"],
        "counts": f"{len(space.boundary.points)} / {len(space.markers.raw)} / "
        f"{len(space.markers.points)}",
        "edges": f"{len(space.graph.edges):,}",
        "tests": f"{int(tests):,}",
    }


#: Target of the search stages, ms, on Berlin_1_256 x2.
TARGET_MS = 100


def docs_table(results: list[dict], full_graph: bool) -> str:
    """The table of block ``search-space``: per case, the stages' time and the counts."""
    pairs = (
        "edges of the full visibility graph"
        if full_graph
        else "visible pairs found by the lazy search"
    )
    rows = [
        (
            "search stages from the grid (distance transform included), ms",
            lambda r: f"{r['ms']:.1f}",
            f"{TARGET_MS} (Berlin)",
        ),
        ("boundary points / raw markers / kept markers", lambda r: r["counts"], ""),
        (pairs, lambda r: r["edges"], ""),
        ("segment tests", lambda r: r["tests"], ""),
    ]
    return _docs.table(
        ["what", *(r["name"] for r in results), "target"],
        [[what, *(cell(r) for r in results), target] for what, cell, target in rows],
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--full-graph", action="store_true", help="test every pair up front")
    _docs.add_option(ap, _docs.DOCS / "performance.md", "search-space")
    args = ap.parse_args(argv)
    start = _docs.load()
    print("median ms per stage over warm runs" + (" (full graph)" if args.full_graph else ""))
    results = [
        run(case, args.repeat, args.full_graph) for case in [*scenario_cases(), berlin_case()]
    ]
    if args.docs:
        body = docs_table(results, args.full_graph)
        body += f"\n\nMedians of {args.repeat} warm runs of the search stages per case."
        _docs.publish(
            args.docs, "search-space", body, "benchmarks.bench_guide", start_load=start, argv=argv
        )


if __name__ == "__main__":
    main()
