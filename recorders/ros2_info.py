"""``ros2 bag info`` without ROS: the topics, types, counts and frames of a rosbag2 bag.

An MCAP bag (a folder of MCAP storage, or one ``.mcap`` file) is read with the *other*
library (``mcap`` with ``mcap-ros2-support``'s decoder), not the ``rosbags`` that
:mod:`fuzzygk.recorders.ros2_bag` writes with, and every message decoded, so its table also
shows that a second implementation of CDR reads what we wrote. A folder of sqlite3 storage
(``.db3``), or one compressed with zstd (each message, or each file: ``.mcap.zstd``,
``.db3.zstd``), is read with ``rosbags``, which reads those; a ``.db3`` file stands for the
bag folder it is in::

    python -m fuzzygk.recorders.ros2_info out/          # a rosbag2 folder or an .mcap file
    python -m fuzzygk.recorders.ros2_info rec/rec_0.db3 # the bag rec/
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from fuzzygk import exitcodes
from fuzzygk.checks import check_input_file, short_repr
from fuzzygk.errors import InputError
from fuzzygk.maps import read_yaml_mapping

__all__ = [
    "BagLayout",
    "TopicSummary",
    "bag_files",
    "bag_folder",
    "bag_layout",
    "bag_topics",
    "format_info",
    "main",
]

#: The one key of a rosbag2 metadata.yaml.
_INFO = "rosbag2_bagfile_information"
#: The storages and compressions ``rosbags`` reads (rosbag2's own identifiers).
STORAGES = ("mcap", "sqlite3")
COMPRESSIONS = ("zstd",)


@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag: its type, message count, serialisation and frame."""

    topic: str
    msgtype: str
    count: int
    encoding: str
    frame: str  #: header.frame_id ("parent -> child" for /tf), "-" without a header


@dataclass(frozen=True)
class BagLayout:
    """What a bag is made of, from its ``metadata.yaml`` (or an ``.mcap`` file's name)."""

    path: Path  #: the folder, or the one .mcap file
    storage: str  #: rosbag2's storage identifier: mcap or sqlite3
    compression_mode: str  #: "" (none), "message" or "file"
    compression_format: str  #: "" or zstd
    files: tuple[Path, ...]  #: the storage files

    @property
    def second_reader(self) -> bool:
        """Whether the other library (mcap) reads it: MCAP storage, not compressed."""
        return self.storage == "mcap" and not self.compression_mode


def bag_folder(path: str | os.PathLike) -> Path:
    """``path``, or for a ``.db3`` file the bag folder it belongs to (its folder, which
    holds the ``metadata.yaml`` naming it).

    Raises
    ------
    InputError
        A ``.db3`` file with no ``metadata.yaml`` beside it: one line saying to give the
        bag's folder (a storage file alone does not say its topics' QoS or compression).
    """
    p = Path(path)
    if p.suffix.lower() != ".db3" or p.is_dir():
        return p
    if not p.exists():
        raise InputError("no such file or folder", source=str(p))
    check_input_file(p, str(p))
    if not os.path.lexists(p.parent / "metadata.yaml"):
        raise InputError(
            "a sqlite3 storage file with no metadata.yaml beside it: give the rosbag2 bag "
            "folder it came from (ros2 bag reindex makes a lost metadata.yaml again)",
            source=str(p),
        )
    return p.parent


