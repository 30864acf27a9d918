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

__all__ = ["TopicSummary", "bag_files", "bag_topics", "format_info", "main"]


@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag: its type, message count, serialisation and frame."""

    topic: str
    msgtype: str
    count: int
    encoding: str
    frame: str  #: header.frame_id ("parent -> child" for /tf), "-" without a header


def bag_files(path: str | os.PathLike) -> list[Path]:
    """The MCAP files of a rosbag2 folder (its ``metadata.yaml``), or ``[path]``."""
    p = Path(path)
    if not p.is_dir():
        return [p]
    import yaml

    meta = yaml.safe_load((p / "metadata.yaml").read_text(encoding="utf-8"))
    info = meta["rosbag2_bagfile_information"]
    if info["storage_identifier"] != "mcap":
        raise ValueError(f"{p}: storage {info['storage_identifier']!r}, not mcap")
    return [p / Path(name).name for name in info["relative_file_paths"]]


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
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts: Counter = Counter()
    first: dict[str, tuple[str, str, str]] = {}
    times: list[int] = []
    for file in bag_files(path):
        with open(file, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for schema, channel, message, msg in reader.iter_decoded_messages():
                counts[channel.topic] += 1
                times.append(message.log_time)
                if channel.topic not in first:
                    first[channel.topic] = (schema.name, channel.message_encoding, _frame(msg))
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
    print(format_info(args.bag))
    return 0


if __name__ == "__main__":
    sys.exit(main())
