"""Golden traces: the committed step tables and guide sequences of real plans.

Each case is a plan on a real map (the shipped scenarios, the reactive planner on two of them,
and MovingAI scenarios with starts facing and not facing the route). ``cases.json`` states
every case exactly (map, scale, start, goal, heading, speed, robot, planner options) with its
guide sequence (points, node indices, cost, length, turning price) and outcome;
``<case>.csv`` holds every column of its step table, the speed the speed law asked for, the
eight fuzzy inputs (``in_F`` ... ``in_PT``, the obstacle distances as the controller read
them) and the fuzzy output of each step, floats written as the shortest string that reads
back to the same double. ``env1.mcap`` is the MCAP recording of the env1 plan
(``fuzzygk plan maps/env1.yaml --mcap env1.mcap --no-timings`` from the repository root):
every topic decoded (boundary points, markers, graph, guide, every step's inputs,
memberships and rule strengths, the aggregated output sets, events, the summary) is compared.

``tests/test_golden.py`` plans each case again and compares every column to 1e-9. A change
that alters behaviour on purpose regenerates them, in the same commit, with the reason in
the commit message::

    python -m tests.golden            # rewrite tests/golden/ from the current planner
    python -m tests.golden --check    # compare only (what the test does), exit 1 on a change
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
MOVINGAI = REPO / "data" / "movingai"

#: The shipped scenarios, each with the Fuzzy-GK planner; two also with the reactive planner.
SHIPPED = ("env1", "env2", "env3", "mk")
REACTIVE = ("env1", "mk")

#: MovingAI scenarios: (map, scale, .scen entry, start heading or None = facing the goal).
#: Robot: the bench's MovingAI robot (4 x 4, max speed 4, acceleration 2, 60 deg).
MOVINGAI_CASES = (
    ("Berlin_1_256", 2, 898, None),
    ("Berlin_1_256", 2, 602, 0.0),
    ("den312d", 4, 999, None),
    ("den312d", 4, 925, 0.0),
    ("room-64-64-8", 8, 629, None),
    ("arena2", 2, 669, 0.0),
)
MOVINGAI_ROBOT = {
    "length": 4.0,
    "width": 4.0,
    "max_speed": 4.0,
    "max_acceleration": 2.0,
    "max_rotation": math.radians(60.0),
}
#: Starts at rest, not facing the route (the robustness benchmark's robot: acceleration 1.5):
#: (map, scale, .scen entry, start heading).
AT_REST_CASES = (
    ("room-32-32-4", 8, 303, -2.014),
    ("room-64-64-8", 8, 712, -0.867),
    ("maze-128-128-2", 8, 631, 2.5),
    ("random-32-32-10", 8, 210, 3.0),
)
AT_REST_ROBOT = {**MOVINGAI_ROBOT, "max_acceleration": 1.5}

#: Step-table columns, then the fuzzy trace columns kept per step.
COLUMNS = (
    "step",
    "x",
    "y",
    "angle",
    "speed",
    "price",
    "turn",
    "target_x",
    "target_y",
    "mode",
    "guide_index",
    "clearance",
    "fallback",
    "crisp",
    "fired",
    "speed_target",
    "in_F",
    "in_LFN",
    "in_RFN",
    "in_LFE",
    "in_RFE",
    "in_HE",
    "in_DG",
    "in_PT",
)
STRING_COLUMNS = ("mode", "fallback")
TOLERANCE = 1e-9
#: The case recorded to MCAP (tests/golden/env1.mcap), its scenario relative to the root.
MCAP_CASE = "env1"
MCAP_SCENARIO = "maps/env1.yaml"
#: Left out of the MCAP comparison: the version string changes with every release.
MCAP_IGNORED = {"/planner/config": ("software_version",)}


def case_specs() -> list[dict]:
    """Every golden case as a plain dict (what ``cases.json`` stores besides the results)."""
    from fuzzygk.maps import load_movingai_scen

    specs = [{"name": m, "scenario": f"maps/{m}.yaml", "use_guide": True} for m in SHIPPED]
    specs += [
        {"name": f"{m}-reactive", "scenario": f"maps/{m}.yaml", "use_guide": False}
        for m in REACTIVE
    ]
    cases = [(*c, None, MOVINGAI_ROBOT) for c in MOVINGAI_CASES]
    cases += [(n, k, i, h, 0.0, AT_REST_ROBOT) for n, k, i, h in AT_REST_CASES]
    for name, scale, entry, heading, start_speed, robot in cases:
        e = load_movingai_scen(MOVINGAI / f"{name}.scen")[entry]
        off = (scale - 1) / 2.0
        start = [e.start[0] * scale + off, e.start[1] * scale + off]
        goal = [e.goal[0] * scale + off, e.goal[1] * scale + off]
        label = f"{name}-x{scale}-{entry}" + ("" if heading is None else "-h0")
        if start_speed is not None:
            label = f"{name}-x{scale}-{entry}-at-rest"
        if heading is None:
            heading = math.atan2(goal[0] - start[0], goal[1] - start[1])
        specs.append(
            {
                "name": label,
                "movingai": f"data/movingai/{name}.map",
                "scale": scale,
                "start": start,
                "goal": goal,
                "start_heading": heading,
                "robot": dict(robot),
                "use_guide": True,
            }
        )
        if start_speed is not None:
            specs[-1]["start_speed"] = start_speed
    return specs


def scenario_of(spec: dict):
    """The Scenario a spec describes."""
    from fuzzygk.maps import load_map
    from fuzzygk.robot import Robot
    from fuzzygk.scenario import load_scenario, make_scenario

    if "scenario" in spec:
        return load_scenario(REPO / spec["scenario"])
    gmap = load_map(REPO / spec["movingai"], upscale=spec["scale"])
    return make_scenario(
        gmap,
        spec["start"],
        spec["goal"],
        Robot(**spec["robot"]),
        start_heading=spec["start_heading"],
        start_speed=spec.get("start_speed"),
        name=spec["name"],
    )


class _SpeedTargets:
    """A recorder keeping each step's speed target (the speed law's, before the limits)."""

    def __init__(self):
        self.values: list[float] = []

    def record(self, rec) -> None:
        if rec.kind == "step":
            self.values.append(rec.speed_target)


def run(spec: dict):
    """Plan one case: (PlanResult, columns dict)."""
    from fuzzygk.planner import PlannerParams, default_fuzzy_system, plan

    targets = _SpeedTargets()
    res = plan(
        scenario_of(spec), params=PlannerParams(use_guide=spec["use_guide"]), recorder=targets
    )
    cols = {k: np.asarray(v) for k, v in res.table.columns().items()}
    cols["crisp"] = np.asarray(res.fuzzy.crisp, dtype=np.float64)
    cols["fired"] = np.asarray(res.fuzzy.fired, dtype=bool)
    cols["speed_target"] = np.asarray(targets.values, dtype=np.float64)
    for j, name in enumerate(default_fuzzy_system().input_names):
        cols[f"in_{name}"] = np.asarray(res.fuzzy.inputs[:, j], dtype=np.float64)
    return res, cols


def outcome(res) -> dict:
    g = res.search.guide if res.search is not None else None
    return {
        "success": bool(res.success),
        "reason": res.reason,
        "steps": int(res.steps),
        "path_length": float(res.path_length),
        "guide": None
        if g is None
        else {
            "found": bool(g.found),
            "points": np.asarray(g.points, dtype=np.float64).tolist(),
            "node_indices": np.asarray(g.node_indices).tolist(),
            "cost": float(g.cost) if math.isfinite(g.cost) else None,
            "length": float(g.length) if math.isfinite(g.length) else None,
            "turning_cost": float(g.turning_cost) if math.isfinite(g.turning_cost) else None,
        },
    }


def _cell(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return str(v)


def write_csv(path: Path, cols: dict) -> None:
    n = len(cols["step"])
    with path.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        for i in range(n):
            w.writerow([_cell(cols[k][i]) for k in COLUMNS])


def read_csv(path: Path) -> dict:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    out = {}
    for j, k in enumerate(head):
        vals = [r[j] for r in body]
        out[k] = vals if k in STRING_COLUMNS else np.array([float(v) for v in vals])
    return out


def differences(spec: dict, res, cols: dict) -> list[str]:
    """What differs between a fresh plan and the committed golden trace of ``spec``."""
    want = read_csv(HERE / f"{spec['name']}.csv")
    problems = []
    if len(want["step"]) != len(cols["step"]):
        problems.append(f"{spec['name']}: {len(cols['step'])} steps, golden {len(want['step'])}")
        return problems
    for k in COLUMNS:
        got = cols[k]
        if k in STRING_COLUMNS:
            bad = [i for i, (a, b) in enumerate(zip(got.tolist(), want[k])) if a != b]
        else:
            g = np.asarray(got, dtype=np.float64)
            bad = np.flatnonzero(~(np.abs(g - want[k]) <= TOLERANCE)).tolist()
        if bad:
            i = bad[0]
            problems.append(
                f"{spec['name']}: column {k} differs in {len(bad)} rows, first at step "
                f"{i + 1}: {got[i]!r} vs golden {want[k][i]!r}"
            )
    return problems


def record_mcap(path: Path) -> Path:
    """The MCAP recording of the env1 plan, as ``fuzzygk plan maps/env1.yaml --mcap path
    --no-timings`` writes it from the repository root (the scenario path as given)."""
    import contextlib

    from fuzzygk.planner import plan
    from fuzzygk.recorders.mcap_recorder import McapRecorder

    path = Path(path).resolve()
    with contextlib.chdir(REPO), McapRecorder(path, timings=False) as rec:
        plan(MCAP_SCENARIO, recorder=rec)
    return path


def mcap_differences(fresh: Path, golden: Path | None = None) -> list[str]:
    """Topics of the recording ``fresh`` that differ from the golden one, decoded (numbers
    to 1e-9; the ``MCAP_IGNORED`` columns left out)."""
    from polars.testing import assert_frame_equal

    from fuzzygk.recorders.mcap_reader import read_topics

    got = read_topics(fresh)
    want = read_topics(golden or HERE / f"{MCAP_CASE}.mcap")
    if list(got) != list(want):
        return [f"{MCAP_CASE}.mcap: topics {list(got)}, golden {list(want)}"]
    problems = []
    for topic, frame in want.items():
        drop = MCAP_IGNORED.get(topic, ())
        try:
            assert_frame_equal(
                got[topic].drop(drop),
                frame.drop(drop),
                check_exact=False,
                rel_tol=0,
                abs_tol=TOLERANCE,
            )
        except AssertionError as exc:
            problems.append(f"{MCAP_CASE}.mcap: topic {topic} differs: {str(exc)[:300]}")
    return problems


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m tests.golden", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare only; exit 1 on a change")
    args = ap.parse_args(argv)
    manifest = []
    problems = []
    for spec in case_specs():
        res, cols = run(spec)
        if args.check:
            problems += differences(spec, res, cols)
        else:
            write_csv(HERE / f"{spec['name']}.csv", cols)
        manifest.append({**spec, "outcome": outcome(res)})
        print(f"{spec['name']:32s} {res.steps:4d} steps  {res.reason}")
    if args.check:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            problems += mcap_differences(record_mcap(Path(tmp) / f"{MCAP_CASE}.mcap"))
        for p in problems:
            print(p)
        return 1 if problems else 0
    (HERE / "cases.json").write_text(json.dumps(manifest, indent=1) + "\n")
    record_mcap(HERE / f"{MCAP_CASE}.mcap")
    return 0
