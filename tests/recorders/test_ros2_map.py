"""Maps out of rosbag2 bags (fuzzygk.recorders.ros2_map), written by the other library."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzygk.errors import InputError, ScenarioError  # noqa: E402
from fuzzygk.frames import MapFrame, cells_to_metres, heading_to_yaw  # noqa: E402
from fuzzygk.recorders.ros2_map import bag_scenario, read_occupancy_grid  # noqa: E402
from tests.recorders.ros2_maps import occupancy_message, write_map_mcap  # noqa: E402

S = 10**9


def _room(width=30, height=20, wall=-1):
    """(H * W,) int8 OccupancyGrid data, row 0 at the origin: a free room in a border of
    ``wall`` (unknown by default), with an occupied block in the first rows."""
    g = np.full((height, width), wall, dtype=np.int8)
    g[1:-1, 1:-1] = 0
    g[1:4, 20:25] = 100
    return g.ravel()


def test_the_last_map_and_the_map_at_a_time(tmp_path):
    first = occupancy_message(np.zeros(6, np.int8), 3, 2, 0.5, (1.0, 2.0, 0.0), stamp=5 * S)
    second = occupancy_message(np.full(6, 100, np.int8), 3, 2, 0.25, (-1.0, 0.0, 0.0), 9 * S)
    path = write_map_mcap(tmp_path / "m.mcap", [(5 * S, first), (9 * S, second)])
    last = read_occupancy_grid(path)
    assert (last.width, last.height, last.resolution) == (3, 2, 0.25)
    assert last.origin == (-1.0, 0.0, 0.0)
    assert last.data.tolist() == [100] * 6 and last.data.dtype == np.int8
    assert (last.frame_id, last.stamp_ns, last.log_time_ns) == ("map", 9 * S, 9 * S)
    # the recording starts at 5 s: 3.9 s in is before the second map
    early = read_occupancy_grid(path, time=3.9)
    assert early.resolution == 0.5 and early.origin == (1.0, 2.0, 0.0)
    assert read_occupancy_grid(path, time=4.0).resolution == 0.25
    with pytest.raises(InputError, match=r"no map at or before t = -1 s \(the first is at t = 0 s"):
        read_occupancy_grid(path, time=-1.0)


def test_unknown_cells_are_obstacles_and_rows_go_up(tmp_path):
    msg = occupancy_message(_room(), 30, 20, 0.1, (0.0, 0.0, 0.0))
    occ = read_occupancy_grid(write_map_mcap(tmp_path / "room.mcap", [(0, msg)]))
    g = occ.grid_map().grid
    assert g.shape == (20, 30)
    assert g[0].all() and g[-1].all() and g[:, 0].all()  # the unknown border
    assert g[-4:-1, 20:25].all() and not g[-4:-1, 19].any()  # the block: our bottom rows
    assert g[1:-4, 1:-1].sum() == 0
    assert occ.grid_map().resolution == pytest.approx(0.1)


def test_scenario_in_metres_on_a_rotated_map(tmp_path):
    yaw0 = math.radians(30)
    msg = occupancy_message(_room(), 30, 20, 0.5, (2.0, -3.0, yaw0))
    path = write_map_mcap(tmp_path / "rot.mcap", [(0, msg)])
    frame = MapFrame(0.5, (2.0, -3.0, yaw0), 20)
    start_c, goal_c = (7.0, 6.0), (22.0, 11.0)
    start_m, goal_m = cells_to_metres(frame, [start_c, goal_c]).tolist()
    yaw = heading_to_yaw(frame, math.radians(75))
    scn, occ = bag_scenario(
        path,
        start_m,
        goal_m,
        start_heading_deg=math.degrees(yaw),
        robot_overrides={"length": 2, "width": 2},
    )
    np.testing.assert_allclose(scn.start, start_c, atol=1e-9)
    np.testing.assert_allclose(scn.goal, goal_c, atol=1e-9)
    assert scn.start_heading == pytest.approx(math.radians(75), abs=1e-12)
    assert occ.origin[2] == pytest.approx(yaw0, abs=1e-12)
    cells, _ = bag_scenario(
        path, start_c, goal_c, frame="image", robot_overrides={"length": 2, "width": 2}
    )
    assert cells.start == start_c and cells.goal == goal_c


def test_a_rosbag2_folder_in_either_storage(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    stamp = T["builtin_interfaces/msg/Time"](sec=3, nanosec=0)
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    msg = T["nav_msgs/msg/OccupancyGrid"](
        header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="map"),
        info=T["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp, resolution=0.5, width=30, height=20, origin=pose
        ),
        data=_room(),
    )
    for plugin in (StoragePlugin.MCAP, StoragePlugin.SQLITE3):
        bag = tmp_path / plugin.name.lower()
        with Writer(bag, version=8, storage_plugin=plugin) as w:
            c = w.add_connection("/slam/map", msg.__msgtype__, typestore=ts)
            w.write(c, 3 * S, ts.serialize_cdr(msg, msg.__msgtype__))
            w.add_connection("/empty", msg.__msgtype__, typestore=ts)
        occ = read_occupancy_grid(bag, "/slam/map")
        assert occ.data.tolist() == _room().tolist()
        assert (occ.origin, occ.stamp_ns, occ.source) == ((1.0, 2.0, 0.0), 3 * S, str(bag))
        with pytest.raises(InputError, match="topic '/empty' holds no messages"):
            read_occupancy_grid(bag, "/empty")
        with pytest.raises(InputError, match=r"no topic '/map' in the bag; topics: /empty"):
            read_occupancy_grid(bag)


def test_errors_name_the_file_topic_and_problem(tmp_path):
    msg = occupancy_message(_room(), 30, 20)
    path = write_map_mcap(tmp_path / "b.mcap", [(0, msg)], extra_topics=["/chatter"])
    with pytest.raises(
        InputError,
        match=r"b\.mcap.*no topic '/scan'.*/chatter \(std_msgs/msg/String\), "
        r"/map \(nav_msgs/msg/OccupancyGrid\)",
    ):
        read_occupancy_grid(path, "/scan")
    with pytest.raises(
        InputError,
        match="topic '/chatter' has type std_msgs/msg/String, expected nav_msgs/msg/OccupancyGrid",
    ):
        read_occupancy_grid(path, "/chatter")
    with pytest.raises(InputError, match="no such file or folder"):
        read_occupancy_grid(tmp_path / "nope.mcap")
    (tmp_path / "folder").mkdir()
    with pytest.raises(InputError, match="no metadata.yaml"):
        read_occupancy_grid(tmp_path / "folder")
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(InputError, match=r"junk\.mcap: cannot read as MCAP"):
        read_occupancy_grid(tmp_path / "junk.mcap")
    bad = occupancy_message([0, 0, 0, 0, 0], 3, 2)  # 5 values for 6 cells
    with pytest.raises(InputError, match="holds 5 values, but the map is 3 x 2"):
        read_occupancy_grid(write_map_mcap(tmp_path / "short.mcap", [(0, bad)]))
    with pytest.raises(InputError, match="needs --start"):
        bag_scenario(path, None, (1, 1))
    # a start in the unknown border: the error says where, in cells and in metres
    with pytest.raises(
        ScenarioError, match=r"start \(0\.5, 19\.5\) is inside an obstacle.*\(1, 0\) m in the map"
    ):
        bag_scenario(path, (1, 0), (10, 10))
