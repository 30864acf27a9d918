"""Plain numpy/Python references for the search-space and guide kernels (as stumpy does).

Readable, slow, written from the definitions in fuzzygk.search_space and fuzzygk.guide
rather than from the kernels.
"""

from __future__ import annotations

import math

import numpy as np


def boundary_points(grid: np.ndarray) -> np.ndarray:
    """(N, 2) float64 (x, y): obstacle cells with >= 2 free 4-neighbours, row-major."""
    free = np.pad(np.asarray(grid) == 0, 1, constant_values=False)
    count = free[1:-1, :-2].astype(int) + free[1:-1, 2:] + free[:-2, 1:-1] + free[2:, 1:-1]
    ys, xs = np.nonzero((np.asarray(grid) != 0) & (count >= 2))
    return np.column_stack([xs, ys]).astype(np.float64)


def raw_markers(grid: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """(M, 2) midpoints of the free runs left, right, up, down of each boundary point."""
    g = np.asarray(grid)
    h, w = g.shape

    def free(x, y):
        return 0 <= x < w and 0 <= y < h and g[y, x] == 0

    out = []
    for bx, by in np.asarray(boundary, dtype=int):
        for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            cells = []
            x, y = bx + dx, by + dy
            while free(x, y):
                cells.append((x, y))
                x, y = x + dx, y + dy
            if cells:
                (x0, y0), (x1, y1) = cells[0], cells[-1]
                out.append(((x0 + x1) / 2, (y0 + y1) / 2))
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def point_clearance(clearance: np.ndarray, x: float, y: float) -> float:
    """Clearance at the nearest cell centre minus the distance to it (off the map: -d)."""
    h, w = clearance.shape
    cx, cy = math.floor(x + 0.5), math.floor(y + 0.5)
    d = math.hypot(x - cx, y - cy)
    return (clearance[cy, cx] if 0 <= cx < w and 0 <= cy < h else 0.0) - d


def merge(raw: np.ndarray, grid: np.ndarray, clearance: np.ndarray, fit: float, radius: float):
    """(kept raw indices increasing, dropped count): the markers farther than ``fit`` from
    every obstacle square (exact), greedy by decreasing clearance lower bound."""
    clr = np.array([point_clearance(clearance, x, y) for x, y in raw])
    fits = [obstacle_distance(grid, x, y) > fit for x, y in raw]
    candidates = sorted((i for i in range(len(raw)) if fits[i]), key=lambda i: (-clr[i], i))
    kept: list[int] = []
    for i in candidates:
        if all(math.dist(raw[i], raw[j]) > radius for j in kept):
            kept.append(i)
    return np.array(sorted(kept), dtype=np.int64), int(len(raw) - len(candidates))


def obstacle_distance(grid: np.ndarray, x: float, y: float) -> float:
    """Exact distance from (x, y) to the nearest obstacle square or the map's outside."""
    g = np.asarray(grid)
    h, w = g.shape
    outside = min(x + 0.5, w - 0.5 - x, y + 0.5, h - 0.5 - y)
    if outside <= 0:
        return 0.0
    ys, xs = np.nonzero(g)
    if xs.size == 0:
        return outside
    dx = np.maximum(np.abs(x - xs) - 0.5, 0.0)
    dy = np.maximum(np.abs(y - ys) - 0.5, 0.0)
    return float(min(outside, np.sqrt(dx * dx + dy * dy).min()))


def segment_distance(grid: np.ndarray, p, q) -> float:
    """Exact distance from the segment p -> q to the obstacles: every obstacle square and
    the map's outside (0 when the segment meets one).

    The outside: each of ``x + 0.5``, ``W - 0.5 - x``, ... is linear along the segment, so
    its least value is at an end point. A square: 0 if an end point lies in it or the
    segment crosses one of its four edges; otherwise the least of the end points' distances
    to the square and the square's corners' distances to the segment.
    """
    g = np.asarray(grid)
    h, w = g.shape
    p, q = np.asarray(p, float), np.asarray(q, float)
    outside = min(min(x + 0.5, w - 0.5 - x, y + 0.5, h - 0.5 - y) for x, y in (p, q))
    if outside <= 0:
        return 0.0
    ys, xs = np.nonzero(g)
    if xs.size == 0:
        return float(outside)
    lo = np.column_stack([xs - 0.5, ys - 0.5])
    hi = np.column_stack([xs + 0.5, ys + 0.5])

    def inside(pt):
        return ((lo <= pt) & (pt <= hi)).all(axis=1)

    meets = inside(p) | inside(q)
    v = q - p
    for axis in (0, 1):  # edges x = const (axis 0), y = const (axis 1)
        other = 1 - axis
        for edge in (lo[:, axis], hi[:, axis]):
            if v[axis] == 0:
                on = p[axis] == edge
                a, b = sorted((p[other], q[other]))
                meets |= on & (a <= hi[:, other]) & (b >= lo[:, other])
            else:
                t = (edge - p[axis]) / v[axis]
                c = p[other] + t * v[other]
                meets |= (t >= 0) & (t <= 1) & (c >= lo[:, other]) & (c <= hi[:, other])
    if meets.any():
        return 0.0
    best = np.inf
    for pt in (p, q):  # end points to the squares
        d = np.maximum(np.maximum(lo - pt, pt - hi), 0.0)
        best = min(best, float(np.hypot(d[:, 0], d[:, 1]).min()))
    l2 = float(v @ v)
    for cx in (lo[:, 0], hi[:, 0]):  # corners to the segment
        for cy in (lo[:, 1], hi[:, 1]):
            c = np.column_stack([cx, cy])
            t = np.zeros(len(c)) if l2 == 0 else np.clip(((c - p) @ v) / l2, 0.0, 1.0)
            f = p + t[:, None] * v
            best = min(best, float(np.hypot(*(c - f).T).min()))
    return float(min(outside, best))


def segment_clear(grid: np.ndarray, p, q, radius: float) -> bool:
    """The definition of "clear": the segment is farther than ``radius`` from every obstacle
    square and from the map's outside."""
    return segment_distance(grid, p, q) > radius


def swept_distance(grid: np.ndarray, p, q, step: float = 0.02) -> float:
    """Smallest obstacle distance of points spaced <= ``step`` along p -> q (brute force,
    every point against every obstacle square and the map's outside); the true minimum
    is at most ``step / 2`` below it."""
    g = np.asarray(grid)
    h, w = g.shape
    p, q = np.asarray(p, float), np.asarray(q, float)
    n = max(int(math.ceil(math.dist(p, q) / step)), 1)
    t = np.arange(n + 1)[:, None] / n
    x, y = (p + (q - p) * t).T
    outside = np.minimum.reduce([x + 0.5, w - 0.5 - x, y + 0.5, h - 0.5 - y])
    best = float(np.maximum(outside, 0.0).min())
    ys, xs = np.nonzero(g)
    if xs.size:
        dx = np.maximum(np.abs(x[:, None] - xs[None]) - 0.5, 0.0)
        dy = np.maximum(np.abs(y[:, None] - ys[None]) - 0.5, 0.0)
        best = min(best, float(np.sqrt(dx * dx + dy * dy).min()))
    return best


def heading(p, q) -> float:
    return math.atan2(q[0] - p[0], q[1] - p[1])


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def path_cost(nodes, path, start_heading: float, r: float) -> tuple[float, float]:
    """(length, turning price) of a node path under eqs. 1-4."""
    length = turning = 0.0
    prev = start_heading
    for a, b in zip(path[:-1], path[1:], strict=True):
        hd = heading(nodes[a], nodes[b])
        length += math.dist(nodes[a], nodes[b])
        turning += 2.0 * math.pi * r * abs(wrap(hd - prev)) / math.pi
        prev = hd
    return length, turning


def exhaustive_guide(nodes, edges, start: int, goal: int, start_heading: float, r: float):
    """(cost, path) minimising eqs. 1-4 over every simple path; (inf, None) if none."""
    adj: dict[int, list[int]] = {i: [] for i in range(len(nodes))}
    for a, b in edges:
        adj[int(a)].append(int(b))
        adj[int(b)].append(int(a))
    best = (math.inf, None)

    def walk(path, seen):
        nonlocal best
        v = path[-1]
        if v == goal:
            cost = sum(path_cost(nodes, path, start_heading, r))
            if cost < best[0]:
                best = (cost, list(path))
            return
        for w in adj[v]:
            if w not in seen:
                seen.add(w)
                path.append(w)
                walk(path, seen)
                path.pop()
                seen.discard(w)

    walk([start], {start})
    return best


class SiftHeap:
    """Plain binary min-heap of ``(key, tie, item)`` entries, as :mod:`fuzzygk._heap`
    documents its order: an entry moves past another (up past its parent, down past a
    child, the right child only when it comes strictly before the left) only when it comes
    strictly before it; ranked: ``(key, tie, item)`` lexicographically, else the key alone.
    With ``indexed`` it keeps each item's position for :meth:`decrease`."""

    def __init__(self, ranked: bool, indexed: bool):
        self.a: list[tuple[float, float, int]] = []
        self.ranked, self.indexed = ranked, indexed
        self.pos: dict[int, int] = {}

    def _before(self, x, y) -> bool:
        return x < y if self.ranked else x[0] < y[0]

    def _put(self, i, entry):
        self.a[i] = entry
        if self.indexed:
            self.pos[entry[2]] = i

    def _up(self, i, entry):
        while i > 0 and self._before(entry, self.a[(i - 1) // 2]):
            self._put(i, self.a[(i - 1) // 2])
            i = (i - 1) // 2
        self._put(i, entry)

    def _down(self, i, entry):
        n = len(self.a)
        while 2 * i + 1 < n:
            c = 2 * i + 1
            if c + 1 < n and self._before(self.a[c + 1], self.a[c]):
                c += 1
            if not self._before(self.a[c], entry):
                break
            self._put(i, self.a[c])
            i = c
        self._put(i, entry)

    def push(self, key, tie, item):
        self.a.append((key, tie, item))
        self._up(len(self.a) - 1, (key, tie, item))

    def decrease(self, item, key):
        i = self.pos[item]
        self._up(i, (key, self.a[i][1], item))

    def pop(self):
        top = self.a[0]
        if self.indexed:
            del self.pos[top[2]]
        last = self.a.pop()
        if self.a:
            self._down(0, last)
        return top[0], top[2]

    def __len__(self):
        return len(self.a)
