"""A plan's bag as a ROS system plays it (fuzzygk.recorders.ros2_bag): the frames, the clock,
the stop and the outcome; and bags of every storage and compression rosbag2 writes, made
here with rosbags' Writer, read by ros2_info and as a plan's map.

The map is a 30 x 21 room whose middle row (row 10) is the same numbers in cells and in
metres (1 m cells, origin (-0.5, -0.5)): the start (3, 10) and goal (26, 10) mean one place
whichever the command line takes them as.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fuzzygk import cli, exitcodes
from fuzzygk.recorders import ros2_info
from fuzzygk.recorders.ros2_bag import TOPICS, write_plan_bag
from fuzzygk.recorders.ros2_map import bag_scenario, read_occupancy_grid

S = 10**9
W, H = 30, 21
START, GOAL = ("3", "10"), ("26", "10")
SMALL = ["--length", "2", "--width", "2"]
#: 2024-01-01 00:00:00 UTC.
T0 = 1_704_067_200


def room(wall: int = -1) -> np.ndarray:
    """(H * W,) OccupancyGrid data, row 0 at the origin: a free room in a border of ``wall``."""
    g = np.full((H, W), wall, dtype=np.int8)
    g[1:-1, 1:-1] = 0
    return g.ravel()


def write_room_bag(path, *, storage="sqlite3", compression="none", frame_id="world", stamp=7 * S):
    """A rosbag2 folder holding the room on /map, written by rosbags' Writer."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    time = T["builtin_interfaces/msg/Time"](sec=stamp // S, nanosec=stamp % S)
    origin = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=-0.5, y=-0.5, z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
    )
    msg = T["nav_msgs/msg/OccupancyGrid"](
        header=T["std_msgs/msg/Header"](stamp=time, frame_id=frame_id),
        info=T["nav_msgs/msg/MapMetaData"](
            map_load_time=time, resolution=1.0, width=W, height=H, origin=origin
        ),
        data=room(),
    )
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
    writer = Writer(path, version=8, storage_plugin=plugin)
    if compression != "none":
        writer.set_compression(
            getattr(CompressionMode, compression.upper()), CompressionFormat.ZSTD
        )
    with writer:
        conn = writer.add_connection("/map", "nav_msgs/msg/OccupancyGrid", typestore=ts)
        writer.write(conn, 2 * S, ts.serialize_cdr(msg, "nav_msgs/msg/OccupancyGrid"))
    return path


