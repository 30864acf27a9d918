"""What the Rerun recording looks like: classes and colours, the legend, the output axis,
the rule heatmap, the config document.

One class per kind of thing on the map (:data:`CLASSES`), each with its label and colour in
one AnnotationContext at the root, so the map, the legend and the plots agree. Sizes are in
screen units (Rerun's negative radii are UI points), so boundary points and markers stay
visible on a 60-cell map and on a 1,000-cell one alike.
"""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from ._json import dumps
from .why import membership

#: (class id, label, RGBA) of everything drawn; ids 0 and 1 are the grid's own cell values.
CLASSES = (
    (0, "free", (235, 235, 235, 255)),
    (1, "obstacle", (60, 60, 60, 255)),
    (2, "boundary point", (255, 127, 14, 255)),
    (3, "raw marker", (160, 160, 160, 255)),
    (4, "marker", (44, 160, 44, 255)),
    (5, "graph edge", (170, 180, 240, 255)),
    (6, "guide sequence", (230, 171, 2, 255)),
    (7, "start", (0, 150, 136, 255)),
    (8, "goal and goal region", (148, 103, 189, 255)),
    (9, "path so far", (214, 39, 40, 255)),
    (10, "robot", (31, 119, 180, 255)),
    (11, "temporary target", (227, 119, 194, 255)),
    (12, "next guide point", (140, 86, 75, 255)),
    (13, "whole path", (244, 170, 170, 255)),
)
CLASS = {label: cid for cid, label, _ in CLASSES}
COLOR = {label: rgba for _, label, rgba in CLASSES}

#: Radii in UI points (negative: screen units) and draw order (higher on top).
RADIUS = {
    "boundary point": -2.5,
    "raw marker": -1.5,
    "marker": -3.5,
    "graph edge": -0.6,
    "guide sequence": -1.5,
    "guide point": -4.5,
    "start": -8.0,
    "path so far": -2.0,
    "whole path": -1.5,
    "robot": -1.5,
    "temporary target": -6.0,
    "next guide point": -9.0,
}
DRAW_ORDER = {
    "graph edge": 5.0,
    "guide sequence": 10.0,
    "raw marker": 11.0,
    "boundary point": 12.0,
    "marker": 14.0,
    "whole path": 16.0,
    "next guide point": 18.0,
    "guide point": 20.0,
    "path so far": 40.0,
    "robot": 45.0,
    "temporary target": 50.0,
    "start": 55.0,
}


def styles() -> dict[str, object]:
    """Static style of the per-step entities (their data comes step by step)."""
    robot = {"class_ids": CLASS["robot"], "radii": RADIUS["robot"], "show_labels": False}
    robot["draw_order"] = DRAW_ORDER["robot"]

    def points(kind):
        return rr.Points2D.from_fields(
            class_ids=CLASS[kind], radii=RADIUS[kind], draw_order=DRAW_ORDER[kind], show_labels=True
        )

    kind = "path so far"
    return {
        "map/robot/footprint": rr.LineStrips2D.from_fields(**robot),
        "map/robot/heading": rr.Arrows2D.from_fields(**robot),
        "map/robot/position": rr.Points2D.from_fields(**{**robot, "radii": -3.0}),
        "map/path_so_far": rr.LineStrips2D.from_fields(
            class_ids=CLASS[kind],
            radii=RADIUS[kind],
            draw_order=DRAW_ORDER[kind],
            show_labels=False,
        ),
        "map/target": points("temporary target"),
        "map/next_guide_point": points("next guide point"),
        "fuzzy/aggregated": rr.LineStrips2D.from_fields(radii=-2.0, colors=(44, 160, 44)),
        "fuzzy/crisp": rr.LineStrips2D.from_fields(
            radii=-1.5, colors=(214, 39, 40), show_labels=True
        ),
        "rules/cursor": rr.LineStrips2D.from_fields(radii=-1.0, colors=(80, 200, 255)),
    }


def annotation_context() -> rr.AnnotationContext:
    return rr.AnnotationContext(
        [rr.AnnotationInfo(id=c, label=label, color=rgba) for c, label, rgba in CLASSES]
    )


def legend(columns: int = 4) -> rr.Points2D:
    """The legend: one labelled point per class drawn on the map, in a grid of
    ``columns`` columns (see :data:`LEGEND_BOUNDS`)."""
    shown = [c for c, label, _ in CLASSES if label not in ("free", "raw marker")]
    dx, dy = LEGEND_STEP
    pos = [(dx * (i % columns), dy * (i // columns)) for i in range(len(shown))]
    return rr.Points2D(pos, class_ids=shown, radii=-6.0, show_labels=True)


#: Spacing of the legend's grid (x, y) and the bounds its view shows (x range, y range).
LEGEND_STEP = (10.0, 1.6)
LEGEND_BOUNDS = ((-5.0, 36.0), (-1.0, 5.2))


def circle(center, radius: float, n: int = 72) -> np.ndarray:
    """(n + 1, 2) closed polygon approximating a circle."""
    t = np.linspace(0.0, 2.0 * math.pi, n + 1)
    return np.column_stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)])


