"""The planner core stays light: ``import fuzzygk.planner`` and ``fuzzygk plan`` load none of
the heavy or optional packages, nor the comparison, the recorders or the viewer.

Each check runs in a fresh interpreter (this test process has imported everything)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from tests.conftest import MAPS, REPO

#: Modules the core must not import (prefix match on module names).
HEAVY = (
    "scipy.sparse",
    "scipy.spatial",
    "scipy.ndimage",
    "polars",
    "matplotlib",
    "rerun",
    "mcap",
    "pyarrow",
    "tqdm",
    "ompl",
    "fuzzygk.comparison",
    "fuzzygk.recorders",
    "fuzzygk.viewer",
)

_REPORT = """
import json, sys
heavy = {heavy!r}
print(json.dumps(sorted(m for m in sys.modules
                        if any(m == h or m.startswith(h + ".") for h in heavy))))
"""


def _loaded(code: str) -> list[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run(
        [sys.executable, "-c", code + _REPORT.format(heavy=HEAVY)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env=env,
        timeout=600,
        check=True,
    ).stdout
    return json.loads(out.splitlines()[-1])


def test_importing_the_planner_loads_no_heavy_module():
    assert _loaded("import fuzzygk.planner") == []


def test_the_plan_command_loads_no_heavy_module():
    code = (
        "import fuzzygk.cli\n"
        f"assert fuzzygk.cli.main(['plan', {str(MAPS / 'env1.yaml')!r}, '--rows', '0']) == 0\n"
    )
    assert _loaded(code) == []


def test_the_report_sees_a_heavy_import():
    # the check itself can fail: importing the comparison is caught
    assert "fuzzygk.comparison.registry" in _loaded("import fuzzygk.comparison.registry")


def test_the_core_never_imports_the_comparison():
    """No module of fuzzygk/ imports the comparison package (the CLI names it only as a
    string in its subcommand table, imported when ``bench`` runs)."""
    core = Path(REPO) / "fuzzygk"
    for path in core.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        for line in text.splitlines():
            words = line.split()
            if words[:1] in (["import"], ["from"]) and len(words) > 1:
                assert not words[1].startswith("fuzzygk.comparison"), (path, line)
