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


def pulled_point(grid, clearance, robot, room, a, p, b, halvings):
    """("dropped" | "moved" | "kept", point)."""
    if math.dist(a, p) + math.dist(p, b) - math.dist(a, b) < SAMPLE_SPACING:
        return "kept", p
    need = min(leg_clearance(clearance, a, p), leg_clearance(clearance, p, b))

    def allowed(u, v):
        return leg_clearance(clearance, u, v) >= need and segment_clear(
            clearance, u, v, robot.width / 2, grid
        )

    if allowed(a, b):
        return "dropped", p
    fit = max(robot.half_diagonal, min(float(point_clearance(clearance, [p])[0]), room))
    ab = np.subtract(b, a)
    t = float(np.clip(np.dot(np.subtract(p, a), ab) / np.dot(ab, ab), 0.0, 1.0))
    move = np.add(a, t * ab) - np.asarray(p)
    lo, hi = 0.0, 1.0
    for _ in range(halvings):
        m = (lo + hi) / 2
        q = (p[0] + m * move[0], p[1] + m * move[1])
        if segment_clear(clearance, q, q, fit, grid) and allowed(a, q) and allowed(q, b):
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
    for _ in range(passes):
        moved, i = False, 1
        while i < len(pts) - 1:
            what, q = pulled_point(
                grid, clearance, robot, room, pts[i - 1], pts[i], pts[i + 1], halvings
            )
            if what == "dropped":
                del pts[i], idx[i]
                moved = True
                continue
            if what == "moved":
                pts[i], idx[i], moved = q, -1, True
            i += 1
        if not moved:
            break
    return np.array(pts), np.array(idx, dtype=np.int64)
