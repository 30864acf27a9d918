"""Rule firing, memberships, fallbacks and kinematic margins over recordings (Polars): the
analysis behind ``fuzzygk analyze run.mcap [more.mcap ...] [--threshold 0.05] [--out DIR]``.

The analysis itself lives in :mod:`fuzzygk.viewer.stats` and every public name of it is available
here (``fuzzygk.viewer.analysis.export_parquet``, ``fuzzygk.viewer.analysis.analyze``, ...),
imported on
first use so that ``fuzzygk --help`` does not load Polars. Typical use over many runs::

    from fuzzygk.viewer import analysis
    analysis.export_parquet(mcap_paths, "exports")          # one flat per-step file each
    lf = pl.scan_parquet("exports/*.parquet")                 # lazy, any number of runs
    tables = analysis.analyze(lf, threshold=0.05)             # dict of DataFrames
    analysis.rule_stats(lf), analysis.margins(lf), ...        # or one table at a time

See :mod:`fuzzygk.viewer.stats` for the definitions (inference steps, firing, dominance, quiet
steps, margins).
"""

from __future__ import annotations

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
    "rule_texts",
    "run_names",
    "run_summary",
    "scan",
    "steps_frame",
    "tables_from_mcaps",
    "turn_limit_expr",
    "write_tables",
    "_frame",
)
__all__ = [n for n in _PUBLIC if not n.startswith("_")]


def __getattr__(name: str):
    if name in _PUBLIC:
        from . import stats

        return getattr(stats, name)
    raise AttributeError(f"module 'fuzzygk.viewer.analysis' has no attribute {name!r}")
