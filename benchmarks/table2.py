"""Regenerate Table 2 and its figure in one command:

    python -m benchmarks.table2 [--seeds 5] [--ompl-time 0.5] [--count 10] [--time-repeats 3]
        [--out build/table2] [--from-parquet] [--docs PAGE]

Runs ``fuzzygk bench`` (in this process, as the command line does) with every available
planner on the shipped maps ``maps/*.yaml`` and on the repository's MovingAI maps
(:data:`MOVINGAI`: each at its scale, the CLI's 4 x 4 robot), writes the per-run rows as
Parquet under ``--out``, draws ``docs/comparison.png`` (benchmarks.plot_comparison) and
rewrites the generated parts of ``docs/comparison.md`` (between ``<!-- table2:NAME:start -->``
and ``<!-- table2:NAME:end -->`` markers), all in one write, aside and renamed. ``--docs PAGE``
writes another page holding the same markers instead, and its figure beside it. Prints the
wall time of each run and of the whole. OMPL's planners are left out, with a message, when
OMPL is not installed.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import polars as pl

from benchmarks import plot_comparison
from fuzzygk.cli import main as fuzzygk_main
from fuzzygk.comparison import registry, tables
from tools.docs_table import write_page

REPO = Path(__file__).resolve().parents[1]

#: The MovingAI maps of the comparison and the scale each is run at (docs/comparison.md
#: says why these scales).
MOVINGAI = {"Berlin_1_256": 2, "arena2": 2, "den312d": 4, "room-64-64-8": 8}
SHIPPED = ["env1", "env2", "env3", "mk"]
#: Fuzzy-GK's targets against the kinodynamic peers.
TIME_FACTOR, LENGTH_SHARE = 2.0, 0.03


def run_bench(args, out: Path, extra: list[str]) -> float:
    """One ``fuzzygk bench`` run writing ``out``; returns its wall time."""
    names = ",".join(registry.PLANNERS)
    argv = ["bench", *extra, "--planners", names, "--seeds", str(args.seeds)]
    argv += ["--ompl-time", str(args.ompl_time), "--time-repeats", str(args.time_repeats)]
    argv += ["--out", str(out), "--no-progress"]
    t0 = time.perf_counter()
    code = fuzzygk_main(argv)
    if code != 0:
        raise SystemExit(f"fuzzygk {' '.join(argv)} exited with {code}")
    return time.perf_counter() - t0


def run_all(args) -> tuple[pl.DataFrame, pl.DataFrame, dict]:
    """(shipped rows, MovingAI rows, seconds per run)."""
    args.out.mkdir(parents=True, exist_ok=True)
    seconds = {}
    shipped = args.out / "shipped.parquet"
    seconds["shipped"] = run_bench(
        args, shipped, [str(REPO / "maps" / f"{m}.yaml") for m in SHIPPED]
    )
    parts = []
    for scale in sorted(set(MOVINGAI.values())):
        maps = [m for m, s in MOVINGAI.items() if s == scale]
        extra = [
            a for m in maps for a in ("--movingai", str(REPO / "data" / "movingai" / f"{m}.map"))
        ]
        out = args.out / f"movingai-x{scale}.parquet"
        seconds[f"MovingAI x{scale}"] = run_bench(
            args, out, [*extra, "--scale", str(scale), "--count", str(args.count)]
        )
        parts.append(pl.read_parquet(out))
    movingai = pl.concat(parts)
    movingai.write_parquet(args.out / "movingai.parquet")
    return pl.read_parquet(shipped), movingai, seconds


def map_of(rows: pl.DataFrame) -> pl.DataFrame:
    """The rows with a ``map`` column: the scenario's MovingAI map (its name's prefix)."""
    pattern = "^(" + "|".join(re.escape(m) for m in MOVINGAI) + ")"
    return rows.with_columns(
        pl.col("scenario").str.extract(pattern).fill_null(pl.col("scenario")).alias("map")
    )


def _fmt(v, spec, none="–"):
    return none if v is None else format(v, spec)


def _pct(v, spec):
    """A share as a percentage, or "–"."""
    return _fmt(None if v is None else 100 * v, spec)


def shipped_table(rows: pl.DataFrame) -> str:
    """Table 2 on the shipped maps: one line per planner."""
    ok = pl.col("success")
    per = rows.group_by(["planner", "scenario"]).agg(pl.col("ratio").filter(ok).median().alias("r"))
    agg = tables.summary_by_planner(rows)
    extra = rows.group_by("planner").agg(
        ok.sum().alias("ok"),
        pl.len().alias("n"),
        pl.col("n_steps").filter(ok).median().alias("steps"),
        pl.col("max_abs_dtheta_deg").filter(ok).max().alias("dmax"),
        pl.col("min_clearance").filter(ok).min().alias("clear"),
    )
    head = (
        "| planner | honours | success | drivable | time median (ms) | "
        + " | ".join(f"ratio {m}" for m in SHIPPED)
        + " | max \\|dtheta\\| (deg) | turns over the limit | min clearance |"
    )
    lines = [head, "|" + "---|" * (8 + len(SHIPPED))]
    for a in agg.iter_rows(named=True):
        e = extra.filter(pl.col("planner") == a["planner"]).row(0, named=True)
        ratios = []
        for m in SHIPPED:
            r = per.filter((pl.col("planner") == a["planner"]) & (pl.col("scenario") == m))
            ratios.append(_fmt(r["r"][0] if r.height else None, ".3f"))
        lines.append(
            f"| {a['planner']} | {a['honours']} | {e['ok']}/{e['n']} | "
            f"{_pct(a['drivable_rate'], '.0f')} % | "
            f"{1000 * a['time_median_s']:.0f} | "
            + " | ".join(ratios)
            + f" | {_fmt(e['dmax'], '.0f')} | "
            f"{_pct(a['share_over_limit'], '.1f')} % | {_fmt(e['clear'], '.1f')} |"
        )
    return "\n".join(lines)


def solvable(rows: pl.DataFrame) -> pl.DataFrame:
    """The MovingAI rows of the scenarios A* solves (those with an optimum)."""
    return map_of(rows).filter(pl.col("optimum_length").is_not_null())


def movingai_table(rows: pl.DataFrame) -> str:
    """Table 2 on MovingAI: success / median ratio / median time, per map."""
    rows = solvable(rows)
    maps = [m for m in MOVINGAI if m in rows["map"].unique().to_list()]
    n = {m: rows.filter(pl.col("map") == m)["scenario"].n_unique() for m in maps}
    head = (
        "| planner | honours | " + " | ".join(f"{m} x{MOVINGAI[m]} ({n[m]})" for m in maps) + " |"
    )
    lines = [head, "|" + "---|" * (len(maps) + 2)]
    ok = pl.col("success")
    agg = rows.group_by(["planner", "map"]).agg(
        ok.cast(pl.Float64).mean().alias("s"),
        pl.col("ratio").filter(ok).median().alias("r"),
        pl.col("seconds").median().alias("t"),
    )
    for name in sorted(rows["planner"].unique().to_list(), key=registry.order):
        cells = []
        for m in maps:
            a = agg.filter((pl.col("planner") == name) & (pl.col("map") == m)).row(0, named=True)
            cells.append(f"{100 * a['s']:.0f} % / {_fmt(a['r'], '.3f')} / {1000 * a['t']:.0f} ms")
        lines.append(
            f"| {name} | {registry.get(name).honours.letters()} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


def target_lines(rows: pl.DataFrame, group: str) -> list[str]:
    """One line per map: Fuzzy-GK's time and length against the kinodynamic peers."""
    ok = pl.col("success")
    agg = rows.group_by(["planner", group]).agg(
        pl.col("kind").first(),
        ok.cast(pl.Float64).mean().alias("s"),
        pl.col("ratio").filter(ok).median().alias("r"),
        pl.col("seconds").median().alias("t"),
    )
    out = []
    for m in agg[group].unique(maintain_order=True).sort().to_list():
        here = agg.filter(pl.col(group) == m)
        fg = here.filter(pl.col("planner") == "fuzzygk")
        if fg.height == 0:
            continue
        fg = fg.row(0, named=True)
        peers = here.filter(
            (pl.col("kind") == "kinodynamic") & ~pl.col("planner").is_in(["fuzzygk", "reactive"])
        )
        out.append(f"* **{m}**: " + _target_text(fg, peers))
    return out


