"""The optional peers (fuzzygk.comparison.peers): scipy's csgraph Dijkstra and OMPL."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzygk.comparison import peers
from fuzzygk.comparison.baselines import astar
from fuzzygk.comparison.baselines._collision import segment_free_reference
from fuzzygk.errors import InputError

#: The only skip in the suite: OMPL is an optional extra.
OMPL_EXTRA = 'OMPL is the optional extra "peers": python -m pip install -e ".[peers]"'


def test_csgraph_matches_astar_length(small):
    r = small.robot.half_diagonal
    a = astar(small.map.grid, small.start, small.goal, r)
    c = peers.csgraph_plan(small.map.grid, small.start, small.goal, r)
    assert a.success and c.success
    assert c.length == pytest.approx(a.length, rel=1e-12)
    assert np.array_equal(c.path[0], a.path[0]) and np.array_equal(c.path[-1], a.path[-1])
    rng = np.random.default_rng(7)
    g = (rng.random((25, 25)) < 0.25).astype(np.uint8)
    g[0, 0] = g[24, 24] = 0
    a, c = astar(g, (0, 0), (24, 24), 0.0), peers.csgraph_plan(g, (0, 0), (24, 24), 0.0)
    assert a.success == c.success
    if a.success:
        assert c.length == pytest.approx(a.length, rel=1e-12)


def test_csgraph_failures_carry_reasons():
    g = np.zeros((10, 20), np.uint8)
    g[:, 9] = 1
    res = peers.csgraph_plan(g, (2, 5), (15, 5))
    assert not res.success and "unreachable" in res.reason and res.expanded == 90
    res = peers.csgraph_plan(g, (9, 5), (15, 5))
    assert not res.success and res.reason.startswith("start cell (9, 5) is within 0")
    with pytest.raises(InputError, match="outside"):
        peers.csgraph_plan(g, (30, 5), (15, 5))


def test_ompl_peer_plans_a_collision_free_path(small):
    """OMPL is not reproducible under a seed (its generators are seeded once a process, so
    a run depends on the tests before it), and its discrete motion check may let a path
    graze a corner, which the exact re-check then refuses (the module notes). So: up to 5
    runs; each is a path the exact reference finds free or that documented refusal, and
    one of them is a path (100 of 100 in a fresh process; one CI run drew a refusal)."""
    pytest.importorskip("ompl", reason=OMPL_EXTRA)
    r = small.robot.half_diagonal
    for _ in range(5):
        b = peers.ompl_plan(small.map.grid, small.start, small.goal, r, planner="ompl-rrtconnect")
        if b.success:
            break
        assert b.reason.endswith("collides under the exact swept-disc check"), b.reason
    assert b.success, b.reason
    for p, q in zip(b.path[:-1], b.path[1:]):
        assert segment_free_reference(small.map.grid, p, q, r)


def test_ompl_rejects_a_blocked_start_and_an_unknown_planner(small):
    pytest.importorskip("ompl", reason=OMPL_EXTRA)
    b = peers.ompl_plan(small.map.grid, (15, 10), small.goal, 1.0)  # inside the first bar
    assert not b.success and b.reason.startswith("start (15, 10) is within 1 of an obstacle")
    with pytest.raises(InputError, match="unknown OMPL planner"):
        peers.ompl_plan(small.map.grid, small.start, small.goal, planner="ompl-dstar")


def test_ompl_missing_is_a_peer_unavailable_error(monkeypatch, small):
    monkeypatch.setitem(__import__("sys").modules, "ompl", None)
    assert not peers.ompl_available()
    with pytest.raises(peers.PeerUnavailable, match="OMPL's Python bindings"):
        peers.ompl_plan(small.map.grid, small.start, small.goal)
