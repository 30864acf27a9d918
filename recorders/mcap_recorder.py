"""McapRecorder: every stage of a plan into one MCAP file, the canonical log.

Layout (each record's topics, schemas and payloads are its codec's, :mod:`fuzzygk.recorders.codec`):

* JSON messages (``json`` encoding) with JSON Schema channel schemas, zstd chunks; each
  channel's metadata carries ``fuzzygk.schema_version``.
* The run configuration as the metadata record ``fuzzygk.config`` (each value a JSON
  string); the scenario file and the rule base TOML as attachments.
* Log times come from the step index (step k at ``k * step_ns``; stages before the first
  step at 0), never from the clock, so the same plan always gives the same bytes. The only
  wall-clock data, stage timings and ``PlanSummary.stage_seconds``, go on
  ``/planner/timings`` and are left out altogether with ``timings=False``.
* Messages are written as they arrive, into ``<path>.partial``
  (:func:`fuzzygk.recorders.outputs.partial_path`), renamed to ``path`` when the plan ends, so an
  existing ``path`` is replaced only by a whole recording. Leaving the ``with`` block
  always finishes the file; an exception (or Ctrl-C) is logged on ``/events`` first and
  the finished, readable file stays ``<path>.partial`` (:attr:`McapRecorder.kept`), and a
  failed write's :class:`~fuzzygk.errors.OutputError` names it. An existing
  ``<path>.partial`` is never written over: :meth:`McapRecorder.open` refuses it. The
  metadata record ``fuzzygk.recording`` tells whether the plan's summary arrived.

Example::

    with McapRecorder("plan.mcap", timings=False) as rec:
        plan(scenario, recorder=rec)
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from fuzzygk.errors import OutputError

from . import codec
from ._json import dumps
from .codec import STEP_NS
from .codec.base import Attachment, EncodeState, Message, Metadata
from .outputs import commit_partial, partial_exists, partial_path, refuse_special, why
from .sink import Sink

__all__ = ["STEP_NS", "McapRecorder"]

_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


class McapRecorder(Sink):
    """Write the records of one plan to an MCAP file.

    Parameters
    ----------
    path : str or Path
        The file to write (replaced when the recording is complete).
    option : str, optional
        The command-line option that named ``path`` (``--mcap``), for error messages.
    timings : bool
        Record wall-clock stage timings (``/planner/timings`` and the summary's
        ``stage_seconds``). False gives files that depend only on the plan.
    step_ns : int
        Log time per step, in nanoseconds.
    chunk_size : int
        Bytes of messages per chunk before it is compressed and written. Moderate chunks
        keep most of a file readable when it is cut short.
    compression : {"zstd", "lz4", "none"}

    Attributes
    ----------
    kept : Path or None
        After an exception: the finished recording of what came before it
        (``<path>.partial``); ``path`` itself is left as it was.
    target : Path
        Where the complete recording is renamed when the recorder closes (default
        ``path``); set it before then to put the recording elsewhere.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        timings: bool = True,
        step_ns: int = STEP_NS,
        chunk_size: int = 64 * 1024,
        compression: str = "zstd",
        option: str | None = None,
    ) -> None:
        self.path = Path(path)
        self.target = self.path
        self.option = option
        self.timings = bool(timings)
        self.step_ns = int(step_ns)
        self.chunk_size = int(chunk_size)
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {sorted(_COMPRESSION)}")
        self.compression = compression
        self._file = None
        self._writer: Writer | None = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._seq: dict[int, int] = {}
        self._state = EncodeState(timings=self.timings, step_ns=self.step_ns)
        self._error = ""
        self._failed = False
        self._closed = False
        self.kept: Path | None = None

    # -- lifecycle -------------------------------------------------------------------
    def open(self) -> McapRecorder:
        """Create the file and write the MCAP header (done by ``with`` and ``record``)."""
        if self._writer is None:
            if self._closed:
                raise RuntimeError(f"{self.path}: recorder already closed")
            partial = partial_path(self.path)
            refuse_special(partial, self.option)  # a FIFO would block, and then be renamed
            try:
                partial.parent.mkdir(parents=True, exist_ok=True)
                # "x": a partial file there is a kept recording (or one being written)
                self._file = open(partial, "xb")  # noqa: SIM115 - closed in close()
            except FileExistsError:
                raise OutputError(self.path, partial_exists(partial), option=self.option) from None
            except OSError as exc:
                raise OutputError(self.path, why(exc, partial.parent), option=self.option) from None
            self._writer = Writer(
                self._file,
                chunk_size=self.chunk_size,
                compression=_COMPRESSION[self.compression],
            )
            self._writer.start(profile="", library=f"fuzzygk-recorders; {LIBRARY_IDENTIFIER}")
        return self

    def __enter__(self) -> McapRecorder:
        return self.open()

    def record_error(self, exc: BaseException) -> None:
        """Log an error event naming ``exc`` (at the current log time)."""
        self._error = codec.describe_error(exc)
        self._failed = True
        try:
            self._put(codec.error_message(exc, self._state))
        except Exception:  # noqa: BLE001 - finishing the file matters more
            pass

    def close(self) -> None:
        """Finish the file (summary section, footer). Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        if self._writer is None:
            return
        try:
            self._put(codec.status_metadata(self._state, self._error))
            self._writer.finish()
            self._file.close()
        except OSError as exc:  # a full disk: the partial file stays as far as it got
            self._failed = True
            raise self._write_error(exc) from None
        except BaseException:
            self._failed = True
            raise
        finally:
            if not self._file.closed:
                with contextlib.suppress(OSError):
                    self._file.close()
            self._writer = None
            if self._failed:
                self.kept = partial_path(self.path)
        if not self._failed:
            commit_partial(self.path, self.target, option=self.option)

    def _write_error(self, exc: OSError) -> OutputError:
        """The OutputError of a failed write, naming the partial file that stays."""
        partial = partial_path(self.path)
        return OutputError(
            self.path,
            f"{why(exc)}; the recording so far stays in {partial}",
            option=self.option,
        )

    # -- protocol (Sink.record) ------------------------------------------------------
    def take(self, kind_codec: codec.Codec, record) -> None:
        """Write ``record`` as its codec encodes it."""
        if self._writer is None:
            self.open()
        try:
            for item in kind_codec.encode(record, self._state):
                self._put(item)
        except OSError as exc:  # a full disk, a vanished folder: one line, exit 3
            self._failed = True
            raise self._write_error(exc) from None

    # -- plumbing --------------------------------------------------------------------
    def _put(self, item: Message | Metadata | Attachment) -> None:
        if isinstance(item, Message):
            cid = self._channel(item.topic)
            seq = self._seq[cid]
            self._seq[cid] = seq + 1
            t = item.log_time
            data = dumps(item.payload)
            self._writer.add_message(cid, log_time=t, data=data, publish_time=t, sequence=seq)
        elif isinstance(item, Metadata):
            self._writer.add_metadata(item.name, item.values)
        else:
            self._writer.add_attachment(0, 0, item.name, item.media_type, item.data)

    def _channel(self, topic: str) -> int:
        cid = self._channels.get(topic)
        if cid is not None:
            return cid
        name, data = codec.schema_of(topic, self._state)
        sid = self._schemas.get(name)
        if sid is None:
            sid = self._writer.register_schema(name, SchemaEncoding.JSONSchema, data)
            self._schemas[name] = sid
        cid = self._writer.register_channel(
            topic, MessageEncoding.JSON, sid, codec.channel_metadata()
        )
        self._channels[topic] = cid
        self._seq[cid] = 0
        return cid
