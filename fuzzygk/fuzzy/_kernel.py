"""Numba kernel: one Mamdani evaluation of a compiled rule base (paper section 4).

It reproduces scikit-fuzzy 0.5.0's ``ControlSystemSimulation.compute`` step by step,
so the two agree bit for bit on memberships and firing strengths (and on the crisp
output to rounding):

1. fuzzify: clip each input to its universe (``clip_to_bounds``), then read every
   term's sampled membership by ``np.interp``'s arithmetic;
2. rules: AND = min, NOT = 1 - mu; a rule's strength cuts its output term
   (implication = min) and the cuts of one term are combined by max;
3. aggregate: the output set is ``max_k min(cut_k, mf_k)``; for the centroid the
   output samples are joined by the points where each used term crosses its cut
   level (scikit-fuzzy's ``find_memberships``), and the piecewise-linear centroid
   of ``skfuzzy.defuzzify.centroid`` is taken over them.

The reference it is tested against is :mod:`fuzzygk.fuzzy.reference`.
"""

from __future__ import annotations

import numpy as np

from .._numba import njit

STATUS_OK = 0
STATUS_NO_RULE_FIRED = 1
STATUS_NAN_INPUT = 2

_EPS = np.finfo(np.float64).eps


# ------------------------------------------------------------------ 1. fuzzify


@njit
def _fuzzify(inputs, grid, grid_start, term_start, term_table, table_start, memberships):
    """Every input term's membership degree into ``memberships``; True when an input is
    NaN (its terms are then 0)."""
    nan_input = False
    for i in range(grid_start.size - 1):
        x = inputs[i]
        if np.isnan(x):
            nan_input = True
            for t in range(term_start[i], term_start[i + 1]):
                memberships[t] = 0.0
            continue
        g0 = grid_start[i]
        n = grid_start[i + 1] - g0
        x, j = _clip_and_locate(grid, g0, n, x)
        exact = j == n - 1 or grid[g0 + j] == x
        for t in range(term_start[i], term_start[i + 1]):
            s = table_start[t] + j
            if exact:
                memberships[t] = term_table[s]
            else:
                slope = (term_table[s + 1] - term_table[s]) / (grid[g0 + j + 1] - grid[g0 + j])
                memberships[t] = slope * (x - grid[g0 + j]) + term_table[s]
    return nan_input


@njit
def _clip_and_locate(grid, g0, n, x):
    """``x`` clipped to the universe ``grid[g0 : g0 + n]`` (``clip_to_bounds``), and the
    sample ``j`` that ``np.interp`` interpolates from: ``grid[j] <= x < grid[j + 1]``, or
    the last sample."""
    lo = grid[g0]
    hi = grid[g0 + n - 1]
    if x > hi:
        x = hi
    if x < lo:
        x = lo
    if x == hi:
        return x, n - 1
    a = 0
    b = n - 1
    while b - a > 1:
        m = (a + b) // 2
        if grid[g0 + m] <= x:
            a = m
        else:
            b = m
    return x, a


# ------------------------------------------------------------------ 2. rules


@njit
def _fire_rules(memberships, rule_terms, rule_negated, rule_size, rule_consequent, strengths, cuts):
    """Rule strength = min over its clauses (NOT = 1 - mu) into ``strengths``; each output
    term's cut = max over the rules that name it, into ``cuts``."""
    for k in range(cuts.size):
        cuts[k] = 0.0
    for r in range(rule_size.size):
        s = 1.0
        for c in range(rule_size[r]):
            mu = memberships[rule_terms[r, c]]
            if rule_negated[r, c]:
                mu = 1.0 - mu
            if c == 0 or mu < s:
                s = mu
        strengths[r] = s
        k = rule_consequent[r]
        if s > cuts[k]:
            cuts[k] = s


# ------------------------------------------------------------------ 3. aggregate


