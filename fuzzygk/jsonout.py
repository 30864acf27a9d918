"""Strict JSON for ``--json`` (RFC 8259): no NaN, no Infinity, ever.

A value that does not exist as a number (the guide cost of the reactive planner, the
cost of an unreachable goal) is ``null``, with a ``<field>_reason`` beside it saying why.
"""

from __future__ import annotations

import json
import math

__all__ = ["dumps_strict", "finite"]


def finite(value):
    """``value`` with every non-finite float (NaN, inf) in it replaced by None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value


def dumps_strict(out: dict, reasons: dict[str, str]) -> str:
    """``out`` as strict JSON (RFC 8259: no NaN, no Infinity).

    A top-level value that does not exist as a number (a NaN or infinite float) becomes
    null with ``<field>_reason`` beside it: ``reasons[field]``, or a generic sentence.
    """
    doc = {}
    for key, value in out.items():
        doc[key] = finite(value)
        if isinstance(value, float) and not math.isfinite(value):
            doc[f"{key}_reason"] = reasons.get(key, f"{key} is not a finite number ({value})")
    return json.dumps(doc, indent=2, allow_nan=False)
