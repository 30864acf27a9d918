"""``fuzzygk report``: the command line of :mod:`fuzzygk.viewer.report` (figures and an
HTML page per recording, a comparison page over several)."""

from __future__ import annotations

import argparse
from pathlib import Path

from fuzzygk.viewer.report import FORMATS, report, report_many

#: Bounds of --dpi: a figure at 600 dpi is already about 100 M pixels of PNG.
MIN_DPI, MAX_DPI = 10, 600


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mcap", nargs="+", type=Path, help="MCAP recordings (fuzzygk plan --mcap)")
    p.add_argument("--out", type=Path, required=True, help="directory for the figures and HTML")
    p.add_argument(
        "--threshold",
        type=float,
        default=0.05,
        help="a rule fires when its strength is above this, in [0, 1] (default 0.05)",
    )
    p.add_argument(
        "--dpi",
        type=int,
        default=150,
        help=f"figure resolution, {MIN_DPI} to {MAX_DPI} (default 150)",
    )
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="png",
        help="format of the figure files: png, pdf or svg (the page embeds PNG)",
    )
    p.add_argument("--zoom", action="store_true", help="zoom the path figures to the path")


def check_dpi(dpi) -> int:
    """``--dpi`` within [:data:`MIN_DPI`, :data:`MAX_DPI`] (memory grows with its square).

    Raises
    ------
    InputError
        Naming ``--dpi`` and the range.
    """
    from fuzzygk.checks import check_count
    from fuzzygk.errors import InputError

    v = check_count(dpi, "--dpi", minimum=1)
    if not MIN_DPI <= v <= MAX_DPI:
        raise InputError(f"{v} must be in [{MIN_DPI}, {MAX_DPI}]", field="--dpi")
    return v


def _check_run(args) -> None:
    """Flag values, the recordings and the output folder, before any figure is drawn."""
    from fuzzygk.viewer.report import check_report_paths

    from ._args import check_threshold

    check_dpi(args.dpi)
    check_threshold(args.threshold)
    check_report_paths(args.mcap, args.out, args.format)


def run(args) -> int:
    from ._interrupt import one_interrupt

    with one_interrupt():  # a Ctrl-C inside a Polars query: one KeyboardInterrupt
        return _run(args)


def _run(args) -> int:
    _check_run(args)
    kw = dict(threshold=args.threshold, dpi=args.dpi, on_damage="print", fmt=args.format)
    if len(args.mcap) == 1:
        written = report(args.mcap[0], args.out, zoom=args.zoom, **kw)
    else:
        written = report_many(args.mcap, args.out, zoom=args.zoom, **kw)
    for name, path in written.items():
        print(f"{name:12s} {path}")
    return 0