@njit
def _aggregate(cuts, out_mf, out_used, aggregated):
    """The output set ``max_k min(cut_k, mf_k)`` into ``aggregated``; True when some used
    output term has a cut above 0 (a rule fired).

    Term by term along the samples (contiguous rows of ``out_mf``); max and min are exact,
    so the order of the terms does not change a bit of the result.
    """
    fired = False
    aggregated[:] = 0.0
    for k in range(out_used.size):
        if not out_used[k]:
            continue
        c = cuts[k]
        if c > 0.0:
            fired = True
        for j in range(out_mf.shape[1]):
            w = min(c, out_mf[k, j])
            if w > aggregated[j]:
                aggregated[j] = w
    return fired


@njit(inline="always")
def _above(ya, y):
    """Whether an output term's sample ``ya`` counts as above its cut level ``y``
    (``find_memberships``: strictly above a cut of 0, else at or above it)."""
    return ya > y if y == 0.0 else ya >= y


@njit
def _next_crossing(out_mf, k, y, j, n_out):
    """The first sample interval ``[j', j' + 1]`` with ``j' >= j`` in which term ``k``
    crosses its cut level ``y`` (:func:`_above` differs at its ends), or ``n_out - 1``."""
    row = out_mf[k]
    prev = _above(row[j], y)
    if y == 0.0:  # _above for each case, the test out of the loop
        while j < n_out - 1:
            cur = row[j + 1] > y
            if cur != prev:
                return j
            j += 1
    else:
        while j < n_out - 1:
            cur = row[j + 1] >= y
            if cur != prev:
                return j
            j += 1
    return n_out - 1


@njit
def _cut_crossings(cuts, out_x, out_mf, out_used, merged, following):
    """The output samples joined by the points where each used term crosses its cut
    level (scikit-fuzzy's ``find_memberships``), into ``merged``; returns their count.

    Interval by interval, each sample then that interval's crossings in term order; the
    crossings are found term by term along a term's row (``following[k]``: term k's next
    crossing interval, a scratch of K floats), and the samples between them are copied
    in runs: the same points in the same order as the interval-by-interval scan."""
    n_out = out_x.size
    none = n_out - 1
    for k in range(out_used.size):
        following[k] = _next_crossing(out_mf, k, cuts[k], 0, n_out) if out_used[k] else none
    m = 0
    j = 0
    while True:
        jn = none  # the next interval with a crossing
        for k in range(out_used.size):
            f = int(following[k])
            if f < jn:
                jn = f
        for i in range(j, min(jn, n_out - 2) + 1):
            merged[m] = out_x[i]
            m += 1
        if jn >= none:
            break
        for k in range(out_used.size):
            if int(following[k]) == jn:
                y = cuts[k]
                ya = out_mf[k, jn]
                yb = out_mf[k, jn + 1]
                merged[m] = out_x[jn] + (y - ya) * (out_x[jn + 1] - out_x[jn]) / (yb - ya)
                m += 1
                following[k] = _next_crossing(out_mf, k, y, jn + 1, n_out)
        j = jn + 1
    merged[m] = out_x[n_out - 1]
    return m + 1


@njit
def _sort_unique(merged, m):
    """Sort ``merged[:m]`` and drop exact duplicates (``np.union1d``); returns the new
    count. The points are nearly sorted already: insertion sort."""
    for p in range(1, m):
        v = merged[p]
        q = p - 1
        while q >= 0 and merged[q] > v:
            merged[q + 1] = merged[q]
            q -= 1
        merged[q + 1] = v
    w = 1
    for p in range(1, m):
        if merged[p] != merged[w - 1]:
            merged[w] = merged[p]
            w += 1
    return w


# ------------------------------------------------------------------ 4. defuzzify


