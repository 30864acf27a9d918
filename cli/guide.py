"""``fuzzygk guide``: the search space and the Dijkstra guide sequence of a scenario (paper
section 3), as text or JSON, and a figure with ``--plot``."""

from __future__ import annotations

import sys

from fuzzygk.jsonout import dumps_strict

from ._args import add_failure_args, add_robot_args, add_ros2_args, add_scenario_args
from ._scenario import (
    NO_GUIDE,
    check_scenario_outputs,
    figure_format,
    inputs_of,
    save_figure,
    scenario_of,
)


def add_arguments(p) -> None:
    add_scenario_args(p)
    p.add_argument(
        "--full-graph",
        action="store_true",
        help="build the whole visibility graph (default: only the pairs the search needs; "
        "--plot implies it)",
    )
    add_robot_args(p)
    add_failure_args(p, "--plot")
    add_ros2_args(p)


def _fmt_pt(p):
    return f"({p[0]:.1f}, {p[1]:.1f})"


def run(args) -> int:
    from fuzzygk.stages import build_search_space

    if args.plot is not None:
        figure_format(args.plot)  # before anything is read
    scn = scenario_of(args)
    check_scenario_outputs(scn, args, ("plot",))
    plot_if_failed = _plot_if_failed(scn, args)
    s = build_search_space(
        scn.map.grid,
        scn.robot,
        scn.start,
        scn.goal,
        scn.start_heading,
        full_graph=args.full_graph or args.plot is not None,
    )
    g = s.guide
    out = {
        "scenario": scn.name,
        "boundary_points": int(len(s.boundary.points)),
        "raw_markers": int(len(s.markers.raw)),
        "markers": int(len(s.markers.points)),
        "graph_nodes": int(len(s.graph.nodes)),
        "graph_edges": int(len(s.graph.edges)),
        "pruned_edges": int(s.graph.pruned_edges),
        "complete_graph": bool(s.graph.complete),
        "turning_radius": s.graph.turning_radius,
        "found": bool(g.found),
        "guide_sequence": [[float(a), float(b)] for a, b in g.points],
        "cost": float(g.cost),
        "length": float(g.length),
        "turning_cost": float(g.turning_cost),
        "stage_ms": {k: v * 1e3 for k, v in s.timings.items()},
    }
    if s.unreachable:
        out["reason"] = s.unreachable
    if scn.units == "si" and scn.map_frame is not None:  # metres beside the cells
        from fuzzygk.frames import cells_to_metres

        res = scn.map_frame.resolution
        pts = cells_to_metres(scn.map_frame, [list(p) for p in g.points] or [[0.0, 0.0]])
        out["guide_sequence_m"] = pts.tolist() if len(g.points) else []
        out["length_m"] = out["length"] * res
        out["turning_radius_m"] = out["turning_radius"] * res
    if args.json:
        reasons = dict.fromkeys(("cost", "length", "turning_cost"), s.unreachable or NO_GUIDE)
        print(dumps_strict(out, reasons))
    else:
        print(f"scenario        {scn.name}")
        print(f"boundary points {out['boundary_points']}")
        print(f"markers         {out['markers']} kept of {out['raw_markers']} raw")
        print(
            f"graph           {out['graph_nodes']} nodes, {out['graph_edges']} edges "
            + (
                f"({out['pruned_edges']} visible pairs pruned)"
                if s.graph.complete
                else "(the visible pairs the lazy search found; --full-graph for all)"
            )
        )
        if g.found:
            print(
                f"guide sequence  {len(g.points)} points: "
                + " -> ".join(_fmt_pt(p) for p in g.points)
            )
            print(
                f"cost            {g.cost:.2f} (length {g.length:.2f} + turning price "
                f"{g.turning_cost:.2f}, r = {s.graph.turning_radius:.3f})"
            )
        else:
            print(f"guide sequence  none: {s.unreachable or NO_GUIDE.partition(': ')[2]}")
        if "guide_sequence_m" in out and g.found:
            print(
                f"in metres       {out['length_m']:.3f} m long, r = "
                f"{out['turning_radius_m']:.3f} m: "
                + " -> ".join(f"({x:.2f}, {y:.2f})" for x, y in out["guide_sequence_m"])
            )
        print("stage times     " + ", ".join(f"{k} {v:.2f} ms" for k, v in out["stage_ms"].items()))
    if args.plot:
        from fuzzygk.viewer.plotting import guide_figure

        plot = args.plot if g.found else plot_if_failed
        if plot != args.plot:
            print(
                f"fuzzygk guide: no guide sequence, so {args.plot} is left as it was; this "
                f"run's is {plot} (--overwrite-on-failure replaces {args.plot})",
                file=sys.stderr,
            )
        save_figure(guide_figure(scn, s, zoom=args.zoom), plot)
    return 0 if g.found else 1


def _plot_if_failed(scn, args):
    """Where ``--plot`` goes when no guide sequence is found: beside an existing file
    (checked now, before the search), unless ``--overwrite-on-failure``."""
    if args.plot is None:
        return None
    from fuzzygk.recorders.outputs import check_outputs, failed_output

    where = failed_output(args.plot, overwrite=args.overwrite_on_failure)
    if where != args.plot:
        check_outputs({"--plot": where}, inputs_of(scn, args))
    return where
