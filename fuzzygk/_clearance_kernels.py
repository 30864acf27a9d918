"""Numba kernels: the exact Euclidean distance transform (Felzenszwalb & Huttenlocher,
"Distance Transforms of Sampled Functions", 2012): the distance along columns, then the
1-D lower envelope of parabolas along rows. The reference is
``scipy.ndimage.distance_transform_edt`` (tests).

One (H, W) float64 array, the result (8 bytes a cell; on 8192 x 8192, 0.5 GB), holds the
column pass's distances too: row ``r`` of them, as ``uint16`` (``int32`` when the map has
65535 rows or more), in the first bytes of the result's row ``r``, read into a row buffer
before the row pass writes that row. Both passes walk the array in memory order.

The row pass is exact integer arithmetic: the squared distances are integers, the envelope
compares parabola intersections by cross-multiplying (no division, no rounding; int64 holds
the products while both sides are below :data:`MAX_SIDE`), and each cell's value is
``max(sqrt(d) - bias, 0)`` of its exact squared distance ``d`` in float64, so the result is
that of any exact transform. The column pass's inner loops are branch-free so that they run
on vector registers; the envelope keeps its top in registers.
"""

from __future__ import annotations

import numpy as np

from ._numba import njit

#: Both sides of the map below this: ``(H^2 + (W + 1)^2) (W + 1) < 2^63``, the largest
#: product of the envelope's comparisons, fits int64.
MAX_SIDE = 1 << 20
#: Maps of fewer rows keep the column distances as uint16 (at most H, the rows outside the
#: map being obstacles), others as int32.
UINT16_ROWS = 65535


@njit
def touch(out, r0, r1):
    """Writes 0 into one element of every 4096 bytes of ``out``'s rows ``r0 <= r < r1``: the
    memory of a fresh array is mapped (and zeroed by the system) when first written, one
    page at a time; threads that each touch their own block of rows first map the pages
    at once, where the column pass's blocks of columns, sharing every page, would queue."""
    w = out.shape[1]
    flat = out.reshape(-1)
    for i in range(r0 * w, r1 * w, 512):
        flat[i] = 0.0


@njit
def column_pass(g1, tf, w, stride, c0, c1):
    """``tf[r * stride + c]`` for the columns ``c0 <= c < c1`` = distance from cell (c, r)
    to the nearest obstacle in column c, the rows -1 and H being obstacles; ``g1`` the flat
    (H * W) grid. One sweep down and one up, row by row (memory order), each keeping every
    column's run of free cells since its last obstacle. Columns are independent: blocks of
    them may run on threads at once."""
    h = g1.shape[0] // w
    n = c1 - c0
    run = np.zeros(n, tf.dtype)
    for r in range(h):
        row = g1[r * w + c0 : r * w + c1]
        tr = tf[r * stride + c0 : r * stride + c1]
        for c in range(n):
            x = (run[c] + 1) * (row[c] == 0)  # arithmetic, not a branch: vectorised
            run[c] = x
            tr[c] = x
    for c in range(n):
        run[c] = 0
    for r in range(h - 1, -1, -1):
        row = g1[r * w + c0 : r * w + c1]
        tr = tf[r * stride + c0 : r * stride + c1]
        for c in range(n):
            x = (run[c] + 1) * (row[c] == 0)
            run[c] = x
            tr[c] = min(x, tr[c])


@njit
def _envelope(f, a, b, mv, mF):
    """The lower envelope of the parabolas ``(x - p)^2 + f[p]``, ``a <= p <= b``, with
    ``f[a] = f[b] = 0`` (obstacles): its parabolas' ``p`` into ``mv[0:k+1]`` and
    ``f[p] + p^2`` into ``mF``, left to right; returns k. Parabola q's intersection with
    the top's comes at or before the top's with the one below it (the top then never
    lowest on its own) when ``(Fq - Ft)(t - s) <= (Ft - Fs)(q - t)``, exact in int64."""
    k = 0
    tv = a  # the top (p, F) in registers, the one below in (bv, bF), the rest in memory
    tF = a * a
    bv = 0
    bF = 0
    for q in range(a + 1, b + 1):
        fq = f[q] + q * q
        while k > 0 and (fq - tF) * (tv - bv) <= (tF - bF) * (q - tv):
            k -= 1
            tv = bv
            tF = bF
            if k > 0:
                bv = mv[k - 1]
                bF = mF[k - 1]
        if k > 0:
            mv[k - 1] = bv
            mF[k - 1] = bF
        bv = tv
        bF = tF
        tv = q
        tF = fq
        k += 1
    mv[k - 1] = bv
    mF[k - 1] = bF
    mv[k] = tv
    mF[k] = tF
    return k


