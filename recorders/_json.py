"""JSON encoding of message payloads: compact, deterministic, NaN-free.

Uses orjson when it is installed (about 15x faster than the standard library on float
arrays) and the standard library otherwise. Both write non-finite floats as ``null`` (JSON
has no NaN) and accept numpy arrays and scalars. Keys keep insertion order, so the same
payload always gives the same bytes (within one environment).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

try:  # pragma: no cover - which branch runs depends on the environment
    import orjson as _orjson
except ImportError:  # pragma: no cover
    _orjson = None


def _clean(obj: Any) -> Any:
    """The standard-library path: numpy -> Python, non-finite floats -> None."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _np_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot encode {type(obj).__name__} as JSON")


if _orjson is not None:
    _OPTS = _orjson.OPT_SERIALIZE_NUMPY

    def dumps(obj: Any) -> bytes:
        """Compact JSON bytes of ``obj`` (dicts, lists, numbers, strings, numpy arrays)."""
        return _orjson.dumps(obj, option=_OPTS, default=_np_default)

    BACKEND = "orjson"
else:  # pragma: no cover

    def dumps(obj: Any) -> bytes:
        """Compact JSON bytes of ``obj`` (dicts, lists, numbers, strings, numpy arrays)."""
        return json.dumps(_clean(obj), separators=(",", ":"), allow_nan=False).encode()

    BACKEND = "json"


def loads(data: bytes | str) -> Any:
    """Parse JSON text."""
    if _orjson is not None:
        return _orjson.loads(data)
    return json.loads(data)  # pragma: no cover


def finite_or_none(v: float) -> float | None:
    """``float(v)``, or None when it is NaN or infinite."""
    v = float(v)
    return v if math.isfinite(v) else None
