"""The planner core stays light: ``import fuzzygk.planner`` and ``fuzzygk plan`` load none of
the heavy or optional packages, nor the comparison, the recorders or the viewer, and
``import fuzzygk`` alone loads no compiled-kernel machinery at all.

Each check runs in a fresh interpreter (this test process has imported everything). Which
module may import which is proven on the source by :mod:`tests.test_layers`."""

from __future__ import annotations

import json
import os
import subprocess
import sys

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
    "skfuzzy",
    "networkx",
    "fuzzygk.comparison",
    "fuzzygk.recorders",
    "fuzzygk.viewer",
)
#: What ``import fuzzygk`` alone must not load either: the numba kernels and their stack,
#: and the command line.
KERNELS = ("numba", "llvmlite", "scipy", "fuzzygk._numba", "fuzzygk.cli")

_REPORT = """
import json, sys
heavy = {heavy!r}
print(json.dumps(sorted(m for m in sys.modules
                        if any(m == h or m.startswith(h + ".") for h in heavy))))
"""


def _loaded(code: str, heavy: tuple[str, ...] = HEAVY) -> list[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run(
        [sys.executable, "-c", code + _REPORT.format(heavy=heavy)],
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


#: The viewer's modules the command line loads for every command: the suffix formats of
#: its output options (no import of their own beyond the core's errors).
COMMAND_LINE = ["fuzzygk.viewer", "fuzzygk.viewer.formats"]


def test_the_plan_command_loads_no_heavy_module():
    code = (
        "import fuzzygk.cli\n"
        f"assert fuzzygk.cli.main(['plan', {str(MAPS / 'env1.yaml')!r}, '--rows', '0']) == 0\n"
    )
    assert _loaded(code) == COMMAND_LINE


def test_the_report_sees_a_heavy_import():
    # the check itself can fail: importing the comparison is caught
    assert "fuzzygk.comparison.registry" in _loaded("import fuzzygk.comparison.registry")


def test_importing_the_package_loads_no_kernel():
    assert _loaded("import fuzzygk", HEAVY + KERNELS) == []


def test_the_report_sees_a_kernel_import():
    assert "numba" in _loaded("import fuzzygk.planner", KERNELS)
