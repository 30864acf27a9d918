"""Median time of one step's clearance: the exact gap (fuzzygk.gap) vs the perimeter lower
bound it replaces (fuzzygk.footprint.footprint_clearance), at the poses of real plans.

Run: ``python -m benchmarks.bench_gap [--plans 3] [--repeats 5]``

Each map's plans are TurtleBot3-sized (30 x 30 cm, 2.6 cm a step, the sensor cap 6 steps)
on the ROS maps, and the shipped scenarios as they are (10 x 10 cells, a 60-cell cap). The
kernel is called from Python as :class:`fuzzygk.steplog.StepLog` calls it, one pose at a
time, so the figures include the Python -> numba dispatch (about 1-2 us of them). Printed:
the median over the steps of each pose's least time over ``--repeats`` calls, and the worst
difference from the brute-force reference (:func:`fuzzygk.gap.footprint_gap_reference`) on
the first 200 steps.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from fuzzygk import _footprint_kernels, _gap_kernels
from fuzzygk.footprint import CLEARANCE_SPACING
from fuzzygk.gap import footprint_gap_reference
from fuzzygk.maps import load_map
from fuzzygk.planner import plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import load_scenario, make_scenario
from tests.conftest import DATA, MAPS

ROS_MAPS = ("turtlebot3_world/map.yaml", "nav2_tb3_sandbox/tb3_sandbox.yaml")


def _tb3_plans(path, n, seed=1):
    """Up to ``n`` successful plans of a TurtleBot3-sized robot between random free cells."""
    g = load_map(path)
    res = g.resolution
    robot = Robot(
        length=0.3 / res,
        width=0.3 / res,
        max_speed=0.026 / res,
        max_acceleration=0.01 / res,
        max_rotation=math.radians(10.4),
        goal_radius=0.25 / res,
    )
    rng = np.random.default_rng(seed)
    free = np.argwhere(g.clearance >= robot.half_diagonal + 0.5)
    out = []
    for _ in range(60):
        if len(out) >= n:
            break
        a, b = free[rng.integers(len(free), size=2)]
        start, goal = (float(a[1]), float(a[0])), (float(b[1]), float(b[0]))
        if math.dist(start, goal) < 40:
            continue
        try:
            scn = make_scenario(g, start, goal, robot, start_heading=0.0, start_speed=0.0)
        except Exception:  # noqa: BLE001 - a start or goal the robot cannot hold: another
            continue
        r = plan(scn)
        if r.success:
            out.append(r)
    return out


def _times(res, repeats):
    """(gap us, lower bound us, worst |gap - reference|) over the plan's steps."""
    scn, t = res.scenario, res.table
    grid = np.array(scn.map.grid, dtype=np.uint8)
    clr = np.ascontiguousarray(scn.map.clearance)
    L, W = float(scn.robot.length), float(scn.robot.width)
    cap = float(res.params.sensor_range * scn.robot.max_speed)
    poses = [(float(t.x[k]), float(t.y[k]), float(t.angle[k])) for k in range(len(t))]
    gap, lower = _gap_kernels.footprint_gap, _footprint_kernels.footprint_clearance
    gap(grid, clr, *poses[0], L, W, cap)
    lower(clr, *poses[0], L, W, CLEARANCE_SPACING, cap)
    clock = time.perf_counter
    g_ts, l_ts = [], []
    for p in poses:
        best_g = best_l = math.inf
        for _ in range(repeats):
            t0 = clock()
            gap(grid, clr, *p, L, W, cap)
            t1 = clock()
            lower(clr, *p, L, W, CLEARANCE_SPACING, cap)
            t2 = clock()
            best_g, best_l = min(best_g, t1 - t0), min(best_l, t2 - t1)
        g_ts.append(best_g)
        l_ts.append(best_l)
    worst = max(
        abs(gap(grid, clr, *p, L, W, cap) - footprint_gap_reference(grid, *p, L, W, cap))
        for p in poses[:200]
    )
    return g_ts, l_ts, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=3, help="TurtleBot3 plans per ROS map")
    ap.add_argument("--repeats", type=int, default=5, help="calls per pose (least kept)")
    args = ap.parse_args()
    cases = [(m, _tb3_plans(DATA / "ros-maps" / m, args.plans)) for m in ROS_MAPS]
    cases += [(f"{s}.yaml", [plan(load_scenario(MAPS / f"{s}.yaml"))]) for s in ("env1", "mk")]
    print(f"{'map':36s} {'steps':>6s} {'gap us':>8s} {'bound us':>9s} {'max |gap-ref|':>14s}")
    for name, plans in cases:
        g_all, l_all, worst = [], [], 0.0
        for r in plans:
            g, lb, w = _times(r, args.repeats)
            g_all += g
            l_all += lb
            worst = max(worst, w)
        print(
            f"{name:36s} {len(g_all):6d} {1e6 * np.median(g_all):8.2f} "
            f"{1e6 * np.median(l_all):9.2f} {worst:14.2e}"
        )


if __name__ == "__main__":
    main()