def output_axis(output: dict, max_rotation_deg: float) -> dict[str, object]:
    """Static entities of the output-set view: its universe as the x axis (ticks labelled
    in degrees of turn) and each output term's membership function, faint.

    The view draws ``(u, -mu)`` so that memberships grow upwards in Rerun's y-down 2-D
    space."""
    lo, hi = (float(v) for v in (output.get("universe") or (-1.0, 1.0))[:2])
    ticks = np.array([lo, 0.5 * (lo + hi), hi])
    labels = [f"{t:+.1f} = {t * max_rotation_deg:+.0f} deg" for t in ticks]
    labels[0] += " (right)"
    labels[-1] += " (left)"
    u = np.linspace(lo, hi, 201)
    terms = output.get("terms") or []
    curves = [np.column_stack([u, -membership(t["mf"], t["params"], u)]) for t in terms]
    peaks = [float(u[np.argmax(-c[:, 1])]) for c in curves]
    heights = [-1.08 - 0.12 * (i % 2) for i in range(len(terms))]
    gray = (150, 150, 150, 160)
    return {
        "fuzzy/axis": rr.LineStrips2D(
            [[(lo, 0.0), (hi, 0.0)], [(lo, -1.0), (hi, -1.0)]],
            radii=-0.8,
            colors=[(200, 200, 200, 255), (110, 110, 110, 255)],
            labels=["universe (turn / max rotation)", "membership 1"],
            show_labels=False,
        ),
        "fuzzy/axis/ticks": rr.Points2D(
            np.column_stack([ticks, np.full(len(ticks), 0.06)]),
            radii=-2.0,
            colors=(200, 200, 200, 255),
            labels=labels,
            show_labels=True,
        ),
        "fuzzy/terms": rr.LineStrips2D(curves, radii=-0.7, colors=gray, show_labels=False),
        "fuzzy/terms/names": rr.Points2D(
            np.column_stack([peaks, heights]),
            radii=-0.5,
            colors=gray,
            labels=[str(t.get("name", "")) for t in terms],
            show_labels=True,
        ),
    }


def heatmap(steps: np.ndarray, strengths: np.ndarray, names) -> dict[str, object]:
    """Static entities of the rule-firing view: an image of rules (rows, rule-base order)
    by steps (columns), strength 0 (dark) to 1 (bright), with the rule names at the left.

    Column ``c`` is centred on x = first step + c; rows are ``row_height`` units tall so
    that the image is about twice as wide as it is high."""
    first, last = int(steps.min()), int(steps.max())
    n_rules = strengths.shape[1]
    img = np.zeros((n_rules, last - first + 1), dtype=np.float32)
    img[:, steps - first] = np.nan_to_num(strengths.T, nan=0.0)
    width = last - first + 1
    row = row_height(width, n_rules)
    ys = (np.arange(n_rules) - 0.3) * row  # a label is drawn just below its point
    return {
        "rules/heatmap": [
            rr.Image(colormap(img)),
            rr.Transform3D(translation=[first - 0.5, 0.0, 0.0], scale=[1.0, row, 1.0]),
        ],
        # the names left of the rows, and one unlabelled point further left: the view fits
        # the points, not their labels
        "rules/names": rr.Points2D(
            np.column_stack([np.full(n_rules, first - 0.5 - 0.05 * width), ys]),
            radii=-0.5,
            colors=(200, 200, 200, 255),
            labels=list(names),
            show_labels=True,
        ),
        "rules/frame": rr.Points2D([(first - 0.5 - 0.1 * width, 0.0)], radii=0.0),
    }


#: Stops of the heatmap's colour map (magma-like: black, purple, red, orange, pale yellow).
_STOPS = np.array(
    [[0, 0, 4], [81, 18, 124], [183, 55, 121], [252, 137, 97], [252, 253, 191]], dtype=np.float64
)


def colormap(v: np.ndarray) -> np.ndarray:
    """(..., 3) uint8 colours of values ``v`` in [0, 1] (NaN as 0)."""
    x = np.clip(np.nan_to_num(v, nan=0.0), 0.0, 1.0) * (len(_STOPS) - 1)
    i = np.minimum(x.astype(np.int64), len(_STOPS) - 2)
    t = (x - i)[..., None]
    return np.round(_STOPS[i] * (1 - t) + _STOPS[i + 1] * t).astype(np.uint8)


def row_height(n_steps: int, n_rules: int) -> float:
    """Height of one rule's row in the heatmap (a step's column is 1 wide): the image is
    0.85 times as high as it is wide, so that in a square view each row is about as tall
    as its name."""
    return max(1.0, 0.85 * n_steps / max(n_rules, 1))


def config_markdown(c) -> str:
    """The run configuration (a RunConfig) as a Markdown document."""
    lines = [f"# {c.scenario_name}", ""]
    lines.append(f"- scenario file: `{c.scenario_path}`; map `{c.map_path}` {c.map_shape}")
    lines.append(f"- start {c.start}, heading {math.degrees(c.start_heading):.1f} deg")
    lines.append(f"- goal {c.goal}; fuzzygk {c.software_version}")
    for title, d in (("Robot", c.robot), ("Planner", c.planner)):
        lines += ["", f"## {title}", ""]
        lines += [f"- {k}: {_short(v)}" for k, v in (d or {}).items()]
    rules = (c.rule_base or {}).get("rules") or []
    lines += ["", f"## Rule base ({len(rules)} rules)", ""]
    lines += [f"- **{r.get('name', '')}** {r.get('text', '')}" for r in rules]
    return "\n".join(lines)


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return dumps(v).decode() if isinstance(v, (dict, list)) else str(v)


def series_colors(n: int) -> list[tuple[int, int, int, int]]:
    """``n`` distinct colours (hues spread by the golden angle)."""
    import colorsys

    out = []
    for i in range(n):
        r, g, b = colorsys.hsv_to_rgb((i * 0.618034) % 1.0, 0.75, 0.95)
        out.append((int(255 * r), int(255 * g), int(255 * b), 255))
    return out
