"""Shared fixtures: keep this file small."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

#: CI runs the property tests on a fixed sequence of examples (``derandomize``), so a
#: submission is judged on the same inputs every time; locally they explore new ones.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

#: The repo's sibling ``shared/`` folder (CI clones the repo beside it; never hard-code /work).
SHARED = Path(__file__).resolve().parents[2] / "shared"


@pytest.fixture(scope="session")
def shared_movingai() -> Path:
    """The real MovingAI benchmark maps and scenarios (``shared/data/movingai``)."""
    path = SHARED / "data" / "movingai"
    if not path.is_dir():
        pytest.fail(f"MovingAI data not found at {path}")
    return path