@njit
def _centroid(merged, m, cuts, out_x, out_mf, out_slope, out_used, aggregated):
    """Piecewise-linear centroid (``skfuzzy.defuzzify.centroid``) of the aggregated set
    over the joined points ``merged[:m]``.

    The set's value at each point is looked up here rather than in a helper: a numba
    call with array arguments costs reference counting, and this runs once per point.
    """
    n_out = out_x.size
    sum_moment_area = 0.0
    sum_area = 0.0
    jj = 0  # the sample interval of the previous, smaller point: the search moves forward
    x1 = 0.0
    y1 = 0.0
    for p in range(m):
        x2 = merged[p]
        if x2 < out_x[0] or x2 > out_x[n_out - 1]:
            y2 = 0.0
        elif x2 == out_x[n_out - 1]:
            y2 = aggregated[n_out - 1]
        else:
            while out_x[jj + 1] <= x2:
                jj += 1
            if out_x[jj] == x2:
                y2 = aggregated[jj]
            else:
                y2 = 0.0
                for k in range(out_used.size):
                    if out_used[k]:
                        u = min(cuts[k], out_slope[k, jj] * (x2 - out_x[jj]) + out_mf[k, jj])
                        if u > y2:
                            y2 = u
        if p > 0 and not ((y1 == y2 and y2 == 0.0) or x1 == x2):
            moment, area = _trapezoid(x1, y1, x2, y2)
            sum_moment_area += moment * area
            sum_area += area
        x1 = x2
        y1 = y2
    return sum_moment_area / max(sum_area, _EPS)


@njit
def _trapezoid(x1, y1, x2, y2):
    """(Centroid, area) of the segment from (x1, y1) to (x2, y2) under the set, as
    ``skfuzzy.defuzzify.centroid`` takes them."""
    if y1 == y2:
        return 0.5 * (x1 + x2), (x2 - x1) * y1
    if y1 == 0.0 and y2 != 0.0:
        return 2.0 / 3.0 * (x2 - x1) + x1, 0.5 * (x2 - x1) * y2
    if y2 == 0.0 and y1 != 0.0:
        return 1.0 / 3.0 * (x2 - x1) + x1, 0.5 * (x2 - x1) * y1
    moment = (2.0 / 3.0 * (x2 - x1) * (y2 + 0.5 * y1)) / (y1 + y2) + x1
    return moment, 0.5 * (x2 - x1) * (y1 + y2)


# ------------------------------------------------------------------ packed entry point
# Numba's dispatcher costs about 0.3 us per array argument; the planner calls the
# kernel once per step, so the compiled arrays travel packed in one float64 and one
# int64 array (7 arguments instead of 19) and are unpacked as views inside.

_HEADER = 8  # n_inputs, n_terms, n_rules, width, n_out, n_out_terms, grid size, table size


def pack(c):
    """Pack a :class:`~fuzzygk.fuzzy.rulebase.CompiledRulebase` for :func:`evaluate_packed`.

    Returns
    -------
    fdata : (F,) float64
        grid, term_table, out_x, out_mf (row-major), out_slope (row-major).
    idata : (I,) int64
        A header of sizes, then grid_start, term_start, table_start, rule_terms
        (row-major), rule_negated, rule_size, rule_consequent, out_used.
    work_size : int
        Length of the float64 scratch array: cuts (K), each term's next crossing (K),
        merged points.
    """
    n_rules, width = c.rule_terms.shape
    k, n = c.out_mf.shape
    header = [
        c.grid_start.size - 1,
        c.term_input.size,
        n_rules,
        width,
        n,
        k,
        c.grid.size,
        c.term_table.size,
    ]
    idata = np.concatenate(
        [
            np.asarray(header, dtype=np.int64),
            c.grid_start,
            c.term_start,
            c.table_start,
            c.rule_terms.ravel(),
            c.rule_negated.ravel().astype(np.int64),
            c.rule_size,
            c.rule_consequent,
            c.out_used.astype(np.int64),
        ]
    ).astype(np.int64)
    fdata = np.concatenate(
        [c.grid, c.term_table, c.out_universe, c.out_mf.ravel(), c.out_slope.ravel()]
    ).astype(np.float64)
    return fdata, idata, 2 * k + c.merged_capacity


