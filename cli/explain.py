"""``fuzzygk explain``: the command line of :mod:`fuzzygk.viewer.explain` (why one step
of a recording did what it did, as text, JSON or a rule-viewer figure)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._args import add_json_and_plot_args, check_threshold


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mcap", type=Path, help="the MCAP recording (fuzzygk plan --mcap)")
    p.add_argument("--step", type=int, required=True, help="the step, 1-based as in Table 1")
    add_json_and_plot_args(p, "the rule-viewer figure")
    p.add_argument(
        "--threshold",
        type=float,
        default=0.0,
        help="a rule fired when its strength is above this, in [0, 1] (default 0: any strength)",
    )


def run(args) -> int:
    from ._interrupt import one_interrupt

    with one_interrupt():  # a Ctrl-C inside a Polars query: one KeyboardInterrupt
        return _run(args)


def _run(args) -> int:
    from fuzzygk.jsonout import dumps_strict
    from fuzzygk.viewer.explain import explain, format_text
    from fuzzygk.viewer.formats import FIGURE_FORMATS, suffix_format

    check_threshold(args.threshold)
    if args.plot is not None:
        from fuzzygk.recorders.outputs import check_outputs

        fmt = suffix_format(args.plot, FIGURE_FORMATS, "--plot")
        check_outputs({"--plot": args.plot}, {"the recording being read": args.mcap})
    rec, w = explain(args.mcap, args.step, args.threshold, on_damage="print")
    if args.json:
        out = {"recording": str(args.mcap), "scenario": rec.config.get("scenario_name")}
        print(dumps_strict({**out, **w.as_dict()}, {}))
    else:
        print(format_text(rec, w))
    if args.plot:
        import matplotlib.pyplot as plt

        from fuzzygk.recorders.outputs import atomic
        from fuzzygk.viewer.explain_plot import rule_viewer

        fig = rule_viewer(rec, w)
        try:  # closed, an error or not: pyplot keeps every figure open until it is closed
            with atomic(args.plot, option="--plot") as tmp:
                fig.savefig(tmp, dpi=150, format=fmt)
        finally:
            plt.close(fig)
        if not args.json:
            print(f"\nwrote {args.plot}", file=sys.stderr)
    return 0
