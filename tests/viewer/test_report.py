"""fuzzygk.viewer.report: PNG figures and a self-contained HTML page from a real recording."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest
from PIL import Image

from fuzzygk.cli import main
from fuzzygk.viewer.figures import FIGURES
from fuzzygk.viewer.report import report


@pytest.fixture(scope="module")
def written(env1_mcap, tmp_path_factory):
    return report(env1_mcap, tmp_path_factory.mktemp("report"), dpi=60)


#: Figure sizes in inches (fuzzygk.viewer.figures) at 60 dpi, before the tight crop of the save.
SIZES_AT_60_DPI = {
    "path": (9.5 * 60, 8 * 60),
    "speed": (9 * 60, 3.4 * 60),
    "angle": (9 * 60, 3.4 * 60),
    "rules": (10 * 60, 60 * (0.18 * 31 + 1.2)),
    "memberships": (11 * 60, 60 * (2.3 * 4 + 0.6)),
}


def test_report_writes_every_figure_as_a_png(written, loaded):
    """Each PNG is its figure saved at the report's dpi (60), cropped tight: the size of
    the same figure saved so here, and within a tenth of its size in inches at 60 dpi."""
    assert set(written) == {*FIGURES, "html"} and set(SIZES_AT_60_DPI) == set(FIGURES)
    for name in FIGURES:
        fig = FIGURES[name][0](loaded)
        assert tuple(fig.get_size_inches() * 60) == pytest.approx(SIZES_AT_60_DPI[name]), name
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=60, bbox_inches="tight")
        with Image.open(buf) as want, Image.open(written[name]) as im:
            assert im.format == "PNG"
            assert im.size == want.size, name
            w, h = SIZES_AT_60_DPI[name]
            assert abs(im.width - w) < 0.1 * w and abs(im.height - h) < 0.1 * h, name


@pytest.fixture(scope="module")
def loaded(env1_mcap):
    from fuzzygk.viewer._recording import open_recording

    return open_recording(env1_mcap)


def _line(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return line


def test_the_path_figure_draws_the_map_the_path_and_the_goal_region(loaded):
    from fuzzygk.viewer._recording import grid_of

    fig = FIGURES["path"][0](loaded)
    ax = fig.axes[0]
    np.testing.assert_array_equal(ax.images[0].get_array(), grid_of(loaded))  # env1's obstacles
    st = loaded.steps
    path = _line(ax, "Fuzzy-GK path")
    np.testing.assert_array_equal(path.get_xdata(), st["x"].to_numpy())
    np.testing.assert_array_equal(path.get_ydata(), st["y"].to_numpy())
    assert st.height == 70
    goal = _line(ax, "goal")
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == (490.0, 490.0)
    (region,) = [p for p in ax.patches if hasattr(p, "get_radius")]
    assert region.get_radius() == 20.0  # env1.yaml's goal_radius
    # a footprint every 5 steps: steps 1, 6, ..., 66
    assert len(ax.collections[-1].get_segments()) == 14


def test_the_step_figures_draw_the_recorded_columns(loaded):
    st = loaded.steps
    ax = FIGURES["speed"][0](loaded).axes[0]
    np.testing.assert_array_equal(_line(ax, "speed").get_ydata(), st["speed"].to_numpy())
    asked = _line(ax, "speed asked for").get_ydata()
    np.testing.assert_array_equal(asked, st["speed_target"].to_numpy())
    assert _line(ax, "max speed 10 cells/step").get_ydata()[0] == 10.0
    angle_ax, turn_ax = FIGURES["angle"][0](loaded).axes
    np.testing.assert_allclose(
        angle_ax.get_lines()[0].get_ydata(), np.degrees(np.unwrap(st["angle"].to_numpy()))
    )
    bars = [b.get_height() for b in turn_ax.patches]
    np.testing.assert_allclose(bars, np.degrees(st["turn"].to_numpy()))
    heat = FIGURES["rules"][0](loaded).axes[0].images[0].get_array()
    _, _, rules = loaded.step_columns()
    assert heat.shape == (31, 70)
    np.testing.assert_array_equal(heat, st.select(rules).to_numpy().T)
    panels = [a for a in FIGURES["memberships"][0](loaded).axes if a.get_visible()]
    names = ["F", "LFN", "RFN", "LFE", "RFE", "HE", "DG", "PT"]
    assert [a.get_ylabel() for a in panels] == [f"{n}: membership" for n in names]
    near = _line(panels[0], "near").get_ydata()
    np.testing.assert_array_equal(near, st["mu_F_near"].to_numpy())


def test_html_is_self_contained(written):
    page = written["html"].read_text(encoding="utf-8")
    srcs = re.findall(r'\bsrc="([^"]*)"', page)
    assert len(srcs) == len(FIGURES)
    assert all(s.startswith("data:image/png;base64,") for s in srcs)
    for s in srcs:  # each embedded image decodes as a PNG
        png = base64.b64decode(s.split(",", 1)[1])
        with Image.open(io.BytesIO(png)) as im:
            assert im.format == "PNG"
    # nothing else is fetched: no links, stylesheets, scripts or url() references
    for pattern in (r"\bhref=", r"<link\b", r"<script\b", r"url\(", r"@import"):
        assert not re.search(pattern, page), pattern
    assert "env1" in page and "SUCCESS" in page and "max_speed" in page
    assert "Rules that fired" in page and "Kinematic margins" in page


def test_report_of_a_truncated_recording(env1_mcap, tmp_path, capsys):
    data = env1_mcap.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 3])
    assert main(["report", str(cut), "--out", str(tmp_path / "cli"), "--dpi", "40"]) == 0
    cap = capsys.readouterr()
    assert "warning" in cap.err and "damaged MCAP file" in cap.err and "cut short" in cap.err
    page = (tmp_path / "cli" / "report.html").read_text(encoding="utf-8")
    assert "Damage" in page and "no summary" in page
    assert (tmp_path / "cli" / "path.png").is_file()


def test_numbers_are_for_people(written):
    page = written["html"].read_text(encoding="utf-8")
    summary = page.split("<h2>Summary</h2>")[1].split("<h2>")[0]
    assert re.search(r"path length</th><td>[0-9.]+ cells", summary)
    assert re.search(r"max \|turn\|</th><td>[0-9.]+ deg", summary)  # degrees, not radians
    assert "cells/step" in summary and "complete: 70 steps" in summary
    assert "None" not in page and "{" not in summary  # no raw values, no JSON dicts
    assert not re.search(r"\de-1\d", page)  # no -1.11e-16: tiny values are 0
    assert "never fired" in page  # the rules that never fired are counted


@pytest.mark.parametrize(
    ("value", "unit", "text"),
    [
        (None, "", "—"),
        (float("nan"), "cells", "—"),
        (-1.11e-16, "deg", "0 deg"),
        (1198.6912, "cells", "1198.7 cells"),
        (3.68412, "cells", "3.684 cells"),
        (True, "", "yes"),
    ],
)
def test_number_format(value, unit, text):
    from fuzzygk.viewer.report import number

    assert number(value, unit) == text


def test_failed_and_reactive_runs_say_so(tiny_yaml, tmp_path):
    from fuzzygk.planner import PlannerParams, plan
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    runs = {}
    for name, params in {
        "failed": PlannerParams(max_steps=5),
        "reactive": PlannerParams(use_guide=False),
    }.items():
        path = tmp_path / f"{name}.mcap"
        with McapRecorder(path, timings=False) as rec:
            plan(tiny_yaml, params=params, recorder=rec)
        runs[name] = path
    page = report(runs["failed"], tmp_path / "f", dpi=40)["html"].read_text(encoding="utf-8")
    assert "FAILURE" in page and "budget of 5 steps" in page
    page = report(runs["reactive"], tmp_path / "r", dpi=40)["html"].read_text(encoding="utf-8")
    assert "reactive fuzzy planner" in page
    from fuzzygk.viewer._recording import open_recording
    from fuzzygk.viewer.figures import path_figure, status_line

    rec = open_recording(runs["failed"])
    assert status_line(rec).startswith("FAILED after 5 steps")
    labels = [t.get_text() for t in path_figure(rec).axes[0].get_legend().get_texts()]
    assert "Fuzzy-GK path (failed)" in labels and "start" in labels and "goal" in labels


def test_several_recordings_give_a_comparison_page(env1_mcap, tmp_path, capsys):
    other = tmp_path / "again.mcap"
    other.write_bytes(env1_mcap.read_bytes())
    out = tmp_path / "cmp"
    argv = ["report", str(env1_mcap), str(other), "--out", str(out), "--dpi", "40"]
    assert main([*argv, "--format", "svg"]) == 0
    page = (out / "report.html").read_text(encoding="utf-8")
    assert page.count("<tr>") == 3  # a header and one row per run
    assert 'href="env1/report.html"' in page and 'href="again/report.html"' in page
    assert page.count("<img") == 1  # both runs share env1's map: one figure of both paths
    assert "675.6 cells" in page  # env1's path length, formatted with its unit
    for run in ("env1", "again"):
        assert (out / run / "report.html").is_file() and (out / run / "path.svg").is_file()
    capsys.readouterr()


def test_help_says_the_formats_and_dpi(capsys):
    with pytest.raises(SystemExit):
        main(["report", "--help"])
    text = capsys.readouterr().out
    assert "png, pdf or svg" in text and "default 150" in text
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = capsys.readouterr().out
    assert ".png (150 dpi), .pdf or .svg" in " ".join(text.split())
