"""``fuzzygk replay``: an MCAP recording back into Rerun.

The stage records are rebuilt from the MCAP topics (:mod:`fuzzygk.viewer._recording`) and handed
to :class:`fuzzygk.recorders.rerun_recorder.RerunRecorder`, so the replay has the same entities,
timelines and default blueprint as a live recording of the same plan (and, for a whole
replay, the same recording id: ``rerun rrd compare`` finds them equal).

``--steps A:B`` replays steps ``A`` up to but not including ``B`` (Python slice rules,
1-based step numbers as in the paper's Table 1); either end may be left out (``A:``,
``:B``). The static stages (map, markers, graph, guide sequence) and the summary are
always replayed; events are kept only for the replayed steps.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from fuzzygk.errors import InputError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mcap", type=Path, help="the MCAP recording (fuzzygk plan --mcap)")
    p.add_argument(
        "--rrd", type=Path, help="write the replay to this .rrd file instead of a viewer"
    )
    p.add_argument(
        "--steps",
        metavar="A:B",
        help="replay steps A (inclusive) to B (exclusive), 1-based; A: or :B for open ends",
    )


def parse_steps(text: str | None, available: range | None = None) -> range | None:
    """``"A:B"`` -> ``range(A, B)`` (A inclusive, B exclusive), checked.

    Parameters
    ----------
    text : str or None
        ``"A:B"``, ``"A:"`` or ``":B"`` with integers ``1 <= A < B``; None means all.
    available : range, optional
        The steps in the recording; an open end is closed with it, and a range that
        selects none of them is an error.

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
    r = range(a, b)
    if available is not None and not range(max(a, available.start), min(b, available.stop)):
        raise InputError(f"{text!r} selects no recorded step{have}", field="--steps")
    return r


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
    return _write(rec, rrd_path, steps, recording_id, RerunRecorder)


def _write(rec, rrd_path, steps, recording_id, recorder_cls) -> int:
    from ._recording import all_records

    records = all_records(rec, steps)
    n = 0
    # the recorder's own defaults (dt, flush size): what `fuzzygk plan --rrd` uses live
    with recorder_cls(rrd_path, recording_id=recording_id) as out:
        for r in records:
            out.record(r)
            n += r.kind == "step"
    return n


def _available(rec) -> range | None:
    df = rec.steps
    if not df.height:
        return None
    return range(int(df["step"].min()), int(df["step"].max()) + 1)


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(args) -> int:
    from fuzzygk.recorders.rerun_recorder import RerunRecorder

    from ._recording import open_recording

    rrd = args.rrd
    if rrd is None and not has_display():
        print(
            "fuzzygk replay: no display to show the Rerun viewer on (DISPLAY and "
            "WAYLAND_DISPLAY are unset): pass --rrd OUT.rrd to write the replay to a file "
            "and open it elsewhere with `rerun OUT.rrd`",
            file=sys.stderr,
        )
        return 2
    if rrd is not None:
        from fuzzygk.recorders.outputs import check_outputs

        check_outputs({"--rrd": rrd}, {"the recording being read": args.mcap})
    rec = open_recording(args.mcap, on_damage="print", steps_required=True)
    steps = parse_steps(args.steps, _available(rec))
    spawn = rrd is None
    if spawn:
        import tempfile

        rrd = Path(tempfile.mkdtemp(prefix="fuzzygk-replay-")) / f"{Path(args.mcap).stem}.rrd"
    n = _write(rec, rrd, steps, None, RerunRecorder)
    if n == 0 or not Path(rrd).is_file():  # never claim a replay that wrote nothing
        raise InputError(f"nothing to replay: {n} steps written, no {rrd}", source=str(args.mcap))
    what = f"{n} steps" + (f" ({steps.start}:{steps.stop})" if steps is not None else "")
    if spawn:
        import subprocess

        subprocess.Popen(  # noqa: S603 - our own interpreter and rerun's viewer
            [sys.executable, "-m", "rerun", str(rrd)],
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
        print(f"replayed {what} of {args.mcap} into the Rerun viewer (from {rrd})")
    else:
        print(f"replayed {what} of {args.mcap} to {rrd}")
    return 0
