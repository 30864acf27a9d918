"""Draw the shipped 500 x 500 maps and write their scenario files (run to regenerate).

    python maps/make_maps.py            # writes maps/<name>.png and maps/<name>.yaml
    python maps/make_maps.py --check    # only checks the committed files match

The maps recreate, from the paper's text, the three environments of section 4 (its
figures 4, 8 and 10) and the Montana-Keshari comparison map (figure 11). The paper gives
no coordinates for the obstacles, so the geometry below is ours, drawn with numpy from
literal shapes (no randomness) so that every run gives the same bytes. Each map is then
checked: every gap between two obstacles (or an obstacle and the map's edge) is at least
four robot diagonals wide, the start and goal are at least two diagonals from any drawn
obstacle, and the robot's footprint disc can reach the goal region.

This script is not part of the fuzzygk package; it imports the installed package for the
checks.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from matplotlib.path import Path as PolyPath
from PIL import Image
from scipy import ndimage

from fuzzygk.maps import MAPSERVER_DEFAULTS
from fuzzygk.robot import Robot
from fuzzygk.scenario import footprint_path_exists

HERE = Path(__file__).resolve().parent

SIZE = 500
YY, XX = np.mgrid[0:SIZE, 0:SIZE].astype(np.float64)


# -- drawing primitives: each returns a (SIZE, SIZE) bool mask, True = obstacle --------------------
def rect(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """Cells with x0 <= x < x1 and y0 <= y < y1."""
    m = np.zeros((SIZE, SIZE), dtype=bool)
    m[max(y0, 0) : min(y1, SIZE), max(x0, 0) : min(x1, SIZE)] = True
    return m


def disc(cx: float, cy: float, r: float) -> np.ndarray:
    return (XX - cx) ** 2 + (YY - cy) ** 2 <= r * r


def ellipse(cx: float, cy: float, a: float, b: float, angle_deg: float = 0.0) -> np.ndarray:
    """Semi-axes ``a`` along the direction ``angle_deg`` (from the x axis) and ``b`` across."""
    t = math.radians(angle_deg)
    u = (XX - cx) * math.cos(t) + (YY - cy) * math.sin(t)
    v = -(XX - cx) * math.sin(t) + (YY - cy) * math.cos(t)
    return (u / a) ** 2 + (v / b) ** 2 <= 1.0


def polygon(points: list[tuple[float, float]]) -> np.ndarray:
    """Cells whose centre lies inside the polygon with vertices ``points`` (x, y)."""
    inside = PolyPath(points).contains_points(np.column_stack([XX.ravel(), YY.ravel()]))
    return inside.reshape(SIZE, SIZE)


def arc_band(
    cx: float, cy: float, r_in: float, r_out: float, open_toward_deg: float, open_half_deg: float
) -> np.ndarray:
    """An annulus with a gap: the C-shaped cells with ``r_in <= r <= r_out`` whose direction
    from the centre is more than ``open_half_deg`` from ``open_toward_deg`` (measured from the
    x axis toward +y)."""
    d = np.hypot(XX - cx, YY - cy)
    ang = np.degrees(np.arctan2(YY - cy, XX - cx))
    off = np.abs((ang - open_toward_deg + 180.0) % 360.0 - 180.0)
    return (d >= r_in) & (d <= r_out) & (off > open_half_deg)


def square_ring(cx: int, cy: int, half: int, thick: int, gaps: list[tuple[str, int, int]]):
    """A square ring of lines ``thick`` cells wide whose outer edge is ``half`` cells from
    the centre, minus openings ``(side, centre_offset, width)`` with side in top/bottom/
    left/right and the opening centred ``centre_offset`` cells along that side from the
    side's middle."""
    outer = rect(cx - half, cy - half, cx + half, cy + half)
    inner = rect(cx - half + thick, cy - half + thick, cx + half - thick, cy + half - thick)
    m = outer & ~inner
    for side, offset, width in gaps:
        lo, hi = -width // 2 + offset, width - width // 2 + offset
        if side == "top":
            m &= ~rect(cx + lo, cy - half, cx + hi, cy - half + thick)
        elif side == "bottom":
            m &= ~rect(cx + lo, cy + half - thick, cx + hi, cy + half)
        elif side == "left":
            m &= ~rect(cx - half, cy + lo, cx - half + thick, cy + hi)
        elif side == "right":
            m &= ~rect(cx + half - thick, cy + lo, cx + half, cy + hi)
        else:
            raise ValueError(side)
    return m