def bag_layout(path: str | os.PathLike) -> BagLayout:
    """The :class:`BagLayout` of a rosbag2 folder, a ``.db3`` file in one, or an ``.mcap``
    file.

    Raises
    ------
    InputError
        Naming the file: no such file, a folder that is not a rosbag2 bag, a
        ``metadata.yaml`` that is cut short, empty or lacks a key, a storage or compression
        that cannot be read (one line saying which and what can), a storage file that is
        missing or no regular file.
    """
    p = bag_folder(path)
    if not p.exists():
        raise InputError("no such file or folder", source=str(p))
    if not p.is_dir():
        check_input_file(p, str(p))  # a FIFO or a device is not opened
        if p.name.lower().endswith(".zstd"):
            raise InputError(
                "a zstd-compressed storage file: give the rosbag2 bag folder it is in (its "
                "metadata.yaml says how it was compressed)",
                source=str(p),
            )
        return BagLayout(p, "mcap", "", "", (p,))
    meta = p / "metadata.yaml"
    if not os.path.lexists(meta):
        raise InputError("a folder, but not a rosbag2 bag (no metadata.yaml)", source=str(p))
    doc = read_yaml_mapping(meta, str(meta), error=InputError)
    info = doc.get("rosbag2_bagfile_information")
    if not isinstance(info, dict):
        raise InputError("not rosbag2 metadata (cut short?)", source=str(meta), field=_INFO)
    storage, names = info.get("storage_identifier"), info.get("relative_file_paths")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise InputError(
            f"must be a list of file names, got {short_repr(names)} (cut short?)",
            source=str(meta),
            field=f"{_INFO}.relative_file_paths",
        )
    if storage not in STORAGES:
        raise InputError(
            f"storage {short_repr(storage)} cannot be read: only {' and '.join(STORAGES)}",
            source=str(meta),
            field=f"{_INFO}.storage_identifier",
        )
    mode = info.get("compression_mode") or ""
    fmt = info.get("compression_format") or ""
    if mode not in ("", "none", "message", "file") or not isinstance(fmt, str):
        raise InputError(
            f"compression mode {short_repr(mode)} cannot be read: only none, message or file",
            source=str(meta),
            field=f"{_INFO}.compression_mode",
        )
    mode = "" if mode == "none" else mode
    if mode and fmt not in COMPRESSIONS:
        raise InputError(
            f"compression {short_repr(fmt)} cannot be read: only {', '.join(COMPRESSIONS)}",
            source=str(meta),
            field=f"{_INFO}.compression_format",
        )
    files = tuple(p / Path(name).name for name in names)
    for f in files:
        check_input_file(f, str(f), referenced_by=str(meta))
    return BagLayout(p, storage, mode, fmt if mode else "", files)


def bag_files(path: str | os.PathLike) -> list[Path]:
    """The storage files of a rosbag2 folder (its ``metadata.yaml``), or ``[path]`` for an
    ``.mcap`` file (:func:`bag_layout`)."""
    return list(bag_layout(path).files)


def _frame(msg) -> str:
    transforms = getattr(msg, "transforms", None)
    if transforms:
        t = transforms[0]
        return f"{t.header.frame_id} -> {t.child_frame_id}"
    markers = getattr(msg, "markers", None)
    if markers:
        return markers[0].header.frame_id or "-"
    header = getattr(msg, "header", None)
    return (header.frame_id or "-") if header is not None else "-"


def bag_topics(path: str | os.PathLike) -> tuple[list[TopicSummary], int, int]:
    """(topics in order of first appearance, first and last log time in ns)."""
    layout = bag_layout(path)
    if not layout.second_reader:
        return _rosbags_topics(layout)
    return _mcap_topics(layout)


def _mcap_topics(layout: BagLayout) -> tuple[list[TopicSummary], int, int]:
    """:func:`bag_topics` of MCAP storage files, by mcap and mcap_ros2."""
    from mcap.exceptions import EndOfFile
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts: Counter = Counter()
    first: dict[str, tuple[str, str, str]] = {}
    times: list[int] = []
    for file in layout.files:
        try:
            with open(file, "rb") as f:
                reader = make_reader(f, decoder_factories=[DecoderFactory()])
                for schema, channel, message, msg in reader.iter_decoded_messages():
                    counts[channel.topic] += 1
                    times.append(message.log_time)
                    if channel.topic not in first:
                        first[channel.topic] = (schema.name, channel.message_encoding, _frame(msg))
        except Exception as exc:  # noqa: BLE001 - a file mcap cannot read or decode is bad input
            why = str(exc) or type(exc).__name__
            if isinstance(exc, EndOfFile):
                why = "the file ends before its last record (cut short?)"
            raise InputError(f"cannot read as MCAP: {why}", source=str(file)) from exc
    topics = [
        TopicSummary(t, msgtype, counts[t], encoding, frame)
        for t, (msgtype, encoding, frame) in first.items()
    ]
    return topics, min(times, default=0), max(times, default=0)


