"""The comparison page of ``fuzzygk report`` over several recordings: a table of their
summaries (with units), and for each map the runs share their paths over it."""

from __future__ import annotations

import base64
import html

from .page import CSS, SUMMARY, number, png_bytes

#: The summary fields in the comparison table, labelled, with units and scaled as the
#: report's summary shows them (:data:`fuzzygk.viewer.page.SUMMARY`).
COLUMNS = ("steps", "path_length", "min_clearance", "max_abs_turn", "max_abs_speed_change")


def _row(rec, name: str) -> str:
    from .figures import is_reactive, summary_of

    s = summary_of(rec)
    planner = "reactive fuzzy" if is_reactive(rec) else "Fuzzy-GK"
    if not s:
        outcome = '<td class="bad">unfinished</td>'
    elif s.get("success"):
        outcome = '<td class="ok">success</td>'
    else:
        outcome = f'<td class="bad">FAILED: {html.escape(str(s.get("reason", "")))}</td>'
    cells = [
        f'<td class="text"><a href="{html.escape(name)}/report.html">{html.escape(name)}</a></td>',
        f'<td class="text">{html.escape(str(rec.config.get("scenario_name", "")))}</td>',
        f'<td class="text">{planner}</td>',
        outcome,
    ]
    for key in COLUMNS:
        v = s.get(key)
        _, unit, scale = SUMMARY[key]
        if scale is not None and isinstance(v, float):
            v = scale(v)
        cells.append(f"<td>{html.escape(number(v, unit))}</td>")
    return "<tr>" + "".join(cells) + "</tr>"


def _by_map(recs, names) -> dict[str, list[int]]:
    """Map hash -> indices of the recordings planned on it, in order."""
    groups: dict[str, list[int]] = {}
    for i, rec in enumerate(recs):
        groups.setdefault(str(rec.config.get("map_sha256") or f"unknown map {i}"), []).append(i)
    return groups


def comparison_html(recs: list, names: list[str], dpi: int = 150, zoom: bool = False) -> str:
    """The comparison page (self-contained but for the links to each run's page)."""
    import matplotlib.pyplot as plt

    from .figures import paths_figure

    labels = (SUMMARY[key][0] for key in COLUMNS)
    head = "".join(f"<th>{h}</th>" for h in ("run", "scenario", "planner", "outcome", *labels))
    rows = "".join(_row(r, n) for r, n in zip(recs, names, strict=True))
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>fuzzygk report: {len(recs)} recordings</title><style>{CSS}</style></head><body>",
        f"<h1>fuzzygk report: {len(recs)} recordings</h1>",
        "<h2>Summaries</h2>",
        f"<table><tr>{head}</tr>{rows}</table>",
        "<h2>Paths</h2>",
    ]
    for idx in _by_map(recs, names).values():
        fig = paths_figure([recs[i] for i in idx], [names[i] for i in idx], zoom=zoom)
        uri = "data:image/png;base64," + base64.b64encode(png_bytes(fig, dpi)).decode("ascii")
        plt.close(fig)
        who = ", ".join(names[i] for i in idx)
        parts.append(
            f'<figure><img alt="paths of {html.escape(who)}" src="{uri}">'
            f"<figcaption>paths of {html.escape(who)} over their map</figcaption></figure>"
        )
    parts.append("</body></html>")
    return "\n".join(parts)