@njit
def _fill(mv, mF, top, a, b, o, bias):
    """``o[q - 1] = max(sqrt(d) - bias, 0)`` for ``a < q < b``, d the lowest of the envelope
    parabolas ``0..top`` at q: parabola i is lowest from the intersection with parabola
    i - 1 to that with i + 1, ``(F[i+1] - F[i]) / (2 (p[i+1] - p[i]))``; its last cell is
    that quotient's floor (a float64 estimate, made exact by integer checks)."""
    q = a + 1
    for i in range(top + 1):
        if i < top:
            num = mF[i + 1] - mF[i]
            den = 2 * (mv[i + 1] - mv[i])
            e = np.int64(np.floor(num / den))
            while den * (e + 1) <= num:
                e += 1
            while den * e > num:
                e -= 1
            e = min(e, b - 1)
        else:
            e = b - 1
        p = mv[i]
        fp = mF[i] - p * p
        for x in range(q, e + 1):
            t = x - p
            o[x - 1] = max(np.sqrt(np.float64(t * t + fp)) - bias, 0.0)
        if e + 1 > q:
            q = e + 1
        if q >= b:
            break


@njit
def row_pass(tf, stride, out, bias, r0, r1):
    """Rows ``r0 <= r < r1`` of ``out`` = ``max(e - bias, 0)``, e the distance from each cell
    centre to the nearest obstacle centre, from the column distances ``tf`` (row r at
    ``tf[r * stride:]``, which may lie in ``out``'s own row r: it is read first). Each row
    is cut at its obstacles (an obstacle's parabola is lowest at and beyond it, so cells
    between two obstacles need only the parabolas between them; the outside columns are
    obstacles). Rows are independent: blocks of them may run on threads at once."""
    w = out.shape[1]
    f = np.empty(w + 2, np.int64)  # squared column distance of column c at f[c + 1]
    mv = np.empty(w + 2, np.int64)
    mF = np.empty(w + 2, np.int64)
    f[0] = 0
    f[w + 1] = 0
    zero = max(np.sqrt(0.0) - bias, 0.0)
    for r in range(r0, r1):
        tr = tf[r * stride : r * stride + w]
        for c in range(w):
            x = np.int64(tr[c])
            f[c + 1] = x * x
        o = out[r]
        a = 0
        for q in range(1, w + 2):
            if f[q] == 0:
                if q > a + 1:
                    top = _envelope(f, a, q, mv, mF)
                    _fill(mv, mF, top, a, q, o, bias)
                if q <= w:
                    o[q - 1] = zero
                a = q


@njit
def column_pass_wide(grid, out, c0, c1):
    """:func:`column_pass` for maps with a side of :data:`MAX_SIDE` or more: squared
    distances in float64 into ``out`` itself."""
    h = grid.shape[0]
    near = np.empty(c1 - c0, dtype=np.int64)
    for c in range(c0, c1):
        near[c - c0] = -1
    for r in range(h):
        for c in range(c0, c1):
            if grid[r, c] != 0:
                near[c - c0] = r
            out[r, c] = float(r - near[c - c0])
    for c in range(c0, c1):
        near[c - c0] = h
    for r in range(h - 1, -1, -1):
        for c in range(c0, c1):
            if grid[r, c] != 0:
                near[c - c0] = r
            d = min(out[r, c], float(near[c - c0] - r))
            out[r, c] = d * d


@njit
def _dt1d(f, n, d, v, z):
    """Squared distance transform of the sampled function f[0:n] into d[0:n] (float64)."""
    k = 0
    v[0] = 0
    z[0] = -1e20
    z[1] = 1e20
    for q in range(1, n):
        s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        while s <= z[k]:  # bounded: k decreases each time and stops at 0 (z[0] = -inf)
            k -= 1
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = 1e20
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


@njit
def row_pass_wide(out, bias, r0, r1):
    """:func:`row_pass` for maps with a side of :data:`MAX_SIDE` or more, in place on
    :func:`column_pass_wide`'s squared distances, in float64."""
    w = out.shape[1]
    wp = w + 2
    f = np.empty(wp)
    f[0] = 0.0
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


def column_store(out: np.ndarray) -> tuple[np.ndarray, int]:
    """The flat array the column pass writes into (a view of ``out``) and its row stride."""
    h, w = out.shape
    if h < UINT16_ROWS:
        return out.view(np.uint16).reshape(-1), 4 * w
    return out.view(np.int32).reshape(-1), 2 * w


def distance_map(grid: np.ndarray, bias: float) -> np.ndarray:
    """(H, W) float64 ``max(e - bias, 0)``, e the distance from each cell centre to the
    nearest obstacle centre, the map's outside being a ring of obstacle cells; ``grid`` a
    C-contiguous (H, W) uint8 array. One call of each pass (the threaded blocks of
    :mod:`fuzzygk.clearance` give the same numbers)."""
    h, w = grid.shape
    out = np.empty((h, w))
    if max(h, w) >= MAX_SIDE:
        column_pass_wide(grid, out, 0, w)
        row_pass_wide(out, bias, 0, h)
        return out
    tf, stride = column_store(out)
    column_pass(grid.reshape(-1), tf, w, stride, 0, w)
    row_pass(tf, stride, out, bias, 0, h)
    return out
