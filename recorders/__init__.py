"""Recorders: sinks for a plan's stage records (:mod:`fuzzygk.records`).

* :class:`McapRecorder` writes the canonical MCAP log; :mod:`fuzzygk.recorders.mcap_reader` reads
  it back into Polars (``read_topics``, ``read_topic``, ``read_config``,
  ``read_attachments``).
* :class:`RerunRecorder` writes a Rerun .rrd with a default blueprint; ``read_rrd`` reads
  it back.

* :mod:`fuzzygk.recorders.ros2_map` reads a map (``nav_msgs/msg/OccupancyGrid``) out of a rosbag2
  bag, :mod:`fuzzygk.recorders.ros2_bag` writes a plan as one (``ros2 bag play`` into RViz) and
  :mod:`fuzzygk.recorders.ros2_info` lists a bag's topics with a second library (``.[ros2]``).

* :mod:`fuzzygk.recorders.codec` holds, for each record kind, its JSON Schema, its MCAP messages and
  its decoding back into the record; both recorders and the viewer go through it.

Both are context managers implementing :class:`fuzzygk.recorder.Recorder`; run them
together with :class:`fuzzygk.recorder.TeeRecorder`. Imports are lazy, so using one does
not import the other's library.
"""

from __future__ import annotations

_EXPORTS = {
    "McapRecorder": "mcap_recorder",
    "read_topics": "mcap_reader",
    "read_topic": "mcap_reader",
    "read_config": "mcap_reader",
    "read_attachments": "mcap_reader",
    "read_recording": "mcap_reader",
    "SchemaVersionError": "mcap_reader",
    "McapDamageWarning": "mcap_reader",
    "RerunRecorder": "rerun_recorder",
    "read_rrd": "rerun_recorder",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'recorders' has no attribute {name!r}")
