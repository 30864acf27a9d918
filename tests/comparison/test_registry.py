"""The planner registry (fuzzygk.comparison.registry): one entry per planner, used by the harness,
the tables and ``fuzzygk bench``."""

from __future__ import annotations

import sys
from types import MappingProxyType

import numpy as np
import pytest

from fuzzygk.comparison import harness as H
from fuzzygk.comparison import registry as R
from fuzzygk.comparison import tables as T
from fuzzygk.comparison.peers import PeerUnavailable
from fuzzygk.errors import InputError

#: Every planner, in table order: the kinodynamic ones first.
ALL_PLANNERS = [
    "fuzzygk",
    "reactive",
    "hybrid-astar",
    "ompl-dubins-rrtstar",
    "ompl-dubins-bitstar",
    "ompl-control-rrt",
    "ompl-control-kpiece",
    "ompl-control-est",
    "mk-fuzzy-prm",
    "astar",
    "prm",
    "rrt",
    "ompl-rrtconnect",
    "ompl-prm",
    "ompl-rrtstar",
    "csgraph",
]
OMPL = [name for name in ALL_PLANNERS if name.startswith("ompl-")]


def test_the_planners_in_table_order():
    assert list(R.PLANNERS) == ALL_PLANNERS
    assert R.default_names() == [
        "fuzzygk",
        "reactive",
        "hybrid-astar",
        "mk-fuzzy-prm",
        "astar",
        "prm",
        "rrt",
    ]
    seeded = [p.name for p in R.PLANNERS.values() if p.seeded]
    assert seeded == [*OMPL[:5], "mk-fuzzy-prm", "prm", "rrt", *OMPL[5:]]
    with pytest.raises(TypeError):
        R.PLANNERS["mine"] = R.PLANNERS["astar"]  # read-only


def test_what_each_planner_honours_by_construction():
    fuzzy = R.PLANNERS["fuzzygk"]
    assert fuzzy.honours.names() == [
        "footprint",
        "speed_limit",
        "acceleration_limit",
        "turn_limit",
    ]
    assert fuzzy.shape == "rectangle" and fuzzy.own_steps
    assert fuzzy.honours.letters() == "FSAT" and fuzzy.kind == "kinodynamic"
    for name in ("astar", "prm", "rrt", "csgraph", "ompl-rrtstar", "mk-fuzzy-prm"):
        p = R.PLANNERS[name]
        assert p.honours == R.Honours.FOOTPRINT and p.shape == "disc" and not p.own_steps
        assert p.kind == "geometric" and not p.kinodynamic
    for name in ("hybrid-astar", "ompl-control-rrt", "ompl-control-kpiece", "ompl-control-est"):
        p = R.PLANNERS[name]
        assert p.honours == R.KINEMATIC and p.shape == "rectangle" and p.own_steps
    for name in ("ompl-dubins-rrtstar", "ompl-dubins-bitstar"):
        p = R.PLANNERS[name]
        assert p.honours.letters() == "FT" and p.shape == "disc" and p.kinodynamic
    assert R.Honours.NONE.names() == [] and R.Honours.NONE.letters() == "-"


def test_optional_extras():
    ompl = [p for p in R.PLANNERS.values() if p.extra]
    assert [p.name for p in ompl] == OMPL
    assert all(p.extra == "peers" and p.packages == ["ompl"] for p in ompl)
    assert R.PLANNERS["ompl-control-est"].requires == ("ompl.base", "ompl.control")
    assert ompl[0].install_hint() == 'python -m pip install -e ".[peers]"'
    assert all(p.available() for p in R.PLANNERS.values() if not p.requires)


def test_a_missing_optional_package_makes_a_planner_unavailable(monkeypatch):
    monkeypatch.setitem(sys.modules, "ompl.base", None)  # import of ompl.base now fails
    spec = R.PLANNERS["ompl-rrtconnect"]
    assert not spec.available()
    assert R.PLANNERS["astar"].available()
    err = spec.unavailable()
    assert isinstance(err, PeerUnavailable) and "ompl" in str(err) and ".[peers]" in str(err)
    with pytest.raises(PeerUnavailable, match="planner ompl-rrtconnect needs ompl"):
        H.compare([], ["astar", "ompl-rrtconnect"], warm_up=False)


def test_check_planners_and_runs_of():
    assert R.check_planners([" AStar", "rrt", "astar"]) == ["astar", "rrt"]
    with pytest.raises(InputError, match="unknown planner 'dstar'; choose from fuzzygk, "):
        R.check_planners(["astar", "dstar"])
    assert R.runs_of(["astar", "prm"], 2) == [("astar", None), ("prm", 0), ("prm", 1)]
    last = len(ALL_PLANNERS) - 1
    assert R.order("csgraph") == last and R.order("not-a-planner") == last + 1


def _straight_line(scn, seed, options):
    """A planner that ignores obstacles: start to goal in one waypoint."""
    return R.Outcome(True, "found", 0.0, np.array([scn.start, scn.goal], dtype=float))


def test_adding_a_planner_is_one_entry(monkeypatch, small):
    entry = R.Planner("straight", _straight_line, "the straight line", honours=R.Honours.NONE)
    monkeypatch.setattr(R, "PLANNERS", MappingProxyType({**R.PLANNERS, "straight": entry}))
    rows = H.compare([small], ["straight", "astar"], seeds=1, warm_up=False)
    assert rows["planner"].to_list() == ["straight", "astar"]
    line = rows.row(0, named=True)
    assert line["success"] and line["seed"] is None
    assert line["planned_length"] == pytest.approx(np.hypot(30, 21))  # |(35, 4) - (5, 25)|
    assert line["ratio"] < 1  # shorter than any collision-free path
    assert not line["drivable"] and line["footprint_collisions"] > 0  # it is driven, and hits
    assert T.aggregate(rows)["planner"].to_list() == ["astar", "straight"]  # registry order
    legend = T.planners_table(["straight"])
    assert legend.row(0, named=True)["honours"] == "-"


def test_docs_list_the_registry():
    """docs/comparison.md's planners table is the registry's (as bench --markdown writes it)."""
    from tests.conftest import REPO

    legend = T.format_table(T.planners_table().drop("available"), str_lengths=200)
    assert legend in (REPO / "docs" / "comparison.md").read_text(encoding="utf-8")


def test_fuzzy_runs_are_timed_with_their_clearance_map(monkeypatch, small):
    """A scenario's map keeps its clearance map (computed when the scenario was checked);
    Table 2 times Fuzzy-GK on a copy that has none, so its time includes the distance
    transform, as the other planners' times include what they compute from the grid."""
    from fuzzygk import clearance

    scn = small
    assert "_clearance" in scn.map.__dict__
    calls = []
    real = clearance._distance_map
    monkeypatch.setattr(clearance, "_distance_map", lambda *a: calls.append(1) or real(*a))
    for planner in ("fuzzygk", "reactive"):
        calls.clear()
        assert R.get(planner).run(scn, 0, R.RunOptions()).seconds > 0.0
        assert calls == [1]