def decoded(folder) -> dict[str, list]:
    """topic -> [(log time, message)] of our bag, by rosbags (storage-neutral)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    out: dict[str, list] = {}
    with Reader(folder) as r:
        for c, t, raw in r.messages():
            out.setdefault(c.topic, []).append((t, ts.deserialize_cdr(raw, c.msgtype)))
    return out


def ns(stamp) -> int:
    return stamp.sec * S + stamp.nanosec


def run(capsys, *argv) -> tuple[int, str, str]:
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def room_bags(tmp_path_factory):
    """Every storage and compression: name -> bag folder."""
    root = tmp_path_factory.mktemp("rooms")
    return {
        f"{s}-{c}": write_room_bag(root / f"{s}_{c}", storage=s, compression=c)
        for s in ("sqlite3", "mcap")
        for c in ("none", "message", "file")
    }


# -- bags of every storage and compression ---------------------------------------------------
@pytest.mark.parametrize(
    "name", ["sqlite3-none", "sqlite3-message", "sqlite3-file", "mcap-message", "mcap-file"]
)
def test_ros2_info_reads_sqlite3_and_compressed_bags(room_bags, name, capsys):
    bag = room_bags[name]
    storage, compression = name.split("-")
    assert ros2_info.main([str(bag)]) == exitcodes.DONE
    out = capsys.readouterr().out
    assert f"Storage id:        {storage}" in out
    assert ("Compression:       zstd (" + compression + ")" in out) == (compression != "none")
    assert "Messages:          1" in out
    line = "Topic: /map | Type: nav_msgs/msg/OccupancyGrid | Count:    1 | "
    assert line + "Serialization Format: cdr | Frame: world" in out
    suffix = {"sqlite3": ".db3", "mcap": ".mcap"}[storage] + (".zstd" * (compression == "file"))
    assert f"Files:             {bag.name}_0{suffix}" in out or f"{bag.name}{suffix}" in out


@pytest.mark.parametrize("name", sorted(["sqlite3-none", "sqlite3-message", "mcap-file"]))
def test_a_map_from_each_storage_reads_the_same(room_bags, name):
    occ = read_occupancy_grid(room_bags[name])
    assert (occ.width, occ.height, occ.frame_id, occ.stamp_ns) == (W, H, "world", 7 * S)
    np.testing.assert_array_equal(occ.data, room())


def test_a_db3_file_is_read_as_its_bag(room_bags, tmp_path, capsys):
    bag = room_bags["sqlite3-none"]
    (db3,) = bag.glob("*.db3")
    assert ros2_info.main([str(db3)]) == exitcodes.DONE
    assert "Storage id:        sqlite3" in capsys.readouterr().out
    occ = read_occupancy_grid(db3)
    assert occ.source == str(bag)
    # as a plan's map: the bag it belongs to, not "unknown map format"
    code, out, err = run(capsys, "plan", db3, "--start", *START, "--goal", *GOAL, *SMALL, "--json")
    assert code == exitcodes.DONE, err
    assert json.loads(out)["steps"] > 1
    # a .db3 that lost its metadata.yaml, and a compressed storage file alone: one line each
    lone = tmp_path / "lone.db3"
    lone.write_bytes(db3.read_bytes())
    (zstd,) = room_bags["mcap-file"].glob("*.zstd")
    for path, says in (
        (lone, "a sqlite3 storage file with no metadata.yaml beside it: give the rosbag2 bag"),
        (zstd, "a zstd-compressed storage file: give the rosbag2 bag folder it is in"),
    ):
        assert ros2_info.main([str(path)]) == exitcodes.USAGE
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and says in err and "Traceback" not in err
        code, _, err = run(capsys, "plan", path, "--start", *START, "--goal", *GOAL)
        assert code == exitcodes.USAGE and says in err and err.count("\n") == 1


def test_a_compression_rosbags_cannot_read_is_one_line(room_bags, tmp_path, capsys):
    import shutil

    bag = shutil.copytree(room_bags["sqlite3-message"], tmp_path / "lz4")
    meta = bag / "metadata.yaml"
    meta.write_text(meta.read_text().replace("compression_format: zstd", "compression_format: lz4"))
    assert ros2_info.main([str(bag)]) == exitcodes.USAGE
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "compression 'lz4' cannot be read: only zstd" in err


# -- a plan's bag: frames, clock, stop, outcome ----------------------------------------------
@pytest.fixture(scope="module")
def room_plan(room_bags, tmp_path_factory):
    """(result, occupancy, bag folder) of a plan on the sqlite3 room, at T0, 0.25 s a step."""
    scn, occ = bag_scenario(
        room_bags["sqlite3-none"],
        (3, 10),
        (26, 10),
        robot_overrides={"length": 2, "width": 2, "period": 0.25},
    )
    from fuzzygk.planner import plan

    res = plan(scn)
    out = write_plan_bag(
        tmp_path_factory.mktemp("plans") / "room", res, occupancy=occ, start_ns=T0 * S
    )
    return res, occ, out


def test_the_tree_clock_and_period_of_a_plan_on_a_bag(room_plan):
    res, occ, out = room_plan
    got = decoded(out)
    n, step = len(res.table), 250_000_000
    assert res.success and n > 1 and set(got) == set(TOPICS)
    # the input's frame (world) is the map frame; its stamp (7 s) is /map's
    ((t, m),) = got["/map"]
    assert (t, m.header.frame_id, ns(m.header.stamp)) == (T0 * S, "world", 7 * S)
    np.testing.assert_array_equal(np.asarray(m.data), room())  # unknown stays -1
    ((_, static),) = got["/tf_static"]
    assert [(s.header.frame_id, s.child_frame_id) for s in static.transforms] == [("world", "odom")]
    # each step at T0 + (k - 1) * 0.25 s: odom -> base_link, /odom, /clock
    times = [T0 * S + k * step for k in range(n)]
    assert [t for t, _ in got["/tf"]] == times == [t for t, _ in got["/odom"]]
    assert [t for t, _ in got["/clock"]] == [*times, times[-1] + step]
    for (_, tf), (_, od), (_, tw) in zip(got["/tf"], got["/odom"], got["/cmd_vel"], strict=False):
        (tr,) = tf.transforms
        assert (tr.header.frame_id, tr.child_frame_id) == ("odom", "base_link")
        assert tr.transform.translation.x == od.pose.pose.position.x
        assert od.twist.twist.linear.x == tw.linear.x
    speeds = [tw.linear.x for _, tw in got["/cmd_vel"]]
    np.testing.assert_allclose(speeds[:-1], res.table.speed * 1.0 / 0.25, atol=1e-12)
    assert got["/cmd_vel"][-1] == (times[-1] + step, got["/cmd_vel"][-1][1])
    assert speeds[-1] == 0.0 and got["/cmd_vel"][-1][1].angular.z == 0.0
    rviz = (out / "room.rviz").read_text()
    assert "Fixed Frame: world" in rviz


def test_frames_start_time_and_a_failed_plan_from_the_command_line(room_bags, tmp_path, capsys):
    bag = tmp_path / "failed"
    code, out, err = run(
        capsys,
        "plan",
        room_bags["mcap-none"],
        "--start",
        *START,
        "--goal",
        *GOAL,
        *SMALL,
        "--max-steps",
        "2",
        "--rows",
        "0",
        "--ros2-bag",
        bag,
        "--map-frame",
        "site",
        "--odom-frame",
        "wheel_odom",
        "--base-frame",
        "robot",
        "--bag-start-time",
        str(T0),
    )
    assert code == exitcodes.NOT_DONE, err  # the exit code of a failed plan, bag or not
    got = decoded(bag)
    ((t, static),) = got["/tf_static"]
    (tr,) = static.transforms
    assert (t, tr.header.frame_id, tr.child_frame_id) == (T0 * S, "site", "wheel_odom")
    ((_, tf), *_) = got["/tf"]
    assert (tf.transforms[0].header.frame_id, tf.transforms[0].child_frame_id) == (
        "wheel_odom",
        "robot",
    )
    assert got["/map"][0][1].header.frame_id == "site"  # --map-frame names /map's frame too
    assert got["/odom"][0][1].child_frame_id == "robot"
    end = got["/clock"][-1][0]
    ((t, log),) = got["/rosout"]
    assert (t, log.level) == (end, 40)  # ERROR
    assert log.msg.startswith("plan failed: ") and "FAILURE" in out
    ((t, diag),) = got["/diagnostics"]
    (status,) = diag.status
    assert (t, status.level) == (end, 2)  # ERROR
    values = {kv.key: kv.value for kv in status.values}
    assert values["success"] == "false" and values["reason"] in log.msg
    assert got["/cmd_vel"][-1] == (end, got["/cmd_vel"][-1][1])
    assert got["/cmd_vel"][-1][1].linear.x == 0.0


@pytest.mark.parametrize(
    ("flags", "says"),
    [
        (["--map-frame", "/map"], "field '--map-frame'"),
        (["--odom-frame", "base_link"], "field '--odom-frame'"),
        (["--base-frame", "a b"], "field '--base-frame'"),
        (["--bag-start-time", "nan"], "field '--bag-start-time'"),
        (["--bag-start-time", "-1"], "field '--bag-start-time'"),
        (["--bag-start-time", "1e10"], "field '--bag-start-time'"),
    ],
)
def test_bad_frames_and_start_times_are_refused_before_planning(flags, says, tmp_path, capsys):
    from tests.conftest import MAPS

    bag = tmp_path / "bag"
    code, out, err = run(capsys, "plan", MAPS / "env1.yaml", "--ros2-bag", bag, *flags)
    assert code == exitcodes.USAGE and says in err and err.count("\n") == 1, err
    assert out == "" and not bag.exists()


def test_bag_flags_need_a_bag(capsys):
    from tests.conftest import MAPS

    code, out, err = run(capsys, "plan", MAPS / "env1.yaml", "--odom-frame", "odom2")
    assert code == exitcodes.USAGE and "--odom-frame applies to --ros2-bag only" in err
    assert out == ""


def test_a_map_server_map_keeps_unknown_yaw_and_is_sized_in_its_rviz(tmp_path, capsys):
    """A map_server YAML: /map carries its -1 cells and origin yaw; the RViz config in the
    bag is sized from its 0.05 m cells and the robot's footprint."""
    from PIL import Image

    grey = np.full((H, W), 205, dtype=np.uint8)  # unknown (p = 0.196..0.65)
    grey[1:-1, 1:-1] = 254  # free
    grey[5, 10:20] = 0  # occupied
    Image.fromarray(grey, mode="L").save(tmp_path / "room.pgm")
    yaw = 0.5
    (tmp_path / "room.yaml").write_text(
        f"image: room.pgm\nresolution: 0.05\norigin: [1.0, 2.0, {yaw}]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    bag = tmp_path / "bag"
    code, _, err = run(
        capsys,
        "plan",
        tmp_path / "room.yaml",
        "--start",
        "3",
        "10",
        "--goal",
        "26",
        "10",
        *SMALL,
        "--rows",
        "0",
        "--ros2-bag",
        bag,
        "--bag-start-time",
        str(T0),
    )
    assert code in (exitcodes.DONE, exitcodes.NOT_DONE), err
    ((_, m),) = decoded(bag)["/map"]
    data = np.asarray(m.data, dtype=np.int8).reshape(H, W)
    want = np.where(grey == 205, -1, np.where(grey == 0, 100, 0))
    np.testing.assert_array_equal(data, np.flipud(want))
    q = m.info.origin.orientation
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(yaw, abs=1e-12)
    assert (m.info.origin.position.x, m.info.origin.position.y) == (1.0, 2.0)
    assert ns(m.header.stamp) == T0 * S
    import yaml

    doc = yaml.safe_load((bag / "bag.rviz").read_text())
    displays = {d["Name"]: d for d in doc["Visualization Manager"]["Displays"]}
    assert displays["Plan"]["Line Width"] == pytest.approx(0.05)
    assert displays["Guide sequence"]["Line Width"] == pytest.approx(0.075)
    assert displays["Robot pose"]["Shaft Length"] == pytest.approx(0.8 * 2 * 0.05)
    assert displays["TF"]["Marker Scale"] == pytest.approx(2 * 2 * 0.05)
    assert doc["Visualization Manager"]["Views"]["Current"]["Scale"] == pytest.approx(800 / 1.5)
