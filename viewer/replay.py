"""``fuzzygk replay``: an MCAP recording back into Rerun.

The stage records are rebuilt from the MCAP topics (:mod:`fuzzygk.viewer._recording`) and handed
to :class:`fuzzygk.recorders.rerun_recorder.RerunRecorder`, so the replay has the same entities,
timelines and default blueprint as a live recording of the same plan (and, for a whole
replay, the same recording id: ``rerun rrd compare`` finds them equal).

``--steps A:B`` replays steps ``A`` up to but not including ``B`` (Python slice rules,
1-based step numbers as in the paper's Table 1); either end may be left out (``A:``,
``:B``), and a ``B`` past the last recorded step means to the end. The static stages
(map, markers, graph, guide sequence) and the summary are always replayed; events are
kept only for the replayed steps.
"""

from __future__ import annotations

import os

from fuzzygk.errors import InputError


def parse_steps(text: str | None, available: range | None = None) -> range | None:
    """``"A:B"`` -> ``range(A, B)`` (A inclusive, B exclusive), checked.

    Parameters
    ----------
    text : str or None
        ``"A:B"``, ``"A:"`` or ``":B"`` with integers ``1 <= A < B``; None means all.
    available : range, optional
        The steps in the recording; an open end is closed with it, a ``B`` past its end
        is brought back to it, and a range that selects none of them is an error.

    Raises
    ------
    InputError
        Naming ``--steps`` and what is wrong (the recorded range included).
    """
    if text is None:
        return None
    have = (
        f" (the recording has steps {available.start} to {available.stop - 1})"
        if available is not None and len(available)
        else ""
    )
    parts = text.split(":")
    if len(parts) != 2:
        raise InputError(f"{text!r} is not A:B (e.g. 10:50){have}", field="--steps")
    try:
        a = int(parts[0]) if parts[0].strip() else None
        b = int(parts[1]) if parts[1].strip() else None
    except ValueError:
        raise InputError(
            f"{text!r}: A and B must be whole step numbers{have}", field="--steps"
        ) from None
    if a is None and b is None:
        raise InputError(f"{text!r}: give A, B or both{have}", field="--steps")
    lo = available.start if available is not None and len(available) else 1
    hi = available.stop if available is not None and len(available) else None
    a = lo if a is None else a
    if a < 1:
        raise InputError(f"{text!r}: steps start at 1{have}", field="--steps")
    if b is None:
        b = max(hi, a + 1) if hi is not None else a + 1
    if b <= a:
        raise InputError(
            f"{text!r}: B must be greater than A (B is exclusive: {a}:{a + 1} is step {a})",
            field="--steps",
        )
    if available is not None:
        if not range(max(a, available.start), min(b, available.stop)):
            raise InputError(f"{text!r} selects no recorded step{have}", field="--steps")
        b = min(b, available.stop)  # B past the last step: to the end, as ``A:`` is
    return range(a, b)


def replay(
    mcap_path: str | os.PathLike,
    rrd_path: str | os.PathLike,
    *,
    steps: range | None = None,
    on_damage: str = "warn",
    recording_id: str | None = None,
) -> int:
    """Write ``mcap_path`` as a Rerun recording to ``rrd_path``.

    Parameters
    ----------
    steps : range, optional
        Only these step numbers (static stages and the summary are always written).
    on_damage : {"warn", "print", "ignore"}
        See :func:`fuzzygk.viewer._recording.open_recording`.
    recording_id : str, optional
        Default: the live recorder's own (derived from the run configuration).

    Returns
    -------
    int
        The number of steps replayed.
    """
    from fuzzygk.recorders.rerun_recorder import RerunRecorder

    from ._recording import open_recording

    rec = open_recording(mcap_path, on_damage=on_damage, steps_required=True)
    return write_records(rec, rrd_path, steps, recording_id, RerunRecorder)


def write_records(rec, rrd_path, steps, recording_id, recorder_cls) -> int:
    """Write the records of the opened recording ``rec`` (only ``steps``, None: all) with a
    ``recorder_cls`` (:class:`~fuzzygk.recorders.rerun_recorder.RerunRecorder`) to ``rrd_path``;
    returns the number of steps written."""
    from ._recording import all_records

    records = all_records(rec, steps)
    n = 0
    # the recorder's own defaults (dt, flush size): what `fuzzygk plan --rrd` uses live
    with recorder_cls(rrd_path, recording_id=recording_id) as out:
        for r in records:
            out.record(r)
            n += r.kind == "step"
    return n


def recorded_steps(rec) -> range | None:
    """The step numbers the opened recording ``rec`` holds (None: no steps)."""
    df = rec.steps
    if not df.height:
        return None
    return range(int(df["step"].min()), int(df["step"].max()) + 1)
