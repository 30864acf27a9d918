"""Numba kernel: the exact Euclidean distance transform (Felzenszwalb & Huttenlocher,
"Distance Transforms of Sampled Functions", 2012): the distance along columns, then the
1-D lower envelope of parabolas along rows. The reference is
``scipy.ndimage.distance_transform_edt`` (tests).

Both passes walk the array in memory order (the column pass row by row, keeping each
column's last obstacle), in one (H, W) float64 array: 8 bytes a cell (on 8192 x 8192,
0.5 GB), where a padded copy, the square roots and the clearance bound made four."""

from __future__ import annotations

import numpy as np

from ._numba import njit

_INF = 1e20


@njit
def _dt1d(f, n, d, v, z):
    """Squared distance transform of the sampled function f[0:n] into d[0:n]."""
    k = 0
    v[0] = 0
    z[0] = -_INF
    z[1] = _INF
    for q in range(1, n):
        s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        while s <= z[k]:  # bounded: k decreases each time and stops at 0 (z[0] = -inf)
            k -= 1
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = _INF
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


@njit
def column_pass(grid, out, c0, c1):
    """``out[r, c]`` for the columns ``c0 <= c < c1`` = squared distance from cell (c, r)
    to the nearest obstacle in column c, the rows -1 and H being obstacles: one sweep down
    and one up, row by row (the array's memory order), each keeping every column's last
    obstacle row. Columns are independent: blocks of them may run on threads at once."""
    h = grid.shape[0]
    near = np.empty(c1 - c0, dtype=np.int64)  # sweep down: the last obstacle row above
    for c in range(c0, c1):  # loops, not np.full / slices: less to compile
        near[c - c0] = -1
    for r in range(h):
        for c in range(c0, c1):
            if grid[r, c] != 0:
                near[c - c0] = r
            out[r, c] = float(r - near[c - c0])
    for c in range(c0, c1):  # sweep up: the last obstacle row below
        near[c - c0] = h
    for r in range(h - 1, -1, -1):
        for c in range(c0, c1):
            if grid[r, c] != 0:
                near[c - c0] = r
            d = min(out[r, c], float(near[c - c0] - r))
            out[r, c] = d * d


@njit
def row_pass(out, bias, r0, r1):
    """Rows ``r0 <= r < r1`` of ``out`` (the column pass's squared distances) in place:
    ``max(e - bias, 0)``, e the distance to the nearest obstacle centre, by the lower
    envelope of parabolas along each row, the outside columns as obstacles. Rows are
    independent: blocks of them may run on threads at once."""
    w = out.shape[1]
    wp = w + 2
    f = np.empty(wp)
    f[0] = 0.0  # f[0] and f[w + 1]: the outside, obstacles
    f[w + 1] = 0.0
    d = np.empty(wp)
    v = np.empty(wp, np.int64)
    z = np.empty(wp + 1)
    for r in range(r0, r1):
        for c in range(w):
            f[c + 1] = out[r, c]
        _dt1d(f, wp, d, v, z)
        for c in range(w):
            out[r, c] = max(np.sqrt(d[c + 1]) - bias, 0.0)


@njit
def distance_map(grid, bias):
    """(H, W) float64 ``max(e - bias, 0)``, e the distance from each cell centre to the
    nearest obstacle centre, the map's outside being a ring of obstacle cells.

    The squared distances are integers (exact in float64), so the result is that of any
    exact transform. One (H, W) array: pass 1 along columns into it, pass 2 (the lower
    envelope of parabolas) row by row in place, with the outside columns as obstacles."""
    h, w = grid.shape
    out = np.empty((h, w))
    column_pass(grid, out, 0, w)
    row_pass(out, bias, 0, h)
    return out
