"""Ctrl-C during the guide search (and its re-plan) takes effect between slices, at once."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fuzzygk import _lazy_kernels as lz
from fuzzygk import guide as gd
from fuzzygk.clearance import clearance_map
from fuzzygk.maps import GridMap
from fuzzygk.planner import plan
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.search_space import markers
from fuzzygk.stages import replan_guide
from tests.conftest import MAPS, MOVINGAI

ROBOT = Robot(length=4, width=4, max_speed=4, max_acceleration=2)

#: A long guide search: Berlin_1_256 upscaled 8 times (2048 x 2048), a wall across most of
#: it, the 10 x 10 robot from one corner to the other (seconds of search).
LONG_SEARCH = textwrap.dedent(
    f"""
    import os, signal, sys, threading, time
    from fuzzygk import stages
    from fuzzygk.maps import GridMap, load_map
    from fuzzygk.planner import plan
    from fuzzygk.robot import Robot
    from fuzzygk.scenario import make_scenario

    plan({str(MAPS / "env1.yaml")!r})  # the kernels loaded (or compiled) first
    grid = load_map({str(MOVINGAI / "Berlin_1_256.map")!r}, upscale=8).grid.copy()
    grid[:1850, 1020:1030] = 1
    scn = make_scenario(GridMap(grid), (67.5, 1699.5), (2003.5, 139.5), Robot(), start_heading=0)
    search, sent = stages._lazy_guide, []

    def interrupted_search(*args, **kwargs):
        def ctrl_c():
            time.sleep(0.1)
            sent.append(time.perf_counter())
            os.kill(os.getpid(), signal.SIGINT)

        threading.Thread(target=ctrl_c, daemon=True).start()
        return search(*args, **kwargs)

    stages._lazy_guide = interrupted_search
    try:
        plan(scn)
        print("not interrupted")
    except BaseException as exc:
        print(type(exc).__name__, time.perf_counter() - sent[0])
    """
)


@pytest.mark.slow
def test_ctrl_c_in_a_long_guide_search_takes_effect_at_once():
    out = subprocess.run(
        [sys.executable, "-c", LONG_SEARCH], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    kind, seconds = out.stdout.split()
    assert kind == "KeyboardInterrupt", out.stdout
    assert float(seconds) < 1.0, out.stdout


def _maze():
    rng = np.random.default_rng(3)
    grid = np.zeros((160, 160), dtype=np.uint8)
    for x, y in rng.integers(0, 150, (60, 2)):
        grid[y : y + 6, x : x + 6] = 1
    grid[:12, :12] = 0
    grid[-14:, -14:] = 0
    return grid


def _counting(monkeypatch, then=None):
    calls = []
    step = lz.lazy_guide_step

    def counted(*args):
        calls.append(1)
        if then is not None and len(calls) == 3:
            then()
        return step(*args)

    monkeypatch.setattr(gd, "SLICE_WORK", 16)
    monkeypatch.setattr(gd, "FIRST_WORK", 16)
    monkeypatch.setattr(lz, "lazy_guide_step", counted)
    return calls


def test_the_re_plan_runs_in_slices(monkeypatch):
    grid = _maze()
    c = clearance_map(grid)
    points = markers(grid, ROBOT, clearance=c).points
    calls = _counting(monkeypatch)
    guide = replan_guide(grid, c, ROBOT, points, (5.0, 5.0), (152.0, 152.0), None)
    assert guide.found and len(calls) > 10


def test_ctrl_c_between_slices_stops_the_plan(monkeypatch):
    def ctrl_c():
        raise KeyboardInterrupt

    calls = _counting(monkeypatch, ctrl_c)
    scn = make_scenario(GridMap(_maze()), (5.0, 5.0), (152.0, 152.0), ROBOT, start_heading=0)
    with pytest.raises(KeyboardInterrupt):
        plan(scn)
    assert len(calls) == 3


def test_ctrl_c_as_numba_hands_back_a_slice_is_a_keyboard_interrupt(monkeypatch):
    """numba boxes each array of a slice's result by calling Python, which raises the
    pending KeyboardInterrupt: a SystemError per array, chained to it."""

    def boxing():
        error = KeyboardInterrupt()
        for _ in range(25):
            try:
                raise SystemError("returned a result with an exception set") from error
            except SystemError as exc:
                error = exc
        raise error

    _counting(monkeypatch, boxing)
    scn = make_scenario(GridMap(_maze()), (5.0, 5.0), (152.0, 152.0), ROBOT, start_heading=0)
    with pytest.raises(KeyboardInterrupt) as caught:
        plan(scn)
    assert caught.type is KeyboardInterrupt


def test_ctrl_c_during_a_kernel_load_waits_for_the_load(monkeypatch):
    """A SIGINT as numba loads a cached kernel is acted on when the load is done: raised in
    llvmlite's object-cache callback, the KeyboardInterrupt was swallowed there and LLVM
    went on with no buffer (the process died by SIGSEGV)."""
    import contextlib
    import os
    import signal
    import time

    from fuzzygk import _numba

    done = []

    class Cache:
        def _guard_against_spurious_io_errors(self):
            return contextlib.nullcontext()

        def _load_overload(self, sig, target_context):
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while LLVM reads the cached code
            time.sleep(0.05)  # Python would run the handler here
            done.append("loaded")
            return "the compiled kernel"

    monkeypatch.setattr(_numba.rtsys, "initialize", lambda ctx: None)
    with pytest.raises(KeyboardInterrupt):
        _numba._Cache.load_overload(Cache(), None, None)
    assert done == ["loaded"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
