"""The one small protocol between the planner and whatever records it.

The planner calls ``recorder.record(rec)`` with each :mod:`fuzzygk.records` record as it
is produced. A recorder's own lifecycle (opening and finishing files) is its business:
recorders in ``recorders/`` are context managers. The planner never checks what a
recorder is, except that it skips building records at all for :data:`NULL_RECORDER`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from .records import Record


@runtime_checkable
class Recorder(Protocol):
    def record(self, record: Record) -> None:
        """Take one stage record. Must not modify it."""


class NullRecorder:
    """Records nothing. The planner recognises it and does not even build the records."""

    __slots__ = ()

    def record(self, record: Record) -> None:  # pragma: no cover - never called
        return None


NULL_RECORDER = NullRecorder()


class MemoryRecorder:
    """Keeps every record in a list, in order (for tests and for in-process analysis)."""

    def __init__(self) -> None:
        self.records: list[Record] = []

    def record(self, record: Record) -> None:
        self.records.append(record)

    def of_kind(self, kind: str) -> list[Record]:
        return [r for r in self.records if r.kind == kind]


class TeeRecorder:
    """Hands each record to several recorders, in order."""

    def __init__(self, *recorders: Recorder) -> None:
        self.recorders = tuple(r for r in recorders if not isinstance(r, NullRecorder))

    def record(self, record: Record) -> None:
        for r in self.recorders:
            r.record(record)


def emitter(recorder: Recorder | None):
    """The callable the planner uses, or None when nothing records (zero cost)."""
    if recorder is None or isinstance(recorder, NullRecorder):
        return None
    if isinstance(recorder, TeeRecorder) and not recorder.recorders:
        return None
    return recorder.record
