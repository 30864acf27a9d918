"""Figures of recordings (matplotlib; returned, never shown: the report saves them).

Every function of :data:`FIGURES` takes a :class:`fuzzygk.viewer._recording.Loaded` and returns a
Figure; :func:`paths_figure` draws several recordings' paths over their shared map. The
map drawing reuses :mod:`fuzzygk.viewer.plotting` (x = column to the right, y = row downward, as
in the paper's figures; markers sized to the map, the path drawn last). Angles are in
degrees (the data are radians), the heading unwrapped; every axis says its unit. A failed
run's title says so; a reactive run's path is labelled as such.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import polars as pl

from fuzzygk.viewer.plotting import step_style


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _title(rec) -> str:
    return str(rec.config.get("scenario_name") or rec.path.stem)


def summary_of(rec) -> dict:
    """The recording's /planner/summary row ({} when the plan did not finish)."""
    s = rec.topic("/planner/summary")
    return s.row(0, named=True) if s is not None else {}


def is_reactive(rec) -> bool:
    """The run had no guide sequence (``fuzzygk plan --reactive``)."""
    return (rec.config.get("planner") or {}).get("use_guide") is False


def status_line(rec) -> str:
    """``success: 124 steps, path 1198.7 cells``, ``FAILED ...``, or that it is unfinished."""
    from fuzzygk.viewer.plotting import outcome

    s = summary_of(rec)
    if not s:
        return f"UNFINISHED: the recording stops at step {rec.steps.height}"
    return outcome(bool(s["success"]), str(s["reason"]), int(s["steps"]), s["path_length"] or 0)


def _search(static: list) -> SimpleNamespace | None:
    """The attributes :func:`fuzzygk.viewer.plotting.draw_search` reads, from rebuilt records."""
    by = {r.kind: r for r in static}
    if not {"boundary_points", "markers", "graph", "guide"} <= set(by):
        return None
    return SimpleNamespace(
        boundary=by["boundary_points"], markers=by["markers"], graph=by["graph"], guide=by["guide"]
    )


def _base_map(ax, rec) -> float:
    """The map (or an empty y-down frame) and the start, goal and goal region; returns
    the map's extent in cells."""
    from fuzzygk.viewer.plotting import draw_ends, draw_map

    from ._recording import grid_of

    grid = grid_of(rec)
    if grid is not None:
        draw_map(ax, grid)
    else:
        ax.set_aspect("equal")
        ax.invert_yaxis()
    c = rec.config
    if c.get("start") and c.get("goal"):
        r = rec.robot.get("goal_region_radius")
        draw_ends(ax, c["start"], c["goal"], r if isinstance(r, (int, float)) else None)
    return float(max(grid.shape)) if grid is not None else 100.0


