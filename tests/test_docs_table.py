"""tools/docs_table.py, run as the benchmarks run it: ``python -m tools.docs_table``."""

import datetime as dt
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

PAGE = """# Figures

Text before.

<!-- begin plan -->
| old | table |
|---|---|
| 1 | 2 |
<!-- end plan -->

Text after.

<!-- begin other -->
kept as it is
<!-- end other -->
"""

TABLE = "| what | ms |\n|---|---|\n| env1 | 6.7 |\n"


def run(tmp_path, page, name="plan", body=TABLE, command="python -m benchmarks.bench_plan"):
    body_file = tmp_path / "body.md"
    body_file.write_text(body, encoding="utf-8")
    args = ["--page", str(page), "--name", name, "--body-file", str(body_file)]
    return subprocess.run(
        [sys.executable, "-m", "tools.docs_table", *args, "--command", command],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_the_block_is_replaced_and_the_rest_untouched(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE, encoding="utf-8")
    res = run(tmp_path, page)
    assert res.returncode == 0, res.stderr
    text = page.read_text(encoding="utf-8")
    head, rest = text.split("<!-- begin plan -->\n", 1)
    block, tail = rest.split("<!-- end plan -->", 1)
    assert head == PAGE.split("<!-- begin plan -->\n", 1)[0]
    assert tail == PAGE.split("<!-- end plan -->", 1)[1]
    assert "| old | table |" not in text
    assert block.startswith(TABLE)
    today = dt.datetime.now(dt.UTC).date().isoformat()
    written = block.strip().splitlines()[-1]
    assert written.startswith(f"Written by `python -m benchmarks.bench_plan` on {today}")
    assert "cores, " in written and "Python 3." in written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["body.md", "page.md"]  # none aside


def test_a_second_write_replaces_the_first(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE, encoding="utf-8")
    assert run(tmp_path, page).returncode == 0
    first = page.read_text(encoding="utf-8")
    assert run(tmp_path, page, body=TABLE.replace("6.7", "7.1")).returncode == 0
    second = page.read_text(encoding="utf-8")
    assert second == first.replace("6.7", "7.1")
    assert second.count("Written by") == 1


def test_a_missing_marker_names_the_page_and_the_block(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE.replace("<!-- end plan -->", ""), encoding="utf-8")
    res = run(tmp_path, page)
    assert res.returncode == 2
    assert str(page) in res.stderr and "'plan'" in res.stderr and "<!-- end plan -->" in res.stderr
    assert "Traceback" not in res.stderr
    assert page.read_text(encoding="utf-8") == PAGE.replace("<!-- end plan -->", "")


def test_an_unknown_block_and_a_missing_page_are_errors(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE, encoding="utf-8")
    res = run(tmp_path, page, name="nowhere")
    assert (
        res.returncode == 2 and "'nowhere'" in res.stderr and "<!-- begin nowhere -->" in res.stderr
    )
    assert page.read_text(encoding="utf-8") == PAGE
    res = run(tmp_path, tmp_path / "absent.md")
    assert res.returncode == 2 and "absent.md" in res.stderr and "does not exist" in res.stderr
