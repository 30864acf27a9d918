"""What the MCAP and the Rerun recorder share: taking records by kind, and ``with``."""

from __future__ import annotations

from .codec import Codec, codec_of


class Sink:
    """Base of the recorders: :meth:`record` finds the record's codec in the one dispatch
    table (:data:`fuzzygk.recorders.codec.CODECS`, keyed by record kind) and hands both to
    :meth:`take`; leaving a ``with`` block logs an exception (:meth:`record_error`) and
    always finishes the file (:meth:`close`)."""

    def record(self, record) -> None:
        """Take one :mod:`fuzzygk.records` record (never modifies it)."""
        self.take(codec_of(record, self), record)

    def take(self, codec: Codec, record) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def record_error(self, exc: BaseException) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is not None:
            self.record_error(exc)
        self.close()
        return False