def path_figure(rec, *, footprint_every: int = 5, zoom: bool = False):
    """Paper fig. 5: the path over the map with boundary points, markers, the guide
    sequence (numbered), start, goal and goal region, and a footprint every few steps;
    ``zoom``: only the path's bounding box."""
    from matplotlib.collections import LineCollection

    from fuzzygk.recorders.footprint import footprint_corners
    from fuzzygk.viewer.plotting import COLORS, draw_path, draw_search, legend, path_label, zoom_to

    from ._recording import static_records

    fig, ax = _plt().subplots(figsize=(9.5, 8))
    extent = _base_map(ax, rec)
    search = _search(static_records(rec))
    if search is not None:
        draw_search(ax, search, edges=False, extent=extent)
        g = search.guide.points
        every = max(1, -(-len(g) // 20))  # at most about 20 numbers: legible on any map
        for i in [*range(0, len(g) - 1, every), len(g) - 1] if len(g) else []:
            ax.annotate(str(i), g[i], xytext=(4, 4), textcoords="offset points", fontsize=7)
    st = rec.steps
    if st.height:
        x, y, a = (st[c].to_numpy() for c in ("x", "y", "angle"))
        length, width = float(rec.robot.get("length", 1.0)), float(rec.robot.get("width", 1.0))
        k = np.arange(0, len(x), max(1, int(footprint_every)))
        fp = footprint_corners(np.column_stack([x[k], y[k]]), a[k], length, width)
        lc = LineCollection(fp, colors=COLORS["robot"], linewidths=0.5, alpha=0.6, zorder=5)
        ax.add_collection(lc)
        label = path_label(is_reactive(rec), bool(summary_of(rec).get("success")))
        draw_path(ax, np.column_stack([x, y]), label, extent)
        if zoom:
            zoom_to(ax, np.column_stack([x, y]))
    ax.set_title(
        f"{_title(rec)}: path, markers and guide sequence (paper fig. 5)\n{status_line(rec)}",
        fontsize=9,
    )
    legend(ax)
    fig.tight_layout()
    return fig


def _per_step(rec, ylabel: str, title: str):
    """(figure, axes, steps) of a plot over the steps."""
    fig, ax = _plt().subplots(figsize=(9, 3.4))
    ax.set_xlabel("step")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{_title(rec)}: {title}", fontsize=9)
    return fig, ax, rec.steps


def speed_figure(rec):
    """Paper fig. 6: speed per step, with the speed asked for and the limit."""
    fig, ax, st = _per_step(rec, "speed (cells/step)", "speed per step (paper fig. 6)")
    ax.plot(st["step"], st["speed"], step_style(st.height), ms=2.5, label="speed")
    if "speed_target" in st.columns:
        ax.plot(st["step"], st["speed_target"], ":", c="gray", lw=1, label="speed asked for")
    vmax = rec.robot.get("max_speed")
    if isinstance(vmax, (int, float)):
        ax.axhline(vmax, ls="--", c="r", lw=0.8, label=f"max speed {vmax:g} cells/step")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig


def angle_figure(rec):
    """Paper fig. 7: heading angle per step (degrees, atan2(dx, dy), unwrapped so that a
    heading through +-180 degrees does not jump) and the turn."""
    from fuzzygk.angles import unwrap

    title = "heading angle and turn per step (paper fig. 7)"
    fig, ax, st = _per_step(rec, "heading (deg, unwrapped)", title)
    heading = np.degrees(unwrap(st["angle"].to_numpy()))
    ax.plot(st["step"], heading, step_style(st.height), ms=2.5, c="#9467bd")
    ax2 = ax.twinx()
    ax2.bar(st["step"], np.degrees(st["turn"].to_numpy()), color="#ff7f0e", alpha=0.35)
    ax2.set_ylabel("turn (deg)", color="#ff7f0e")
    fig.tight_layout()
    return fig


def rule_heatmap(rec):
    """Rule firing strengths: rules (rows, rule-base order) by steps (columns)."""
    plt = _plt()
    st = rec.steps
    _, _, rules = rec.step_columns()
    m = st.select(pl.col(rules).fill_null(0.0)).to_numpy().T if rules else np.zeros((0, 0))
    fig, ax = plt.subplots(figsize=(10, max(3.0, 0.18 * len(rules) + 1.2)))
    steps = st["step"].to_numpy()
    lo, hi = (steps.min() - 0.5, steps.max() + 0.5) if len(steps) else (0, 1)
    im = ax.imshow(
        m,
        aspect="auto",
        cmap="magma",
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
        extent=(lo, hi, len(rules) - 0.5, -0.5),
    )
    ax.set_yticks(range(len(rules)), [r.removeprefix("rule_") for r in rules], fontsize=6)
    ax.set_xlabel("step")
    ax.set_ylabel("rule (texts: table below)")
    ax.set_title(f"{_title(rec)}: rule firing strength per step", fontsize=9)
    fig.colorbar(im, ax=ax, label="firing strength (0 to 1)", fraction=0.03)
    fig.tight_layout()
    return fig


def _term_groups(rec) -> list[tuple[str, list[tuple[str, str]]]]:
    """(input, [(column, term), ...]) in rule-base order, from the in_/mu_ columns."""
    ins, mus, _ = rec.step_columns()
    names = [i.removeprefix("in_") for i in ins]
    by_len = sorted(names, key=len, reverse=True)
    groups: dict[str, list] = {n: [] for n in names}
    for col in mus:
        rest = col.removeprefix("mu_")
        inp = next((n for n in by_len if rest.startswith(f"{n}_")), None)
        groups.setdefault(inp or "terms", []).append((col, rest[len(inp) + 1 :] if inp else rest))
    return [(k, v) for k, v in groups.items() if v]


def memberships_figure(rec):
    """Each input's term memberships over the steps, one panel per input; each panel's
    legend sits above its curves, not over them."""
    plt = _plt()
    st = rec.steps
    groups = _term_groups(rec)
    n = max(1, len(groups))
    ncols = 2 if n > 1 else 1
    nrows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(11, 2.3 * nrows + 0.6), sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, (inp, terms) in zip(axes, groups, strict=False):
        for col, term in terms:
            ax.plot(st["step"], st[col].fill_null(float("nan")), lw=1.1, label=term)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel(f"{inp}: membership", fontsize=8)
        ax.legend(
            fontsize=6,
            loc="lower left",
            bbox_to_anchor=(0.0, 1.0),
            ncol=len(terms),
            frameon=False,
            borderaxespad=0.1,
        )
    for ax in axes[len(groups) :]:
        ax.set_visible(False)
    for ax in axes[-ncols:]:
        ax.set_xlabel("step")
    fig.suptitle(f"{_title(rec)}: input term memberships per step", fontsize=9)
    fig.tight_layout()
    return fig


def paths_figure(recs: list, names: list[str], *, zoom: bool = False):
    """Several recordings of one map: the map once, each path in its own colour, labelled
    with its run name, planner and outcome."""
    from fuzzygk.viewer.plotting import draw_path, legend, path_label, zoom_to

    fig, ax = _plt().subplots(figsize=(9.5, 8))
    extent = _base_map(ax, recs[0])
    colors = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"]
    pts = []
    for i, (rec, name) in enumerate(zip(recs, names, strict=True)):
        st = rec.steps
        if not st.height:
            continue
        xy = np.column_stack([st["x"].to_numpy(), st["y"].to_numpy()])
        pts.append(xy)
        label = f"{name}: {path_label(is_reactive(rec), bool(summary_of(rec).get('success')))}"
        draw_path(ax, xy, label, extent, color=colors[i % len(colors)])
    if zoom and pts:
        zoom_to(ax, np.vstack(pts))
    n = len(recs)
    ax.set_title(f"{_title(recs[0])}: {n} recording{'s' if n > 1 else ''} on this map", fontsize=9)
    legend(ax)
    fig.tight_layout()
    return fig


#: name -> (function, caption), in report order.
FIGURES = {
    "path": (path_figure, "Path over the map with markers and the guide sequence (fig. 5)"),
    "speed": (speed_figure, "Speed per step, cells/step (fig. 6)"),
    "angle": (angle_figure, "Heading angle (unwrapped) and turn per step, degrees (fig. 7)"),
    "rules": (rule_heatmap, "Rule firing strengths, rules by steps"),
    "memberships": (memberships_figure, "Input term memberships over time"),
}
