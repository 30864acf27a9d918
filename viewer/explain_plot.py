"""The Rule Viewer figure of ``fuzzygk explain --plot``: one row per fired rule, one column
per input the shown rules use and one for the output (matplotlib; returned, never shown).

In a rule's row, each input cell draws the term the rule tests (``1 - mu`` for ``NOT``) over
the input's universe, shaded up to the input's membership, with the crisp input as a red
line; the output cell draws the rule's output term clipped at the rule's strength. The last
row is the aggregated output set with its centroid. Everything is read from the recorded
rule base and the step's record.
"""

from __future__ import annotations

import numpy as np

from fuzzygk.recorders.why import membership

#: At most this many rules (the strongest) get a row.
MAX_RULES = 10


def _by_name(items) -> dict:
    return {str(i.get("name")): i for i in items or []}


def _curve(var: dict, term: str, neg: bool, n: int = 201):
    lo, hi = (float(v) for v in var.get("universe", (0.0, 1.0))[:2])
    u = np.linspace(lo, hi, n)
    t = _by_name(var.get("terms")).get(term)
    mu = membership(t["mf"], t["params"], u) if t else np.zeros(n)
    return u, (1.0 - mu if neg else mu)


def _input_cell(ax, var: dict, term: str, neg: bool, value: float) -> None:
    u, mu = _curve(var, term, neg)
    x = float(np.clip(value, u[0], u[-1])) if np.isfinite(value) else np.nan
    level = float(np.interp(x, u, mu)) if np.isfinite(x) else 0.0
    ax.plot(u, mu, c="0.45", lw=0.9)
    ax.fill_between(u, np.minimum(mu, level), color="#f2b134", alpha=0.8, lw=0)
    if np.isfinite(x):
        ax.axvline(x, c="#d62728", lw=1.0)
    ax.text(
        0.02, 0.95, ("NOT " if neg else "") + term, transform=ax.transAxes, fontsize=6, va="top"
    )


def _output_cell(ax, out: dict, term: str, strength: float) -> None:
    u, mu = _curve(out, term, False)
    ax.plot(u, mu, c="0.45", lw=0.9)
    ax.fill_between(u, np.minimum(mu, strength), color="#1f77b4", alpha=0.8, lw=0)
    ax.text(0.02, 0.95, term, transform=ax.transAxes, fontsize=6, va="top")


def _columns(rb: dict, rules: list) -> list[str]:
    used = {v for r in rules for v, _, _ in r.get("if", [])}
    return [str(i["name"]) for i in rb.get("inputs", []) if i.get("name") in used]


def rule_viewer(rec, w):
    """The figure of :class:`fuzzygk.recorders.why.StepWhy` ``w`` of recording ``rec``."""
    from .figures import _plt

    rb = rec.config.get("rule_base") or {}
    by_rule = _by_name(rb.get("rules"))
    shown = [r for r in w.rules[:MAX_RULES] if r.name in by_rule]
    specs = [by_rule[r.name] for r in shown]
    cols = _columns(rb, specs)
    inputs = _by_name(rb.get("inputs"))
    values = {i.name: (i.value, i.unit) for i in w.inputs}
    nrows, ncols = len(shown) + 1, len(cols) + 1
    plt = _plt()
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(1.55 * ncols + 1.2, 0.62 * nrows + 1.9), squeeze=False
    )
    for j, name in enumerate(cols):
        v, unit = values.get(name, (np.nan, ""))
        axes[0, j].set_title(f"{name} = {v:.2f}\n{unit}", fontsize=7)
    out = rb.get("output") or {}
    axes[0, -1].set_title(f"{out.get('name', 'output')}\n(turn / max rotation)", fontsize=7)
    for i, (r, spec) in enumerate(zip(shown, specs, strict=True)):
        tests = {v: (t, bool(n)) for v, t, n in spec.get("if", [])}
        for j, name in enumerate(cols):
            if name in tests:
                _input_cell(axes[i, j], inputs.get(name, {}), *tests[name], values[name][0])
            else:
                axes[i, j].set_axis_off()
        cell = axes[i, -1]
        _output_cell(cell, out, str(spec.get("then", "")), r.strength)
        cell.yaxis.set_label_position("right")  # the output column is in every row
        cell.set_ylabel(
            f"{r.name}\n{r.strength:.2f}", rotation=0, ha="left", va="center", fontsize=7
        )
    _aggregated_row(axes[-1], w)
    for ax in axes.ravel():
        ax.set_ylim(-0.05, 1.1)
        ax.set_yticks([])
        ax.tick_params(labelsize=5, length=2)
    fig.suptitle(_title(rec, w), fontsize=8)
    texts = "\n".join(f"{r.name} ({r.strength:.2f}): {r.text}" for r in shown)
    fig.text(0.01, 0.005, texts or "no rule fired", fontsize=5.5, va="bottom", family="monospace")
    fig.tight_layout(rect=(0, 0.012 * (len(shown) + 1) + 0.02, 1, 0.95))
    return fig


def _aggregated_row(row, w) -> None:
    for ax in row[:-1]:
        ax.set_axis_off()
    ax = row[-1]
    agg = np.asarray(w.aggregated, dtype=np.float64)
    u = np.linspace(*w.universe, len(agg)) if len(agg) else np.zeros(0)
    ax.fill_between(u, agg, color="#2ca02c", alpha=0.8, lw=0)
    ax.axvline(w.crisp, c="#d62728", lw=1.2)
    ax.set_xlabel(f"aggregated; centroid {w.crisp:+.3f} = {w.crisp_deg:+.1f} deg", fontsize=6)


def _title(rec, w) -> str:
    name = rec.config.get("scenario_name") or rec.path.stem
    gov = f"; governor: {w.governor_reason}" if w.governor else ""
    return (
        f"{name}, step {w.step} ({w.mode}): {len(w.rules)} of {w.n_rules} rules fired; turn "
        f"{w.turn_deg:+.1f} deg, speed {w.speed:.2f} cells/step set by {w.speed_bound}{gov}"
    )
