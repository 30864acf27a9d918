"""The MCAP log's topics and their JSON Schemas, declared once.

Two kinds of channel:

* analysis topics (``planner.*`` schemas, ours): flat objects whose keys Polars reads as
  columns. The step schema is built from the run's rule base, so every key is declared:
  ``in_<input>``, ``mu_<input>_<term>``, ``rule_<rule>``.
* visual topics under Foxglove's well-known schema names (``foxglove.Grid``,
  ``foxglove.SceneUpdate``, ``foxglove.PoseInFrame``, ``foxglove.Log``), whose JSON
  Schemas are Foxglove's published files, copied unchanged into ``schemas/foxglove/``.

Floats that may be non-finite (NaN, inf) are written as ``null``: JSON has no NaN.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path
from typing import Any

_FOXGLOVE_DIR = Path(__file__).resolve().parent / "schemas" / "foxglove"

#: Channel metadata key holding the schema version the channel was written with.
VERSION_KEY = "fuzzygk.schema_version"
#: MCAP metadata record holding the run configuration (values JSON-encoded).
CONFIG_METADATA = "fuzzygk.config"
#: MCAP metadata record saying whether the recording finished normally.
STATUS_METADATA = "fuzzygk.recording"

# Topic -> schema name. Analysis topics first, then the visual ones.
TOPICS: dict[str, str] = {
    "/planner/config": "planner.Config",
    "/planner/boundary_points": "planner.BoundaryPoints",
    "/planner/markers": "planner.Markers",
    "/planner/graph": "planner.Graph",
    "/planner/guide": "planner.Guide",
    "/planner/steps": "planner.Step",
    "/planner/fuzzy_output": "planner.FuzzyOutput",
    "/planner/summary": "planner.Summary",
    "/planner/timings": "planner.Timing",
    "/map": "foxglove.Grid",
    "/viz/boundary_points": "foxglove.SceneUpdate",
    "/viz/markers": "foxglove.SceneUpdate",
    "/viz/graph": "foxglove.SceneUpdate",
    "/viz/guide": "foxglove.SceneUpdate",
    "/viz/robot": "foxglove.SceneUpdate",
    "/viz/pose": "foxglove.PoseInFrame",
    "/events": "foxglove.Log",
}

_NUM = {"type": "number"}
_NUM_OR_NULL = {"type": ["number", "null"]}
_INT = {"type": "integer"}
_STR = {"type": "string"}
_BOOL = {"type": "boolean"}
_NUMS = {"type": "array", "items": _NUM}
_NUMS_OR_NULL = {"type": "array", "items": _NUM_OR_NULL}
_INTS = {"type": "array", "items": _INT}


def _obj(title: str, props: dict[str, Any], required: list[str] | None = None) -> dict:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": props,
        "required": list(props) if required is None else required,
        "additionalProperties": False,
    }


def sanitize(name: str) -> str:
    """A name made safe for a column key: letters, digits and ``_`` only."""
    return re.sub(r"[^0-9A-Za-z_]", "_", str(name))


def step_keys(rule_base: dict | None, n_inputs: int, n_terms: int, n_rules: int):
    """Column keys of a step's inputs, input terms and rules.

    Parameters
    ----------
    rule_base : dict or None
        RunConfig.rule_base; None (no config seen) gives positional keys ``in_0`` ...
    n_inputs, n_terms, n_rules : int
        Lengths of StepRecord.inputs, .memberships and .strengths, used when there is no
        rule base or it does not match.

    Returns
    -------
    (list[str], list[str], list[str])
        ``in_<input>``, ``mu_<input>_<term>``, ``rule_<rule>`` keys, in record order.
    """
    ins = terms = rules = None
    if rule_base:
        try:
            ins = [f"in_{sanitize(i['name'])}" for i in rule_base["inputs"]]
            terms = [
                f"mu_{sanitize(i['name'])}_{sanitize(t['name'])}"
                for i in rule_base["inputs"]
                for t in i["terms"]
            ]
            rules = [f"rule_{sanitize(r['name'])}" for r in rule_base["rules"]]
        except (KeyError, TypeError):
            ins = terms = rules = None
    if ins is None or len(ins) != n_inputs:
        ins = [f"in_{i}" for i in range(n_inputs)]
    if terms is None or len(terms) != n_terms:
        terms = [f"mu_{i}" for i in range(n_terms)]
    if rules is None or len(rules) != n_rules:
        rules = [f"rule_{i}" for i in range(n_rules)]
    seen: set[str] = set()
    out = []
    for group in (ins, terms, rules):
        fixed = []
        for k in group:
            base, n = k, 1
            while k in seen:
                n += 1
                k = f"{base}_{n}"
            seen.add(k)
            fixed.append(k)
        out.append(fixed)
    return tuple(out)


STEP_FIXED: dict[str, dict] = {
    "step": _INT,
    "x": _NUM_OR_NULL,
    "y": _NUM_OR_NULL,
    "angle": _NUM_OR_NULL,
    "speed": _NUM_OR_NULL,
    "price": _NUM_OR_NULL,
    "turn": _NUM_OR_NULL,
    "target_x": _NUM_OR_NULL,
    "target_y": _NUM_OR_NULL,
    "mode": _STR,
    "guide_index": _INT,
    "clearance": _NUM_OR_NULL,
    "crisp": _NUM_OR_NULL,
    "fired": _BOOL,
    "fallback": _STR,
    "speed_target": _NUM_OR_NULL,
}


def step_schema(in_keys: list[str], mu_keys: list[str], rule_keys: list[str]) -> dict:
    """planner.Step: one flat row per step, a key per input, input term and rule."""
    props = dict(STEP_FIXED)
    for k in [*in_keys, *mu_keys, *rule_keys]:
        props[k] = _NUM_OR_NULL
    return _obj("planner.Step", props)


def analysis_schemas() -> dict[str, dict]:
    """Every planner.* schema except planner.Step (which depends on the rule base)."""
    return {
        "planner.Config": _obj(
            "planner.Config",
            {
                "scenario_name": _STR,
                "scenario_path": {"type": ["string", "null"]},
                "map_path": {"type": ["string", "null"]},
                "map_sha256": _STR,
                "map_height": _INT,
                "map_width": _INT,
                "start_x": _NUM,
                "start_y": _NUM,
                "goal_x": _NUM,
                "goal_y": _NUM,
                "start_heading": _NUM,
                "start_speed": _NUM,
                "software_version": _STR,
                "robot": {"type": "string", "description": "JSON object"},
                "planner": {"type": "string", "description": "JSON object"},
                "rule_base": {"type": "string", "description": "JSON object"},
            },
        ),
        "planner.BoundaryPoints": _obj("planner.BoundaryPoints", {"x": _NUMS, "y": _NUMS}),
        "planner.Markers": _obj(
            "planner.Markers",
            {
                "raw_x": _NUMS,
                "raw_y": _NUMS,
                "x": _NUMS,
                "y": _NUMS,
                "source": _INTS,
                "merge_radius": _NUM_OR_NULL,
                "dropped_no_fit": _INT,
                "merged": _INT,
            },
        ),
        "planner.Graph": _obj(
            "planner.Graph",
            {
                "node_x": _NUMS,
                "node_y": _NUMS,
                "edge_i": _INTS,
                "edge_j": _INTS,
                "weight": _NUMS_OR_NULL,
                "start_index": _INT,
                "goal_index": _INT,
                "turning_radius": _NUM_OR_NULL,
                "pruned_edges": _INT,
                "complete": _BOOL,
            },
        ),
        "planner.Guide": _obj(
            "planner.Guide",
            {
                "x": _NUMS,
                "y": _NUMS,
                "node_index": _INTS,
                "cost": _NUM_OR_NULL,
                "length": _NUM_OR_NULL,
                "turning_cost": _NUM_OR_NULL,
                "found": _BOOL,
            },
        ),
        "planner.FuzzyOutput": _obj(
            "planner.FuzzyOutput",
            {
                "step": _INT,
                "universe_lo": _NUM_OR_NULL,
                "universe_hi": _NUM_OR_NULL,
                "aggregated": _NUMS_OR_NULL,
            },
        ),
        "planner.Summary": _obj(
            "planner.Summary",
            {
                "success": _BOOL,
                "reason": _STR,
                "steps": _INT,
                "path_length": _NUM_OR_NULL,
                "min_clearance": _NUM_OR_NULL,
                "max_abs_turn": _NUM_OR_NULL,
                "max_abs_speed_change": _NUM_OR_NULL,
                "guide_cost": _NUM_OR_NULL,
                "stage_seconds": {"type": "object", "additionalProperties": _NUM_OR_NULL},
            },
            required=[
                "success",
                "reason",
                "steps",
                "path_length",
                "min_clearance",
                "max_abs_turn",
                "max_abs_speed_change",
                "guide_cost",
            ],
        ),
        "planner.Timing": _obj("planner.Timing", {"stage": _STR, "seconds": _NUM_OR_NULL}),
    }


@cache
def foxglove_schema_bytes(name: str) -> bytes:
    """Foxglove's published JSON Schema for ``name`` (e.g. ``"foxglove.Grid"``), as is."""
    short = name.removeprefix("foxglove.")
    path = _FOXGLOVE_DIR / f"{short}.json"
    return path.read_bytes()


def schema_bytes(schema: dict) -> bytes:
    """Compact bytes of one of our schemas (keys in declared order)."""
    return json.dumps(schema, separators=(",", ":")).encode()
