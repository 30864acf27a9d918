"""``fuzzygk replay``: the command line of :mod:`fuzzygk.viewer.replay` (an MCAP recording
back into Rerun: a viewer when there is a display, else ``--rrd FILE``)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from fuzzygk.errors import InputError
from fuzzygk.viewer.replay import parse_steps, recorded_steps, write_records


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


def has_display() -> bool:
    """A display to show the Rerun viewer on."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(args) -> int:
    from ._interrupt import one_interrupt

    with one_interrupt():  # a Ctrl-C inside a Polars query: one KeyboardInterrupt
        return _run(args)


def _run(args) -> int:
    from fuzzygk.recorders.rerun_recorder import RerunRecorder
    from fuzzygk.viewer._recording import open_recording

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
        from fuzzygk.recorders.outputs import check_no_partial, check_outputs
        from fuzzygk.viewer.formats import suffix_format

        suffix_format(rrd, ("rrd",), "--rrd")
        check_outputs({"--rrd": rrd}, {"the recording being read": args.mcap})
        check_no_partial(rrd, "--rrd")
    rec = open_recording(args.mcap, on_damage="print", steps_required=True)
    steps = parse_steps(args.steps, recorded_steps(rec))
    spawn = rrd is None
    if spawn:
        import tempfile

        rrd = Path(tempfile.mkdtemp(prefix="fuzzygk-replay-")) / f"{Path(args.mcap).stem}.rrd"
    n = write_records(rec, rrd, steps, None, RerunRecorder)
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
