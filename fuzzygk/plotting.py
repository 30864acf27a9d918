"""Figures with matplotlib (returned, never saved here: the CLI writes files)."""

from __future__ import annotations

import numpy as np


def _figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def draw_map(ax, grid: np.ndarray) -> None:
    """The grid in image coordinates: x = column to the right, y = row downward."""
    h, w = grid.shape
    ax.imshow(
        grid,
        cmap="gray_r",
        vmin=0,
        vmax=1.6,
        origin="upper",
        interpolation="nearest",
        extent=(-0.5, w - 0.5, h - 0.5, -0.5),
    )
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")


def draw_search(ax, search, *, edges: bool = True) -> None:
    """Boundary points, markers, graph edges and the guide sequence."""
    from matplotlib.collections import LineCollection

    if edges and len(search.graph.edges):
        segs = search.graph.nodes[search.graph.edges]
        ax.add_collection(
            LineCollection(segs, colors="#9ecae1", linewidths=0.4, alpha=0.6, zorder=1)
        )
    b = search.boundary.points
    if len(b):
        ax.scatter(b[:, 0], b[:, 1], s=3, c="#e6550d", label="boundary points", zorder=2)
    m = search.markers.points
    if len(m):
        ax.scatter(m[:, 0], m[:, 1], s=5, c="#3182bd", label="markers", zorder=3)
    g = search.guide.points
    if len(g):
        ax.plot(g[:, 0], g[:, 1], "-o", c="#31a354", ms=4, lw=1.5, label="guide sequence", zorder=4)


def guide_figure(scenario, search):
    fig, ax = _figure(figsize=(7, 7))
    draw_map(ax, scenario.map.grid)
    draw_search(ax, search)
    ax.plot(*scenario.start, "g^", ms=9, label="start")
    ax.plot(*scenario.goal, "r*", ms=12, label="goal")
    ax.set_title(f"{scenario.name}: search space and guide sequence")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig


def plan_figure(result):
    """Paper figs. 5-7: the path on the map, speed per step, angle per step."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 7))
    gs = fig.add_gridspec(2, 2, width_ratios=(1.1, 1))
    ax = fig.add_subplot(gs[:, 0])
    draw_map(ax, result.scenario.map.grid)
    if result.search is not None:
        draw_search(ax, result.search, edges=False)
    t = result.table
    ax.plot(t.x, t.y, "-", c="#d62728", lw=1.5, label="Fuzzy-GK path")
    ax.plot(*result.scenario.start, "g^", ms=9)
    ax.plot(*result.scenario.goal, "r*", ms=12)
    circ = plt.Circle(
        result.scenario.goal,
        result.scenario.robot.goal_region_radius,
        fill=False,
        ls="--",
        color="r",
    )
    ax.add_patch(circ)
    status = "success" if result.success else f"FAILED: {result.reason}"
    ax.set_title(
        f"{result.scenario.name}: {status}, {result.steps} steps, length {result.path_length:.1f}",
        fontsize=9,
    )
    ax.legend(loc="upper right", fontsize=7)
    a1 = fig.add_subplot(gs[0, 1])
    a1.plot(t.step, t.speed, "-o", ms=2)
    a1.axhline(result.scenario.robot.max_speed, ls=":", c="gray")
    a1.set_ylabel("speed (cells/step)")
    a1.set_title("speed per step (paper fig. 6)", fontsize=9)
    a2 = fig.add_subplot(gs[1, 1], sharex=a1)
    a2.plot(t.step, t.angle, "-o", ms=2, c="#9467bd")
    a2.set_xlabel("step")
    a2.set_ylabel("angle (rad, atan2(dx, dy))")
    a2.set_title("heading angle per step (paper fig. 7)", fontsize=9)
    fig.tight_layout()
    return fig
