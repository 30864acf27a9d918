"""Rule firing, memberships, fallbacks and kinematic margins over step tables (Polars).

The implementation behind :mod:`fuzzygk.viewer.analysis` (which re-exports every public name here
and holds the ``fuzzygk analyze`` command; it imports this module, and so Polars, only when
used, keeping ``fuzzygk --help`` fast).

Two layers:

* :func:`steps_frame` / :func:`export_parquet` turn MCAP recordings into flat per-step
  tables (one row per step, a ``run`` column, the rule strengths ``rule_*``, input term
  memberships ``mu_*``, crisp inputs ``in_*`` and the robot's limits ``robot_*``);
* the analysis functions take a :class:`polars.LazyFrame` over any number of such tables
  (``pl.scan_parquet("exports/*.parquet")``) and return DataFrames, so many recordings are
  analysed at once without loading them one by one.

Definitions (``threshold`` defaults to 0.05):

* *inference steps*: every step except the start pose (``mode == "start"``, step 1 of
  Table 1, which has no inference); all rates are over inference steps;
* a rule *fires* at a step when its strength is ``> threshold``; a missing (NaN) strength
  counts as 0;
* a rule *dominates* a step when it fires and no rule has a higher strength; rules tied
  at the top all dominate (``dominant``); ``dominant_alone`` counts the steps where it is
  the only one at the top;
* *quiet steps*: inference steps where no rule fired (by the threshold, or the record's
  own ``fired`` flag is false) or a fallback ran (``fallback != ""``);
* *margins* per step: speed ``max_speed - speed``; acceleration
  ``max_acceleration - |speed - previous speed|`` (none on a run's first step, nor after a
  step lost from a damaged file); turn
  ``turn_limit(speed) - |turn|`` with :meth:`fuzzygk.robot.Robot.turn_limit`
  (linear from ``max_rotation`` at speed 0 to ``turn_at_max_speed * max_rotation`` at
  ``max_speed``); clearance, the step's own clearance. A negative margin is a violation.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import polars as pl

from fuzzygk.errors import InputError

#: Robot parameters copied into every row (from the recording's config).
ROBOT_KEYS = ("max_speed", "max_acceleration", "max_rotation", "turn_at_max_speed")
#: Tables of :func:`analyze`, in print order (and the files ``--out`` writes).
TABLES = (
    "runs",
    "rules",
    "rules_by_run",
    "rules_by_mode",
    "rules_by_segment",
    "memberships",
    "quiet_steps",
    "margin_summary",
    "margins",
)
_KEYS = ["run", "step"]
_EPS = 1e-9


# -- per-step tables ---------------------------------------------------------------------
def steps_frame(
    path: str | os.PathLike, *, run: str | None = None, on_damage: str = "warn"
) -> pl.DataFrame:
    """The flat per-step table of one MCAP recording.

    Parameters
    ----------
    path : path of the MCAP file
    run : str, optional
        Value of the ``run`` column (default: the file name without extension).
    on_damage : {"warn", "print", "ignore"}
        How to tell about a damaged file (its complete chunks are used either way).

    Returns
    -------
    polars.DataFrame
        One row per step, sorted by step: ``run``, the /planner/steps fields, ``in_*``,
        ``mu_*``, ``rule_*``, and ``robot_<key>`` for each of :data:`ROBOT_KEYS`
        (Float64, null when the config lacks it).
    """
    from ._recording import open_recording

    rec = open_recording(path, on_damage=on_damage, steps_required=True)
    return _frame(rec, run if run is not None else Path(path).stem)


def _frame(rec, run: str) -> pl.DataFrame:
    df = rec.steps
    if "log_time" in df.columns:
        df = df.drop("log_time")
    robot = rec.robot
    consts = [pl.lit(run, dtype=pl.String).alias("run")]
    for k in ROBOT_KEYS:
        v = robot.get(k)
        ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        consts.append(pl.lit(float(v) if ok else None, dtype=pl.Float64).alias(f"robot_{k}"))
    return df.select(consts[0], pl.all(), *consts[1:])


def run_names(paths: Iterable[str | os.PathLike]) -> list[str]:
    """File stems, made unique with ``_2``, ``_3`` ... where two files share a stem."""
    out, seen = [], set()
    for p in paths:
        base = name = Path(p).stem
        n = 1
        while name in seen:
            n += 1
            name = f"{base}_{n}"
        seen.add(name)
        out.append(name)
    return out


def export_parquet(
    mcap_paths: Iterable[str | os.PathLike],
    out_dir: str | os.PathLike,
    *,
    on_damage: str = "warn",
) -> list[Path]:
    """Write one flat per-step Parquet file per recording into ``out_dir``.

    Returns
    -------
    list of Path
        ``out_dir/<run>.parquet`` for each recording, in order; scan them all with
        ``pl.scan_parquet(out_dir / "*.parquet")``.
    """
    from fuzzygk.recorders.outputs import atomic

    paths = list(mcap_paths)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for p, run in zip(paths, run_names(paths), strict=True):
        f = out / f"{run}.parquet"
        frame = steps_frame(p, run=run, on_damage=on_damage)
        with atomic(f) as tmp:
            frame.write_parquet(tmp)
        written.append(f)
    return written


def scan(source) -> pl.LazyFrame:
    """A LazyFrame over Parquet exports: a glob, a directory, a file or a list of files."""
    if isinstance(source, pl.LazyFrame):
        return source
    if isinstance(source, pl.DataFrame):
        return source.lazy()
    if isinstance(source, (list, tuple)):
        return pl.scan_parquet([str(s) for s in source], missing_columns="insert")
    s = Path(source)
    if s.is_dir():
        return pl.scan_parquet(str(s / "*.parquet"), missing_columns="insert")
    return pl.scan_parquet(str(s), missing_columns="insert")


# -- analysis over a LazyFrame -----------------------------------------------------------
def _names(lf: pl.LazyFrame, prefix: str) -> list[str]:
    return [c for c in lf.collect_schema().names() if c.startswith(prefix)]


def _inference(lf: pl.LazyFrame) -> pl.LazyFrame:
    return lf.filter(pl.col("mode") != "start")


def _with_top(lf: pl.LazyFrame, rules: list[str]) -> pl.LazyFrame:
    """Rule strengths with NaN/null as 0, plus ``max_strength`` and ``n_top``."""
    lf = lf.with_columns(pl.col(rules).cast(pl.Float64).fill_nan(0.0).fill_null(0.0))
    top = pl.max_horizontal(rules) if rules else pl.lit(0.0)
    lf = lf.with_columns(top.alias("max_strength"))
    n_top = pl.sum_horizontal([(pl.col(r) == pl.col("max_strength")) for r in rules])
    return lf.with_columns((n_top if rules else pl.lit(0)).cast(pl.Int64).alias("n_top"))


def _long(lf: pl.LazyFrame, threshold: float, extra: list[str]) -> pl.LazyFrame:
    rules = _names(lf, "rule_")
    lf = _with_top(_inference(lf), rules)
    long = lf.unpivot(
        on=rules,
        index=[*_KEYS, *extra, "max_strength", "n_top"],
        variable_name="rule",
        value_name="strength",
    )
    fires = pl.col("strength") > threshold
    dom = fires & (pl.col("strength") == pl.col("max_strength"))
    return long.with_columns(
        pl.col("rule").str.strip_prefix("rule_"),
        fires.alias("fires"),
        dom.alias("dominant"),
        (dom & (pl.col("n_top") == 1)).alias("dominant_alone"),
    )


def _rule_aggs() -> list[pl.Expr]:
    n = pl.len()
    return [
        n.alias("steps"),
        pl.col("fires").sum().alias("fires"),
        (pl.col("fires").sum() / n).alias("fire_rate"),
        pl.col("strength").mean().alias("mean_strength"),
        pl.col("strength").filter(pl.col("fires")).mean().alias("mean_when_fired"),
        pl.col("strength").max().alias("max_strength"),
        pl.col("dominant").sum().alias("dominant"),
        (pl.col("dominant").sum() / n).alias("dominant_share"),
        pl.col("dominant_alone").sum().alias("dominant_alone"),
    ]


def _rule_order(lf: pl.LazyFrame) -> pl.DataFrame:
    names = [r.removeprefix("rule_") for r in _names(lf, "rule_")]
    return pl.DataFrame({"rule": names, "_order": list(range(len(names)))})


def rule_stats(
    lf: pl.LazyFrame, threshold: float = 0.05, texts: dict[str, str] | None = None
) -> pl.DataFrame:
    """Per rule over all inference steps of all runs in ``lf``.

    Parameters
    ----------
    texts : dict, optional
        Rule name -> its text (the recorded rule base, :func:`rule_texts`): adds a
        ``text`` column.

    Returns
    -------
    polars.DataFrame
        ``rule, steps, fires, fire_rate, mean_strength, mean_when_fired, max_strength,
        dominant, dominant_share, dominant_alone`` (and ``text``), in rule-base order.
    """
    lf = scan(lf)
    long = _long(lf, threshold, [])
    out = long.group_by("rule").agg(_rule_aggs())
    order = _rule_order(lf).lazy()
    return _with_text(out.join(order, on="rule").sort("_order").drop("_order").collect(), texts)


def rule_stats_by(
    lf: pl.LazyFrame, by: str | list[str], threshold: float = 0.05, texts=None
) -> pl.DataFrame:
    """:func:`rule_stats` per value of ``by`` (a column or columns: ``"run"``, ``"mode"``,
    or ``["run", "guide_index"]`` for the guide-sequence segment; the segment ``i`` of a
    run is the stretch driven towards its guide point ``i``, so segments are told apart by
    run). Sorted by ``by`` then rule order."""
    lf = scan(lf)
    keys = [by] if isinstance(by, str) else list(by)
    extra = [k for k in keys if k not in _KEYS]
    long = _long(lf, threshold, extra)
    out = long.group_by(*keys, "rule").agg(_rule_aggs())
    order = _rule_order(lf).lazy()
    df = out.join(order, on="rule").sort(*keys, "_order").drop("_order").collect()
    return _with_text(df, texts)


def _with_text(df: pl.DataFrame, texts: dict[str, str] | None) -> pl.DataFrame:
    if not texts:
        return df
    return df.with_columns(pl.col("rule").replace_strict(texts, default="").alias("text"))


def rule_texts(configs) -> dict[str, str]:
    """Rule name -> text from recorded run configurations (the first that has a rule)."""
    out: dict[str, str] = {}
    for c in configs:
        for r in ((c or {}).get("rule_base") or {}).get("rules") or []:
            if isinstance(r, dict) and r.get("name") is not None:
                out.setdefault(str(r["name"]), str(r.get("text", "")))
    return out


def _term_table(lf: pl.LazyFrame) -> pl.DataFrame:
    """``mu_<input>_<term>`` column -> input and term names (from the ``in_*`` columns;
    the longest matching input wins; null input when none matches)."""
    inputs = sorted((c.removeprefix("in_") for c in _names(lf, "in_")), key=len, reverse=True)
    rows = []
    for col in _names(lf, "mu_"):
        name = col.removeprefix("mu_")
        inp = next((i for i in inputs if name.startswith(f"{i}_")), None)
        term = name[len(inp) + 1 :] if inp is not None else name
        rows.append((name, inp, term))
    return pl.DataFrame(rows, schema=["column", "input", "term"], orient="row")


def membership_stats(lf: pl.LazyFrame) -> pl.DataFrame:
    """The distribution of each input term's membership over inference steps.

    Returns
    -------
    polars.DataFrame
        ``input, term, steps, mean, q05, q25, median, q75, q95, max, share_positive``
        (share of steps with membership > 0), in rule-base order.
    """
    lf = scan(lf)
    mus = _names(lf, "mu_")
    terms = _term_table(lf).with_row_index("_order")
    long = _inference(lf).unpivot(on=mus, index=_KEYS, variable_name="column", value_name="mu")
    long = long.with_columns(
        pl.col("column").str.strip_prefix("mu_"), pl.col("mu").cast(pl.Float64).fill_nan(None)
    )
    q = pl.col("mu")
    out = long.group_by("column").agg(
        q.count().alias("steps"),
        q.mean().alias("mean"),
        q.quantile(0.05, "linear").alias("q05"),
        q.quantile(0.25, "linear").alias("q25"),
        q.median().alias("median"),
        q.quantile(0.75, "linear").alias("q75"),
        q.quantile(0.95, "linear").alias("q95"),
        q.max().alias("max"),
        ((q > 0).sum() / q.count()).alias("share_positive"),
    )
    out = out.join(terms.lazy(), on="column").sort("_order")
    return out.select(
        "input", "term", pl.all().exclude("input", "term", "column", "_order")
    ).collect()


def quiet_steps(lf: pl.LazyFrame, threshold: float = 0.05) -> pl.DataFrame:
    """Inference steps where no rule fired or a fallback ran.

    Returns
    -------
    polars.DataFrame
        ``run, step, mode, guide_index, fired, max_strength, fallback, why`` where ``why``
        is ``"no rule fired"``, ``"fallback"`` or both joined by ``" + "``.
    """
    lf = scan(lf)
    lf = _with_top(_inference(lf), _names(lf, "rule_"))
    silent = (pl.col("max_strength") <= threshold) | ~pl.col("fired")
    fb = pl.col("fallback").fill_null("") != ""
    why = (
        pl.when(silent & fb)
        .then(pl.lit("no rule fired + fallback"))
        .when(silent)
        .then(pl.lit("no rule fired"))
        .otherwise(pl.lit("fallback"))
    )
    return (
        lf.filter(silent | fb)
        .select(
            *_KEYS, "mode", "guide_index", "fired", "max_strength", "fallback", why.alias("why")
        )
        .sort(_KEYS)
        .collect()
    )


def turn_limit_expr(speed: pl.Expr) -> pl.Expr:
    """:meth:`fuzzygk.robot.Robot.turn_limit` as a Polars expression over ``robot_*``."""
    s = (speed / pl.col("robot_max_speed")).clip(0.0, 1.0)
    return pl.col("robot_max_rotation") * (1.0 - (1.0 - pl.col("robot_turn_at_max_speed")) * s)


def _margins_lazy(lf: pl.LazyFrame) -> pl.LazyFrame:
    prev = pl.col("speed").shift(1).over("run", order_by="step")
    prev_step = pl.col("step").shift(1).over("run", order_by="step")
    # no speed change across a gap (steps lost from a damaged file)
    dv = pl.when(prev_step == pl.col("step") - 1).then(pl.col("speed") - prev)
    lf = lf.with_columns(dv.alias("dv"), turn_limit_expr(pl.col("speed")).alias("turn_limit"))
    return lf.select(
        *_KEYS,
        "mode",
        "speed",
        (pl.col("robot_max_speed") - pl.col("speed")).alias("speed_margin"),
        "dv",
        (pl.col("robot_max_acceleration") - pl.col("dv").abs()).alias("accel_margin"),
        "turn",
        "turn_limit",
        (pl.col("turn_limit") - pl.col("turn").abs()).alias("turn_margin"),
        pl.col("clearance").alias("clearance_margin"),
    ).sort(_KEYS)


def margins(lf: pl.LazyFrame) -> pl.DataFrame:
    """Kinematic margins of every step (all steps, the start pose included).

    Returns
    -------
    polars.DataFrame
        ``run, step, mode, speed, speed_margin, dv, accel_margin, turn, turn_limit,
        turn_margin, clearance_margin`` sorted by run and step.
    """
    return _margins_lazy(scan(lf)).collect()


def margin_summary(lf: pl.LazyFrame) -> pl.DataFrame:
    """Per margin: steps, min, where the min is (run, step), q05, mean, violations (< 0)."""
    m = _margins_lazy(scan(lf))
    parts = []
    for name in ("speed_margin", "accel_margin", "turn_margin", "clearance_margin"):
        c = pl.col(name).fill_nan(None)
        parts.append(
            m.select(
                pl.lit(name.removesuffix("_margin")).alias("margin"),
                c.count().alias("steps"),
                c.min().alias("min"),
                pl.col("run").sort_by(c, "run", "step", nulls_last=True).first().alias("min_run"),
                pl.col("step").sort_by(c, "run", "step", nulls_last=True).first().alias("min_step"),
                c.quantile(0.05, "linear").alias("q05"),
                c.mean().alias("mean"),
                (c < -_EPS).sum().alias("violations"),
            )
        )
    return pl.concat(parts).collect()


def run_summary(lf: pl.LazyFrame, threshold: float = 0.05) -> pl.DataFrame:
    """Per run: steps, inference steps, quiet steps, fallbacks, min clearance."""
    lf = scan(lf)
    lf = _with_top(lf, _names(lf, "rule_"))
    inf = pl.col("mode") != "start"
    silent = inf & ((pl.col("max_strength") <= threshold) | ~pl.col("fired"))
    return (
        lf.group_by("run", maintain_order=True)
        .agg(
            pl.len().alias("steps"),
            inf.sum().alias("inference_steps"),
            silent.sum().alias("no_rule_fired"),
            (inf & (pl.col("fallback").fill_null("") != "")).sum().alias("fallbacks"),
            pl.col("clearance").min().alias("min_clearance"),
            pl.col("price").max().alias("path_length"),
        )
        .sort("run")
        .collect()
    )


def analyze(lf, threshold: float = 0.05, texts: dict[str, str] | None = None):
    """Every table of :data:`TABLES` over ``lf`` (a LazyFrame, or what :func:`scan` takes),
    as a dict of DataFrames; ``texts`` (rule name -> text) adds the rules' texts."""
    if not threshold >= 0:
        raise InputError(f"threshold = {threshold!r} must be >= 0", field="--threshold")
    lf = scan(lf)
    if not _names(lf, "rule_"):
        raise InputError("no rule strengths (rule_* columns) in the step tables")
    return {
        "runs": run_summary(lf, threshold),
        "rules": rule_stats(lf, threshold, texts),
        "rules_by_run": rule_stats_by(lf, "run", threshold),
        "rules_by_mode": rule_stats_by(lf, "mode", threshold),
        "rules_by_segment": rule_stats_by(lf, ["run", "guide_index"], threshold),
        "memberships": membership_stats(lf),
        "quiet_steps": quiet_steps(lf, threshold),
        "margin_summary": margin_summary(lf),
        "margins": margins(lf),
    }


