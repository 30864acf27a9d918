"""The figures of ``fuzzygk plan --plot`` (fuzzygk.viewer.plotting) and of the report: degrees,
unwrapped headings, start and goal in the legend, sizes that follow the map, the zoom."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from fuzzygk.angles import unwrap  # noqa: E402
from fuzzygk.planner import plan  # noqa: E402
from fuzzygk.viewer import plotting  # noqa: E402


@pytest.fixture(scope="module")
def tiny_result(tiny_yaml):
    return plan(tiny_yaml)


def test_plan_figure_degrees_legend_and_units(tiny_result):
    fig = plotting.plan_figure(tiny_result)
    ax_map, ax_speed, ax_heading, ax_turn = fig.axes
    labels = [t.get_text() for t in ax_map.get_legend().get_texts()]
    for want in ("start", "goal", "goal region", "Fuzzy-GK path", "markers"):
        assert want in labels, want
    heading = ax_heading.get_lines()[0].get_ydata()
    np.testing.assert_allclose(heading, np.degrees(unwrap(tiny_result.table.angle)))
    assert "deg" in ax_heading.get_ylabel() and "deg" in ax_turn.get_ylabel()
    assert "cells/step" in ax_speed.get_ylabel() and "cells" in ax_map.get_xlabel()
    assert "success" in ax_map.get_title()
    # the path is drawn above everything else on the map
    path = next(ln for ln in ax_map.get_lines() if ln.get_label() == "Fuzzy-GK path")
    others = [a.get_zorder() for a in (*ax_map.collections, *ax_map.get_lines()) if a is not path]
    assert path.get_zorder() > max(z for z in others if z < plotting.Z["ends"])


def _search(n: int) -> SimpleNamespace:
    pts = np.column_stack([np.linspace(0, n - 1, 50), np.linspace(0, n - 1, 50)])
    return SimpleNamespace(
        boundary=SimpleNamespace(points=pts),
        markers=SimpleNamespace(points=pts),
        graph=SimpleNamespace(edges=np.zeros((0, 2), int), nodes=pts),
        guide=SimpleNamespace(points=pts[:5], found=True),
    )


@pytest.mark.parametrize("n", [300, 1500])
def test_marker_sizes_follow_the_map(n):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 8))
    plotting.draw_map(ax, np.zeros((n, n), np.uint8))
    plotting.draw_search(ax, _search(n), extent=n)
    (boundary, markers) = ax.collections
    d = np.sqrt(boundary.get_sizes()[0])  # diameter, points
    cell = plotting.cell_points(ax, n)
    if n == 300:  # 1.5 cells across, and fully opaque
        assert d == pytest.approx(1.5 * cell) and boundary.get_alpha() == 1.0
    else:  # held at a legible minimum, faint so as not to hide the path
        assert d == pytest.approx(1.4) and d > 1.5 * cell and boundary.get_alpha() < 0.5
    plt.close(fig)


def test_zoom_to_the_path(tiny_result):
    fig = plotting.plan_figure(tiny_result, zoom=True)
    ax = fig.axes[0]
    t = tiny_result.table
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert y0 > y1  # y still points down the map
    assert x0 <= t.x.min() and x1 >= t.x.max() and y1 <= t.y.min() and y0 >= t.y.max()
    assert (x1 - x0) < 60  # narrower than the 60-cell map


def test_reactive_and_failed_labels():
    assert plotting.path_label(True, True) == "reactive fuzzy path"
    assert plotting.path_label(False, False) == "Fuzzy-GK path (failed)"
    text = plotting.outcome(False, "stalled: no progress along the guide sequence " * 2, 9, 1.0)
    assert text.startswith("FAILED after 9 steps") and max(map(len, text.splitlines())) <= 60
