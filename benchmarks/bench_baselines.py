"""Median wall times of the baseline planners (A*, PRM + Dijkstra, RRT; Hybrid A*, the mk
fuzzy PRM and the path driver on the scenario files).

On the four MovingAI maps (point robot, a few of the longest scenarios of each) and, when
they exist, on the repo's scenario files ``maps/*.yaml`` (the paper's robot: footprint disc
of radius ``robot.half_diagonal``), with the path-quality measures of the comparison table.

    python -m benchmarks.bench_baselines [--scenarios 4] [--repeats 5] [--kinodynamic-only]

A* is timed over ``repeats`` warm runs of each scenario; PRM and RRT over seeds
``0 .. repeats - 1`` (each a different plan), after one warm-up run that compiles the kernels.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from fuzzygk.comparison.baselines import astar, path_quality, prm, resample, rrt
from fuzzygk.maps import load_map, load_movingai_scen

REPO = Path(__file__).resolve().parents[1]

MOVINGAI = REPO / "data" / "movingai"
MOVINGAI_MAPS = ["Berlin_1_256", "arena2", "den312d", "room-64-64-8"]


def longest_scenarios(scen_path: Path, n: int):
    """``n`` scenarios spread over the longer half of the file (the longest included)."""
    scens = sorted(load_movingai_scen(scen_path), key=lambda s: s.optimal_length)
    half = scens[len(scens) // 2 :]
    idx = np.unique(np.linspace(0, len(half) - 1, n).round().astype(int))
    return [half[i] for i in idx]


def run(planner, grid, start, goal, radius, repeats, kwargs):
    """(median seconds, successes, median length of successes, last successful result)."""
    planner(grid, start, goal, radius, **kwargs)  # warm-up (numba compile, caches)
    times, lengths, ok, last = [], [], 0, None
    for rep in range(repeats):
        extra = {} if planner is astar else {"seed": rep}
        res = planner(grid, start, goal, radius, **kwargs, **extra)
        times.append(res.seconds)
        if res.success:
            ok += 1
            lengths.append(res.length)
            last = res
    med_len = statistics.median(lengths) if lengths else float("nan")
    return statistics.median(times), ok, med_len, last


def bench_movingai(n_scen: int, repeats: int) -> None:
    print("## MovingAI maps, point robot (radius 0)")
    print(
        f"{'map':14} {'scen':>4} {'optimum':>8} | {'planner':7} {'median ms':>10} "
        f"{'ok':>5} {'median length':>13}"
    )
    for name in MOVINGAI_MAPS:
        grid = load_map(MOVINGAI / f"{name}.map").grid
        step = max(3.0, min(15.0, min(grid.shape) / 20))
        for k, s in enumerate(longest_scenarios(MOVINGAI / f"{name}.scen", n_scen)):
            for planner, kwargs in ((astar, {}), (prm, {}), (rrt, {"step": step})):
                t, ok, length, _ = run(planner, grid, s.start, s.goal, 0.0, repeats, kwargs)
                n = repeats
                print(
                    f"{name:14} {k:>4} {s.optimal_length:8.2f} | {planner.__name__:7} "
                    f"{1e3 * t:10.2f} {ok:>2}/{n:<2} {length:13.2f}"
                )


def bench_scenarios(repeats: int) -> None:
    files = sorted((REPO / "maps").glob("*.yaml"))
    if not files:
        print("## no maps/*.yaml scenario files yet")
        return
    from fuzzygk.scenario import load_scenario

    print("\n## maps/*.yaml scenarios, footprint disc radius = robot.half_diagonal")
    print(
        f"{'scenario':10} | {'planner':7} {'median ms':>10} {'ok':>5} {'median length':>13} "
        f"{'max|dth|':>8} {'mean|dth|':>9} {'>limit':>6} {'min clear':>9}"
    )
    for f in files:
        sc = load_scenario(f)
        grid, robot = sc.map.grid, sc.robot
        r = robot.half_diagonal
        for planner in (astar, prm, rrt):
            t, ok, length, res = run(planner, grid, sc.start, sc.goal, r, repeats, {})
            q = (
                path_quality(resample(res.path, robot.max_speed), grid, robot)
                if res is not None
                else dict.fromkeys(
                    ("max_abs_dtheta", "mean_abs_dtheta", "share_over_turn_limit", "min_clearance"),
                    float("nan"),
                )
            )
            print(
                f"{sc.name:10} | {planner.__name__:7} {1e3 * t:10.2f} {ok:>2}/{repeats:<2} "
                f"{length:13.2f} {q['max_abs_dtheta']:8.3f} {q['mean_abs_dtheta']:9.3f} "
                f"{q['share_over_turn_limit']:6.2f} {q['min_clearance']:9.2f}"
            )


def _median_ms(fn, repeats: int):
    """(median milliseconds over ``repeats`` calls after one warm-up, the last result)."""
    fn()
    times, res = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times), res


def _kinodynamic_rows(sc, repeats: int, fis) -> None:
    from fuzzygk.comparison.baselines.drive import drive_path
    from fuzzygk.comparison.baselines.hybrid_astar import hybrid_astar
    from fuzzygk.comparison.baselines.mk_fuzzy_prm import mk_fuzzy_prm

    g, rb = sc.map.grid, sc.robot
    t, h = _median_ms(
        lambda: hybrid_astar(g, sc.start, sc.goal, rb, sc.start_heading, sc.start_speed),
        repeats,
    )
    print(f"{sc.name:10} | {'hybrid-astar':14} {t:10.2f} {h.length:8.1f} {len(h.steps):6} ", end="")
    print(f"{h.expanded:6}")
    t, m = _median_ms(
        lambda: mk_fuzzy_prm(g, sc.start, sc.goal, rb.half_diagonal, rb.width, fis=fis), repeats
    )
    print(f"{sc.name:10} | {'mk-fuzzy-prm':14} {t:10.2f} {m.length:8.1f}")
    a = astar(g, sc.start, sc.goal, rb.half_diagonal)
    t, d = _median_ms(lambda: drive_path(a.path, rb, sc.start_heading, sc.start_speed), repeats)
    print(f"{sc.name:10} | {'drive A* path':14} {t:10.2f} {d.length:8.1f} {len(d):6}")


def bench_kinodynamic(repeats: int) -> None:
    """Hybrid A*, mk-fuzzy-prm (seed 0) and the driver of A*'s path, on maps/*.yaml."""
    from fuzzygk.comparison.baselines.mk_fuzzy_prm import smoother
    from fuzzygk.scenario import load_scenario

    print("\n## maps/*.yaml: Hybrid A* (the robot's steps), mk-fuzzy-prm, drive_path of A*")
    print(
        f"{'scenario':10} | {'what':14} {'median ms':>10} {'length':>8} {'steps':>6} {'nodes':>6}"
    )
    fis = smoother()
    for f in sorted((REPO / "maps").glob("*.yaml")):
        _kinodynamic_rows(load_scenario(f), repeats, fis)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=4, help="MovingAI scenarios per map")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs (seeds) per planner")
    ap.add_argument("--kinodynamic-only", action="store_true", help="only bench_kinodynamic")
    args = ap.parse_args(argv)
    if not args.kinodynamic_only:
        bench_movingai(args.scenarios, args.repeats)
        bench_scenarios(args.repeats)
    bench_kinodynamic(args.repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
