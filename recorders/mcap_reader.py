"""Read a fuzzygk MCAP log back: topics as Polars DataFrames, the config, the attachments.

The data section is walked here, record by record, rather than with the mcap package's
readers (which stop at the first damage), so that a damaged file still gives everything it
can: the walk keeps every chunk that decompresses and parses whole, resumes at the next
chunk after a wrecked record header, and lists what it could not read in a
:class:`McapReport` (a file cut short, a chunk whose bytes were changed, a missing
footer). The summary section is not needed. Records are named and read with the mcap
package's own :class:`mcap.opcode.Opcode` and ``mcap.records`` classes, except Message
records: their headers are walked by a numba kernel and read with numpy, all at once (a
recording has four messages per step). JSON payloads are decoded in bulk:
one topic's payloads are joined with newlines and read by :func:`polars.read_ndjson`, with
column types taken from the channel's JSON Schema when it is one of ours.

Every DataFrame gets a ``log_time`` column (UInt64 nanoseconds) besides the message's own
fields. A channel written with a newer schema version than this code knows raises
:class:`SchemaVersionError` naming the file, the topic and both versions.
"""

from __future__ import annotations

import io
import json
import os
import struct
import warnings
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import mcap.records as mr
import numpy as np
import polars as pl
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode

from fuzzygk.errors import InputError
from fuzzygk.records import SCHEMA_VERSION

from . import _mcap_scan as _scan
from .codec import CONFIG_METADATA, STATUS_METADATA, VERSION_KEY

MAGIC = b"\x89MCAP0\r\n"
#: Every opcode the MCAP specification defines.
_KNOWN = frozenset(int(op) for op in Opcode)
_U64 = struct.Struct("<Q")
_REC = struct.Struct("<BQ")
_CHUNK_HEADER = 28  # start and end time, uncompressed size and CRC


def _name(op: int) -> str:
    """A record's name in the MCAP specification (``MessageIndex``), from its opcode."""
    try:
        return "".join(w.capitalize() for w in Opcode(op).name.split("_"))
    except ValueError:
        return f"opcode {op:#x}"


class _Body(ReadDataStream):
    """A record's body for the mcap package's ``Record.read``, strict about its end: a
    field that runs past it is an error (the package's stream returns what is there)."""

    def __init__(self, buf, start: int, end: int) -> None:
        super().__init__(io.BytesIO(buf[start:end]))

    def read(self, length: int) -> bytes:
        data = super().read(length)
        if len(data) != length:
            raise ValueError("a field runs past the end of its record")
        return data


class SchemaVersionError(InputError):
    """A channel was written with a newer schema version than this code reads."""

    def __init__(self, path: str, topic: str, found: int, known: int) -> None:
        self.topic, self.found, self.known = topic, found, known
        super().__init__(
            f"topic {topic} was written with fuzzygk schema version {found}, but this "
            f"fuzzygk reads schema versions up to {known}: upgrade fuzzygk to read it",
            source=path,
            field=topic,
        )


class McapDamageWarning(UserWarning):
    """Part of an MCAP file could not be read; the rest was returned."""


class McapDamageError(InputError):
    """Part of an MCAP file could not be read (raised with ``on_damage="raise"``)."""


@dataclass
class McapReport:
    """What was read from a file and what was damaged.

    Attributes
    ----------
    complete : bool
        The footer and the closing magic were read: the writer finished the file.
    damage : list of str
        One sentence per problem (with byte offsets); empty for a sound file.
    chunks, chunks_lost, messages : int
        Chunks read whole, chunks dropped as unreadable, messages returned.
    status : dict
        The ``fuzzygk.recording`` metadata (``complete``, ``summary``, ``error``, ``steps``)
        when the file has it: whether the plan's summary arrived, and the exception that
        interrupted it.
    """

    path: str
    complete: bool = False
    damage: list[str] = field(default_factory=list)
    chunks: int = 0
    chunks_lost: int = 0
    messages: int = 0
    status: dict[str, str] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.damage

    @property
    def interrupted(self) -> bool:
        """The recording ended without a summary or with an error (or was cut short)."""
        return self.status.get("complete") != "true"

    def describe(self) -> str:
        head = f"{self.path}: " + ("damaged MCAP file" if self.damage else "MCAP file OK")
        lines = [head, f"  read {self.chunks} chunks, {self.messages} messages"]
        if self.chunks_lost:
            lines.append(f"  lost {self.chunks_lost} chunk(s)")
        lines += [f"  - {d}" for d in self.damage]
        return "\n".join(lines)


