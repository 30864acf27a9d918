"""Fuzzy-GK's plan time against Hybrid A*'s on every map of Table 2, in the same run.

    python -m benchmarks.bench_table2_speed [--count 10] [--time-repeats 3] [--maps a,b]
        [--out build/table2-speed] [--from-parquet] [--docs [PAGE]]

Runs ``fuzzygk bench --planners fuzzygk,hybrid-astar`` with Table 2's settings
(``benchmarks.table2``: the shipped maps ``maps/*.yaml`` as they are; each MovingAI map at
its scale, the CLI's 4 x 4 robot, ``--count`` scenarios, each deterministic planner timed
``--time-repeats`` times, the row keeping the least) on the four shipped maps, the four
MovingAI maps of Table 2 and the repository's five other MovingAI maps (at ``--scale auto``:
passages two robot widths). Both planners plan each scenario in turn, so they share the
machine's load. Prints per map the scenarios, each planner's successes and median time per
plan over all its runs, the ratio of the medians, and whether Fuzzy-GK's median is at most
:data:`TARGET_RATIO` of Hybrid A*'s.

``fuzzygk bench`` plans each Fuzzy-GK run on a copy of the scenario's map that no plan has
seen: its time includes the distance transform and every stage's whole work, as the other
planners' times include what they compute from the grid. A map keeps what the plans on it
found (:mod:`fuzzygk.memo`: the clearance map, boundary points, markers, pair tests, the
search's hop fields), as a planner serving many queries on one static map would; the
**map seen** column times that: each scenario planned once on its own map, then
``--time-repeats`` times again on it, the least kept; its median over the scenarios.

``--docs`` writes the table into block ``table2-speed`` of ``docs/performance.md``
(``benchmarks._docs``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import polars as pl

from benchmarks import _docs
from benchmarks.table2 import MOVINGAI, SHIPPED

REPO = Path(__file__).resolve().parents[1]
#: The repository's other MovingAI maps, at ``--scale auto``.
OTHER_MOVINGAI = (
    "maze-128-128-2",
    "orz900d",
    "random-32-32-10",
    "room-32-32-4",
    "warehouse-10-20-10-2-1",
)
PLANNERS = ("fuzzygk", "hybrid-astar")
#: Target: Fuzzy-GK's median plan time at most this share of Hybrid A*'s.
TARGET_RATIO = 0.5


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10, help="scenarios per MovingAI map (10)")
    ap.add_argument("--time-repeats", type=int, default=3, help="plans per row, least kept (3)")
    names = ["shipped", *MOVINGAI, *OTHER_MOVINGAI]
    ap.add_argument("--maps", help=f"comma-separated, of {', '.join(names)} (default all)")
    ap.add_argument("--out", type=Path, default=REPO / "build" / "table2-speed")
    ap.add_argument("--from-parquet", action="store_true", help="reuse --out's Parquet files")
    _docs.add_option(ap, _docs.DOCS / "performance.md", "table2-speed")
    return ap


def runs(args) -> list[tuple[str, list[str]]]:
    """(name, ``fuzzygk bench`` arguments) of every run asked for."""
    out = []
    for name in ["shipped", *MOVINGAI, *OTHER_MOVINGAI]:
        if name == "shipped":
            extra = [str(REPO / "maps" / f"{m}.yaml") for m in SHIPPED]
        else:
            scale = str(MOVINGAI.get(name, "auto"))
            extra = ["--movingai", str(REPO / "data" / "movingai" / f"{name}.map")]
            extra += ["--scale", scale, "--count", str(args.count)]
        out.append((name, extra))
    if args.maps:
        keep = {m.strip() for m in args.maps.split(",")}
        unknown = keep - {n for n, _ in out}
        if unknown:
            raise SystemExit(f"--maps: unknown map(s) {', '.join(sorted(unknown))}")
        out = [r for r in out if r[0] in keep]
    return out


def bench(name: str, extra: list[str], args) -> pl.DataFrame:
    """The rows of one ``fuzzygk bench`` run (or of its Parquet file, ``--from-parquet``)."""
    from fuzzygk.cli import main as fuzzygk_main

    path = args.out / f"{name}.parquet"
    if not (args.from_parquet and path.is_file()):
        argv = ["bench", *extra, "--planners", ",".join(PLANNERS)]
        argv += ["--time-repeats", str(args.time_repeats), "--no-progress", "--out", str(path)]
        t0 = time.perf_counter()
        code = fuzzygk_main(argv)
        if code != 0:
            raise SystemExit(f"fuzzygk {' '.join(argv)} exited with {code}")
        print(f"{name}: {time.perf_counter() - t0:.0f} s")
    rows = pl.read_parquet(path)
    if name == "shipped":
        return rows.with_columns(pl.col("scenario").alias("map"))
    return rows.with_columns(pl.lit(name).alias("map"))


def scenarios_of(name: str, args) -> list:
    """The scenarios ``fuzzygk bench`` plans for run ``name`` (the same choice)."""
    import math

    from fuzzygk.cli.bench import MOVINGAI_ROBOT
    from fuzzygk.comparison.movingai import movingai_scenarios
    from fuzzygk.comparison.scaling import scale_of
    from fuzzygk.maps import load_map
    from fuzzygk.robot import Robot
    from fuzzygk.scenario import load_scenario

    if name == "shipped":
        return [load_scenario(REPO / "maps" / f"{m}.yaml") for m in SHIPPED]
    path = REPO / "data" / "movingai" / f"{name}.map"
    spec = dict(MOVINGAI_ROBOT)  # the CLI's MovingAI robot
    robot = Robot(max_rotation=math.radians(spec.pop("max_rotation_deg")), **spec)
    scale = scale_of(MOVINGAI.get(name, "auto"), load_map(path).grid, robot)
    sel = movingai_scenarios(path, path.with_suffix(".scen"), scale=scale, robot=robot,
                             count=args.count)  # fmt: skip
    return sel.scenarios


def seen_map_medians(name: str, args) -> dict[str, float]:
    """Map name -> median ms of Fuzzy-GK plans on a map planned on before (module
    docstring)."""
    from fuzzygk.planner import plan

    per_map: dict[str, list[float]] = {}
    for scn in scenarios_of(name, args):
        plan(scn)
        best = float("inf")
        for _ in range(args.time_repeats):
            t0 = time.perf_counter()
            plan(scn)
            best = min(best, time.perf_counter() - t0)
        key = scn.name if name == "shipped" else name
        per_map.setdefault(key, []).append(1000 * best)
    return {k: statistics.median(v) for k, v in per_map.items()}


def table(rows: pl.DataFrame, new_map: dict[str, float]) -> tuple[list[str], list[list[object]]]:
    header = [
        "map",
        "scenarios",
        "Fuzzy-GK success",
        "Hybrid A* success",
        "Fuzzy-GK median (ms)",
        "Hybrid A* median (ms)",
        "ratio",
        f"at most {TARGET_RATIO:g}",
        "Fuzzy-GK, map seen (ms)",
        "ratio, map seen",
    ]
    body = []
    for (name,), part in rows.group_by(["map"], maintain_order=True):
        cells = {}
        for planner in PLANNERS:
            p = part.filter(pl.col("planner") == planner)
            cells[planner] = (
                int(p["success"].sum()),
                p.height,
                1000 * statistics.median(p["seconds"].to_list()),
            )
        fg, ha = cells["fuzzygk"], cells["hybrid-astar"]
        ratio = fg[2] / ha[2]
        body.append(
            [
                name,
                fg[1],
                f"{fg[0]}/{fg[1]}",
                f"{ha[0]}/{ha[1]}",
                f"{fg[2]:.1f}",
                f"{ha[2]:.1f}",
                f"{ratio:.2f}",
                "yes" if ratio <= TARGET_RATIO else "**no**",
                f"{new_map[name]:.1f}" if name in new_map else "–",
                f"{new_map[name] / ha[2]:.2f}" if name in new_map else "–",
            ]
        )
    return header, body


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    start = _docs.load()
    parts = [bench(name, extra, args) for name, extra in runs(args)]
    rows = pl.concat(parts, how="diagonal_relaxed")
    new_map = {}
    for name, _ in runs(args):
        new_map.update(seen_map_medians(name, args))
    header, body = table(rows, new_map)
    text = _docs.table(header, body)
    print(text)
    if args.docs:
        note = (
            "Median over all runs of each planner (failed runs included), both planners "
            "in one `fuzzygk bench` run per map; each row is the least of "
            f"{args.time_repeats} plans of the scenario."
        )
        _docs.publish(args.docs, "table2-speed", text + "\n\n" + note,
                      "benchmarks.bench_table2_speed", start_load=start)  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
