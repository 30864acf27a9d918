"""``fuzzygk analyze``: rule firing, memberships, fallbacks and kinematic margins (Polars).

Usage: ``fuzzygk analyze run.mcap [more.mcap ...] [--threshold 0.05] [--out DIR|F.csv]``.

The analysis itself lives in :mod:`viewer.stats` and every public name of it is available
here (``viewer.analysis.export_parquet``, ``viewer.analysis.analyze``, ...), imported on
first use so that ``fuzzygk --help`` does not load Polars. Typical use over many runs::

    from viewer import analysis
    analysis.export_parquet(mcap_paths, "exports")          # one flat per-step file each
    lf = pl.scan_parquet("exports/*.parquet")                 # lazy, any number of runs
    tables = analysis.analyze(lf, threshold=0.05)             # dict of DataFrames
    analysis.rule_stats(lf), analysis.margins(lf), ...        # or one table at a time

See :mod:`viewer.stats` for the definitions (inference steps, firing, dominance, quiet
steps, margins).
"""

from __future__ import annotations

import argparse
from pathlib import Path

_PUBLIC = (
    "ROBOT_KEYS",
    "TABLES",
    "analyze",
    "export_parquet",
    "margin_summary",
    "margins",
    "membership_stats",
    "quiet_steps",
    "rule_stats",
    "rule_stats_by",
    "run_names",
    "run_summary",
    "scan",
    "steps_frame",
    "tables_from_mcaps",
    "turn_limit_expr",
    "write_tables",
    "_frame",
)
__all__ = [n for n in _PUBLIC if not n.startswith("_")] + ["add_arguments", "run"]


def __getattr__(name: str):
    if name in _PUBLIC:
        from . import stats

        return getattr(stats, name)
    raise AttributeError(f"module 'viewer.analysis' has no attribute {name!r}")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mcap", nargs="+", type=Path, help="MCAP recordings (fuzzygk plan --mcap)")
    p.add_argument(
        "--threshold",
        type=float,
        default=0.05,
        help="a rule fires when its strength is above this (default 0.05)",
    )
    p.add_argument(
        "--out",
        type=Path,
        help="a directory (one file per table) or NAME.parquet / NAME.csv "
        "(files NAME_<table>.parquet|csv)",
    )
    p.add_argument("--format", choices=("parquet", "csv"), help="file format with a directory")
    p.add_argument("--rows", type=int, default=40, help="table rows to print")


def run(args) -> int:
    import polars as pl

    from .stats import tables_from_mcaps, write_tables

    tables = tables_from_mcaps(args.mcap, args.threshold, on_damage="print")
    titles = {
        "runs": "runs",
        "rules": f"rules (fires: strength > {args.threshold})",
        "rules_by_mode": "rule firing by planner mode",
        "rules_by_segment": "rule firing by guide-sequence segment (guide_index)",
        "memberships": "input term memberships",
        "quiet_steps": "steps where no rule fired or a fallback ran",
        "margin_summary": "kinematic margins (negative = limit exceeded)",
    }
    with pl.Config(
        tbl_rows=args.rows,
        tbl_cols=14,
        float_precision=4,
        tbl_width_chars=160,
        tbl_hide_dataframe_shape=True,
        tbl_hide_column_data_types=True,
    ):
        for name, title in titles.items():
            df = tables[name]
            print(f"\n== {title} ({df.height} rows) ==")
            if name == "rules_by_segment" or name == "rules_by_mode":
                df = df.filter(pl.col("fires") > 0)
            print(df if df.height else "(none)")
    if args.out:
        written = write_tables(tables, args.out, args.format)
        print(f"\nwrote {len(written)} tables: " + ", ".join(str(w) for w in written))
    return 0
