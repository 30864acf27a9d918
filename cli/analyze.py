"""``fuzzygk analyze``: the command line of :mod:`fuzzygk.viewer.analysis` (rule firing,
memberships, fallbacks and kinematic margins over recordings, with Polars); it prints the
main columns of each table and writes every table with ``--out``."""

from __future__ import annotations

import argparse
from pathlib import Path

#: How ``fuzzygk analyze`` explains its columns (``--help`` and README).
COLUMNS_HELP = """\
columns (a rule *fires* at a step when its strength is above --threshold; rates are over
inference steps, i.e. every step but the start pose):
  run              the recording (its file name); by-segment rows are per run
  steps            inference steps counted in the row
  fires            steps where the rule fired; fire_rate = fires / steps
  mean_strength    mean firing strength over the steps; mean_when_fired: over those it fired
  max_strength     the largest strength it reached
  dominant         steps where it fired with the highest strength (ties: each counts)
  dominant_share   dominant / steps
  dominant_alone   steps where it alone had the highest strength
  text             the rule, from the rule base recorded with the run
  share_positive   (memberships) share of steps where the term's membership is above 0
  no_rule_fired    (runs) steps where no rule fired; fallbacks: steps the planner did not
                   take the fuzzy step as it was (the governor, or no rule fired)
  margins          limit minus value per step: speed and acceleration (cells/step), turn
                   (rad), clearance (cells); below 0 = limit exceeded (violations)
Printed tables show the main columns and fit 100 characters; --out writes every column
and row (one file per table)."""

#: Table -> (title, printed columns, what rows are left out of the print).
PRINTED = {
    "runs": (
        "runs",
        [
            "run",
            "steps",
            "no_rule_fired",
            "fallbacks",
            "min_clearance",
            "path_length",
        ],
        None,
    ),
    "rules": (
        "rules",
        ["rule", "fires", "fire_rate", "mean_when_fired", "dominant_share", "text"],
        None,
    ),
    "rules_by_run": (
        "rule firing by run",
        ["run", "rule", "steps", "fires", "fire_rate", "mean_when_fired", "dominant_share"],
        "fires",
    ),
    "rules_by_mode": (
        "rule firing by planner mode",
        ["mode", "rule", "steps", "fires", "fire_rate", "dominant_share"],
        "fires",
    ),
    "rules_by_segment": (
        "rule firing by guide-sequence segment (run, guide_index)",
        ["run", "guide_index", "rule", "steps", "fires", "fire_rate", "dominant_share"],
        "fires",
    ),
    "memberships": (
        "input term memberships",
        ["input", "term", "mean", "q05", "median", "q95", "max", "share_positive"],
        None,
    ),
    "quiet_steps": (
        "steps where no rule fired or a fallback ran",
        ["run", "step", "mode", "guide_index", "max_strength", "why", "fallback"],
        None,
    ),
    "margin_summary": (
        "kinematic margins (negative = limit exceeded)",
        ["margin", "steps", "min", "min_run", "min_step", "q05", "mean", "violations"],
        None,
    ),
}
WIDTH = 100


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = COLUMNS_HELP
    p.add_argument("mcap", nargs="+", type=Path, help="MCAP recordings (fuzzygk plan --mcap)")
    p.add_argument(
        "--threshold",
        type=float,
        default=0.05,
        help="a rule fires when its strength is above this, in [0, 1] (default 0.05)",
    )
    p.add_argument(
        "--out",
        type=Path,
        help="a directory (one file per table) or NAME.parquet / NAME.csv "
        "(files NAME_<table>.parquet|csv)",
    )
    p.add_argument("--format", choices=("parquet", "csv"), help="file format with a directory")
    p.add_argument("--rows", type=int, default=40, help="table rows to print (0: headers only)")


def _never_fired(rules) -> str:
    never = rules.filter(rules["fires"] == 0)["rule"].to_list()
    if not never:
        return f"every one of the {rules.height} rules fired"
    return f"{len(never)} of {rules.height} rules never fired: " + ", ".join(never)


def print_tables(tables: dict, threshold: float, rows: int) -> None:
    """The main columns of each table, each table within :data:`WIDTH` characters; says
    what is left out (never-fired rule rows, columns) instead of hiding it."""
    import textwrap

    import polars as pl

    for name, (title, cols, nonzero) in PRINTED.items():
        df = tables[name]
        if name == "rules_by_run" and df["run"].n_unique() < 2:
            continue  # the same as "rules" for one run
        shown = df.filter(pl.col(nonzero) > 0) if nonzero else df
        note = f"{df.height} rows"
        if nonzero:
            note += f"; {df.height - shown.height} where the rule never fired not shown"
        if shown.height > rows:
            note += f"; first {rows} shown"
        cols = [c for c in cols if c in shown.columns]
        left = [c for c in df.columns if c not in cols]
        if name == "rules":
            title = f"rules (fires: strength > {threshold})"
        print("\n" + textwrap.fill(f"== {title} ({note}) ==", WIDTH, subsequent_indent="   "))
        if name == "rules":
            print(textwrap.fill(_never_fired(df), WIDTH, subsequent_indent="  "))
        with _table_config(rows, shown.select(cols)):
            print(shown.select(cols) if shown.height else "(none)")
        if left:
            print(textwrap.fill("also in --out: " + ", ".join(left), WIDTH, subsequent_indent="  "))


def _table_config(rows: int, df):
    import polars as pl

    # Polars wraps a cell that does not fit (a rule's text) rather than pass WIDTH
    return pl.Config(
        tbl_rows=rows,
        tbl_cols=-1,
        float_precision=3,
        tbl_width_chars=WIDTH,
        fmt_str_lengths=WIDTH,
        tbl_hide_dataframe_shape=True,
        tbl_hide_column_data_types=True,
        tbl_formatting="ASCII_MARKDOWN",
    )


def run(args) -> int:
    from ._interrupt import one_interrupt

    with one_interrupt():  # a Ctrl-C inside a Polars query: one KeyboardInterrupt
        return _run(args)


def _run(args) -> int:
    from fuzzygk.checks import check_count
    from fuzzygk.viewer.stats import check_tables_out, tables_from_mcaps, write_tables

    from ._args import check_threshold

    check_threshold(args.threshold)
    check_count(args.rows, "--rows", minimum=0)
    if args.out is not None:
        check_tables_out(args.out, args.format, args.mcap)
    tables = tables_from_mcaps(args.mcap, args.threshold, on_damage="print")
    print_tables(tables, args.threshold, args.rows)
    if args.out:
        written = write_tables(tables, args.out, args.format)
        print(f"\nwrote {len(written)} tables: " + ", ".join(str(w) for w in written))
    return 0
