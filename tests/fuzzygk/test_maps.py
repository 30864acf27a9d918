"""Map loaders on tiny hand-made files with exact expected grids, and on the real MovingAI maps."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from fuzzygk.errors import InputError, MapError
from fuzzygk.maps import GridMap, MovingAIScenario, grid_sha256, load_map, load_movingai_scen

#: 3 x 4 grey image: 0 and 127 are obstacle (< 128), 128 and 255 free.
GREY = np.array([[0, 255, 128, 127], [255, 255, 255, 0], [10, 200, 255, 255]], dtype=np.uint8)
GREY_OCC = np.array([[1, 0, 0, 1], [0, 0, 0, 1], [1, 0, 0, 0]], dtype=np.uint8)


def write_map(path, rows, height=None, width=None, header=None):
    h = len(rows) if height is None else height
    w = len(rows[0]) if width is None else width
    head = header if header is not None else f"type octile\nheight {h}\nwidth {w}\nmap\n"
    path.write_text(head + "\n".join(rows) + "\n")
    return path


# -- GridMap ---------------------------------------------------------------------------------
def test_gridmap_properties_and_hash():
    g = np.array([[0, 1, 0], [0, 0, 0]], dtype=np.uint8)
    m = GridMap(grid=g, source=None, name="t")
    assert (m.height, m.width) == (2, 3)
    assert m.sha256 == grid_sha256(g)
    # shape is part of the hash: same bytes, other shape, other hash
    assert m.sha256 != grid_sha256(g.reshape(3, 2))
    assert m.in_bounds(0, 0) and m.in_bounds(2.5, 1.5) and m.in_bounds(-0.5, -0.5)
    assert not m.in_bounds(3.0, 0) and not m.in_bounds(0, -0.6)
    assert not m.grid.flags.writeable
    g[0, 0] = 1  # the map keeps its own copy
    assert m.grid[0, 0] == 0
    assert m == GridMap(grid=np.array([[0, 1, 0], [0, 0, 0]]), name="t")


def test_gridmap_rejects_non_2d():
    with pytest.raises(MapError, match="2-D"):
        GridMap(grid=np.zeros(5, dtype=np.uint8))


# -- images ----------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".png", ".pgm", ".bmp"])
def test_image_grey_threshold(tmp_path, suffix):
    p = tmp_path / f"m{suffix}"
    Image.fromarray(GREY, mode="L").save(p)
    m = load_map(p)
    np.testing.assert_array_equal(m.grid, GREY_OCC)
    assert m.grid.dtype == np.uint8
    assert m.source == str(p) and m.name == "m"


def test_rgb_image_converted_to_grey(tmp_path):
    rgb = np.zeros((2, 2, 3), dtype=np.uint8)
    rgb[0, 1] = (255, 255, 255)
    rgb[1, 0] = (255, 0, 0)  # luma 76: obstacle
    rgb[1, 1] = (0, 255, 0)  # luma 150: free
    p = tmp_path / "c.ppm"
    Image.fromarray(rgb, mode="RGB").save(p)
    np.testing.assert_array_equal(load_map(p).grid, [[1, 0], [1, 0]])


def test_upscale_image(tmp_path):
    p = tmp_path / "u.png"
    Image.fromarray(np.array([[0, 255]], dtype=np.uint8), mode="L").save(p)
    np.testing.assert_array_equal(load_map(p, upscale=2).grid, [[1, 1, 0, 0], [1, 1, 0, 0]])


def test_corrupt_image(tmp_path):
    p = tmp_path / "bad.png"
    p.write_bytes(b"\x89PNG\r\n\x1a\nnot really a png")
    with pytest.raises(MapError, match="cannot read image") as e:
        load_map(p)
    assert str(p) in str(e.value)
    assert e.value.__cause__ is not None


# -- npy -------------------------------------------------------------------------------------
def test_npy_bool_and_int(tmp_path):
    a = np.array([[True, False], [False, False]])
    np.save(tmp_path / "b.npy", a)
    np.save(tmp_path / "i.npy", a.astype(np.int64))
    np.save(tmp_path / "f.npy", a.astype(np.float32))
    for name in ("b", "i", "f"):
        np.testing.assert_array_equal(load_map(tmp_path / f"{name}.npy").grid, [[1, 0], [0, 0]])


def test_npy_errors(tmp_path):
    np.save(tmp_path / "3d.npy", np.zeros((2, 2, 2)))
    with pytest.raises(MapError, match=r"must be 2-D .*\(2, 2, 2\)") as e:
        load_map(tmp_path / "3d.npy")
    assert "3d.npy" in str(e.value)
    np.save(tmp_path / "v.npy", np.array([[0, 2]]))
    with pytest.raises(MapError, match="only 0 and 1; found 2 at row 0, column 1"):
        load_map(tmp_path / "v.npy")
    (tmp_path / "junk.npy").write_bytes(b"garbage bytes")
    with pytest.raises(MapError, match="cannot read .npy") as e:
        load_map(tmp_path / "junk.npy")
    assert "junk.npy" in str(e.value)


def test_no_free_cell(tmp_path):
    np.save(tmp_path / "full.npy", np.ones((3, 3), dtype=np.uint8))
    with pytest.raises(MapError, match="no free cell") as e:
        load_map(tmp_path / "full.npy")
    assert "full.npy" in str(e.value)


# -- map_server yaml -------------------------------------------------------------------------
def write_mapserver(tmp_path, grey, **keys):
    Image.fromarray(np.asarray(grey, dtype=np.uint8), mode="L").save(tmp_path / "img.pgm")
    lines = ["image: img.pgm"] + [f"{k}: {v}" for k, v in keys.items()]
    (tmp_path / "m.yaml").write_text("\n".join(lines) + "\n")
    return tmp_path / "m.yaml"


def test_mapserver_thresholds(tmp_path):
    # p = (255 - grey) / 255: 255 -> 0, 200 -> 0.216, 150 -> 0.41, 0 -> 1
    path = write_mapserver(
        tmp_path,
        [[255, 200, 150, 0]],
        resolution=0.05,
        origin="[-1.5, 2.0, 0.0]",
        occupied_thresh=0.65,
        free_thresh=0.3,
    )
    m = load_map(path)
    # 255 and 200 free (p < 0.3); 150 unknown -> obstacle; 0 occupied
    np.testing.assert_array_equal(m.grid, [[0, 0, 1, 1]])
    assert m.resolution == 0.05 and m.origin == (-1.5, 2.0)
    assert m.name == "m" and m.source == str(path)


def test_mapserver_negate(tmp_path):
    # negate: p = grey / 255: 0 -> free, 40 -> 0.157 free, 255 -> occupied
    path = write_mapserver(tmp_path, [[0, 40, 255], [100, 0, 0]], negate=1, free_thresh=0.196)
    np.testing.assert_array_equal(load_map(path).grid, [[0, 0, 1], [1, 0, 0]])


def test_mapserver_image_relative_to_yaml_and_upscale(tmp_path, monkeypatch):
    sub = tmp_path / "sub"
    sub.mkdir()
    path = write_mapserver(sub, [[255, 0]], resolution=1.0)
    monkeypatch.chdir(tmp_path)  # the image must be found beside the yaml, not in the cwd
    m = load_map(path, upscale=3)
    np.testing.assert_array_equal(m.grid, np.repeat(np.repeat([[0, 1]], 3, 0), 3, 1))
    assert m.resolution == pytest.approx(1 / 3)


def test_mapserver_errors(tmp_path):
    path = write_mapserver(tmp_path, [[255, 0]], free_thresh=0.9, occupied_thresh=0.5)
    with pytest.raises(MapError, match="free_thresh") as e:
        load_map(path)
    assert "m.yaml" in str(e.value)
    (tmp_path / "m.yaml").write_text("image: missing.png\nresolution: 1\n")
    with pytest.raises(MapError, match="file not found") as e:
        load_map(tmp_path / "m.yaml")
    assert "missing.png" in str(e.value) and "m.yaml" in str(e.value)
    (tmp_path / "m.yaml").write_text("resolution: 1\n")
    with pytest.raises(MapError, match="no 'image' key"):
        load_map(tmp_path / "m.yaml")
    (tmp_path / "m.yaml").write_text("image: img.pgm\nresolution: fast\n")
    with pytest.raises(MapError, match="resolution must be a finite number") as e:
        load_map(tmp_path / "m.yaml")
    assert e.value.field == "resolution"


# -- MovingAI .map ---------------------------------------------------------------------------
def test_movingai_map_exact(tmp_path):
    p = write_map(tmp_path / "t.map", [".@G", "TS.", "OW."])
    np.testing.assert_array_equal(load_map(p).grid, [[0, 1, 0], [1, 0, 0], [1, 1, 0]])


def test_movingai_map_upscale(tmp_path):
    p = write_map(tmp_path / "t.map", [".@", ".."])
    expected = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 0, 0], [0, 0, 0, 0]]
    np.testing.assert_array_equal(load_map(p, upscale=2).grid, expected)


def test_movingai_unknown_character(tmp_path):
    p = write_map(tmp_path / "t.map", ["...", ".X."])
    with pytest.raises(MapError, match=r"unknown map character 'X' at line 6, column 2") as e:
        load_map(p)
    assert "t.map" in str(e.value)


def test_movingai_inconsistent_sizes(tmp_path):
    p = write_map(tmp_path / "short.map", ["...", ".."], width=3)
    with pytest.raises(MapError, match="row 1 has 2 characters, header says width 3") as e:
        load_map(p)
    assert "short.map" in str(e.value) and "line 6" in str(e.value)
    p = write_map(tmp_path / "few.map", ["...", "..."], height=3)
    with pytest.raises(MapError, match="height 3 but the file has 2 map rows"):
        load_map(p)
    p = write_map(tmp_path / "many.map", ["...", "...", "..."], height=2)
    with pytest.raises(MapError, match="more map rows"):
        load_map(p)
    p = write_map(tmp_path / "hdr.map", ["..."], header="type octile\nheight 1\nmap\n")
    with pytest.raises(MapError, match="no 'width' line"):
        load_map(p)


def test_movingai_all_blocked(tmp_path):
    p = write_map(tmp_path / "wall.map", ["@@", "TT"])
    with pytest.raises(MapError, match="no free cell") as e:
        load_map(p)
    assert "wall.map" in str(e.value)


# -- generic file errors ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["gone.png", "gone.map", "gone.npy", "gone.yaml"])
def test_missing_file(tmp_path, name):
    with pytest.raises(MapError, match="file not found") as e:
        load_map(tmp_path / name)
    assert name in str(e.value)


@pytest.mark.parametrize("name", ["e.png", "e.map", "e.npy", "e.yaml"])
def test_empty_file(tmp_path, name):
    (tmp_path / name).write_bytes(b"")
    with pytest.raises(MapError, match="empty") as e:
        load_map(tmp_path / name)
    assert name in str(e.value)


def test_unknown_suffix_and_bad_upscale(tmp_path):
    (tmp_path / "m.txt").write_text("...")
    with pytest.raises(MapError, match="unknown map format '.txt'"):
        load_map(tmp_path / "m.txt")
    p = write_map(tmp_path / "t.map", [".."])
    with pytest.raises(MapError, match="upscale must be an integer >= 1"):
        load_map(p, upscale=0)


# -- MovingAI .scen --------------------------------------------------------------------------
def test_scen_version_1_tabs(tmp_path):
    p = tmp_path / "a.scen"
    p.write_text(
        "version 1\n"
        "3\tmy map.map\t64\t32\t1\t2\t60\t30\t75.5\n"
        "0\tmy map.map\t64\t32\t0\t0\t1\t1\t1.41421\n\n"
    )
    s = load_movingai_scen(p)
    assert s == [
        MovingAIScenario(3, "my map.map", 64, 32, (1, 2), (60, 30), 75.5),
        MovingAIScenario(0, "my map.map", 64, 32, (0, 0), (1, 1), 1.41421),
    ]


def test_scen_version_1_0_spaces(tmp_path):
    p = tmp_path / "b.scen"
    p.write_text("version 1.0\n0 maps/x.map 10 10 1 1 8 8  9.89949\n1   x.map 10 10 0 9 9 0 12\n")
    s = load_movingai_scen(p)
    assert s[0] == MovingAIScenario(0, "maps/x.map", 10, 10, (1, 1), (8, 8), 9.89949)
    assert s[1].start == (0, 9) and s[1].goal == (9, 0) and s[1].optimal_length == 12.0


@pytest.mark.parametrize(
    "line, problem",
    [
        ("0\tm.map\t10\t10\t1\t1\t8\n", "expected 9 fields"),
        ("0\tm.map\t10\t10\t1\tone\t8\t8\t3\n", "start_y must be an integer"),
        ("0\tm.map\t10\t10\t1\t1\t8\t8\tfar\n", "optimal_length must be a number"),
        ("0\tm.map\t10\t10\t1\t1\t10\t8\t3\n", r"goal \(10, 8\) lies outside the 10 x 10 map"),
    ],
)
def test_scen_bad_line(tmp_path, line, problem):
    p = tmp_path / "bad.scen"
    p.write_text("version 1\n0\tm.map\t10\t10\t1\t1\t8\t8\t9.9\n" + line)
    with pytest.raises(InputError, match=problem) as e:
        load_movingai_scen(p)
    assert "bad.scen" in str(e.value) and "line 3" in str(e.value)


def test_scen_empty_and_missing(tmp_path):
    (tmp_path / "e.scen").write_text("\n\n")
    with pytest.raises(InputError, match="empty"):
        load_movingai_scen(tmp_path / "e.scen")
    with pytest.raises(InputError, match="file not found"):
        load_movingai_scen(tmp_path / "none.scen")


# -- the real MovingAI benchmark maps --------------------------------------------------------
REAL = {  # name: width, height, number of .scen entries, first entry
    "Berlin_1_256": (256, 256, 1010, (26, "Berlin_1_256.map", (143, 219), (46, 200), 104.87005768)),
    "arena2": (281, 209, 929, (0, "maps/dao/arena2.map", (100, 41), (98, 44), 3.82843)),
    "den312d": (65, 81, 1000, (16, "den312d.map", (61, 40), (8, 14), 66.69848480)),
    "room-64-64-8": (64, 64, 1000, (18, "room-64-64-8.map", (10, 58), (42, 14), 72.04163055)),
}


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_movingai(movingai, name):
    width, height, entries, first = REAL[name]
    m = load_map(movingai / f"{name}.map")
    assert (m.width, m.height) == (width, height)
    assert 0 < m.grid.sum() < m.grid.size
    scen = load_movingai_scen(movingai / f"{name}.scen")
    assert len(scen) == entries
    s = scen[0]
    assert (s.bucket, s.map_name, s.start, s.goal) == first[:4]
    assert s.optimal_length == pytest.approx(first[4])
    assert (s.width, s.height) == (width, height)
    # every scenario's start and goal are passable cells of the map
    starts = np.array([e.start for e in scen])
    goals = np.array([e.goal for e in scen])
    assert not m.grid[starts[:, 1], starts[:, 0]].any()
    assert not m.grid[goals[:, 1], goals[:, 0]].any()