def union(masks) -> np.ndarray:
    out = np.zeros((SIZE, SIZE), dtype=bool)
    for m in masks:
        out |= m
    return out


# -- the maps --------------------------------------------------------------------------------------
ROBOT_10 = {"length": 10, "width": 10, "max_speed": 10, "max_acceleration": 3,
            "max_rotation_deg": 60}  # fmt: skip
ROBOT_6 = {"length": 6, "width": 6, "max_speed": 6, "max_acceleration": 2, "max_rotation_deg": 60}

#: Environment 1: ordinary axis-aligned rectangles (x0, y0, x1, y1).
ENV1_RECTS = [
    (170, 0, 240, 60),  # H: top edge, right of the start's open wedge
    (300, 0, 420, 90),  # D: top edge
    (60, 220, 160, 290),  # A: below the straight first run (Table 1 turns at step 21)
    (230, 190, 310, 290),  # B: on the diagonal
    (420, 160, 500, 240),  # E: right edge
    (110, 370, 230, 440),  # F: lower left
    (360, 330, 430, 420),  # C: on the diagonal, before the open area at the goal
    (0, 400, 50, 500),  # G: bottom-left corner
]

#: Environment 2: three concentric square rings of lines around the centre, each with one
#: opening on a different side: (outer half-size, thickness, [(side, offset, width)]).
ENV2_RINGS = [
    (50, 5, [("top", 0, 64)]),
    (117, 5, [("bottom", 0, 70)]),
    (184, 5, [("left", 0, 80)]),
]

#: Environment 3: the local-optimum pocket, a C opening toward the start on the diagonal:
#: (cx, cy, r_in, r_out, opening direction in degrees from +x toward +y, opening half-angle).
ENV3_POCKET = (300, 300, 50, 72, -135, 58)
#: ... and curved-edged obstacles around it: ("disc", cx, cy, r), ("ellipse", cx, cy, a, b,
#: angle), ("blob", [(cx, cy, r), ...]) (overlapping discs).
ENV3_SHAPES = [
    ("ellipse", 136, 52, 32, 7, 21),
    ("disc", 227, 54, 10),
    ("ellipse", 304, 53, 19, 12, 140),
    ("disc", 182, 119, 13),
    ("ellipse", 268, 127, 31, 18, 3),
    ("ellipse", 363, 125, 31, 15, 116),
    ("ellipse", 436, 120, 46, 12, 98),
    ("blob", [(52, 188, 12), (55, 201, 9), (57, 177, 11)]),
    ("ellipse", 127, 197, 36, 13, 67),
    ("ellipse", 386, 205, 17, 15, 172),
    ("disc", 82, 271, 22),
    ("blob", [(168, 284, 19), (177, 266, 10), (181, 269, 11)]),
    ("blob", [(429, 278, 18), (435, 261, 17), (426, 260, 12)]),
    ("ellipse", 54, 354, 16, 13, 154),
    ("blob", [(131, 357, 14), (143, 351, 9), (132, 343, 10)]),
    ("ellipse", 90, 424, 23, 22, 156),
    ("disc", 186, 435, 22),
    ("blob", [(274, 426, 14), (260, 422, 12), (286, 435, 16)]),
    ("ellipse", 430, 416, 34, 31, 90),
]

