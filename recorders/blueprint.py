"""The default Rerun blueprint of a fuzzygk recording.

Three columns. Left: the map (grid, boundary points, markers, graph, guide sequence, the
path so far over the whole path, the robot, the temporary target and the guide point it
follows) above its legend. Middle: time series (speed, turn, heading, clearance, path
length) above the fuzzy inference (the rules x steps heatmap first, then the strengths
and the memberships of each input). Right: the aggregated output set of the current step,
the step's explanation, and the event log (or the configuration).
"""

from __future__ import annotations

import rerun.blueprint as rrb


def _series(name: str, *entities: str, legend: bool = True) -> rrb.TimeSeriesView:
    contents = [f"/plots/motion/{e}" for e in entities]
    return rrb.TimeSeriesView(
        origin="/plots/motion",
        contents=contents,
        name=name,
        plot_legend=rrb.PlotLegend(corner="RightBottom", visible=legend),
    )


def _motion() -> rrb.Tabs:
    return rrb.Tabs(
        _series("speed (cells/step)", "speed", "speed_target"),
        _series("turn (deg)", "turn_deg", "fuzzy_turn_deg", "turn_limit_deg"),
        _series("heading (deg)", "heading_deg"),
        _series("clearance (cells)", "clearance"),
        _series("path length (cells)", "price"),
        name="motion",
    )


def _rules(input_names: list[str]) -> rrb.Tabs:
    views = [
        rrb.Spatial2DView(origin="/rules", name="rule firing: rules x steps"),
        rrb.TimeSeriesView(
            origin="/plots/rules",
            name="rule strengths (rules that fired)",
            plot_legend=rrb.PlotLegend(visible=False),
        ),
    ]
    views += [
        rrb.TimeSeriesView(
            origin=f"/plots/memberships/{name}",
            name=f"memberships {name}",
            axis_y=rrb.ScalarAxis(range=(0.0, 1.05)),
            plot_legend=rrb.PlotLegend(corner="RightBottom"),
        )
        for name in input_names
    ]
    return rrb.Tabs(*views, name="fuzzy inference")


def _log() -> rrb.Tabs:
    columns = rrb.TextLogColumns(
        timeline_columns=[
            rrb.encodings.TimelineColumn("step", visible=True),
            rrb.encodings.TimelineColumn("sim_time", visible=False),
        ],
        text_log_columns=[
            rrb.components.TextLogColumn("loglevel", visible=True),
            rrb.components.TextLogColumn("body", visible=True),
            rrb.components.TextLogColumn("entitypath", visible=False),
        ],
    )
    return rrb.Tabs(
        rrb.TextLogView(origin="/events", name="events", columns=columns),
        rrb.TextDocumentView(origin="/config", name="config"),
        name="log",
    )


def default_blueprint(input_names: list[str]) -> rrb.Blueprint:
    """The blueprint; ``input_names`` are the entity names of the membership panels."""
    from .rerun_scene import LEGEND_BOUNDS

    x_range, y_range = LEGEND_BOUNDS
    left = rrb.Vertical(
        rrb.Spatial2DView(origin="/map", name="map"),
        rrb.Spatial2DView(
            origin="/legend",
            name="legend",
            visual_bounds=rrb.VisualBounds2D(x_range=x_range, y_range=y_range),
        ),
        row_shares=[7, 1],
    )
    middle = rrb.Vertical(_motion(), _rules(input_names), row_shares=[1, 2])
    right = rrb.Vertical(
        rrb.Spatial2DView(origin="/fuzzy", name="aggregated output set"),
        rrb.TextDocumentView(origin="/why", name="why this step"),
        _log(),
        row_shares=[2, 3, 2],
    )
    return rrb.Blueprint(
        rrb.Horizontal(left, middle, right, column_shares=[4, 3, 3]),
        rrb.TimePanel(timeline="step", state="collapsed"),
        collapse_panels=True,
    )