# -- writing -----------------------------------------------------------------------------
#: Formats of the written tables, by suffix (any case).
TABLE_FORMATS = ("parquet", "csv")


def tables_layout(out: str | os.PathLike, fmt: str | None = None) -> tuple[Path, str, bool]:
    """(out, format, is a folder) of an ``--out`` for :func:`write_tables`.

    ``out`` ending in ``.parquet`` or ``.csv`` (any case) names files beside it; an
    existing folder, or a name without a suffix, is a folder.

    Raises
    ------
    InputError
        Another suffix (``an.txt``), or ``fmt`` contradicting the file name.
    """
    o = Path(out)
    suffix = o.suffix.lower().lstrip(".")
    if suffix in TABLE_FORMATS and not o.is_dir():
        if (fmt or suffix) != suffix:
            raise InputError(f"--format {fmt} contradicts the file name {o.name}", field="--out")
        return o, suffix, False
    if o.suffix and not o.is_dir():
        raise InputError(
            f"{o}: unknown suffix {o.suffix!r}; give NAME.parquet, NAME.csv or a folder "
            "(a name without a suffix)",
            field="--out",
        )
    return o, fmt or "parquet", True


def _table_targets(o: Path, fmt: str, folder: bool, names) -> dict[str, Path]:
    if folder:
        return {t: o / f"{t}.{fmt}" for t in names}
    return {t: o.with_name(f"{o.stem}_{t}.{fmt}") for t in names}