def _target_text(fg: dict, peers: pl.DataFrame) -> str:
    as_often = peers.filter(pl.col("s") >= fg["s"] - 1e-9)
    if as_often.height == 0:
        best = peers.sort("s", descending=True).row(0, named=True) if peers.height else None
        who = f" (the most: {best['planner']}, {100 * best['s']:.0f} %)" if best else ""
        return f"Fuzzy-GK succeeds in {100 * fg['s']:.0f} %, no kinodynamic peer as often{who}."
    fast = as_often.sort("t").row(0, named=True)
    t_ok = fg["t"] <= TIME_FACTOR * fast["t"]
    text = (
        f"time {1000 * fg['t']:.0f} ms against {fast['planner']}'s {1000 * fast['t']:.0f} ms, the "
        f"fastest kinodynamic peer that succeeds as often ({100 * fast['s']:.0f} % against "
        f"{100 * fg['s']:.0f} %): {'met' if t_ok else 'NOT met'}"
        f" ({fg['t'] / fast['t']:.2f} x; target {TIME_FACTOR:g} x)"
    )
    rated = as_often.drop_nulls("r")
    if rated.height and fg["r"] is not None:
        best = rated.sort("r").row(0, named=True)
        l_ok = fg["r"] <= (1 + LENGTH_SHARE) * best["r"]
        text += (
            f"; length ratio {fg['r']:.3f} against {best['planner']}'s {best['r']:.3f}, the "
            f"shortest of them: {'met' if l_ok else 'NOT met'} "
            f"({100 * (fg['r'] / best['r'] - 1):+.1f} %; target within {100 * LENGTH_SHARE:g} %)"
        )
    return text + "."


