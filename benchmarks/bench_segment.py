"""The swept-disc segment test on the pairs a real guide search tests, timed pair by pair.

    python -m benchmarks.bench_segment [--maps berlin orz big] [--repeat 9]
        [--save FILE] [--load FILE] [--guide]

For each map the pairs are those :func:`fuzzygk._lazy_kernels.lazy_guide_kernel` tests on
the nodes of a plan (``plan(scn).search``): its ``vis`` matrix is nonzero at every pair it
decided, :data:`~fuzzygk._visibility_kernels.VISIBLE` or
:data:`~fuzzygk._visibility_kernels.BLOCKED`.

* ``berlin``: Berlin_1_256 upscaled 2x, the 10 scenarios of
  :func:`fuzzygk.comparison.movingai.movingai_scenarios` (its 4 x 4 robot, radius 2);
* ``orz``: orz900d upscaled 2x, 2 of its scenarios, the same robot;
* ``big``: the 2048 x 2048 Berlin of :mod:`benchmarks.bench_big_maps` (40 x 40 robot).

Each pair set is then decided again by
:func:`~fuzzygk._visibility_kernels.segment_clear_kernel` in one compiled loop (the pairs'
end points as :func:`~fuzzygk._visibility_kernels.decide_pair` passes them), visible and
blocked pairs apart; printed per map: the pairs, their mean length, and the median over
``--repeat`` rounds of the CPU time per test (``time.process_time``) in ns, and "same" when
every answer equals the one the guide search recorded.

``--save FILE`` writes the collected pairs (maps, clearance maps, nodes, pairs, answers) to
an ``.npz`` file; ``--load FILE`` times those instead of collecting them, so that two
versions of the kernel (another checkout on ``PYTHONPATH``) are timed on the same pairs and
their answers compared with the same record. ``--guide`` also prints the median warm guide
stage (``stage_seconds['guide']``, CPU time) of each Berlin scenario's plan and their sum.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT / "data" / "movingai"
MAPS = ("berlin", "orz", "big")


def _scenarios(name: str):
    from fuzzygk.comparison.movingai import movingai_scenarios

    if name == "big":
        from benchmarks.bench_big_maps import _scenario

        return [_scenario(2048)]
    stem, count = {"berlin": ("Berlin_1_256", 10), "orz": ("orz900d", 2)}[name]
    sel = movingai_scenarios(MOVINGAI / f"{stem}.map", MOVINGAI / f"{stem}.scen", count=count)
    return sel.scenarios


def collect(name: str) -> list[dict]:
    """The tested pairs of each scenario of map ``name`` (see the module docstring)."""
    from fuzzygk import _lazy_kernels as lz
    from fuzzygk import _visibility_kernels as vk
    from fuzzygk.planner import plan

    out = []
    for scn in _scenarios(name):
        sp = plan(scn).search
        grid = np.ascontiguousarray(scn.map.grid, dtype=np.uint8)
        clearance, nodes = sp.clearance, np.ascontiguousarray(sp.graph.nodes)
        radius = 0.5 * scn.robot.width
        r, h = float(scn.robot.min_turning_radius), scn.start_heading
        h = np.nan if h is None else float(h)
        *_, vis, _ = lz.lazy_guide_kernel(
            grid, clearance, nodes, radius, vk.SAMPLE_SPACING, 0, 1, h, r, lz.DETOUR_BUCKET, True
        )
        state = vis & getattr(lz, "STATE", 0xFF)  # the pair state, without any flag bits
        a, b = np.nonzero(np.triu(state != 0, 1))
        keep = (nodes[a] != nodes[b]).any(axis=1)  # same position: marked, never tested
        a, b = a[keep], b[keep]
        out.append(
            {
                "grid": grid,
                "clearance": clearance,
                "nodes": nodes,
                "radius": radius,
                "a": a.astype(np.int64),
                "b": b.astype(np.int64),
                "visible": state[a, b] == vk.VISIBLE,
            }
        )
    return out


def save(path: Path, sets: dict[str, list[dict]]) -> None:
    arrays = {}
    for name, cases in sets.items():
        for i, case in enumerate(cases):
            for key, value in case.items():
                arrays[f"{name}/{i}/{key}"] = np.asarray(value)
    np.savez_compressed(path, **arrays)


def load(path: Path) -> dict[str, list[dict]]:
    data = np.load(path)
    sets: dict[str, dict[int, dict]] = {}
    for key in data.files:
        name, i, field = key.split("/")
        sets.setdefault(name, {}).setdefault(int(i), {})[field] = data[key]
    return {
        name: [{**c, "radius": float(c["radius"])} for _, c in sorted(cases.items())]
        for name, cases in sets.items()
    }


def _loop():
    import numba

    from fuzzygk import _visibility_kernels as vk

    @numba.njit
    def decide(grid, clearance, nodes, a, b, radius, out):
        for k in range(a.shape[0]):
            i, j = a[k], b[k]
            out[k] = vk.segment_clear_kernel(
                grid, clearance, nodes[i, 0], nodes[i, 1], nodes[j, 0], nodes[j, 1], radius, 0.5
            )

    return decide


def time_sets(sets: dict[str, list[dict]], repeat: int) -> None:
    decide = _loop()
    for name, cases in sets.items():
        for kind in ("visible", "blocked"):
            runs, same, count, lengths = [], True, 0, []
            chosen = []
            for c in cases:
                sel = c["visible"] if kind == "visible" else ~c["visible"]
                a, b = c["a"][sel].copy(), c["b"][sel].copy()
                chosen.append((c, a, b, np.empty(a.shape[0], dtype=np.bool_)))
                count += a.shape[0]
                lengths.append(np.hypot(*(c["nodes"][a] - c["nodes"][b]).T))
            for c, a, b, out in chosen:  # compile and warm
                decide(c["grid"], c["clearance"], c["nodes"], a, b, c["radius"], out)
                same &= bool((out == (kind == "visible")).all())
            for _ in range(repeat):
                t = 0.0
                for c, a, b, out in chosen:
                    t0 = time.process_time()
                    decide(c["grid"], c["clearance"], c["nodes"], a, b, c["radius"], out)
                    t += time.process_time() - t0
                runs.append(t)
            ns = 1e9 * statistics.median(runs) / max(count, 1)
            mean = float(np.concatenate(lengths).mean()) if count else 0.0
            ok = "same" if same else "DIFFERENT"
            print(f"{name:7s} {kind:8s} {count:9d} pairs, mean length {mean:6.1f}: "
                  f"{ns:8.1f} ns/test  {ok}", flush=True)  # fmt: skip


def guide_times(repeat: int) -> None:
    from fuzzygk.planner import plan

    time.perf_counter = time.process_time  # the stage clocks read CPU time
    total = 0.0
    for scn in _scenarios("berlin"):
        plan(scn)
        t = statistics.median(plan(scn).summary.stage_seconds["guide"] for _ in range(repeat))
        total += t
        print(f"guide {scn.name:28s} {1e3 * t:8.2f} ms", flush=True)
    print(f"guide sum of medians {1e3 * total:8.2f} ms")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--maps", nargs="+", choices=MAPS, default=list(MAPS))
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--save", type=Path, help="write the collected pairs here (.npz)")
    ap.add_argument("--load", type=Path, help="time the pairs of this file instead")
    ap.add_argument("--guide", action="store_true", help="also the Berlin guide stage times")
    args = ap.parse_args()
    if args.load:
        sets = {k: v for k, v in load(args.load).items() if k in args.maps}
    else:
        sets = {name: collect(name) for name in args.maps}
        if args.save:
            save(args.save, sets)
    time_sets(sets, args.repeat)
    if args.guide:
        guide_times(args.repeat)


if __name__ == "__main__":
    main()
