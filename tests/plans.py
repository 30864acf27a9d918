"""Small real plans for the recorder and viewer tests: the planner's own records.

:func:`write_tiny_scenario` writes a hand-made 60 x 60 map (a wall border and one 10 x 20
obstacle between start and goal) as a map_server PNG and a scenario YAML file, so that a
plan of it carries a scenario file and its text like a shipped one; the planner plans it
in a few milliseconds. :func:`records_of` plans a scenario through a
:class:`fuzzygk.recorder.MemoryRecorder` (``tests/conftest.py`` shares the plans across the
session).
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np

from fuzzygk.planner import plan
from fuzzygk.recorder import MemoryRecorder
from fuzzygk.records import PlanSummary, StageTiming

TINY_YAML = """\
name: tiny
description: a 60 x 60 test map with one 10 x 20 obstacle between start and goal
image: tiny.png
resolution: 1.0
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
start: [8, 8]
goal: [52, 52]
start_heading_deg: 45
start_speed: 1
robot: {length: 4, width: 3, max_speed: 3, max_acceleration: 1, max_rotation_deg: 60}
"""


def tiny_grid() -> np.ndarray:
    """(60, 60) uint8: 1 on the border and on rows 20-39 of columns 25-34."""
    g = np.zeros((60, 60), dtype=np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[20:40, 25:35] = 1
    return g


def write_tiny_scenario(directory: Path) -> Path:
    """``directory/tiny.yaml`` and its map ``tiny.png`` (black = obstacle)."""
    from PIL import Image

    Image.fromarray(np.where(tiny_grid() == 1, 0, 255).astype(np.uint8)).save(
        directory / "tiny.png"
    )
    path = directory / "tiny.yaml"
    path.write_text(TINY_YAML, encoding="utf-8")
    return path


def records_of(scenario, **kw) -> list:
    """Every record of ``plan(scenario, **kw)``, in the order the planner emitted them."""
    mem = MemoryRecorder()
    plan(scenario, recorder=mem, **kw)
    return mem.records


def write_mcap(path: Path, records, **kw) -> Path:
    """Write ``records`` to an MCAP file at ``path`` with no timings (``kw`` go to
    :class:`fuzzygk.recorders.mcap_recorder.McapRecorder`); returns ``path``."""
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    with McapRecorder(path, timings=False, **kw) as rec:
        for r in records:
            rec.record(r)
    return path


def retimed(records: list, scale: float) -> list:
    """The same plan timed differently: every wall-clock figure times ``scale``."""
    out = []
    for r in records:
        if isinstance(r, StageTiming):
            r = dataclasses.replace(r, seconds=r.seconds * scale)
        elif isinstance(r, PlanSummary):
            seconds = {k: v * scale for k, v in r.stage_seconds.items()}
            r = dataclasses.replace(r, stage_seconds=seconds)
        out.append(r)
    return out


def of_kind(records: list, kind: str) -> list:
    return [r for r in records if r.kind == kind]


def unchanged_by(records: list, write) -> None:
    """Assert that ``write(records)`` leaves every record as it was (arrays included)."""
    from tests.same import assert_same_records

    snapshot = copy.deepcopy(records)
    write(records)
    assert_same_records(records, snapshot)


def stretched(records: list, n_steps: int):
    """The plan's records with its steps repeated and renumbered ``1 .. n_steps`` (a long
    recording of real records, for benchmarks); its events are left out."""
    steps = of_kind(records, "step")
    yield from (r for r in records if r.kind not in ("step", "event", "summary"))
    for k in range(n_steps):
        yield dataclasses.replace(steps[k % len(steps)], step=k + 1)
    yield from of_kind(records, "summary")
