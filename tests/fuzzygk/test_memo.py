"""The map's search memo: later plans reuse what earlier plans found, and nothing else moves."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from fuzzygk import memo as memo_mod
from fuzzygk.checks import kernel_grid
from fuzzygk.comparison.movingai import movingai_scenarios
from fuzzygk.guide import _lazy_guide, graph_nodes
from fuzzygk.maps import load_map
from fuzzygk.planner import plan
from fuzzygk.recorder import MemoryRecorder
from fuzzygk.robot import Robot
from fuzzygk.scenario import make_scenario
from fuzzygk.stages import GuideTask, _search_space
from tests.same import assert_same_records

MOVINGAI = Path(__file__).resolve().parents[2] / "data" / "movingai"


@pytest.fixture(scope="module")
def den_scenarios():
    sel = movingai_scenarios(MOVINGAI / "den312d.map", MOVINGAI / "den312d.scen", scale=4, count=3)
    assert len(sel.scenarios) == 3
    return sel.scenarios  # one GridMap shared by the three


def _records(scn):
    rec = MemoryRecorder()
    res = plan(scn, recorder=rec)
    return res, [r for r in rec.records if r.kind not in ("timing", "summary")]


def _fresh(scn):
    """The scenario on a copy of its map: no memo, no clearance map yet."""
    return make_scenario(
        load_map(MOVINGAI / "den312d.map", upscale=4),
        scn.start,
        scn.goal,
        robot=scn.robot,
        start_heading=scn.start_heading,
        start_speed=scn.start_speed,
        name=scn.name,
    )


def test_plans_on_a_map_planned_before_are_the_plans_on_a_fresh_map(den_scenarios):
    first = den_scenarios[0]
    assert first.map.search_memo.known_pairs(first.robot) == 0
    for scn in [*den_scenarios, first]:  # the last one: a map that knows its pairs already
        res, records = _records(scn)
        fresh_res, fresh_records = _records(_fresh(scn))
        assert res.success == fresh_res.success
        assert_same_records(records, fresh_records)
        assert np.array_equal(res.table.x, fresh_res.table.x)
        assert np.array_equal(res.table.y, fresh_res.table.y)
    known = first.map.search_memo.known_pairs(first.robot)
    k = len(next(r for r in _records(first)[1] if r.kind == "markers").points)
    assert 0 < known <= k * (k - 1) // 2


def test_a_search_over_known_pairs_tests_only_the_new_ones(den_scenarios):
    scn = den_scenarios[1]
    g = kernel_grid(scn.map.grid)
    c = scn.map.clearance
    space = _search_space(g, scn.robot, GuideTask(scn.start, scn.goal, None, None), c, None)
    nodes = graph_nodes(scn.start, scn.goal, space.markers.points)
    n = nodes.shape[0]
    known = np.zeros((n, n), dtype=np.uint8)
    cold = _lazy_guide(c, g, scn.robot, nodes, None, known=known)
    warm = _lazy_guide(c, g, scn.robot, nodes, None, known=known)
    plain = _lazy_guide(c, g, scn.robot, nodes, None)
    assert cold[2] == plain[2]  # an empty matrix: the same search as without one
    assert warm[2]["pair_tests"] < cold[2]["pair_tests"] / 4  # start and goal rows only
    assert {k: v for k, v in warm[2].items() if k != "pair_tests"} == {
        k: v for k, v in cold[2].items() if k != "pair_tests"
    }
    for a, b in ((warm, cold), (warm, plain)):
        assert np.array_equal(a[0].edges, b[0].edges)  # the pairs this search looked at
        assert np.array_equal(a[1].node_indices, b[1].node_indices)
        assert a[1].cost == b[1].cost
    assert set(np.unique(known)) <= {0, 1, 2}  # states only: no search flags left behind
    # rows 0 and 1 (start and goal) are the next search's own: reset before it starts
    other = graph_nodes(scn.goal, scn.start, space.markers.points)
    back = _lazy_guide(c, g, scn.robot, other, None, known=known)
    assert back[1].cost == _lazy_guide(c, g, scn.robot, other, None)[1].cost


def test_the_memo_is_not_pickled_and_keeps_a_few_footprints(den_scenarios):
    gmap = den_scenarios[0].map
    plan(den_scenarios[0])
    assert gmap.search_memo.nbytes > 0
    copy = pickle.loads(pickle.dumps(gmap))
    assert "_search_memo" not in copy.__dict__ and copy.search_memo.nbytes == 0
    memo = memo_mod.SearchMemo()
    calls = []

    def compute(robot):
        def run():
            calls.append(robot.width)
            grid = kernel_grid(gmap.grid)
            space = _search_space(
                grid, robot, GuideTask((20.0, 20.0), (20.0, 20.0), None, None), gmap.clearance,
                None,
            )  # fmt: skip
            return space.markers

        return run

    robots = [Robot(length=2 + i, width=2 + i) for i in range(memo_mod.MAX_FOOTPRINTS + 1)]
    for rb in robots:
        memo.markers(rb, compute(rb))
    memo.markers(robots[-1], compute(robots[-1]))  # kept: not computed again
    assert len(calls) == len(robots)
    memo.markers(robots[0], compute(robots[0]))  # the least recently used was dropped
    assert len(calls) == len(robots) + 1
    assert memo.pairs(robots[0], 3) is None  # a search over other nodes starts afresh
