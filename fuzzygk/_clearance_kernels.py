"""Numba kernel: the exact Euclidean distance transform (Felzenszwalb & Huttenlocher,
"Distance Transforms of Sampled Functions", 2012), two passes of the 1-D lower envelope
of parabolas. The reference is ``scipy.ndimage.distance_transform_edt`` (tests)."""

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
def center_distance(grid):
    """(H, W) float64 distance from each cell centre to the nearest obstacle centre, the
    map's outside being a ring of obstacle cells."""
    h, w = grid.shape
    hp, wp = h + 2, w + 2
    sq = np.empty((hp, wp))
    for r in range(hp):
        for c in range(wp):
            if r == 0 or c == 0 or r == hp - 1 or c == wp - 1 or grid[r - 1, c - 1] != 0:
                sq[r, c] = 0.0
            else:
                sq[r, c] = _INF
    # pass 1, along columns: for a binary image the 1-D transform is the distance to the
    # nearest obstacle in the column, found by one sweep down and one up
    for c in range(wp):
        last = -1
        for r in range(hp):
            if sq[r, c] == 0.0:
                last = r
            elif last >= 0:
                sq[r, c] = float((r - last) * (r - last))
        last = -1
        for r in range(hp - 1, -1, -1):
            if sq[r, c] == 0.0:
                last = r
            elif last >= 0:
                dd = float((last - r) * (last - r))
                if dd < sq[r, c]:
                    sq[r, c] = dd
    # pass 2, along rows: the lower envelope of parabolas
    f = np.empty(wp)
    d = np.empty(wp)
    v = np.empty(wp, np.int64)
    z = np.empty(wp + 1)
    for r in range(hp):
        for c in range(wp):
            f[c] = sq[r, c]
        _dt1d(f, wp, d, v, z)
        for c in range(wp):
            sq[r, c] = d[c]
    out = np.empty((h, w))
    for r in range(h):
        for c in range(w):
            out[r, c] = np.sqrt(sq[r + 1, c + 1])
    return out
