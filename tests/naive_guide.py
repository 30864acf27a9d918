"""Plain-Python reference for fuzzygk._pull_kernels: the string-pull of the guide, spelled
out with the public tests (fuzzygk.search_space.segment_clear with the grid: exact;
point_clearance: the clearance lower bound), not with the kernels it checks."""

from __future__ import annotations

import math

import numpy as np

from fuzzygk.search_space import SAMPLE_SPACING, point_clearance, segment_clear


def leg_clearance(clearance, a, b):
    n = max(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / SAMPLE_SPACING), 1)
    pts = [(a[0] + k / n * (b[0] - a[0]), a[1] + k / n * (b[1] - a[1])) for k in range(n + 1)]
    return float(point_clearance(clearance, np.array(pts)).min())


def pulled_point(grid, clearance, robot, floors, a, p, b, halvings):
    """("dropped" | "moved" | "kept", point); ``floors`` = (leg a p, leg p b, point)."""
    need_in, need_out, keep = floors
    if math.dist(a, p) + math.dist(p, b) - math.dist(a, b) < SAMPLE_SPACING:
        return "kept", p

    def allowed(u, v, need):
        return leg_clearance(clearance, u, v) >= need and segment_clear(
            clearance, u, v, robot.width / 2, grid
        )

    if allowed(a, b, min(need_in, need_out)):
        return "dropped", p
    fit = max(robot.half_diagonal, keep)
    ab = np.subtract(b, a)
    t = float(np.clip(np.dot(np.subtract(p, a), ab) / np.dot(ab, ab), 0.0, 1.0))
    move = np.add(a, t * ab) - np.asarray(p)
    lo, hi = 0.0, 1.0
    for _ in range(halvings):
        m = (lo + hi) / 2
        q = (p[0] + m * move[0], p[1] + m * move[1])
        fits = segment_clear(clearance, q, q, fit, grid)
        if fits and allowed(a, q, need_in) and allowed(q, b, need_out):
            lo = m
        else:
            hi = m
    if lo == 0.0:
        return "kept", p
    return "moved", (p[0] + lo * move[0], p[1] + lo * move[1])


def pull(grid, clearance, robot, room, points, nodes, passes, halvings):
    """(points, node indices) of the pulled guide."""
    pts = [tuple(map(float, q)) for q in points]
    idx = [int(i) for i in nodes]
    floor = [leg_clearance(clearance, u, v) for u, v in zip(pts, pts[1:])]
    keep = [min(float(point_clearance(clearance, [q])[0]), room) for q in pts]
    for _ in range(passes):
        moved, i = False, 1
        while i < len(pts) - 1:
            floors = (floor[i - 1], floor[i], keep[i])
            what, q = pulled_point(
                grid, clearance, robot, floors, pts[i - 1], pts[i], pts[i + 1], halvings
            )
            if what == "dropped":
                floor[i - 1] = min(floor[i - 1], floor[i])
                del pts[i], idx[i], keep[i], floor[i]
                moved = True
                continue
            if what == "moved":
                pts[i], idx[i], moved = q, -1, True
            i += 1
        if not moved:
            break
    return np.array(pts), np.array(idx, dtype=np.int64)
