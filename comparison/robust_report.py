"""The robustness benchmark's tables, its targets and its score, from the rows of
:func:`fuzzygk.comparison.robustness.run_cases`.

* :func:`summarize`: one line per map or shipped scenario, then ``MovingAI``, ``shipped``
  and ``all``: success and failure kinds; the ratio's median, p95
  and max over the successful runs; detours (ratio over 1.3); runs whose path crosses
  itself; turn chatter (the runs' mean |change of turn|: median and p95 over the runs; the
  median run's share of sign changes); speed chatter (median of the runs' mean |change of
  speed|); time per plan (median, p95); steps outside a limit.
* :func:`targets`: the benchmark's targets on every run together (the benchmark and the shipped
  maps): success >= 99 %; ratio p95 <= 1.15 and no detour; no loops; mean |change of turn|
  <= 5 deg in the median run and <= 10 deg at p95; no step outside a limit.
* :func:`score`: one number, lower is better, for ``fuzzygk tune`` (:class:`ScoreWeights`).
* :func:`format_summary` (under 100 columns), :func:`markdown`, :func:`failure_lines`.
* The real robots on ROS maps (``suite == "ros"``): :func:`family_summary`, one line per map
  and robot family, then one per family over every map and ``all``: success, the failures
  by kind, the ratio, detours, loops, turn chatter, the longest stop (steps at speed 0 in a
  row, the start's spot turn left out: median and max over the runs), the median run's
  shares of turn and of speed sign changes (stop-and-go) and time per plan;
  :func:`format_family_summary`, :func:`family_markdown_table`, :func:`ros_markdown`,
  :func:`failure_cases` (map, family, start, goal, heading and why, one line per failure).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

from fuzzygk.errors import InputError

from .robustness import ROW_COLUMNS

#: Columns of :func:`summarize`, in order.
SUMMARY_COLUMNS = (
    "map",
    "scale",
    "runs",
    "success",
    "success_rate",
    "boxed_in",
    "stalled",
    "other_failures",
    "ratio_median",
    "ratio_p95",
    "ratio_max",
    "detours",
    "loops",
    "dturn_median_deg",
    "dturn_p95_deg",
    "turn_sign_share",
    "dspeed_median",
    "ms_median",
    "ms_p95",
    "violations",
)
#: The robustness benchmark's targets.
SUCCESS_TARGET = 0.99
RATIO_P95_TARGET = 1.15
DTURN_MEDIAN_TARGET = 5.0
DTURN_P95_TARGET = 10.0


def _check_rows(rows) -> None:
    missing = [c for c in ROW_COLUMNS if c not in rows.columns]
    if missing:
        raise InputError(f"rows lack columns {missing}", field="rows")


def _aggregates():
    """The polars expressions of one summary line."""
    import polars as pl

    ok = pl.col("success")
    kind = pl.col("kind")
    ratio = pl.col("ratio").filter(ok)
    dturn = pl.col("mean_abs_dturn_deg")
    return [
        pl.col("scale").first().cast(pl.String).alias("scale"),
        pl.len().alias("runs"),
        ok.sum().alias("success"),
        ok.cast(pl.Float64).mean().alias("success_rate"),
        (kind == "boxed in").sum().alias("boxed_in"),
        (kind == "stalled").sum().alias("stalled"),
        (~ok & (kind != "boxed in") & (kind != "stalled")).sum().alias("other_failures"),
        ratio.median().alias("ratio_median"),
        ratio.quantile(0.95, "linear").alias("ratio_p95"),
        ratio.max().alias("ratio_max"),
        pl.col("detour").sum().alias("detours"),
        (pl.col("loops") > 0).sum().alias("loops"),
        dturn.median().alias("dturn_median_deg"),
        dturn.quantile(0.95, "linear").alias("dturn_p95_deg"),
        pl.col("turn_sign_change_share").median().alias("turn_sign_share"),
        pl.col("mean_abs_dspeed").median().alias("dspeed_median"),
        (pl.col("seconds").median() * 1e3).alias("ms_median"),
        (pl.col("seconds").quantile(0.95, "linear") * 1e3).alias("ms_p95"),
        pl.col("violations").sum().alias("violations"),
    ]


def summarize(rows):
    """One line per group (map or shipped scenario), then the totals ``MovingAI``,
    ``shipped`` (when more than one line adds up to them) and ``all`` (both suites).

    Returns
    -------
    polars.DataFrame
        Columns :data:`SUMMARY_COLUMNS` (``scale`` as text: ``mixed`` on the total lines).
    """
    import polars as pl

    _check_rows(rows)
    per = rows.group_by("group", maintain_order=True).agg(_aggregates()).rename({"group": "map"})
    parts = [per]
    suites = rows["suite"].unique().to_list()
    for suite, name in (("movingai", "MovingAI"), ("shipped", "shipped")):
        mine = rows.filter(pl.col("suite") == suite)
        if mine["group"].n_unique() > 1:
            parts.append(_total(mine, name))
    if len(suites) > 1:
        parts.append(_total(rows, "all"))
    return pl.concat([p.select(SUMMARY_COLUMNS) for p in parts], how="vertical_relaxed")


def _total(rows, name: str):
    import polars as pl

    return rows.select(_aggregates()).with_columns(
        pl.lit(name).alias("map"), pl.lit("mixed").alias("scale")
    )


@dataclass(frozen=True)
class Target:
    """One target of the benchmark: what it asks, the value measured, whether it is met."""

    name: str
    value: str
    met: bool


def _q(values, q: float) -> float:
    import numpy as np

    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.quantile(v, q)) if v else math.nan


def targets(rows) -> list[Target]:
    """The targets over every row together (see the module notes)."""
    _check_rows(rows)
    n = rows.height
    ok = rows.filter(rows["success"])
    rate = ok.height / n if n else math.nan
    p95 = _q(ok["ratio"].to_list(), 0.95)
    detours = int(rows["detour"].sum())
    loops = int((rows["loops"] > 0).sum())
    dturn = rows["mean_abs_dturn_deg"].to_list()
    med, p95_turn = _q(dturn, 0.5), _q(dturn, 0.95)
    bad = int(rows["violations"].sum())
    return [
        Target("success >= 99 %", f"{rate:.1%} ({ok.height}/{n})", rate >= SUCCESS_TARGET),
        Target("length ratio p95 <= 1.15", f"{p95:.3f}", p95 <= RATIO_P95_TARGET),
        Target("no detour over 1.3", f"{detours} detours", detours == 0),
        Target("no loops", f"{loops} runs cross themselves", loops == 0),
        Target("mean |dturn| <= 5 deg (median run)", f"{med:.2f} deg", med <= DTURN_MEDIAN_TARGET),
        Target(
            "mean |dturn| <= 10 deg (p95 run)", f"{p95_turn:.2f} deg", p95_turn <= DTURN_P95_TARGET
        ),
        Target("every step within limits", f"{bad} steps outside", bad == 0),
    ]


@dataclass(frozen=True)
class ScoreWeights:
    """The weights of :func:`score` (lower is better).

    ``score = failure * failure rate + detour * detour share + ratio_p95 * (ratio p95 - 1)
    + turn_median * median run's mean |dturn| (deg) + turn_p95 * p95 run's (deg)
    + loops * share of runs that cross themselves``.

    With the defaults one failure in 40 runs (2.5) outweighs a ratio p95 of 1.2 (2.0) and a
    chatter of 5 deg median, 10 deg p95 (2.0); a detour in 10 runs adds 2.0, loops in 10
    runs 0.5. Shares are over all runs; the ratio over the successful ones (a run of no
    successes scores its failures and chatter only).
    """

    failure: float = 100.0
    detour: float = 20.0
    ratio_p95: float = 10.0
    turn_median: float = 0.2
    turn_p95: float = 0.1
    loops: float = 5.0


def score_parts(rows) -> dict[str, float]:
    """The measures :func:`score` weighs: ``failure``, ``detour``, ``ratio_p95`` (excess
    over 1), ``turn_median``, ``turn_p95``, ``loops``."""
    _check_rows(rows)
    n = max(rows.height, 1)
    ok = rows.filter(rows["success"])
    p95 = _q(ok["ratio"].to_list(), 0.95)
    dturn = rows["mean_abs_dturn_deg"].to_list()
    return {
        "failure": 1.0 - ok.height / n,
        "detour": float(rows["detour"].sum()) / n,
        "ratio_p95": max(p95 - 1.0, 0.0) if math.isfinite(p95) else 0.0,
        "turn_median": _q(dturn, 0.5) if dturn else 0.0,
        "turn_p95": _q(dturn, 0.95) if dturn else 0.0,
        "loops": float((rows["loops"] > 0).sum()) / n,
    }


def score(rows, weights: ScoreWeights | None = None) -> float:
    """The weighted sum of :func:`score_parts` (see :class:`ScoreWeights`); nan for no rows
    (no plan is no score, not a perfect or a worst one)."""
    _check_rows(rows)
    if rows.height == 0:
        return math.nan
    w = asdict(weights or ScoreWeights())
    return float(sum(w[k] * v for k, v in score_parts(rows).items()))


# -- text ---------------------------------------------------------------------------------------
_HEADER = (
    f"{'map':<22} {'k':>2} {'ok':>7} {'b/s/o':>7} {'ratio med/p95/max':>17} "
    f"{'det':>3} {'loop':>4} {'dturn med/p95':>13} {'sign':>4} {'dv':>4} {'ms':>5}"
)


def _num(v, fmt: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def _line(r: dict) -> str:
    ratio = "/".join(_num(r[c], ".2f") for c in ("ratio_median", "ratio_p95", "ratio_max"))
    dturn = "/".join(_num(r[c], ".1f") for c in ("dturn_median_deg", "dturn_p95_deg"))
    fails = f"{r['boxed_in']}/{r['stalled']}/{r['other_failures']}"
    scale = r["scale"] if r["scale"] != "mixed" else ""
    sign = _num(None if r["turn_sign_share"] is None else 100 * r["turn_sign_share"], ".0f")
    return (
        f"{r['map'][:22]:<22} {scale:>2} {r['success']:>3}/{r['runs']:<3} {fails:>7} "
        f"{ratio:>17} {r['detours']:>3} {r['loops']:>4} {dturn:>13} {sign:>3}% "
        f"{_num(r['dspeed_median'], '.2f'):>4} {_num(r['ms_median'], '.0f'):>5}"
    )


def format_summary(summary) -> str:
    """The summary as a text table under 100 columns: k = scale, b/s/o = failures boxed in /
    stalled / other, det = detours, loop = runs that cross themselves, dturn = the runs'
    mean |change of turn| (deg), sign = the median run's share of turn sign changes, dv =
    median mean |change of speed|, ms = median time per plan."""
    lines = [_HEADER, "-" * len(_HEADER)]
    lines += [_line(r) for r in summary.iter_rows(named=True)]
    return "\n".join(lines)


def format_targets(found: Sequence[Target]) -> str:
    """One line per target: met or NOT met, and the value."""
    return "\n".join(f"  [{'met' if t.met else 'NOT met'}] {t.name}: {t.value}" for t in found)


def failure_lines(rows) -> list[str]:
    """One line per failed run: scenario, reason, explanation, plot."""
    lines = []
    for r in rows.filter(~rows["success"]).iter_rows(named=True):
        where = f" -> {r['plot']}" if r["plot"] else ""
        lines.append(f"{r['scenario']}: {r['explanation']}{where}")
    return lines


#: The markdown table's header (:func:`markdown_table`).
MARKDOWN_HEADER = (
    "| map | scale | success | failures boxed in / stalled / other | ratio median / p95 / max "
    "| detours | loops | mean \\|dturn\\| median / p95 run (deg) | turn sign changes "
    "| mean \\|dv\\| | ms per plan median / p95 | steps outside limits |"
)


def markdown_table(summary) -> str:
    """The summary as a markdown table (README's "Robustness" table)."""
    lines = [MARKDOWN_HEADER, "|" + "---|" * MARKDOWN_HEADER.count(" | ") + "---|"]
    for r in summary.iter_rows(named=True):
        ratio = " / ".join(_num(r[c], ".3f") for c in ("ratio_median", "ratio_p95", "ratio_max"))
        dturn = " / ".join(_num(r[c], ".1f") for c in ("dturn_median_deg", "dturn_p95_deg"))
        ms = " / ".join(_num(r[c], ".0f") for c in ("ms_median", "ms_p95"))
        sign = _num(None if r["turn_sign_share"] is None else 100 * r["turn_sign_share"], ".0f")
        cells = [
            r["map"],
            "" if r["scale"] == "mixed" else f"x{r['scale']}",
            f"{r['success']}/{r['runs']}",
            f"{r['boxed_in']} / {r['stalled']} / {r['other_failures']}",
            ratio,
            str(r["detours"]),
            str(r["loops"]),
            dturn,
            f"{sign} %",
            _num(r["dspeed_median"], ".2f"),
            ms,
            str(r["violations"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def markdown(rows, notes: Sequence[str] = (), command: str | None = None) -> str:
    """The report as markdown: the command, the notes, the summary table, the targets,
    the score and every failure."""
    score_line = (
        f"Score (lower is better, `fuzzygk.comparison.robust_report.score`): {score(rows):.3f}"
    )
    table = markdown_table(summarize(rows))
    return _report(rows, notes, command, table, [score_line], failure_lines(rows))


def _report(rows, notes, command, table: str, after: Sequence[str], fails) -> str:
    """A report's markdown: the command, the notes, ``table``, the targets over every run,
    the paragraphs ``after`` and the failures."""
    parts = []
    if command:
        parts.append(f"`{command}`")
    if notes:
        parts.append("\n".join(f"- {n}" for n in notes))
    parts.append(table)
    parts.append(
        "Targets (every run together):\n\n"
        + "\n".join(
            f"- {'met' if t.met else '**not met**'}: {t.name}: {t.value}" for t in targets(rows)
        )
    )
    parts.extend(after)
    parts.append("Failures:\n\n" + ("\n".join(f"- {f}" for f in fails) if fails else "none"))
    return "\n\n".join(parts) + "\n"


# -- real robots on ROS maps -----------------------------------------------------------------
#: Columns of :func:`family_summary`, in order.
FAMILY_COLUMNS = (
    "map",
    "family",
    "runs",
    "success",
    "success_rate",
    "failures",
    "ratio_median",
    "ratio_p95",
    "ratio_max",
    "detours",
    "loops",
    "dturn_median_deg",
    "dturn_p95_deg",
    "turn_sign_share",
    "speed_sign_share",
    "stop_median",
    "stop_max",
    "ms_median",
    "violations",
)


def _family_aggregates():
    import polars as pl

    ok = pl.col("success")
    ratio = pl.col("ratio").filter(ok)
    dturn = pl.col("mean_abs_dturn_deg")
    return [
        pl.len().alias("runs"),
        ok.sum().alias("success"),
        ok.cast(pl.Float64).mean().alias("success_rate"),
        pl.col("kind").filter(~ok).alias("fail_kinds"),
        ratio.median().alias("ratio_median"),
        ratio.quantile(0.95, "linear").alias("ratio_p95"),
        ratio.max().alias("ratio_max"),
        pl.col("detour").sum().alias("detours"),
        (pl.col("loops") > 0).sum().alias("loops"),
        dturn.median().alias("dturn_median_deg"),
        dturn.quantile(0.95, "linear").alias("dturn_p95_deg"),
        pl.col("turn_sign_change_share").median().alias("turn_sign_share"),
        pl.col("speed_sign_change_share").median().alias("speed_sign_share"),
        pl.col("longest_stop").median().alias("stop_median"),
        pl.col("longest_stop").max().alias("stop_max"),
        (pl.col("seconds").median() * 1e3).alias("ms_median"),
        pl.col("violations").sum().alias("violations"),
    ]


def failure_counts(kinds) -> str:
    """``"stalled 2, boxed in 1"``: the failure kinds, most common first (``"-"`` for
    none)."""
    from collections import Counter

    found = Counter(k or "?" for k in kinds).most_common()
    return ", ".join(f"{k} {n}" for k, n in found) if found else "-"


def family_summary(rows):
    """One line per map and robot family of the ``"ros"`` rows (in their order), then one
    per family over every map (map ``all maps``) and ``all`` (every row).

    Returns
    -------
    polars.DataFrame
        Columns :data:`FAMILY_COLUMNS`; ``failures`` as :func:`failure_counts`.
    """
    import polars as pl

    _check_rows(rows)
    rows = rows.filter(pl.col("suite") == "ros")
    parts = [
        rows.group_by("group", "family", maintain_order=True)
        .agg(_family_aggregates())
        .rename({"group": "map"})
    ]
    if rows["group"].n_unique() > 1:
        per = rows.group_by("family", maintain_order=True).agg(_family_aggregates())
        parts.append(per.with_columns(pl.lit("all maps").alias("map")))
    if rows.height and (rows["group"].n_unique() > 1 or rows["family"].n_unique() > 1):
        whole = (
            rows.with_columns(pl.lit("all").alias("map"), pl.lit("all").alias("family"))
            .group_by("map", "family")
            .agg(_family_aggregates())
        )
        parts.append(whole)
    out = pl.concat([p.select(["map", "family", *_FAMILY_AGG]) for p in parts], how="vertical")
    kinds = [failure_counts(k) for k in out["fail_kinds"].to_list()]
    return out.with_columns(pl.Series("failures", kinds, dtype=pl.String)).select(FAMILY_COLUMNS)


_FAMILY_AGG = [c for c in FAMILY_COLUMNS if c not in ("map", "family", "failures")]
_FAMILY_AGG.insert(_FAMILY_AGG.index("ratio_median"), "fail_kinds")

_FAMILY_HEADER = (
    f"{'map':<18} {'family':<17} {'ok':>7} {'ratio med/p95/max':>17} {'det':>3} {'loop':>4} "
    f"{'dturn':>9} {'stop':>6} {'ms':>5}"
)


def format_family_summary(summary) -> str:
    """:func:`family_summary` as text (under 100 columns, the failures on a line of their
    own): ok = successes / runs, det = detours, loop = runs that cross themselves, dturn =
    the runs' mean |change of turn| median / p95 (deg), stop = the longest stop in steps
    (median / max), ms = median time per plan."""
    lines = [_FAMILY_HEADER, "-" * len(_FAMILY_HEADER)]
    for r in summary.iter_rows(named=True):
        ratio = "/".join(_num(r[c], ".2f") for c in ("ratio_median", "ratio_p95", "ratio_max"))
        dturn = "/".join(_num(r[c], ".1f") for c in ("dturn_median_deg", "dturn_p95_deg"))
        stop = f"{_num(r['stop_median'], '.0f')}/{_num(r['stop_max'], '.0f')}"
        lines.append(
            f"{r['map'][:18]:<18} {r['family'][:17]:<17} {r['success']:>3}/{r['runs']:<3} "
            f"{ratio:>17} {r['detours']:>3} {r['loops']:>4} {dturn:>9} {stop:>6} "
            f"{_num(r['ms_median'], '.0f'):>5}"
        )
        if r["failures"] != "-":
            lines.append(f"{'':<18} failures: {r['failures']}")
    return "\n".join(lines)


#: The header of :func:`family_markdown_table`.
FAMILY_MARKDOWN_HEADER = (
    "| map | robot family | success | failures | ratio median / p95 / max | detours | loops "
    "| mean \\|dturn\\| median / p95 run (deg) | turn sign changes | speed sign changes "
    "| longest stop median / max (steps) | ms per plan median | steps outside limits |"
)


def family_markdown_table(summary) -> str:
    """:func:`family_summary` as a markdown table."""
    head = FAMILY_MARKDOWN_HEADER
    lines = [head, "|" + "---|" * (head.count(" | ") + 1)]
    for r in summary.iter_rows(named=True):
        ratio = " / ".join(_num(r[c], ".3f") for c in ("ratio_median", "ratio_p95", "ratio_max"))
        dturn = " / ".join(_num(r[c], ".1f") for c in ("dturn_median_deg", "dturn_p95_deg"))
        sign = _num(None if r["turn_sign_share"] is None else 100 * r["turn_sign_share"], ".0f")
        vsign = r["speed_sign_share"]
        vsign = _num(None if vsign is None else 100 * vsign, ".0f")
        cells = [
            r["map"],
            r["family"],
            f"{r['success']}/{r['runs']} ({_num(100 * r['success_rate'], '.0f')} %)",
            r["failures"],
            ratio,
            str(r["detours"]),
            str(r["loops"]),
            dturn,
            f"{sign} %",
            f"{vsign} %",
            f"{_num(r['stop_median'], '.0f')} / {_num(r['stop_max'], '.0f')}",
            _num(r["ms_median"], ".0f"),
            str(r["violations"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def failure_cases(rows) -> list[str]:
    """One line per failed ``"ros"`` run: map, family, start, goal (cells), start heading
    (deg), the failure's kind and its explanation."""
    import polars as pl

    lines = []
    fails = rows.filter((pl.col("suite") == "ros") & ~pl.col("success"))
    for r in fails.iter_rows(named=True):
        lines.append(
            f"{r['group']} {r['family']} start ({r['start_x']:g}, {r['start_y']:g}) goal "
            f"({r['goal_x']:g}, {r['goal_y']:g}) heading {r['start_heading_deg']:.1f} deg "
            f"[{r['scenario']}]: {r['explanation']}" + (f" -> {r['plot']}" if r["plot"] else "")
        )
    return lines


def ros_markdown(rows, notes: Sequence[str] = (), command: str | None = None) -> str:
    """The real-robot report as markdown: the command, the notes, the table per map and
    family, the targets over every run, and every failure."""
    table = family_markdown_table(family_summary(rows))
    return _report(rows, notes, command, table, [], failure_cases(rows))
