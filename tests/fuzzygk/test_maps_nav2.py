"""map_server maps as nav2's map_server reads them (fuzzygk.maps.mapserver_image): the
occupancy values of each mode, alpha, colour, negate, and the origin's yaw.

Expected values are worked by hand from nav2_map_server's map_io.cpp (loadMapFromFile):
shade = mean of the channels / 255 (alpha averaged in for trinary), p = 1 - shade.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from fuzzygk.errors import MapError
from fuzzygk.maps import GridMap, load_map, make_gridmap


def write(tmp_path, pixels, pil_mode, **keys):
    """A map_server YAML beside a PNG of ``pixels`` in Pillow mode ``pil_mode``."""
    Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode=pil_mode).save(tmp_path / "m.png")
    lines = ["image: m.png", "resolution: 0.5"] + [f"{k}: {v}" for k, v in keys.items()]
    (tmp_path / "m.yaml").write_text("\n".join(lines) + "\n")
    return tmp_path / "m.yaml"


def test_trinary_averages_alpha_in(tmp_path):
    # (grey, alpha): white opaque, white transparent (shade 0.75, p 0.25: unknown), black
    # transparent (shade 0: occupied), white half transparent (shade 0.8755: free)
    path = write(tmp_path, [[[255, 255], [255, 0], [0, 0], [255, 128]]], "LA")
    m = load_map(path)
    assert m.occupancy.tolist() == [[0, -1, 100, 0]]
    assert m.grid.tolist() == [[0, 1, 1, 0]]  # unknown is an obstacle to the planner


def test_trinary_averages_the_alpha_of_opaque_pixels_too(tmp_path):
    # nav2 averages alpha in whenever the image has it: opaque grey 205 (unknown in a PGM)
    # has shade (3 * 205 + 255) / 1020 = 0.853, p 0.147: free; opaque black 0.25: occupied
    rgba = [[[205, 205, 205, 255], [0, 0, 0, 255]]]
    assert load_map(write(tmp_path, rgba, "RGBA")).occupancy.tolist() == [[0, 100]]


def test_trinary_without_alpha_is_the_grey_rule(tmp_path):
    # p = (255 - grey) / 255: 254 free, 205 and 200 (p 0.216) unknown, 0 occupied
    path = write(tmp_path, [[254, 205, 0, 200]], "L")
    assert load_map(path).occupancy.tolist() == [[0, -1, 100, -1]]


def test_scale_makes_every_pixel_not_opaque_unknown(tmp_path):
    rgba = [[[255, 255, 255, 255], [255, 255, 255, 254], [0, 0, 0, 0], [128, 128, 128, 255]]]
    m = load_map(write(tmp_path, rgba, "RGBA", mode="scale"))
    # 128 opaque: p = 0.49804, rint((p - 0.196) / (0.65 - 0.196) * 100) = rint(66.53) = 67
    assert m.occupancy.tolist() == [[0, -1, -1, 67]]
    assert m.grid.tolist() == [[0, 1, 1, 1]]


def test_raw_takes_the_value_and_ignores_alpha_and_negate(tmp_path):
    la = [[[0, 0], [50, 255], [100, 10], [101, 255], [255, 255]]]
    m = load_map(write(tmp_path, la, "LA", mode="raw", negate=1))
    assert m.occupancy.tolist() == [[0, 50, 100, -1, -1]]
    assert m.grid.tolist() == [[0, 1, 1, 1, 1]]  # free: value / 100 < free_thresh 0.196


def test_colour_is_the_mean_of_red_green_and_blue(tmp_path):
    # pure green: mean 85 (p 0.667, occupied) where a luma grey (150, p 0.41) is unknown
    m = load_map(write(tmp_path, [[[0, 255, 0], [255, 255, 255]]], "RGB"))
    assert m.occupancy.tolist() == [[100, 0]]


def test_negate_and_a_transparent_palette_colour(tmp_path):
    im = Image.fromarray(np.array([[0, 1, 2]], dtype=np.uint8), mode="P")
    im.putpalette([0, 0, 0, 0, 0, 0, 255, 255, 255] + [0] * 759)
    im.save(tmp_path / "m.png", transparency=0)
    (tmp_path / "m.yaml").write_text("image: m.png\nnegate: 1\n")
    # negate: p = shade. Black transparent: shade 0, free; black opaque: shade 0.25 (its alpha
    # averaged in), unknown; white opaque: shade 1, occupied
    assert load_map(tmp_path / "m.yaml").occupancy.tolist() == [[0, -1, 100]]


def test_origin_yaw_is_kept_and_upscaled_values_follow(tmp_path):
    path = write(tmp_path, [[254, 205]], "L", origin="[1.0, 2.0, 0.75]")
    m = load_map(path, upscale=2)
    assert (m.origin, m.yaw, m.resolution) == ((1.0, 2.0), 0.75, 0.25)
    assert m.occupancy.tolist() == [[0, 0, -1, -1], [0, 0, -1, -1]]
    assert not m.occupancy.flags.writeable
    assert m != make_gridmap(m.grid, source=m.source, resolution=0.25, origin=(1.0, 2.0), name="m")


def test_a_grid_map_checks_its_yaw_and_occupancy():
    g = np.zeros((2, 2), dtype=np.uint8)
    assert GridMap(g).yaw == 0.0 and GridMap(g).occupancy is None
    with pytest.raises(MapError, match="origin yaw must be a finite number"):
        GridMap(g, yaw=float("nan"))
    with pytest.raises(MapError, match="occupancy must be integers of the grid's shape"):
        GridMap(g, occupancy=np.zeros((3, 2), dtype=np.int8))
    with pytest.raises(MapError, match=r"occupancy values must be -1 \(unknown\) .. 100"):
        GridMap(g, occupancy=np.full((2, 2), 101))
