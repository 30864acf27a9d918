"""fuzzygk.comparison.robust_report on hand-made rows: the summary's numbers, the targets, the
score's weighted sum, and tables that fit the terminal."""

from __future__ import annotations

import polars as pl
import pytest

from fuzzygk.comparison import robust_report as rr
from fuzzygk.comparison.robustness import ROW_COLUMNS, row_schema


def make_rows(specs) -> pl.DataFrame:
    """Rows of :data:`ROW_COLUMNS` from (group, suite, success, kind, ratio, loops,
    dturn, violations)."""
    rows = []
    for i, (group, suite, ok, kind, ratio, loops, dturn, bad) in enumerate(specs):
        r = dict.fromkeys(ROW_COLUMNS)
        r.update(
            group=group,
            suite=suite,
            scenario=f"{group}-{i}",
            scale=1 if suite == "shipped" else 4,
            planner="fuzzygk",
            success=ok,
            reason="reached goal region" if ok else kind,
            kind="" if ok else kind,
            seconds=0.01 * (i + 1),
            ratio=ratio,
            detour=ratio is not None and ratio > 1.3,
            loops=loops,
            mean_abs_dturn_deg=dturn,
            turn_sign_change_share=0.25,
            mean_abs_dspeed=0.5,
            violations=bad,
            explanation=f"{kind} at step 9; why" if not ok else None,
            plot="",
        )
        rows.append(r)
    return pl.DataFrame(rows, schema=row_schema(), orient="row")


ROWS = make_rows(
    [
        ("den312d", "movingai", True, "", 1.0, 0, 2.0, 0),
        ("den312d", "movingai", True, "", 1.1, 0, 4.0, 0),
        ("den312d", "movingai", False, "boxed in", None, 0, 12.0, 0),
        ("maze", "movingai", True, "", 1.4, 2, 6.0, 0),
        ("maze", "movingai", False, "stalled", None, 1, 8.0, 0),
        ("env1", "shipped", True, "", 1.2, 0, 3.0, 1),
    ]
)


def test_summary_per_map_and_totals():
    s = rr.summarize(ROWS)
    assert s["map"].to_list() == ["den312d", "maze", "env1", "MovingAI", "all"]
    den = s.row(0, named=True)
    assert (den["runs"], den["success"], den["boxed_in"], den["stalled"]) == (3, 2, 1, 0)
    assert den["ratio_median"] == pytest.approx(1.05)
    assert den["ratio_p95"] == pytest.approx(1.0 + 0.95 * 0.1)
    assert den["dturn_median_deg"] == 4.0
    every = s.row(4, named=True)
    assert (every["runs"], every["success"], every["detours"], every["loops"]) == (6, 4, 1, 2)
    assert every["violations"] == 1 and every["scale"] == "mixed"
    assert every["ms_median"] == pytest.approx(35.0)


def test_targets_over_every_row():
    found = {t.name: t for t in rr.targets(ROWS)}
    assert not found["success >= 99 %"].met and found["success >= 99 %"].value.endswith("(4/6)")
    assert not found["no loops"].met and not found["no detour over 1.3"].met
    assert found["mean |dturn| <= 5 deg (median run)"].value == "5.00 deg"
    assert found["mean |dturn| <= 5 deg (median run)"].met
    assert not found["every step within limits"].met
    good = make_rows([("a", "movingai", True, "", 1.0, 0, 1.0, 0)] * 3)
    assert all(t.met for t in rr.targets(good))


def test_score_is_the_documented_weighted_sum():
    parts = rr.score_parts(ROWS)
    assert parts["failure"] == pytest.approx(2 / 6) and parts["detour"] == pytest.approx(1 / 6)
    assert parts["loops"] == pytest.approx(2 / 6)
    # p95 of 1, 1.1, 1.2, 1.4 (linear): 1.2 + 0.85 * 0.2
    assert parts["ratio_p95"] == pytest.approx(0.37)
    w = rr.ScoreWeights()
    want = (
        w.failure * parts["failure"]
        + w.detour * parts["detour"]
        + w.ratio_p95 * parts["ratio_p95"]
        + w.turn_median * parts["turn_median"]
        + w.turn_p95 * parts["turn_p95"]
        + w.loops * parts["loops"]
    )
    assert rr.score(ROWS) == pytest.approx(want)
    assert rr.score(ROWS, rr.ScoreWeights(failure=0.0)) == pytest.approx(want - 100 * 2 / 6)
    # one failure more costs more than any plausible chatter or length
    worse = pl.concat([ROWS, make_rows([("x", "movingai", False, "stalled", None, 0, 0.0, 0)])])
    better = pl.concat([ROWS, make_rows([("x", "movingai", True, "", 1.29, 0, 30.0, 0)])])
    assert rr.score(worse) > rr.score(better)


def test_text_fits_100_columns_and_markdown_has_every_line():
    text = rr.format_summary(rr.summarize(ROWS))
    assert max(len(line) for line in text.splitlines()) <= 100
    assert text.splitlines()[2].startswith("den312d")
    md = rr.markdown(ROWS, ["a note"], "python benchmarks/bench_robustness.py")
    assert md.startswith("`python benchmarks/bench_robustness.py`\n\n- a note\n")
    assert md.count("\n| den312d | x4 | 2/3 | 1 / 0 / 0 |") == 1
    assert "**not met**: success >= 99 %" in md
    assert "- den312d-2: boxed in at step 9; why" in md
    assert rr.failure_lines(ROWS)[1] == "maze-4: stalled at step 9; why"
