"""Figures with matplotlib (returned, never saved here: the CLI writes files).

Maps are drawn as the paper's figures are: x = column to the right, y = row downward, in
cells. Sizes follow the map: boundary points and markers are about 1.5 cells across (never
under 2.2 or over 4 points), lines thin on large maps, and the path is drawn last, above
everything, so that it stays visible on a 1,000-cell map. Angles are shown in degrees
(the data are radians); the heading is unwrapped so that a turn through +-180 degrees does
not jump.
"""

from __future__ import annotations

import math

import numpy as np

#: Colours shared by the figures (those of the Rerun recording).
COLORS = {
    "boundary": "#ff7f0e",
    "markers": "#2ca02c",
    "edges": "#9ecae1",
    "guide": "#e6ab02",
    "path": "#d62728",
    "start": "#009688",
    "goal": "#9467bd",
    "robot": "#1f77b4",
}
#: Draw order: the path above everything but start and goal.
Z = {"edges": 1, "boundary": 2, "markers": 3, "guide": 4, "robot": 5, "path": 8, "ends": 9}


def _figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


#: The most map cells drawn along a side: a larger grid is drawn from blocks of cells
#: (obstacle when any of the block is), so the figure costs a few bytes a cell of the
#: block-reduced image, not of the map (a figure at 150 dpi has ~1000 pixels a side).
MAX_DRAWN_SIDE = 4096


