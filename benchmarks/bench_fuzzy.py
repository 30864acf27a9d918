"""Median time of one fuzzy evaluation: the numba kernel vs scikit-fuzzy.

Run: ``python -m benchmarks.bench_fuzzy [--inputs 2000] [--skfuzzy 30]``

* ``evaluate_into``: the planner's fast path (preallocated arrays, no checks), timed
  one call at a time, so the figure includes the Python -> numba dispatch.
* ``evaluate``: the checked path that returns an :class:`Evaluation`.
* scikit-fuzzy ``compute()``, stock (``ControlSystem``; it rebuilds its rule order on
  every call) and with the rule order computed once (``FixedOrderControlSystem``),
  reading only the crisp output; median of single calls on fresh inputs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from skfuzzy import control as ctrl

from fuzzygk.fuzzy import FuzzySystem
from fuzzygk.fuzzy.reference import build_control_system


def _inputs(n, seed=0):
    rng = np.random.default_rng(seed)
    lo = np.array([0, 0, 0, 0, 0, -np.pi, 0, -1.0])
    hi = np.array([6, 6, 6, 6, 6, np.pi, 20, 1.0])
    return rng.uniform(lo, hi, size=(n, 8))


def _median_us(fn, xs, repeats=5):
    """Median over ``repeats`` warm passes of the mean time per call, microseconds."""
    for x in xs[: min(len(xs), 50)]:
        fn(x)
    passes = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for x in xs:
            fn(x)
        passes.append((time.perf_counter() - t0) / len(xs))
    return 1e6 * float(np.median(passes))


def _per_call_median_us(fn, xs):
    """Median of single-call times, microseconds (timer overhead included)."""
    for x in xs[:50]:
        fn(x)
    ts = np.empty(len(xs))
    clock = time.perf_counter
    for i, x in enumerate(xs):
        t0 = clock()
        fn(x)
        ts[i] = clock() - t0
    return 1e6 * float(np.median(ts))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", type=int, default=2000, help="random inputs for the kernel")
    ap.add_argument("--skfuzzy", type=int, default=30, help="random inputs for scikit-fuzzy")
    args = ap.parse_args()

    fs = FuzzySystem.from_toml()
    xs = list(_inputs(args.inputs))
    m, s, a = np.zeros(fs.n_terms), np.zeros(fs.n_rules), np.zeros(fs.n_out)

    def fast(x):
        fs.evaluate_into(x, m, s, a)

    print(f"rule base: {fs}")
    print(f"evaluate_into  median of per-call times  : {_per_call_median_us(fast, xs):9.2f} us")
    print(f"evaluate_into  median of 5 passes (mean) : {_median_us(fast, xs):9.2f} us")
    print(f"evaluate       median of 5 passes (mean) : {_median_us(fs.evaluate, xs):9.2f} us")

    # Fresh inputs for every call: scikit-fuzzy's cache answers a repeated input from
    # memory, which is not what a planner sees.
    n = args.skfuzzy
    for fixed, name in ((False, "stock ControlSystem"), (True, "rule order computed once")):
        sk_xs = list(_inputs(4 * n, seed=1 + fixed))
        system, antecedents, consequent, _ = build_control_system(fs.rulebase, fixed_order=fixed)
        sim = ctrl.ControlSystemSimulation(system)

        def compute(x, sim=sim, antecedents=antecedents, label=consequent.label):
            for ant, v in zip(antecedents, x):
                sim.input[ant.label] = float(v)
            sim.compute()
            return sim.output.get(label, 0.0)

        for x in sk_xs[:n]:
            compute(x)  # warm up
        ts = []
        for x in sk_xs[n:]:
            t0 = time.perf_counter()
            compute(x)
            ts.append(time.perf_counter() - t0)
        us = 1e6 * float(np.median(ts))
        print(f"scikit-fuzzy compute(), {name:25s}: {us:9.1f} us")


if __name__ == "__main__":
    main()