def check_tables_out(out, fmt, inputs) -> None:
    """Check ``--out`` (and every file it will write) before any work: see
    :func:`fuzzygk.recorders.outputs.check_outputs`."""
    from fuzzygk.recorders.outputs import check_outputs

    o, fmt, folder = tables_layout(out, fmt)
    files = _table_targets(o, fmt, folder, TABLES)
    given = {f"--out ({t})": p for t, p in files.items()}
    check_outputs(given, {f"the recording {p}": p for p in inputs})


def write_tables(tables: dict[str, pl.DataFrame], out: str | os.PathLike, fmt: str | None = None):
    """Write each table to its own file: every one aside first, then all renamed into
    place (Ctrl-C held back for the renames), so an error or a Ctrl-C leaves the old set
    of tables whole.

    ``out`` ending in ``.parquet`` or ``.csv`` (any case) names the files
    ``<stem>_<table>.<format>`` beside it; any other ``out`` without a suffix is a
    directory receiving ``<table>.<fmt>`` (``fmt`` default ``parquet``). Returns the paths
    written.
    """
    import contextlib

    from fuzzygk._signals import sigint_held
    from fuzzygk.recorders.outputs import atomic

    o, fmt, folder = tables_layout(out, fmt)
    targets = _table_targets(o, fmt, folder, tables)
    with contextlib.ExitStack() as stack:
        for t, path in targets.items():
            tmp = stack.enter_context(atomic(path, option="--out"))
            if fmt == "csv":
                tables[t].write_csv(tmp)
            else:
                tables[t].write_parquet(tmp)
        written = stack.pop_all()  # renamed below, all at once
    with sigint_held():
        written.close()
    return list(targets.values())


def tables_from_mcaps(paths, threshold: float = 0.05, on_damage: str = "warn"):
    """:func:`analyze` over MCAP files read in memory (no Parquet export), the rules'
    texts taken from the recordings' own rule bases."""
    from ._recording import open_recording

    paths = list(paths)
    recs = [open_recording(p, on_damage=on_damage, steps_required=True) for p in paths]
    frames = [_frame(rec, run) for rec, run in zip(recs, run_names(paths), strict=True)]
    lf = pl.concat(frames, how="diagonal_relaxed").lazy()
    return analyze(lf, threshold, rule_texts(r.config for r in recs))
