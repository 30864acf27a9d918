"""The default Rerun blueprint of a fuzzygk recording.

Left: the 2-D map (grid, boundary points, markers, graph, guide sequence, robot footprint
and heading). Right: time-series panels (motion, memberships per input, rule firing
strengths), the aggregated output set of the current step, and the event log.
"""

from __future__ import annotations

import rerun.blueprint as rrb


def default_blueprint(input_names: list[str]) -> rrb.Blueprint:
    """The blueprint; ``input_names`` are the entity names of the membership panels."""
    membership_views = [
        rrb.TimeSeriesView(origin=f"/plots/memberships/{name}", name=f"memberships {name}")
        for name in input_names
    ]
    children = [
        rrb.Tabs(
            rrb.TimeSeriesView(origin="/plots/motion/speed", name="speed"),
            rrb.TimeSeriesView(origin="/plots/motion/angle", name="angle"),
            rrb.TimeSeriesView(origin="/plots/motion/turn", name="turn"),
            rrb.TimeSeriesView(origin="/plots/motion/price", name="price"),
            rrb.TimeSeriesView(origin="/plots/motion/clearance", name="clearance"),
            name="motion",
        ),
    ]
    if membership_views:
        children.append(rrb.Tabs(*membership_views, name="memberships"))
    children.append(rrb.TimeSeriesView(origin="/plots/rules", name="rule firing"))
    children.append(
        rrb.Horizontal(
            rrb.Spatial2DView(origin="/fuzzy", name="aggregated output set"),
            rrb.TextLogView(origin="/events", name="events"),
        )
    )
    right = rrb.Vertical(*children)
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Spatial2DView(origin="/map", name="map"), right, column_shares=[3, 2]),
        collapse_panels=True,
    )
