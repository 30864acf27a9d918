"""Figure of Table 2: each planner's median length ratio against its median time per plan.

    python -m benchmarks.plot_comparison RUNS.parquet [MORE.parquet ...] [--out docs/comparison.png]

Reads the per-run rows ``fuzzygk bench --out`` writes (one panel per file, titled by its
name), over the successful runs of each planner: the median of ``ratio`` (length driven,
plus the distance left to the goal, over the footprint-aware optimum) against the median
wall time per plan, on a log axis. One marker per planner; kinodynamic planners (those that
keep the turn limit by construction) filled, geometric ones hollow; the marker's size grows
with the planner's success rate (its share of all runs, in the legend).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import polars as pl

from fuzzygk.comparison import registry

REPO = Path(__file__).resolve().parents[1]

MARKERS = "o s ^ D v P X * h < > p d 8 H".split()


def points(rows: pl.DataFrame) -> pl.DataFrame:
    """One row per planner: kind, success rate, median time (ms) and median ratio over its
    successful runs (planners with no success are left out), in registry order."""
    ok = pl.col("success")
    out = (
        rows.group_by("planner")
        .agg(
            pl.col("kind").first(),
            ok.cast(pl.Float64).mean().alias("success_rate"),
            (pl.col("seconds").filter(ok).median() * 1000).alias("time_ms"),
            pl.col("ratio").filter(ok).median().alias("ratio"),
        )
        .drop_nulls(["time_ms", "ratio"])
    )
    order = {name: i for i, name in enumerate(registry.PLANNERS)}
    return (
        out.with_columns(
            pl.col("planner")
            .replace_strict(order, default=len(order), return_dtype=pl.Int64)
            .alias("_o")
        )
        .sort("_o")
        .drop("_o")
    )


def draw(panels: list[tuple[str, pl.DataFrame]], out: Path) -> None:
    """The figure: one panel per (title, rows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(registry.PLANNERS)
    fig, axes = plt.subplots(1, len(panels), figsize=(8.5 * len(panels), 6.0), squeeze=False)
    for ax, (title, rows) in zip(axes[0], panels):
        pts = points(rows)
        for p in pts.iter_rows(named=True):
            i = names.index(p["planner"]) if p["planner"] in names else len(names)
            colour = f"C{i % 10}"
            filled = p["kind"] == "kinodynamic"
            ax.scatter(
                p["time_ms"],
                p["ratio"],
                s=40 + 120 * p["success_rate"],
                marker=MARKERS[i % len(MARKERS)],
                facecolors=colour if filled else "none",
                edgecolors=colour,
                linewidths=1.5,
                label=f"{p['planner']} ({100 * p['success_rate']:.0f} %)",
                zorder=3,
            )
        ax.set_xscale("log")
        ax.set_xlabel("median time per plan (ms, log scale)")
        ax.set_ylabel("median length ratio to the footprint-aware optimum")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(
            fontsize=7,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            title="planner (success)\nfilled: kinodynamic\nhollow: geometric",
            title_fontsize=7,
        )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="per-run rows of fuzzygk bench --out")
    ap.add_argument("--title", action="append", default=[], help="one per file (default: its name)")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "comparison.png")
    args = ap.parse_args(argv)
    titles = args.title + [p.stem for p in args.runs[len(args.title) :]]
    draw([(t, pl.read_parquet(p)) for t, p in zip(titles, args.runs)], args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