#: Montana-Keshari style map: assorted rectangles ("rect", x0, y0, x1, y1) and polygons
#: ("poly", [(x, y), ...]).
MK_SHAPES = [
    ("poly", [(97, 124), (130, 109), (153, 141), (130, 172), (96, 160)]),
    ("rect", 338, 149, 369, 176),
    ("rect", 121, 450, 158, 510),
    ("poly", [(147, 348), (89, 364), (79, 306), (132, 290)]),
    ("poly", [(532, 357), (514, 397), (469, 387), (465, 346), (503, 323)]),
    ("rect", 452, -67, 547, 42),
    ("rect", 311, 252, 377, 323),
    ("rect", 301, 455, 385, 527),
    ("rect", -23, 457, 43, 541),
    ("poly", [(210, 203), (223, 242), (183, 232)]),
    ("rect", 218, 354, 248, 409),
    ("rect", 331, -17, 367, 60),
    ("poly", [(-16, 233), (-6, 199), (31, 186), (52, 225), (22, 249)]),
    ("poly", [(443, 220), (448, 184), (485, 175), (507, 205), (482, 233)]),
    ("poly", [(218, 8), (198, 45), (150, 40), (142, -1), (187, -20)]),
]


def draw_shapes(shapes) -> np.ndarray:
    masks = []
    for kind, *args in shapes:
        if kind == "rect":
            masks.append(rect(*args))
        elif kind == "disc":
            masks.append(disc(*args))
        elif kind == "ellipse":
            masks.append(ellipse(*args))
        elif kind == "blob":
            masks.append(union(disc(*c) for c in args[0]))
        elif kind == "poly":
            masks.append(polygon(args[0]))
        else:
            raise ValueError(kind)
    return union(masks)


def env1() -> np.ndarray:
    """Environment 1 of the paper (section 4, figure 4, Table 1): a 500 x 500 map of
    ordinary axis-aligned rectangular obstacles; the robot only needs simple obstacle
    avoidance. Start (10, 10) heading 60 degrees at speed 4, goal (490, 490) with a goal
    region of radius 20, robot 10 x 10, max speed 10, max acceleration 3, max rotation 60
    degrees, all as in the paper. The rectangles are our own layout (the paper gives none);
    the region ahead of the start is open, as Table 1 runs straight at full speed for its
    first 20 steps."""
    return union(rect(*r) for r in ENV1_RECTS)


def env2() -> np.ndarray:
    """Environment 2 of the paper (section 4, figure 8, Table 2): encircling loops built of
    lines; three concentric square rings around the centre, each with one opening on a
    different side (top, bottom, left), so the robot must circle out several times. Start at
    the loops' centre (250, 250), goal (490, 490), as in the paper; robot as in environment
    1. Ring sizes and openings are ours."""
    return union(square_ring(250, 250, half, t, gaps) for half, t, gaps in ENV2_RINGS)


def env3() -> np.ndarray:
    """Environment 3 of the paper (section 4, figure 10): dense curved-edged obstacles
    (discs, ellipses, blobs) and a local-optimum region: a C-shaped obstacle on the straight
    line from start to goal, opening toward the start, which a greedy planner heading at the
    goal walks into. Start (10, 10), goal (490, 490), robot 6 x 6, max speed 6, max
    acceleration 2, max rotation 60 degrees, as in the paper; the shapes are ours."""
    return arc_band(*ENV3_POCKET) | draw_shapes(ENV3_SHAPES)


def mk() -> np.ndarray:
    """In the style of the map of Montana and Keshari (2019) that the paper re-plans in
    section 4 (figure 11): a cluttered field of assorted rectangles and polygons, start in
    the top-left region, goal in the bottom-right. Robot as in environment 1. The paper does
    not reproduce the map's coordinates; this layout is ours."""
    return draw_shapes(MK_SHAPES)


ROBOT_10_GOAL_20 = {**ROBOT_10, "goal_radius": 20}


def scenario_spec(draw, start, heading_deg, speed, goal=(490, 490), robot=ROBOT_10_GOAL_20):
    """One map's scenario: drawn by ``draw``, whose docstring is the description."""
    return {
        "draw": draw,
        "description": " ".join(draw.__doc__.split()),
        "start": list(start),
        "goal": list(goal),
        "start_heading_deg": heading_deg,
        "start_speed": speed,
        "robot": robot,
    }


MAPS = {
    "env1": scenario_spec(env1, (10, 10), heading_deg=60, speed=4),
    "env2": scenario_spec(env2, (250, 250), heading_deg=0, speed=4),
    "env3": scenario_spec(env3, (10, 10), heading_deg=45, speed=2, robot=ROBOT_6),
    "mk": scenario_spec(mk, (40, 40), heading_deg=45, speed=4, goal=(460, 460)),
}


