"""Shared fixtures: keep this file small."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest
from hypothesis import settings

#: CI runs the property tests on a fixed sequence of examples (``derandomize``), so a
#: submission is judged on the same inputs every time; locally they explore new ones.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

#: Ctrl-C as at a terminal: a suite started in the background (``cmd &``, a CI runner) inherits
#: SIGINT ignored, and then neither this process nor the commands it starts would see the
#: Ctrl-C the interrupt tests send. Python's own handler here; a child gets the default.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: The repository root; the data the tests read is carried in it (``data/``, ``maps/``).
REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"
DATA = REPO / "data"
MOVINGAI = DATA / "movingai"
FOXGLOVE_SCHEMAS = DATA / "foxglove-jsonschema"


@pytest.fixture(autouse=True)
def _no_open_figures():
    """Figures a test made itself are closed after it (pyplot keeps every figure open, and
    past 20 warns, which the strict suite turns into an error in a later test)."""
    yield
    import sys

    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


@pytest.fixture(scope="session")
def movingai() -> Path:
    """The real MovingAI benchmark maps and scenarios (``data/movingai``, ODC-By)."""
    return MOVINGAI


@pytest.fixture(scope="session")
def tiny_yaml(tmp_path_factory) -> Path:
    """The hand-made 60 x 60 scenario of :mod:`tests.plans` (a YAML file and its PNG)."""
    from tests.plans import write_tiny_scenario

    return write_tiny_scenario(tmp_path_factory.mktemp("tiny"))


@pytest.fixture(scope="session")
def tiny_plan(tiny_yaml) -> list:
    """The records of a real plan of the tiny scenario (records are immutable: share them)."""
    from tests.plans import records_of

    return records_of(tiny_yaml)


@pytest.fixture(scope="session")
def env2_plan() -> list:
    """The records of the real plan of maps/env2.yaml (124 steps)."""
    from tests.plans import records_of

    return records_of(MAPS / "env2.yaml")


@pytest.fixture(scope="session")
def env1_mcap(tmp_path_factory) -> Path:
    """maps/env1.yaml planned and recorded to MCAP (no timings, 4 KiB chunks)."""
    from fuzzygk.planner import plan
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    path = tmp_path_factory.mktemp("env1") / "env1.mcap"
    with McapRecorder(path, timings=False, chunk_size=4096) as rec:
        assert plan(MAPS / "env1.yaml", recorder=rec).success
    return path