def _rosbags_topics(layout: BagLayout) -> tuple[list[TopicSummary], int, int]:
    """:func:`bag_topics` of a sqlite3 or compressed bag folder, by rosbags (which
    decompresses); a message of a type rosbags does not know, and whose definition the bag
    does not hold, shows its frame as ``?``."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    counts: Counter = Counter()
    first: dict[str, tuple[str, str, str]] = {}
    times: list[int] = []
    store = get_typestore(Stores.ROS2_HUMBLE)
    try:
        with Reader(layout.path) as reader:
            for c in reader.connections:
                if c.msgtype not in store.types and c.msgdef and c.msgdef[1]:
                    try:
                        store.register(get_types_from_msg(c.msgdef[1], c.msgtype))
                    except Exception:  # noqa: BLE001, S110 - a definition we cannot parse: "?"
                        pass
            for c, t, raw in reader.messages():
                counts[c.topic] += 1
                times.append(t)
                if c.topic not in first:
                    encoding = getattr(c.ext, "serialization_format", "cdr")
                    frame = "?"
                    if encoding == "cdr" and c.msgtype in store.types:
                        frame = _frame(store.deserialize_cdr(raw, c.msgtype))
                    first[c.topic] = (c.msgtype, encoding, frame)
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - rosbags' (and its decompressor's) any failure
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(
            f"cannot read the {layout.storage} bag: {why}", source=str(layout.path)
        ) from exc
    topics = [
        TopicSummary(t, msgtype, counts[t], encoding, frame)
        for t, (msgtype, encoding, frame) in first.items()
    ]
    return topics, min(times, default=0), max(times, default=0)


def format_info(path: str | os.PathLike) -> str:
    """``ros2 bag info``'s layout: files, duration, message count, one line per topic."""
    layout = bag_layout(path)
    topics, t0, t1 = bag_topics(layout.path)
    files = layout.files
    lines = [
        f"Files:             {', '.join(f.name for f in files)}",
        f"Bag size:          {sum(f.stat().st_size for f in files) / 1024:.1f} KiB",
        f"Storage id:        {layout.storage}",
    ]
    if layout.compression_mode:
        lines.append(f"Compression:       {layout.compression_format} ({layout.compression_mode})")
    lines += [
        f"Duration:          {(t1 - t0) / 1e9:.3f} s",
        f"Messages:          {sum(t.count for t in topics)}",
        "Topic information:",
    ]
    w = max((len(t.topic) for t in topics), default=0)
    v = max((len(t.msgtype) for t in topics), default=0)
    for t in topics:
        lines.append(
            f"  Topic: {t.topic:<{w}} | Type: {t.msgtype:<{v}} | Count: {t.count:>4} | "
            f"Serialization Format: {t.encoding} | Frame: {t.frame}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fuzzygk.recorders.ros2_info", description=__doc__)
    ap.add_argument(
        "bag",
        type=Path,
        help="a rosbag2 folder (MCAP or sqlite3 storage, zstd compression or none), a .db3 "
        "file in one, or an .mcap file",
    )
    args = ap.parse_args(argv)
    try:
        text = format_info(args.bag)
    except InputError as exc:
        print(f"{ap.prog}: error: {exc}", file=sys.stderr)
        return exitcodes.USAGE
    except KeyboardInterrupt:
        return exitcodes.INTERRUPTED
    try:
        print(text, flush=True)
    except BrokenPipeError:  # e.g. `... | head`
        sys.stderr.close()
    except OSError as exc:  # a full disk or /dev/full
        print(f"{ap.prog}: error: cannot write the standard output: {exc}", file=sys.stderr)
        return exitcodes.OUTPUT
    return exitcodes.DONE


if __name__ == "__main__":
    sys.exit(main())