def drawn_grid(grid: np.ndarray, max_side: int = MAX_DRAWN_SIDE) -> tuple[np.ndarray, int]:
    """(image, k): the (ceil(H / k), ceil(W / k)) uint8 image of the (H, W) ``grid`` to
    draw, each pixel a ``k x k`` block of cells, 1 when any of them is an obstacle; k is
    the smallest block that fits ``max_side`` (1: ``grid`` itself)."""
    h, w = grid.shape
    k = -(-max(h, w) // max_side)
    if k <= 1:
        return grid, 1
    ph, pw = -(-h // k) * k, -(-w // k) * k
    padded = np.zeros((ph, pw), dtype=np.uint8)
    padded[:h, :w] = grid
    return padded.reshape(ph // k, k, pw // k, k).max(axis=(1, 3)), k


def draw_map(ax, grid: np.ndarray) -> None:
    """The grid in image coordinates: x = column to the right, y = row downward."""
    h, w = grid.shape
    image, k = drawn_grid(grid)
    ax.imshow(
        image,
        cmap="gray_r",
        vmin=0,
        vmax=1.6,
        origin="upper",
        interpolation="nearest",
        extent=(-0.5, image.shape[1] * k - 0.5, image.shape[0] * k - 0.5, -0.5),
    )
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cells, column)")
    ax.set_ylabel("y (cells, row)")


def cell_points(ax, extent: float) -> float:
    """Points per cell of a map ``extent`` cells across drawn in ``ax`` (its width)."""
    fig = ax.figure
    width_in = ax.get_position().width * fig.get_figwidth()
    return 72.0 * width_in / max(float(extent), 1.0)


def marker_area(ax, extent: float, cells: float = 1.5, lo: float = 1.4, hi: float = 4.0):
    """A scatter size (points squared): ``cells`` cells across, clipped to [lo, hi] points."""
    d = min(max(cells * cell_points(ax, extent), lo), hi)
    return d * d


def marker_alpha(ax, extent: float, cells: float = 1.5, lo: float = 1.4) -> float:
    """Opacity of markers held at their smallest size on a large map: fainter the more
    cells they cover, so that they do not hide the path."""
    d = cells * cell_points(ax, extent)
    return float(min(1.0, max(0.35, d / lo)))


def line_width(ax, extent: float, cells: float = 0.6, lo: float = 0.8, hi: float = 1.8):
    """A line width in points: ``cells`` cells wide, clipped to [lo, hi]."""
    return min(max(cells * cell_points(ax, extent), lo), hi)


def draw_search(ax, search, *, edges: bool = True, extent: float | None = None) -> None:
    """Boundary points, markers, graph edges and the guide sequence, sized for a map
    ``extent`` cells across (default: the current x range)."""
    from matplotlib.collections import LineCollection

    if extent is None:
        extent = abs(np.subtract(*ax.get_xlim()))
    if edges and len(search.graph.edges):
        segs = search.graph.nodes[search.graph.edges]
        ax.add_collection(
            LineCollection(segs, colors=COLORS["edges"], linewidths=0.4, alpha=0.6, zorder=1)
        )
    s, alpha = marker_area(ax, extent), marker_alpha(ax, extent)
    layers = (
        (search.boundary.points, s, "boundary", "boundary points"),
        (search.markers.points, s * 1.5, "markers", "markers"),
    )
    for points, size, kind, label in layers:
        if len(points):
            ax.scatter(
                points[:, 0],
                points[:, 1],
                s=size,
                alpha=alpha,
                c=COLORS[kind],
                lw=0,
                label=label,
                zorder=Z[kind],
            )
    g = search.guide.points
    if len(g):
        ms = math.sqrt(marker_area(ax, extent, 2.5, 2.0, 5.0))
        lw = line_width(ax, extent, 0.5, 0.8, 1.5)
        ax.plot(
            g[:, 0],
            g[:, 1],
            "-o",
            c=COLORS["guide"],
            ms=ms,
            lw=lw,
            label="guide sequence",
            zorder=Z["guide"],
        )


def draw_path(ax, xy: np.ndarray, label: str, extent: float, color: str | None = None) -> None:
    """The path, above everything else (drawn last), with a white halo so that it stands
    out from markers and walls on a large map."""
    import matplotlib.patheffects as pe

    if len(xy):
        lw = line_width(ax, extent, lo=1.0)
        halo = [pe.withStroke(linewidth=lw + 1.6, foreground="white", alpha=0.9)]
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            "-",
            c=color or COLORS["path"],
            lw=lw,
            label=label,
            zorder=Z["path"],
            path_effects=halo,
        )


def step_style(n: int) -> str:
    """Line style of a per-step series: dots only while they can be told apart."""
    return "-o" if n <= 200 else "-"


def draw_ends(ax, start, goal, radius: float | None) -> None:
    """Start (triangle), goal (star) and the goal region (dashed circle), in the legend."""
    import matplotlib.pyplot as plt

    ax.plot(
        *start[:2], "^", c=COLORS["start"], ms=9, mec="k", mew=0.5, label="start", zorder=Z["ends"]
    )
    ax.plot(
        *goal[:2], "*", c=COLORS["goal"], ms=13, mec="k", mew=0.5, label="goal", zorder=Z["ends"]
    )
    if radius is not None and radius > 0:
        ax.add_patch(
            plt.Circle(
                goal[:2],
                radius,
                fill=False,
                ls="--",
                color=COLORS["goal"],
                label="goal region",
                zorder=Z["ends"],
            )
        )


def zoom_to(ax, points: np.ndarray, margin: float = 0.08, pad: float = 5.0) -> None:
    """Limit ``ax`` to the bounding box of ``points`` (N, 2), plus ``margin`` of its size
    and at least ``pad`` cells (y stays downward)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    p = p[np.isfinite(p).all(axis=1)]
    if not len(p):
        return
    lo, hi = p.min(axis=0), p.max(axis=0)
    m = np.maximum((hi - lo) * margin, pad)
    ax.set_xlim(lo[0] - m[0], hi[0] + m[0])
    ax.set_ylim(hi[1] + m[1], lo[1] - m[1])


def path_label(reactive: bool, success: bool) -> str:
    """The legend entry of a path: the planner, and whether it reached the goal."""
    name = "reactive fuzzy path" if reactive else "Fuzzy-GK path"
    return name if success else f"{name} (failed)"


def outcome(success: bool, reason: str, steps: int, length: float, width: int = 60) -> str:
    """A title line: ``success, 124 steps, path 1198.7 cells`` or ``FAILED: reason``,
    wrapped at ``width`` characters."""
    import textwrap

    if success:
        return f"success: {steps} steps, path {length:.1f} cells"
    return textwrap.fill(f"FAILED after {steps} steps: {reason}", width)


def legend(ax) -> None:
    """A small legend that does not hide the map: outside, to the right; the tiny map
    markers get legible dots there."""
    from matplotlib.collections import PathCollection

    leg = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    for h in leg.legend_handles:
        if isinstance(h, PathCollection):
            h.set_sizes([16.0])


def guide_figure(scenario, search, *, zoom: bool = False):
    fig, ax = _figure(figsize=(8.5, 7))
    draw_map(ax, scenario.map.grid)
    extent = float(max(scenario.map.grid.shape))
    draw_search(ax, search, extent=extent)
    draw_ends(ax, scenario.start, scenario.goal, scenario.robot.goal_region_radius)
    if zoom and search.guide.found:
        zoom_to(ax, search.guide.points)
    ax.set_title(f"{scenario.name}: search space and guide sequence", fontsize=9)
    legend(ax)
    fig.tight_layout()
    return fig


def plan_figure(result, *, zoom: bool = False):
    """Paper figs. 5-7: the path on the map, speed per step, heading per step (degrees,
    unwrapped) with the turns."""
    import matplotlib.pyplot as plt

    from fuzzygk.angles import unwrap

    scn, t = result.scenario, result.table
    reactive = result.params is not None and not result.params.use_guide
    fig = plt.figure(figsize=(14, 7))
    gs = fig.add_gridspec(2, 2, width_ratios=(1.15, 1))
    ax = fig.add_subplot(gs[:, 0])
    draw_map(ax, scn.map.grid)
    extent = float(max(scn.map.grid.shape))
    if result.search is not None:
        draw_search(ax, result.search, edges=False, extent=extent)
    draw_ends(ax, scn.start, scn.goal, scn.robot.goal_region_radius)
    xy = np.column_stack([t.x, t.y])
    draw_path(ax, xy, path_label(reactive, result.success), extent)
    if zoom:
        zoom_to(ax, np.vstack([xy, [scn.start, scn.goal]]))
    status = outcome(result.success, result.reason, result.steps, result.path_length)
    ax.set_title(f"{scn.name}\n{status}", fontsize=9, color="k" if result.success else "#c62828")
    legend(ax)
    a1 = fig.add_subplot(gs[0, 1])
    a1.plot(t.step, t.speed, step_style(len(t)), ms=2, c=COLORS["robot"], label="speed")
    a1.axhline(scn.robot.max_speed, ls=":", c="gray", label="max speed")
    a1.set_ylabel("speed (cells/step)")
    a1.set_title("speed per step (paper fig. 6)", fontsize=9)
    a1.legend(fontsize=7, loc="lower right")
    a2 = fig.add_subplot(gs[1, 1], sharex=a1)
    heading = np.degrees(unwrap(t.angle))
    a2.plot(t.step, heading, step_style(len(t)), ms=2, c="#9467bd", label="heading")
    a2.set_xlabel("step")
    a2.set_ylabel("heading (deg, atan2(dx, dy), unwrapped)")
    a3 = a2.twinx()
    a3.bar(t.step, np.degrees(t.turn), color="#ff7f0e", alpha=0.35, label="turn")
    a3.set_ylabel("turn (deg)", color="#ff7f0e")
    a2.set_title("heading and turn per step (paper fig. 7)", fontsize=9)
    fig.tight_layout()
    return fig
