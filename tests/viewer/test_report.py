"""viewer.report: PNG figures and a self-contained HTML page from a real recording."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest
from PIL import Image

from fuzzygk.cli import main
from viewer.figures import FIGURES
from viewer.report import report


@pytest.fixture(scope="module")
def written(env1_mcap, tmp_path_factory):
    return report(env1_mcap, tmp_path_factory.mktemp("report"), dpi=60)


def test_report_writes_every_figure_as_a_png(written):
    assert set(written) == {*FIGURES, "html"}
    for name in FIGURES:
        with Image.open(written[name]) as im:
            assert im.format == "PNG"
            assert im.width > 200 and im.height > 100
            # not a blank canvas: a figure with data has many colours
            assert len(im.convert("RGB").getcolors(maxcolors=1 << 20) or []) > 20


def test_path_figure_shows_the_map(written):
    with Image.open(written["path"]) as im:
        rgb = np.asarray(im.convert("RGB"))
    dark = (rgb.max(axis=2) < 120).mean()
    assert dark > 0.02  # env1's obstacles are drawn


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
    from viewer.report import number

    assert number(value, unit) == text


def test_failed_and_reactive_runs_say_so(tiny_yaml, tmp_path):
    from fuzzygk.planner import PlannerParams, plan
    from recorders.mcap_recorder import McapRecorder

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
    from viewer._recording import open_recording
    from viewer.figures import path_figure, status_line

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
    assert "677.5 cells" in page  # env1's path length, formatted with its unit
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