@njit
def evaluate_packed(inputs, fdata, idata, memberships, strengths, aggregated, work):
    """Evaluate the system once on its packed arrays (see :func:`pack`), filling the
    caller's arrays; allocates nothing.

    Parameters
    ----------
    inputs : (n_inputs,) float64
    fdata, idata
        :func:`pack`'s arrays of a :class:`~fuzzygk.fuzzy.rulebase.CompiledRulebase`,
        unpacked here as views.
    memberships : (T,) float64, out
        Every input term's membership degree (0 for the terms of a NaN input).
    strengths : (R,) float64, out
        Every rule's firing strength (all 0 when an input is NaN).
    aggregated : (N,) float64, out
        The aggregated output set on the output universe samples.
    work : (2 K + N + K * (N - 1),) float64, scratch
        The cuts of the K output terms, their next crossings, then the merged output
        points.

    Returns
    -------
    crisp : float
        Centroid of the aggregated set; 0.0 unless the status is ``STATUS_OK``.
    status : int
        ``STATUS_OK``, ``STATUS_NO_RULE_FIRED`` or ``STATUS_NAN_INPUT``.
    """
    n_in = idata[0]
    n_terms = idata[1]
    n_rules = idata[2]
    width = idata[3]
    n_out = idata[4]
    k = idata[5]
    g = idata[6]
    tt = idata[7]
    p = _HEADER
    grid_start = idata[p : p + n_in + 1]
    p += n_in + 1
    term_start = idata[p : p + n_in + 1]
    p += n_in + 1
    table_start = idata[p : p + n_terms]
    p += n_terms
    rule_terms = idata[p : p + n_rules * width].reshape((n_rules, width))
    p += n_rules * width
    rule_negated = idata[p : p + n_rules * width].reshape((n_rules, width))
    p += n_rules * width
    rule_size = idata[p : p + n_rules]
    p += n_rules
    rule_consequent = idata[p : p + n_rules]
    p += n_rules
    out_used = idata[p : p + k]
    q = 0
    grid = fdata[q : q + g]
    q += g
    term_table = fdata[q : q + tt]
    q += tt
    out_x = fdata[q : q + n_out]
    q += n_out
    out_mf = fdata[q : q + k * n_out].reshape((k, n_out))
    q += k * n_out
    out_slope = fdata[q : q + k * (n_out - 1)].reshape((k, n_out - 1))
    cuts, following, merged = work[:k], work[k : 2 * k], work[2 * k :]
    if _fuzzify(inputs, grid, grid_start, term_start, term_table, table_start, memberships):
        strengths[:] = 0.0
        aggregated[:] = 0.0
        return 0.0, STATUS_NAN_INPUT
    _fire_rules(memberships, rule_terms, rule_negated, rule_size, rule_consequent, strengths, cuts)
    if not _aggregate(cuts, out_mf, out_used, aggregated):
        return 0.0, STATUS_NO_RULE_FIRED
    m = _cut_crossings(cuts, out_x, out_mf, out_used, merged, following)
    m = _sort_unique(merged, m)
    return _centroid(merged, m, cuts, out_x, out_mf, out_slope, out_used, aggregated), STATUS_OK


@njit
def evaluate_flat(fdata, idata, flat):
    """:func:`evaluate_packed` with every per-caller array a view into one: ``flat`` is
    inputs, memberships, strengths, aggregated and the scratch, end to end (the layout of
    :func:`flat_layout`). Three dispatcher arguments instead of seven."""
    n_in = idata[0]
    n_terms = idata[1]
    n_rules = idata[2]
    n_out = idata[4]
    a = n_in
    b = a + n_terms
    c = b + n_rules
    d = c + n_out
    return evaluate_packed(flat[:a], fdata, idata, flat[a:b], flat[b:c], flat[c:d], flat[d:])


def flat_layout(idata, work_size):
    """The (start, stop) of inputs, memberships, strengths, aggregated and work in the
    flat buffer of :func:`evaluate_flat`, and its length."""
    sizes = [int(idata[0]), int(idata[1]), int(idata[2]), int(idata[4]), int(work_size)]
    bounds = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    return list(zip(bounds[:-1], bounds[1:])), bounds[-1]
