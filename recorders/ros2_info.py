"""``ros2 bag info`` without ROS: the topics, types, counts and frames of a rosbag2 bag.

Reads with the *other* library (``mcap`` with ``mcap-ros2-support``'s decoder), not the
``rosbags`` that :mod:`fuzzygk.recorders.ros2_bag` writes with, and decodes every message, so its
table also shows that a second implementation of CDR reads what we wrote::

    python -m fuzzygk.recorders.ros2_info out/          # a rosbag2 folder or an .mcap file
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

__all__ = ["TopicSummary", "bag_files", "bag_topics", "format_info", "main"]

#: The one key of a rosbag2 metadata.yaml.
_INFO = "rosbag2_bagfile_information"


@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag: its type, message count, serialisation and frame."""

    topic: str
    msgtype: str
    count: int
    encoding: str
    frame: str  #: header.frame_id ("parent -> child" for /tf), "-" without a header


def bag_files(path: str | os.PathLike) -> list[Path]:
    """The MCAP files of a rosbag2 folder (its ``metadata.yaml``), or ``[path]``.

    Raises
    ------
    InputError
        Naming the file: no such file, a folder that is not a rosbag2 bag, a
        ``metadata.yaml`` that is cut short, empty or lacks a key, a storage other than MCAP.
    """
    p = Path(path)
    if not p.exists():
        raise InputError("no such file or folder", source=str(p))
    if not p.is_dir():
        check_input_file(p, str(p))  # a FIFO or a device is not opened
        return [p]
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
    if storage != "mcap":
        raise InputError(
            f"storage {short_repr(storage)}, not mcap",
            source=str(meta),
            field=f"{_INFO}.storage_identifier",
        )
    files = [p / Path(name).name for name in names]
    for f in files:
        check_input_file(f, str(f), referenced_by=str(meta))
    return files


def _frame(msg) -> str:
    transforms = getattr(msg, "transforms", None)
    if transforms:
        t = transforms[0]
        return f"{t.header.frame_id} -> {t.child_frame_id}"
    markers = getattr(msg, "markers", None)
    if markers:
        return markers[0].header.frame_id
    header = getattr(msg, "header", None)
    return header.frame_id if header is not None else "-"


def bag_topics(path: str | os.PathLike) -> tuple[list[TopicSummary], int, int]:
    """(topics in order of first appearance, first and last log time in ns)."""
    from mcap.exceptions import EndOfFile
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts: Counter = Counter()
    first: dict[str, tuple[str, str, str]] = {}
    times: list[int] = []
    for file in bag_files(path):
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


def format_info(path: str | os.PathLike) -> str:
    """``ros2 bag info``'s layout: files, duration, message count, one line per topic."""
    topics, t0, t1 = bag_topics(path)
    files = bag_files(path)
    lines = [
        f"Files:             {', '.join(f.name for f in files)}",
        f"Bag size:          {sum(f.stat().st_size for f in files) / 1024:.1f} KiB",
        "Storage id:        mcap",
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
    ap.add_argument("bag", type=Path, help="a rosbag2 folder (MCAP storage) or an .mcap file")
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