# -- checks ----------------------------------------------------------------------------------------
def narrowest_gap(grid: np.ndarray) -> tuple[float, tuple[int, int]]:
    """Smallest free width between two obstacle components (the map's edge is one of them;
    an obstacle touching the edge joins it): (width in cells, (component a, component b))."""
    occ = np.pad(grid.astype(bool), 1, constant_values=True)
    labels, n = ndimage.label(occ, structure=np.ones((3, 3)))
    best, pair = math.inf, (0, 0)
    for k in range(1, n + 1):
        dist = ndimage.distance_transform_edt(labels != k)
        for j in range(k + 1, n + 1):
            d = float(dist[labels == j].min()) - 1.0  # free cells between the two centres
            if d < best:
                best, pair = d, (k, j)
    return best, pair


def check(name: str, grid: np.ndarray, spec: dict) -> list[str]:
    """Problems with a drawn map (empty list when it is fine)."""
    kw = dict(spec["robot"])
    max_rotation = math.radians(kw.pop("max_rotation_deg"))
    robot = Robot(**kw, max_rotation=max_rotation)
    problems = []
    gap, _ = narrowest_gap(grid)
    if gap < 4 * robot.diagonal:
        problems.append(f"{name}: narrowest gap {gap:.1f} < 4 diagonals {4 * robot.diagonal:.1f}")
    free_edges = np.pad(grid, 1, constant_values=0)  # drawn obstacles only, not the map's edge
    drawn = ndimage.distance_transform_edt(free_edges == 0)[1:-1, 1:-1]
    for key in ("start", "goal"):
        x, y = spec[key]
        if drawn[y, x] < 2 * robot.diagonal:
            problems.append(f"{name}: {key} {drawn[y, x]:.1f} from an obstacle < 2 diagonals")
    if not footprint_path_exists(
        grid, spec["start"], spec["goal"], robot.half_diagonal, robot.goal_region_radius
    ):
        problems.append(f"{name}: no footprint path from start to goal")
    return problems


def scenario_yaml(name: str, spec: dict) -> str:
    import yaml

    doc = {
        "name": name,
        "description": spec["description"],
        "image": f"{name}.png",
        "resolution": 1.0,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": MAPSERVER_DEFAULTS["occupied_thresh"],
        "free_thresh": MAPSERVER_DEFAULTS["free_thresh"],
        "start": spec["start"],
        "goal": spec["goal"],
        "start_heading_deg": spec["start_heading_deg"],
        "start_speed": spec["start_speed"],
        "robot": spec["robot"],
    }
    head = "# Generated by maps/make_maps.py; edit that script, not this file.\n"
    return head + yaml.safe_dump(doc, sort_keys=False, width=90, default_flow_style=None)


def read_png(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im)


def png_bytes(grid: np.ndarray) -> np.ndarray:
    return np.where(grid, 0, 255).astype(np.uint8)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed files")
    ap.add_argument("names", nargs="*", default=list(MAPS))
    args = ap.parse_args(argv)
    failures = []
    for name in args.names:
        spec = MAPS[name]
        grid = spec["draw"]().astype(np.uint8)
        failures += check(name, grid, spec)
        gap, _ = narrowest_gap(grid)
        print(f"{name}: {int(grid.sum())} obstacle cells ({grid.mean():.1%}), narrowest gap "
              f"{gap:.0f} cells")  # fmt: skip
        png, yml = HERE / f"{name}.png", HERE / f"{name}.yaml"
        if args.check:
            same = png.exists() and np.array_equal(read_png(png), png_bytes(grid))
            same = same and yml.exists() and yml.read_text() == scenario_yaml(name, spec)
            if not same:
                failures.append(f"{name}: committed files differ from the script's output")
        else:
            Image.fromarray(png_bytes(grid), mode="L").save(png, optimize=True)
            yml.write_text(scenario_yaml(name, spec))
    for f in failures:
        print("PROBLEM:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