def failures_table(rows: pl.DataFrame) -> str:
    """Every scenario Fuzzy-GK fails: its reason, whether A* solves it, and the planners
    that do (successful runs / runs)."""
    lines = [
        "| scenario | A* solves it | Fuzzy-GK's reason | planners that solve it (runs) |",
        "|---|---|---|---|",
    ]
    fg = rows.filter((pl.col("planner") == "fuzzygk") & ~pl.col("success"))
    for r in fg.iter_rows(named=True):
        here = rows.filter(pl.col("scenario") == r["scenario"])
        solved = (
            here.group_by("planner")
            .agg(pl.col("success").sum().alias("ok"), pl.len().alias("n"))
            .filter(pl.col("ok") > 0)
        )
        names = sorted(solved["planner"].to_list(), key=registry.order)
        who = ", ".join(
            f"{n} ({solved.filter(pl.col('planner') == n).row(0, named=True)['ok']}/"
            f"{solved.filter(pl.col('planner') == n).row(0, named=True)['n']})"
            for n in names
        )
        astar_ok = "yes" if r["optimum_length"] is not None else "no"
        lines.append(f"| {r['scenario']} | {astar_ok} | {r['reason']} | {who or 'none'} |")
    return "\n".join(lines) if fg.height else "Fuzzy-GK solves every scenario."


