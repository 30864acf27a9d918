"""The comparison's tables: Table 2 per scenario and planner (:func:`aggregate`), one line
per planner (:func:`summary_by_planner`), the planners themselves (:func:`planners_table`,
from the registry), and their text for the terminal and for markdown (:func:`markdown`).

Every table lists planners in the order of :data:`fuzzygk.comparison.registry.PLANNERS`.
"""

from __future__ import annotations

from collections.abc import Sequence

from fuzzygk.errors import InputError

from . import registry
from .harness import ROW_COLUMNS

#: Columns of :func:`aggregate`'s table, in order.
AGG_COLUMNS = (
    "scenario",
    "planner",
    "honours",
    "runs",
    "success_rate",
    "drivable_rate",
    "time_median_s",
    "steps_median",
    "length_median",
    "ratio_median",
    "max_dtheta_median_deg",
    "mean_dtheta_deg",
    "share_over_limit",
    "min_clearance",
    "optimum_length",
)
#: Columns of :func:`summary_by_planner`'s table, in order: ``planner`` to ``time_median_s``
#: as in :data:`AGG_COLUMNS`, then ``ratio_median, max_dtheta_median_deg, share_over_limit``.
SUMMARY_COLUMNS = (*AGG_COLUMNS[1:7], "ratio_median", "max_dtheta_median_deg", "share_over_limit")


def _statistics(names):
    """The aggregations of the output columns ``names`` (of :data:`AGG_COLUMNS`), in that
    order, each defined once: ``runs``, ``success_rate`` and ``time_median_s`` are over all
    runs of the group, the others over its successful runs (``optimum_length``: the first)."""
    import polars as pl

    ok = pl.col("success")
    every = {
        "runs": pl.len(),
        "success_rate": ok.cast(pl.Float64).mean(),
        "drivable_rate": pl.col("drivable").filter(ok).cast(pl.Float64).mean(),
        "time_median_s": pl.col("seconds").median(),
        "steps_median": pl.col("n_steps").filter(ok).median(),
        "length_median": pl.col("path_length").filter(ok).median(),
        "ratio_median": pl.col("ratio").filter(ok).median(),
        "max_dtheta_median_deg": pl.col("max_abs_dtheta_deg").filter(ok).median(),
        "mean_dtheta_deg": pl.col("mean_abs_dtheta_deg").filter(ok).mean(),
        "share_over_limit": pl.col("share_over_turn_limit").filter(ok).mean(),
        "min_clearance": pl.col("min_clearance").filter(ok).min(),
        "optimum_length": pl.col("optimum_length").first(),
    }
    return [every[n].alias(n) for n in names]


def _planner_order():
    """A column expression: each row's planner's place in the registry."""
    import polars as pl

    places = {name: registry.order(name) for name in registry.PLANNERS}
    return (
        pl.col("planner")
        .replace_strict(places, default=len(places), return_dtype=pl.Int64)
        .alias("_p")
    )


def aggregate(rows):
    """Table 2, per scenario and planner.

    Parameters
    ----------
    rows : polars.DataFrame
        :func:`fuzzygk.comparison.harness.compare`'s rows.

    Returns
    -------
    polars.DataFrame
        Columns :data:`AGG_COLUMNS`: ``honours`` (the registry's letters F, S, A, T: footprint,
        speed, acceleration, turn limit kept by construction); ``runs``; ``success_rate``;
        ``drivable_rate`` (the share of the successful runs whose steps keep every limit and
        the swept footprint); ``time_median_s`` (all runs); over the successful runs:
        ``steps_median`` (steps driven), ``length_median`` (path length driven),
        ``ratio_median``, ``max_dtheta_median_deg`` (median of each run's max |dtheta|),
        ``mean_dtheta_deg`` (mean of the runs' means), ``share_over_limit`` (mean share of
        turns over the limit), ``min_clearance`` (least over the runs); and the scenario's
        ``optimum_length``. Ordered by scenario (first appearance) and planner (registry
        order).
    """
    import polars as pl

    missing = [c for c in ROW_COLUMNS if c not in rows.columns]
    if missing:
        raise InputError(f"rows lack columns {missing}", field="rows")
    order_s = {s: i for i, s in enumerate(rows["scenario"].unique(maintain_order=True))}
    out = (
        rows.group_by(["scenario", "planner"], maintain_order=True)
        .agg(_statistics(AGG_COLUMNS[3:]))
        .with_columns(
            pl.col("scenario").replace_strict(order_s, return_dtype=pl.Int64).alias("_s"),
            _planner_order(),
            _honours(),
        )
        .sort(["_s", "_p"])
        .drop(["_s", "_p"])
    )
    return out.select(AGG_COLUMNS)


def _honours():
    """A column expression: each row's planner's honours letters (registry)."""
    import polars as pl

    letters = {name: p.honours.letters() for name, p in registry.PLANNERS.items()}
    return (
        pl.col("planner")
        .replace_strict(letters, default="?", return_dtype=pl.String)
        .alias("honours")
    )


def summary_by_planner(rows):
    """Success rate and medians per planner over all scenarios (one line per planner).

    Returns
    -------
    polars.DataFrame
        ``planner, honours, runs, success_rate, drivable_rate, time_median_s, ratio_median,
        max_dtheta_median_deg, share_over_limit``.
    """
    return (
        rows.group_by("planner", maintain_order=True)
        .agg(_statistics(SUMMARY_COLUMNS[2:]))
        .with_columns(_planner_order(), _honours())
        .sort("_p")
        .drop("_p")
        .select(SUMMARY_COLUMNS)
    )


def planners_table(names: Sequence[str] | None = None):
    """The registry's entries as a table: ``planner, kind, plans_for, seeded, honours,
    extra, available, what`` (default: every planner)."""
    import polars as pl

    specs = [registry.get(n) for n in (registry.PLANNERS if names is None else names)]
    return pl.DataFrame(
        {
            "planner": [p.name for p in specs],
            "kind": [p.kind for p in specs],
            "plans_for": [p.shape for p in specs],
            "seeded": ["yes" if p.seeded else "no" for p in specs],
            "honours": [", ".join(p.honours.names()) or "-" for p in specs],
            "extra": [p.extra or "-" for p in specs],
            "available": ["yes" if p.available() else "no" for p in specs],
            "what": [p.summary for p in specs],
        }
    )


def format_table(df, str_lengths: int | None = None) -> str:
    """A table as markdown (also what the terminal shows); strings longer than
    ``str_lengths`` are cut (default: polars' limit)."""
    import polars as pl

    with pl.Config(
        fmt_str_lengths=str_lengths,
        tbl_rows=-1,
        tbl_cols=-1,
        tbl_width_chars=400,
        float_precision=3,
        tbl_hide_dataframe_shape=True,
        tbl_hide_column_data_types=True,
        tbl_formatting="ASCII_MARKDOWN",
    ):
        return str(df)


def markdown(rows, notes: Sequence[str] = ()) -> str:
    """``fuzzygk bench --markdown``: the notes, Table 2, the per-planner summary, and the
    planners that ran (from the registry)."""
    names = sorted(rows["planner"].unique().to_list(), key=registry.order)
    parts = ["\n".join(notes)] if notes else []
    parts += [format_table(aggregate(rows)), format_table(summary_by_planner(rows))]
    parts.append(format_table(planners_table(names).drop("available"), str_lengths=200))
    return "\n\n".join(parts) + "\n"
