"""A realistic synthetic sequence of stage records, in the planner's order.

Stands in for :mod:`fuzzygk.planner` in the recorder tests until the real planner
exists: a 100 x 100 grid with two walls, boundary points and markers derived from it,
a small visibility graph, a guide sequence and ``n_steps`` steps of a robot driving along
the guide with fuzzy-controller internals (memberships of triangular terms, rule
strengths, a Mamdani aggregated output set and its centroid). Deterministic: the same
arguments give equal records.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from fuzzygk.records import (
    BoundaryPoints,
    Event,
    GuideSequence,
    MapRecord,
    Markers,
    PlanSummary,
    RunConfig,
    SearchGraph,
    StageTiming,
    StepRecord,
)

N_OUT = 61

_DIST_TERMS = [
    {"name": "near", "mf": "trimf", "params": [0.0, 0.0, 6.0]},
    {"name": "mid", "mf": "trimf", "params": [3.0, 8.0, 13.0]},
    {"name": "far", "mf": "trimf", "params": [10.0, 20.0, 20.0]},
]
_ANGLE_TERMS = [
    {"name": "neg_big", "mf": "trimf", "params": [-3.1416, -3.1416, -0.8]},
    {"name": "neg", "mf": "trimf", "params": [-1.6, -0.6, 0.0]},
    {"name": "zero", "mf": "trimf", "params": [-0.4, 0.0, 0.4]},
    {"name": "pos", "mf": "trimf", "params": [0.0, 0.6, 1.6]},
    {"name": "pos_big", "mf": "trimf", "params": [0.8, 3.1416, 3.1416]},
]
_TURN = math.radians(60.0)
_OUT_TERMS = [
    {"name": "right_big", "mf": "trimf", "params": [-_TURN, -_TURN, -0.5]},
    {"name": "right", "mf": "trimf", "params": [-0.8, -0.4, 0.0]},
    {"name": "zero", "mf": "trimf", "params": [-0.2, 0.0, 0.2]},
    {"name": "left", "mf": "trimf", "params": [0.0, 0.4, 0.8]},
    {"name": "left_big", "mf": "trimf", "params": [0.5, _TURN, _TURN]},
]
_RULES = [
    ("A", "zero", "zero", "keep heading towards the temporary target"),
    ("A", "pos", "left", "target a little to the left"),
    ("A", "pos_big", "left_big", "target far to the left"),
    ("A", "neg", "right", "target a little to the right"),
    ("A", "neg_big", "right_big", "target far to the right"),
    ("F", "near", "left_big", "obstacle ahead: turn away"),
    ("L", "near", "right", "obstacle on the left"),
    ("R", "near", "left", "obstacle on the right"),
    ("F", "far", "zero", "free ahead"),
]


def rule_base() -> dict:
    """The fuzzy system as data, in the shape RunConfig.rule_base carries."""
    inputs = [
        {"name": "F", "universe": [0.0, 20.0], "terms": _DIST_TERMS},
        {"name": "L", "universe": [0.0, 20.0], "terms": _DIST_TERMS},
        {"name": "R", "universe": [0.0, 20.0], "terms": _DIST_TERMS},
        {"name": "A", "universe": [-3.1416, 3.1416], "terms": _ANGLE_TERMS},
    ]
    rules = []
    for i, (var, term, out, purpose) in enumerate(_RULES, start=1):
        rules.append(
            {
                "name": f"R{i:02d}",
                "if": [[var, term, False]],
                "then": out,
                "text": f"IF {var} is {term} THEN TURN is {out}",
                "purpose": purpose,
            }
        )
    return {
        "inputs": inputs,
        "output": {"name": "TURN", "universe": [-_TURN, _TURN], "terms": _OUT_TERMS},
        "rules": rules,
        "and": "min",
        "implication": "min",
        "aggregation": "max",
        "defuzzification": "centroid",
    }


def _trimf(x: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    left = np.where(b > a, (x - a) / max(b - a, 1e-12), (x >= b).astype(float))
    right = np.where(c > b, (c - x) / max(c - b, 1e-12), (x <= b).astype(float))
    return np.clip(np.minimum(left, right), 0.0, 1.0)


def fake_grid(size: int = 100) -> np.ndarray:
    """(size, size) uint8 grid: a border, a thick and a thin wall with gaps, three pillars."""
    g = np.zeros((size, size), dtype=np.uint8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[30:33, 0:70] = 1
    g[66, 30:100] = 1
    for cx, cy in [(20, 50), (45, 80), (75, 45)]:
        g[cy : cy + 2, cx : cx + 2] = 1
    return g


def _boundary(grid: np.ndarray) -> np.ndarray:
    h, w = grid.shape
    pad = np.ones((h + 2, w + 2), dtype=np.uint8)
    pad[1:-1, 1:-1] = grid
    free_n = (pad[:-2, 1:-1] == 0).astype(int)
    free_s = (pad[2:, 1:-1] == 0).astype(int)
    free_w = (pad[1:-1, :-2] == 0).astype(int)
    free_e = (pad[1:-1, 2:] == 0).astype(int)
    mask = (grid == 1) & ((free_n + free_s + free_w + free_e) >= 2)
    rows, cols = np.nonzero(mask)
    return np.column_stack([cols, rows]).astype(np.float64)


def fake_plan(
    n_steps: int = 60,
    *,
    seed: int = 7,
    timings: bool = True,
    timing_scale: float = 1.0,
    with_summary: bool = True,
) -> list:
    """The records of one plan, in the order the planner emits them.

    Parameters
    ----------
    n_steps : int
        Number of StepRecords (step 1 is the start pose).
    seed : int
        Seed of the small noise added to the path (deterministic).
    timings : bool
        Include StageTiming records and PlanSummary.stage_seconds.
    timing_scale : float
        Multiplies every wall-clock figure: two plans that differ only in it are the same
        plan timed differently.
    with_summary : bool
        End with a PlanSummary (a real plan always does; interrupted ones may not).
    """
    rng = np.random.default_rng(seed)
    grid = fake_grid()
    rb = rule_base()
    start, goal = (10.0, 10.0), (85.0, 85.0)
    cfg = RunConfig(
        scenario_name="fake-two-walls",
        scenario_path="scenarios/fake.yaml",
        map_path="maps/fake.map",
        map_sha256=hashlib.sha256(
            grid.tobytes() + str(grid.shape).encode() + str(grid.dtype).encode()
        ).hexdigest(),
        map_shape=grid.shape,
        start=start,
        goal=goal,
        start_heading=math.pi / 2,
        start_speed=0.0,
        robot={
            "length": 4.0,
            "width": 3.0,
            "max_speed": 3.0,
            "max_acceleration": 1.0,
            "max_rotation": math.radians(60.0),
            "turn_at_max_speed": 0.5,
            "min_speed": None,
            "goal_radius": None,
        },
        planner={"max_steps": 2000, "blend": 0.5, "dt": 0.1},
        rule_base=rb,
        software_version="0.1.0",
        scenario_text="name: fake-two-walls\nmap: maps/fake.map\nstart: [10, 10]\ngoal: [85, 85]\n",
        rule_base_text='[[inputs]]\nname = "F"\nuniverse = [0.0, 20.0]\n',
    )
    out: list = [cfg, MapRecord(grid=grid)]

    def timing(stage: str, seconds: float) -> None:
        if timings:
            out.append(StageTiming(stage=stage, seconds=seconds * timing_scale))

    bpts = _boundary(grid)
    out.append(BoundaryPoints(points=bpts))
    timing("boundary_points", 0.0012)

    raw = np.array(
        [[35.0, 15.0], [35.2, 15.1], [85.0, 31.0], [15.0, 48.0], [50.0, 49.0], [15.0, 82.0]],
        dtype=np.float64,
    )
    kept = np.array([0, 2, 3, 4, 5], dtype=np.int64)
    out.append(
        Markers(
            raw=raw,
            points=raw[kept].copy(),
            source=kept,
            merge_radius=1.5,
            dropped_no_fit=0,
            merged=1,
        )
    )
    timing("markers", 0.0031)

    nodes = np.vstack([[start], [goal], raw[kept]])
    edges = np.array([[0, 2], [0, 3], [2, 3], [2, 5], [3, 5], [5, 1], [4, 5], [4, 6]], np.int64)
    weights = np.linalg.norm(nodes[edges[:, 0]] - nodes[edges[:, 1]], axis=1)
    out.append(
        SearchGraph(
            nodes=nodes,
            edges=edges,
            weights=weights,
            start_index=0,
            goal_index=1,
            turning_radius=2.5,
            pruned_edges=3,
        )
    )
    timing("graph", 0.0104)

    guide_idx = np.array([0, 3, 5, 1], dtype=np.int64)
    gpts = nodes[guide_idx]
    glen = float(np.linalg.norm(np.diff(gpts, axis=0), axis=1).sum())
    out.append(
        GuideSequence(
            points=gpts,
            node_indices=guide_idx,
            cost=glen + 4.2,
            length=glen,
            turning_cost=4.2,
        )
    )
    timing("guide", 0.0007)

    # A path along the guide polyline, resampled to n_steps poses, with a little noise.
    seg = np.linalg.norm(np.diff(gpts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.linspace(0.0, cum[-1], n_steps)
    px = np.interp(s, cum, gpts[:, 0]) + rng.normal(0.0, 0.3, n_steps) * (s > 0)
    py = np.interp(s, cum, gpts[:, 1]) + rng.normal(0.0, 0.3, n_steps) * (s > 0)
    out_terms = rb["output"]["terms"]
    lo, hi = rb["output"]["universe"]
    universe = np.linspace(lo, hi, N_OUT)
    terms_flat = [(inp["name"], t) for inp in rb["inputs"] for t in inp["terms"]]
    term_index = {(v, t["name"]): i for i, (v, t) in enumerate(terms_flat)}
    out_mf = {t["name"]: _trimf(universe, *t["params"]) for t in out_terms}

    heading = cfg.start_heading
    price = 0.0
    prev_speed = 0.0
    min_clear = math.inf
    max_turn = 0.0
    max_dv = 0.0
    gi = 1
    for k in range(n_steps):
        step = k + 1
        x, y = float(px[k]), float(py[k])
        if k == 0:
            speed = 0.0
            turn = 0.0
            inputs = np.zeros(4)
            memberships = np.zeros(len(terms_flat))
            strengths = np.zeros(len(rb["rules"]))
            aggregated = np.zeros(N_OUT)
            crisp, fired, mode = 0.0, False, "start"
        else:
            dx, dy = x - float(px[k - 1]), y - float(py[k - 1])
            speed = math.hypot(dx, dy)
            new_heading = math.atan2(dx, dy)
            turn = math.remainder(new_heading - heading, math.tau)
            heading = new_heading
            while gi < len(gpts) - 1 and s[k] > cum[gi]:
                gi += 1
                out.append(Event(step=step, level="info", message=f"guide switch to {gi}"))
            tx, ty = gpts[gi]
            bearing = math.remainder(math.atan2(tx - x, ty - y) - heading, math.tau)
            inputs = np.array(
                [
                    float(rng.uniform(2.0, 20.0)),
                    float(rng.uniform(1.0, 20.0)),
                    float(rng.uniform(1.0, 20.0)),
                    bearing,
                ]
            )
            memberships = np.array(
                [
                    float(_trimf(inputs[["F", "L", "R", "A"].index(v)], *t["params"]))
                    for v, t in terms_flat
                ]
            )
            strengths = np.array(
                [memberships[term_index[(r["if"][0][0], r["if"][0][1])]] for r in rb["rules"]]
            )
            aggregated = np.zeros(N_OUT)
            for r, w in zip(rb["rules"], strengths, strict=True):
                aggregated = np.maximum(aggregated, np.minimum(w, out_mf[r["then"]]))
            fired = bool(strengths.max() > 0)
            total = aggregated.sum()
            crisp = float((aggregated * universe).sum() / total) if total > 0 else 0.0
            mode = "goal" if gi == len(gpts) - 1 else ("blend" if k % 5 else "fixed")
        price += speed
        clearance = float(rng.uniform(0.5, 12.0))
        min_clear = min(min_clear, clearance)
        max_turn = max(max_turn, abs(turn))
        max_dv = max(max_dv, abs(speed - prev_speed))
        prev_speed = speed
        fallback = "" if fired or k == 0 else "no rule fired: kept heading"
        if k == 17:
            out.append(Event(step=step, level="warning", message="clearance below 1 cell"))
        tgt = gpts[gi] if k else gpts[0]
        out.append(
            StepRecord(
                step=step,
                x=x,
                y=y,
                angle=heading,
                speed=speed,
                price=price,
                turn=turn,
                target=(float(tgt[0]), float(tgt[1])),
                mode=mode,
                guide_index=gi,
                clearance=clearance,
                inputs=inputs,
                memberships=memberships,
                strengths=strengths,
                aggregated=aggregated,
                crisp=crisp,
                fired=fired,
                fallback=fallback,
                speed_target=min(speed + 0.5, 3.0),
            )
        )
    timing("control", 0.0005 * n_steps)
    if with_summary:
        stage_seconds = {}
        if timings:
            stage_seconds = {r.stage: r.seconds for r in out if isinstance(r, StageTiming)}
        out.append(
            PlanSummary(
                success=True,
                reason="reached goal region",
                steps=n_steps,
                path_length=price,
                stage_seconds=stage_seconds,
                min_clearance=min_clear,
                max_abs_turn=max_turn,
                max_abs_speed_change=max_dv,
                guide_cost=glen + 4.2,
            )
        )
    return out