@dataclass
class Channel:
    id: int
    topic: str
    schema_name: str
    schema: bytes
    message_encoding: str
    metadata: dict[str, str]


@dataclass
class McapContents:
    """Everything parsed from one file (raw payloads, not yet decoded)."""

    path: str
    profile: str = ""
    library: str = ""
    channels: dict[int, Channel] = field(default_factory=dict)
    payloads: dict[int, list[bytes]] = field(default_factory=dict)
    log_times: dict[int, list[int]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    report: McapReport | None = None

    def topics(self) -> dict[str, int]:
        return {c.topic: cid for cid, c in self.channels.items()}


# -- parsing -----------------------------------------------------------------------------
class _Parser:
    def __init__(self, path: str, topics: set[str] | None = None) -> None:
        self.c = McapContents(path=path, report=McapReport(path=path))
        self.topics = None if topics is None else set(topics)
        self.schemas: dict[int, tuple[str, bytes]] = {}
        self.readers = {
            Opcode.HEADER: self.header,
            Opcode.SCHEMA: self.schema,
            Opcode.CHANNEL: self.channel,
            Opcode.CHUNK: self.chunk,
            Opcode.ATTACHMENT: self.attachment,
            Opcode.METADATA: self.metadata,
        }

    def header(self, body: _Body) -> None:
        h = mr.Header.read(body)
        self.c.profile, self.c.library = h.profile, h.library

    def schema(self, body: _Body) -> None:
        s = mr.Schema.read(body)
        self.schemas[s.id] = (s.name, s.data)

    def channel(self, body: _Body) -> None:
        ch = mr.Channel.read(body)
        name, data = self.schemas.get(ch.schema_id, ("", b""))
        self.c.channels[ch.id] = Channel(
            ch.id, ch.topic, name, data, ch.message_encoding, ch.metadata
        )
        self.c.payloads.setdefault(ch.id, [])
        self.c.log_times.setdefault(ch.id, [])

    def attachment(self, body: _Body) -> None:
        a = mr.Attachment.read(body)
        self.c.attachments[a.name] = a.data

    def metadata(self, body: _Body) -> None:
        m = mr.Metadata.read(body)
        self.c.metadata[m.name] = m.metadata

    def records(self, buf, start: int, end: int, msgs: dict) -> None:
        """Schema, Channel and Message records in ``buf[start:end]`` (a chunk's contents).

        Messages go to ``msgs[channel_id] = (payloads, log_times)``. The record headers are
        walked by a numba kernel (:mod:`fuzzygk.recorders._mcap_scan`); message headers are read
        with numpy, all at once.
        """
        arr = np.frombuffer(buf, dtype=np.uint8)
        ops, bodies, nexts, status, bad_op = _scan.scan_records(arr, start, end)
        if status == _scan.HEADER_PAST_END:
            raise ValueError("record header runs past the end")
        if status == _scan.RECORD_PAST_END:
            raise ValueError(f"{_name(int(bad_op))} record runs past the end")
        for k in np.flatnonzero((ops == Opcode.SCHEMA) | (ops == Opcode.CHANNEL)).tolist():
            self.readers[int(ops[k])](_Body(buf, int(bodies[k]), int(nexts[k])))
        sel = ops == Opcode.MESSAGE
        if sel.any():
            self.messages(buf, arr, bodies[sel], nexts[sel], msgs)

    def messages(self, buf, arr, b, nx, msgs: dict) -> None:
        """Message records with bodies ``buf[b[i]:nx[i]]``, into ``msgs`` by channel."""
        if np.any(nx - b < 22):
            raise ValueError("Message record shorter than its header")
        cids = arr[b].astype(np.int64) | (arr[b + 1].astype(np.int64) << 8)
        # log_time: the uint64 after the channel id (2 bytes) and the sequence (4 bytes)
        times = np.ascontiguousarray(arr[(b + 6)[:, None] + np.arange(8)]).view("<u8")[:, 0]
        starts = (b + 22).tolist()
        stops = nx.tolist()
        for cid in np.unique(cids).tolist():
            idx = np.flatnonzero(cids == cid)
            ch = self.c.channels.get(cid)
            if self.topics is not None and ch is not None and ch.topic not in self.topics:
                self.c.report.messages += len(idx)  # counted, not kept
                continue
            lists = msgs.get(cid)
            if lists is None:
                lists = msgs[cid] = ([], [])
            lists[0].extend([buf[starts[i] : stops[i]] for i in idx.tolist()])
            lists[1].extend(times[idx].tolist())

    def chunk(self, body: _Body) -> None:
        ch = mr.Chunk.read(body)
        data, usize = ch.data, ch.uncompressed_size
        if ch.compression == "zstd":
            import zstandard

            data = zstandard.ZstdDecompressor().decompress(data, max_output_size=usize)
        elif ch.compression == "lz4":
            import lz4.frame

            data = lz4.frame.decompress(data)
        elif ch.compression:
            raise ValueError(f"unknown chunk compression {ch.compression!r}")
        if len(data) != usize:
            raise ValueError(f"chunk holds {len(data)} bytes, its header says {usize}")
        if ch.uncompressed_crc and zlib.crc32(data) != ch.uncompressed_crc:
            raise ValueError("chunk CRC mismatch: its bytes were changed")
        msgs: dict = {}
        self.records(data, 0, len(data), msgs)
        self.commit(msgs)
        self.c.report.chunks += 1

    def commit(self, msgs: dict) -> None:
        payloads, times = self.c.payloads, self.c.log_times
        for cid, (data, t) in msgs.items():
            if cid not in payloads:  # messages whose channel record was lost
                continue
            payloads[cid].extend(data)
            times[cid].extend(t)
            self.c.report.messages += len(data)

    def parse(self, buf: bytes) -> McapContents:
        if not buf:
            raise InputError(
                "empty file (0 bytes): nothing was recorded (a run killed as it started?)",
                source=self.c.path,
            )
        if buf[:8] != MAGIC:
            raise InputError("not an MCAP file (no MCAP magic at the start)", source=self.c.path)
        pos = 8
        while pos is not None and pos < len(buf):
            pos = self.next_record(buf, pos)
        rep = self.c.report
        if not rep.complete and not any("cut short" in d for d in rep.damage):
            rep.damage.append("no footer: the file was not finished")
        rep.status = dict(self.c.metadata.get(STATUS_METADATA, {}))
        return self.c

    def next_record(self, buf: bytes, pos: int) -> int | None:
        """Read the record at ``pos``: the offset of the next one, or None to stop."""
        rep, n = self.c.report, len(buf)
        if pos + 9 > n:
            rep.damage.append(f"file cut short at byte {pos}: incomplete record header")
            return None
        op, length = _REC.unpack_from(buf, pos)
        body, end = pos + 9, pos + 9 + length
        if op not in _KNOWN or end > n:
            return self.bad_header(buf, pos, op, length)
        try:
            if op == Opcode.FOOTER:
                self.footer(buf, end)
                return None
            if op == Opcode.MESSAGE:
                msgs: dict = {}
                self.records(buf, pos, end, msgs)
                self.commit(msgs)
            elif op in self.readers:
                self.readers[op](_Body(buf, body, end))
        except Exception as exc:  # noqa: BLE001 - any failure here is damage to report
            if op == Opcode.CHUNK:
                rep.chunks_lost += 1
            rep.damage.append(f"{_name(op)} record at byte {pos} unreadable: {exc}")
        return end

    def bad_header(self, buf: bytes, pos: int, op: int, length: int) -> int | None:
        """A record header that is not one (or runs past the end): resume at the next
        chunk if there is one (its offset), else stop (None)."""
        rep, n, name = self.c.report, len(buf), _name(op)
        nxt = _resync(buf, pos + 1, n)
        if nxt >= 0:
            rep.damage.append(
                f"bytes {pos}-{nxt} unreadable (bad {name} record header); "
                f"resumed at the chunk at byte {nxt}"
            )
            rep.chunks_lost += 1
            return nxt
        if pos + 9 + length > n:
            rep.damage.append(
                f"file cut short at byte {n}: {name} record at byte {pos} needs "
                f"{length} bytes, only {n - pos - 9} present"
            )
        else:
            rep.damage.append(f"bytes {pos}-{n} unreadable (bad record header)")
        if op == Opcode.CHUNK:
            rep.chunks_lost += 1
        return None

    def footer(self, buf: bytes, end: int) -> None:
        if buf[end : end + 8] == MAGIC and end + 8 == len(buf):
            self.c.report.complete = True
        else:
            self.c.report.damage.append(f"bytes after the footer at {end} are not MCAP magic")


def _resync(buf: bytes, start: int, n: int) -> int:
    """Offset of the next plausible Chunk record at or after ``start``, or -1.

    Plausible: opcode 0x06, a length that fits in the file, and a known opcode (or the end
    of the file) right after it. Bounded by the file length.
    """
    p = start
    while p < n:
        p = buf.find(bytes([Opcode.CHUNK]), p, n)
        if p < 0 or p + 9 > n:
            return -1
        (length,) = _U64.unpack_from(buf, p + 1)
        e = p + 9 + length
        if length > _CHUNK_HEADER and e <= n and (e == n or buf[e] in _KNOWN):
            return p
        p += 1
    return -1


def scan(path: str | os.PathLike, topics: set[str] | None = None) -> McapContents:
    """Parse ``path`` into raw payloads per channel and a :class:`McapReport`.

    With ``topics``, only those topics' payloads are kept (the others are counted and
    skipped: slicing them out costs as much as reading them)."""
    p = str(path)
    try:
        buf = Path(p).read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read MCAP file: {exc.strerror or exc}", source=p) from exc
    return _Parser(p, topics).parse(buf)


# -- decoding ------------------------------------------------------------------------
def _polars_type(prop: dict):
    t = prop.get("type")
    types = set(t) if isinstance(t, list) else {t}
    types.discard("null")
    if types == {"integer"}:
        return pl.Int64
    if types == {"number"}:
        return pl.Float64
    if types == {"string"}:
        return pl.String
    if types == {"boolean"}:
        return pl.Boolean
    if types == {"array"}:
        inner = _polars_type(prop.get("items", {}))
        return None if inner is None else pl.List(inner)
    return None


def _polars_schema(ch: Channel) -> tuple[dict | None, dict | None]:
    """(full schema, overrides) from one of our planner.* JSON Schemas; (None, None) else."""
    if not ch.schema_name.startswith("planner."):
        return None, None
    try:
        js = json.loads(ch.schema)
    except ValueError:
        return None, None
    if not isinstance(js, dict) or not isinstance(js.get("properties"), dict):
        return None, None  # no properties to type: infer them (do not drop every field)
    props, required = js["properties"], set(js.get("required") or [])
    if not props:
        return None, None
    types = {k: _polars_type(v) for k, v in props.items()}
    if all(v is not None for v in types.values()) and required == set(props):
        return types, None
    return None, {k: v for k, v in types.items() if v is not None and k in required}


def _check_version(path: str, ch: Channel) -> None:
    try:
        v = int(ch.metadata.get(VERSION_KEY, "0"))
    except ValueError:
        v = 0
    if v > SCHEMA_VERSION:
        raise SchemaVersionError(path, ch.topic, v, SCHEMA_VERSION)


#: Schemas decoded to a ``json`` string column by default: Polars parses their deeply
#: nested lists of structs at well under 1,000 messages a second.
RAW_JSON_SCHEMAS = frozenset({"foxglove.SceneUpdate"})


def _decode(contents: McapContents, cid: int, nested: bool = False) -> pl.DataFrame:
    ch = contents.channels[cid]
    _check_version(contents.path, ch)
    payloads = contents.payloads.get(cid, [])
    times = pl.Series("log_time", contents.log_times.get(cid, []), dtype=pl.UInt64)
    if ch.message_encoding != "json":
        return pl.DataFrame({"log_time": times, "data": [bytes(p) for p in payloads]})
    if not payloads:
        full, _ = _polars_schema(ch)
        return pl.DataFrame(schema={**(full or {}), "log_time": pl.UInt64})
    if ch.schema_name in RAW_JSON_SCHEMAS and not nested:
        raw = pl.Series("json", payloads, dtype=pl.Binary).cast(pl.String)
        return pl.DataFrame([raw, times])
    full, overrides = _polars_schema(ch)
    text = b"\n".join(payloads)
    try:
        # Our flat schemas give the column types; Foxglove's nested messages are uniform
        # per topic, so the first rows suffice to infer them (scanning all is very slow).
        infer = None if ch.schema_name.startswith("planner.") else 100
        df = pl.read_ndjson(
            io.BytesIO(text), schema=full, schema_overrides=overrides, infer_schema_length=infer
        )
    except Exception as exc:  # noqa: BLE001 - name the topic, not polars internals
        raise InputError(
            f"cannot decode JSON messages: {exc}", source=contents.path, field=ch.topic
        ) from exc
    return df.with_columns(times)


def _handle_damage(report: McapReport, on_damage: str) -> None:
    if report.ok or on_damage == "ignore":
        return
    if on_damage == "raise":
        raise McapDamageError(report.describe(), source=report.path)
    warnings.warn(report.describe(), McapDamageWarning, stacklevel=3)


@dataclass
class Recording:
    """A whole log: topics as DataFrames, config, attachments, metadata and the damage
    report. :func:`fuzzygk.recorders.codec.decode_records` rebuilds its stage records.

    Attributes
    ----------
    path : Path
    topics : dict of str -> polars.DataFrame
    config : dict
        The ``fuzzygk.config`` metadata, decoded ({} when the file has none).
    attachments : dict of str -> bytes
    report : McapReport
        What was damaged (``report.ok`` for a sound file).
    metadata : dict of str -> dict of str -> str
        Every metadata record, by name, as written.
    """

    path: Path
    topics: dict[str, pl.DataFrame]
    config: dict
    attachments: dict[str, bytes]
    report: McapReport
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    def topic(self, name: str) -> pl.DataFrame | None:
        """The topic's messages, or None when the file has none."""
        df = self.topics.get(name)
        return df if df is not None and df.height else None


def read_recording(path: str | os.PathLike, *, nested: bool = False) -> Recording:
    """Everything in ``path``; damage is in ``.report`` (no warning)."""
    c = scan(path)
    topics = {c.channels[cid].topic: _decode(c, cid, nested) for cid in c.channels}
    return Recording(Path(path), topics, _config(c), dict(c.attachments), c.report, c.metadata)


def read_topics(
    path: str | os.PathLike, *, on_damage: str = "warn", nested: bool = False
) -> dict[str, pl.DataFrame]:
    """Every topic of ``path`` as a DataFrame (one row per message, plus ``log_time``).

    Parameters
    ----------
    on_damage : {"warn", "raise", "ignore"}
        What to do when part of the file is unreadable: warn with a
        :class:`McapDamageWarning` describing the damage (the default), raise
        :class:`McapDamageError`, or say nothing. Readable messages are returned either way.
    nested : bool
        Decode ``foxglove.SceneUpdate`` topics into nested struct columns (slow: Polars
        parses them at well under 1,000 messages a second). By default they come back as
        a ``json`` string column (decode with ``pl.col("json").str.json_decode()``).
    """
    c = scan(path)
    _handle_damage(c.report, on_damage)
    return {c.channels[cid].topic: _decode(c, cid, nested) for cid in c.channels}


def read_topic(
    path: str | os.PathLike, topic: str, *, on_damage: str = "warn", nested: bool = False
) -> pl.DataFrame:
    """One topic of ``path`` as a DataFrame (see :func:`read_topics`); InputError when the
    file has no such topic."""
    c = scan(path, topics={topic})
    _handle_damage(c.report, on_damage)
    by_topic = c.topics()
    if topic not in by_topic:
        raise InputError(
            f"no topic {topic!r} (topics: {', '.join(sorted(by_topic))})",
            source=str(path),
            field=topic,
        )
    return _decode(c, by_topic[topic], nested)


def _config(c: McapContents) -> dict:
    meta = c.metadata.get(CONFIG_METADATA)
    if meta is None:
        return {}
    out = {}
    for k, v in meta.items():
        try:
            out[k] = json.loads(v)
        except ValueError as exc:
            raise InputError(f"config value is not JSON: {exc}", source=c.path, field=k) from exc
    version = out.get("schema_version", 0)
    if isinstance(version, int) and version > SCHEMA_VERSION:
        raise SchemaVersionError(c.path, CONFIG_METADATA, version, SCHEMA_VERSION)
    return out


def read_config(path: str | os.PathLike) -> dict:
    """The run configuration (metadata ``fuzzygk.config``), values decoded; {} if absent."""
    return _config(scan(path))


def read_attachments(path: str | os.PathLike) -> dict[str, bytes]:
    """Attachment name -> bytes (the scenario file, ``rule_base.toml``)."""
    return dict(scan(path).attachments)


def inspect_file(path: str | os.PathLike) -> McapReport:
    """Only the damage report of ``path``."""
    return scan(path).report


class JsonDecoderFactory:
    """A decoder factory for the mcap package's readers (it has no JSON decoder built in).

    Example::

        reader = mcap.reader.make_reader(f, decoder_factories=[JsonDecoderFactory()])
        for schema, channel, message, obj in reader.iter_decoded_messages(): ...
    """

    def decoder_for(self, message_encoding: str, schema):
        if message_encoding != "json":
            return None
        return json.loads
