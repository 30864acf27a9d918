"""Scenarios from MovingAI files (fuzzygk.comparison.movingai)."""

from __future__ import annotations

import numpy as np

from fuzzygk.comparison.movingai import movingai_scenarios, visiting_order
from fuzzygk.maps import load_movingai_scen
from fuzzygk.robot import Robot


def test_movingai_choice_counts_invalid_entries(movingai):
    robot = Robot(length=4, width=4, max_speed=4, max_acceleration=2)
    m, s = movingai / "den312d.map", movingai / "den312d.scen"
    sel = movingai_scenarios(m, s, scale=2, robot=robot, count=3)
    again = movingai_scenarios(m, s, scale=2, robot=robot, count=3)
    assert [x.name for x in sel.scenarios] == [x.name for x in again.scenarios]
    assert len(sel.scenarios) == 3
    assert len(sel.invalid) == sel.tried - 3 > 0
    assert "the robot needs 2.83" in sel.invalid[0]["problem"]
    # coordinates scale to the centre of the cell's block: x * 2 + 0.5
    for scn in sel.scenarios:
        assert (np.asarray(scn.start) % 2 == 0.5).all()


def test_visiting_order_prefers_long_buckets_round_robin(movingai):
    entries = load_movingai_scen(movingai / "arena2.scen")
    order = list(visiting_order(entries, 3))
    buckets = sorted({e.bucket for e in entries})
    upper = buckets[len(buckets) // 4 :]
    # every entry of the upper three quarters once, none of the lowest quarter
    assert sorted(i for _, i in order) == [i for i, e in enumerate(entries) if e.bucket in upper]
    # first round: 3 evenly spaced buckets from the longest down, then the others
    middle = upper[round((len(upper) - 1) / 2)]  # half to even, as numpy rounds
    assert [b for b, _ in order[:3]] == [upper[-1], middle, upper[0]]
    first = order[0][1]
    longest = max(
        (i for i, e in enumerate(entries) if e.bucket == upper[-1]),
        key=lambda i: (entries[i].optimal_length, -i),
    )
    assert first == longest
    assert list(visiting_order([], 3)) == []
