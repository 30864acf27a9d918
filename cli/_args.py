"""Argument helpers shared by the subcommands of :mod:`fuzzygk.cli` (a module of its own:
a subcommand module never imports the package that loads it)."""

from __future__ import annotations

from pathlib import Path


def add_json_and_plot_args(p, figure: str) -> None:
    """``--json`` (JSON instead of text) and ``--plot FILE`` (``figure``, in one of
    :data:`fuzzygk.viewer.formats.FIGURE_FORMATS` by the file's
    suffix): the options of every command that prints
    a result and may draw it."""
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument(
        "--plot",
        type=Path,
        metavar="FILE",
        help=f"write {figure}: .png (150 dpi), .pdf or .svg, by the file's suffix",
    )
