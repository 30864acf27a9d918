"""A record field as keys of a flat JSON message: its schema and its conversions, together.

A :class:`Field` names one attribute of a :mod:`fuzzygk.records` record, the message keys
it is written as (with their JSON Schemas, in write order) and the two conversions:
``encode`` (attribute -> one JSON value per key) and ``decode`` (the keys' values, None
where a key is missing or null, -> attribute). The codecs (:mod:`fuzzygk.recorders.codec`) are
lists of these, so one line declares a field's schema, its encoding and its decoding.

Non-finite floats are encoded as they are; the JSON encoder writes them as ``null``
(:mod:`fuzzygk.recorders._json`), and decoding turns ``null`` back into NaN.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from operator import attrgetter
from typing import Any

import numpy as np

from .. import schemas as js
from .._json import dumps, loads


@dataclass(frozen=True)
class Field:
    """One record attribute as one or more keys of a flat message."""

    name: str  #: the record's attribute
    keys: dict[str, dict]  #: message key -> JSON Schema, in write order
    encode: Callable[[Any], tuple]  #: attribute -> one JSON value per key
    decode: Callable[..., Any]  #: one value per key (None if missing) -> attribute
    required: bool = True
    #: (record -> raw value, raw value -> JSON value) per key, for fields that have them:
    #: a codec whose fields all do builds its payload in one comprehension (it runs for
    #: every step); the others go through :meth:`put`
    columns: tuple[tuple[Callable, Callable], ...] | None = None

    def put(self, record: Any, payload: dict) -> None:
        """Write this field of ``record`` into ``payload``."""
        payload.update(zip(self.keys, self.encode(getattr(record, self.name)), strict=True))

    def get(self, row: dict) -> Any:
        """This field's value from a decoded message ``row``."""
        return self.decode(*(row.get(k) for k in self.keys))


# -- scalar conversions ------------------------------------------------------------------
def as_float(v: Any) -> float:
    """``float(v)``; None (JSON null) is NaN."""
    return float("nan") if v is None else float(v)


def _text(v: Any) -> str:
    return "" if v is None else str(v)


def _same(v: Any) -> Any:
    return v


def _one(schema: dict, encode: Callable, decode: Callable):
    def make(name: str, key: str | None = None) -> Field:
        columns = ((attrgetter(name), encode),)
        return Field(name, {key or name: schema}, lambda v: (encode(v),), decode, columns=columns)

    return make


#: A float written as a number (the writer never has a non-finite one here).
number = _one(js.NUM, float, as_float)
#: A float that may be NaN or infinite (``null`` in the message).
maybe_number = _one(js.NUM_OR_NULL, float, as_float)
integer = _one(js.INT, int, int)
boolean = _one(js.BOOL, bool, bool)
string = _one(js.STR, str, _text)
#: A string or None.
maybe_string = _one(js.STR_OR_NULL, _same, _same)
#: A dict written as one JSON string (a nested object in a flat row).
json_text = _one(js.JSON_TEXT, lambda v: dumps(v).decode(), lambda v: loads(v))


def flag(name: str, default: bool) -> Field:
    """A boolean that files written before it existed lack (``default`` then)."""
    return Field(
        name, {name: js.BOOL}, lambda v: (bool(v),), lambda v: default if v is None else bool(v)
    )


def pair(name: str, keys: tuple[str, str], schema: dict, cast: Callable = float) -> Field:
    """A 2-tuple as two keys (``target`` -> ``target_x``, ``target_y``)."""
    back = as_float if cast is float else cast
    return Field(
        name,
        {keys[0]: schema, keys[1]: schema},
        lambda v: (cast(v[0]), cast(v[1])),
        lambda a, b: (back(a), back(b)),
        columns=tuple((_item(name, i), cast) for i in (0, 1)),
    )


def _item(name: str, i: int) -> Callable:
    return lambda record: getattr(record, name)[i]


# -- arrays --------------------------------------------------------------------------------
def float_array(v: Any) -> np.ndarray:
    """float64 array of a JSON list (None items are NaN; a missing list is empty)."""
    return np.asarray(v if v is not None else [], dtype=np.float64)


def _xy(xs: Any, ys: Any) -> np.ndarray:
    x, y = float_array(xs), float_array(ys)
    return np.column_stack([x, y]) if len(x) else np.zeros((0, 2))


def _ints(v: Any) -> np.ndarray:
    return np.asarray(v if v is not None else [], dtype=np.int64)


def _int_list(a: np.ndarray) -> list[int]:
    return [int(i) for i in a.tolist()]


def points(name: str, kx: str, ky: str) -> Field:
    """(N, 2) float64 of (x, y) as two number lists."""
    return Field(
        name, {kx: js.NUMS, ky: js.NUMS}, lambda p: (p[:, 0].tolist(), p[:, 1].tolist()), _xy
    )


def index_pairs(name: str, ki: str, kj: str) -> Field:
    """(E, 2) int64 as two integer lists (a graph's edges)."""
    return Field(
        name,
        {ki: js.INTS, kj: js.INTS},
        lambda e: (_int_list(e[:, 0]), _int_list(e[:, 1])),
        lambda i, j: np.column_stack([_ints(i), _ints(j)]).reshape(-1, 2),
    )


def ints(name: str, key: str | None = None) -> Field:
    """(K,) int64 as an integer list."""
    return Field(name, {key or name: js.INTS}, lambda a: (_int_list(a),), _ints)


def numbers(name: str, key: str | None = None) -> Field:
    """(K,) float64 that may hold NaN, as a number-or-null list.

    The array itself is handed to the JSON encoder (which writes numpy arrays directly).
    """
    return Field(name, {key or name: js.NUMS_OR_NULL}, lambda a: (a,), float_array)


def number_list(name: str, key: str | None = None) -> Field:
    """Like :func:`numbers`, written through ``tolist`` (a Python list of floats)."""
    return Field(name, {key or name: js.NUMS_OR_NULL}, lambda a: (a.tolist(),), float_array)


def number_map(name: str) -> Field:
    """A dict of str -> float (NaN as null), e.g. PlanSummary.stage_seconds."""
    return Field(
        name,
        {name: js.NUM_MAP},
        lambda d: ({str(k): float(v) for k, v in d.items()},),
        lambda d: {k: as_float(v) for k, v in (d or {}).items()},
        required=False,
    )


def row_schema(title: str, fields: tuple[Field, ...], extra: dict | None = None) -> dict:
    """The ``planner.*`` object schema of a message made of ``fields`` (and ``extra`` keys)."""
    props = {k: s for f in fields for k, s in f.keys.items()}
    required = [k for f in fields if f.required for k in f.keys]
    if extra:
        props.update(extra)
        required += list(extra)
    return js.object_schema(title, props, required)
