"""JSON Schema building blocks for the MCAP log, and Foxglove's published schemas.

Two kinds of channel:

* analysis topics (``planner.*`` schemas, ours): flat objects whose keys Polars reads as
  columns. Each is declared by its record's codec (:mod:`fuzzygk.recorders.codec`) from the
  pieces here.
* visual topics under Foxglove's well-known schema names (``foxglove.Grid``,
  ``foxglove.SceneUpdate``, ``foxglove.PoseInFrame``, ``foxglove.Log``), whose JSON
  Schemas are Foxglove's published files, copied unchanged into ``schemas/foxglove/``.

Floats that may be non-finite (NaN, inf) are written as ``null``: JSON has no NaN.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

_FOXGLOVE_DIR = Path(__file__).resolve().parent / "schemas" / "foxglove"

NUM = {"type": "number"}
NUM_OR_NULL = {"type": ["number", "null"]}
INT = {"type": "integer"}
STR = {"type": "string"}
STR_OR_NULL = {"type": ["string", "null"]}
BOOL = {"type": "boolean"}
NUMS = {"type": "array", "items": NUM}
NUMS_OR_NULL = {"type": "array", "items": NUM_OR_NULL}
INTS = {"type": "array", "items": INT}
JSON_TEXT = {"type": "string", "description": "JSON object"}
#: An object of string keys and number-or-null values (PlanSummary.stage_seconds).
NUM_MAP = {"type": "object", "additionalProperties": NUM_OR_NULL}


def object_schema(title: str, props: dict[str, Any], required: list[str]) -> dict:
    """A flat ``planner.*`` object schema: ``props`` only, ``required`` present."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": False,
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