def replace_block(doc: str, name: str, text: str, path: Path) -> str:
    """``doc`` (the text of ``path``) with the text between its ``table2:NAME`` markers
    replaced by ``text``."""
    start, end = f"<!-- table2:{name}:start -->", f"<!-- table2:{name}:end -->"
    if doc.count(start) != 1 or doc.count(end) != 1 or doc.index(end) < doc.index(start):
        raise SystemExit(f"{path} lacks the markers {start} ... {end} (once each, in order)")
    head, rest = doc.split(start, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{start}\n{text.strip()}\n{end}{tail}"


def write_docs(shipped: pl.DataFrame, movingai: pl.DataFrame, seconds: dict, args) -> None:
    """The generated parts of the comparison page (``--docs``: docs/comparison.md)."""
    run = (
        f"`python -m benchmarks.table2 --seeds {args.seeds} --ompl-time {args.ompl_time:g} "
        f"--count {args.count} --time-repeats {args.time_repeats}` "
        f"({sum(seconds.values()) / 60:.0f} min)"
    )
    section = "\n\n".join(
        [
            f"Shipped maps, {run}; success over all runs (seeded planners: {args.seeds} seeds); "
            "ratio: the median over the successful runs of (length driven + distance left) / "
            "the footprint-aware optimum; honours: what the planner keeps by construction "
            "(F footprint, S speed, A acceleration, T turn limit):",
            shipped_table(shipped),
            "MovingAI maps (4 x 4 robot), over the scenarios A* solves; success / median ratio "
            "/ median time per plan:",
            movingai_table(movingai),
            "![Table 2 as a figure](comparison.png)",
            "*Median length ratio against median time per plan (successful runs), one marker "
            "per planner; filled: kinodynamic (keeps the turn limit by construction), hollow: "
            "geometric; the marker grows with the success rate.*",
            "Fuzzy-GK against the kinodynamic peers (targets: time within "
            f"{TIME_FACTOR:g} x the fastest that succeeds as often, length within "
            f"{100 * LENGTH_SHARE:g} % of the shortest of them):",
            "\n".join(target_lines(shipped, "scenario") + target_lines(solvable(movingai), "map")),
        ]
    )
    timing = ", ".join(f"{k} {v:.0f} s" for k, v in seconds.items())
    blocks = {
        "readme": section,
        "shipped": tables.format_table(tables.aggregate(shipped)),
        "movingai": tables.format_table(movingai_aggregate(map_of(movingai))),
        "planners": tables.format_table(tables.planners_table().drop("available"), str_lengths=200),
        "failures": failures_table(pl.concat([shipped, movingai])),
        "timing": f"{run}: {timing}.",
    }
    page = args.docs
    if not page.is_file():
        raise SystemExit(f"{page}: the page does not exist")
    doc = page.read_text(encoding="utf-8")
    for name, text in blocks.items():
        doc = replace_block(doc, name, text, page)
    write_page(page, doc)


def movingai_aggregate(rows: pl.DataFrame) -> pl.DataFrame:
    """Table 2 per MovingAI map (over the scenarios A* solves)."""
    rows = rows.filter(pl.col("optimum_length").is_not_null())
    return tables.aggregate(rows.with_columns(pl.col("map").alias("scenario"))).drop(
        "optimum_length"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--ompl-time", type=float, default=0.5)
    ap.add_argument("--count", type=int, default=10, help="scenarios per MovingAI map")
    ap.add_argument(
        "--time-repeats", type=int, default=3, help="timed plans of each deterministic planner"
    )
    ap.add_argument("--out", type=Path, default=REPO / "build" / "table2")
    ap.add_argument("--from-parquet", action="store_true", help="reuse --out's Parquet files")
    ap.add_argument(
        "--docs",
        type=Path,
        default=REPO / "docs" / "comparison.md",
        metavar="PAGE",
        help="the page to rewrite, its figure beside it (default: docs/comparison.md)",
    )
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.from_parquet:
        shipped = pl.read_parquet(args.out / "shipped.parquet")
        movingai = pl.read_parquet(args.out / "movingai.parquet")
        seconds = {"(reused)": 0.0}
    else:
        shipped, movingai, seconds = run_all(args)
    plot_comparison.draw(
        [
            ("shipped maps (maps/*.yaml)", shipped),
            ("MovingAI maps, scenarios A* solves", solvable(movingai)),
        ],
        args.docs.parent / "comparison.png",
    )
    write_docs(shipped, movingai, seconds, args)
    for k, v in seconds.items():
        print(f"{k}: {v:.1f} s")
    print(f"table2: {time.perf_counter() - t0:.1f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
