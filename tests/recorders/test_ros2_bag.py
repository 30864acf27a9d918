"""Plans as rosbag2 bags (fuzzygk.recorders.ros2_bag), read back by the other library.

The bags are written through ``rosbags`` and read here with ``mcap`` and
``mcap-ros2-support``'s CDR decoder, message by message; the map bag of the acceptance test
is written by ``mcap_ros2.writer`` and read by ``rosbags``' deserialiser.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fuzzygk import cli  # noqa: E402
from fuzzygk.frames import (  # noqa: E402
    MapFrame,
    cells_to_metres,
    grid_to_occupancy,
    heading_to_yaw,
)
from fuzzygk.planner import plan  # noqa: E402
from fuzzygk.recorders.ros2_bag import TOPICS, write_plan_bag  # noqa: E402
from fuzzygk.recorders.ros2_info import format_info  # noqa: E402
from fuzzygk.recorders.ros2_map import bag_scenario  # noqa: E402
from tests.conftest import MAPS  # noqa: E402
from tests.recorders.ros2_maps import ENV1_M, env1_bag  # noqa: E402

#: The rest of env1's scenario (beside ENV1_M) as flags.
ENV1_REST = ["--start-speed", "4", "--goal-radius", "20"]
#: The bags' start (2023-11-14 22:13:20 UTC): a fixed one, so the bytes are the same each run.
START = 1_700_000_000 * 10**9


@pytest.fixture(scope="module")
def env1_map_bag(tmp_path_factory):
    return env1_bag(tmp_path_factory.mktemp("ros2") / "env1_map.mcap")


def _env1_scenario(bag):
    """(scenario, occupancy) of env1 from its map bag: ENV1_M and ENV1_REST as arguments."""
    return bag_scenario(
        bag,
        (10.5, 489.5),
        (490.5, 9.5),
        start_heading_deg=-30,
        start_speed=4,
        robot_overrides={"goal_radius": 20},
    )


def _cli_table(capsys, *argv) -> list[dict]:
    """The paper's columns of ``plan --json``'s table (a plan in metres has SI ones too)."""
    from fuzzygk.cli.plan import TABLE_COLUMNS

    assert cli.main(["plan", *map(str, argv), "--json"]) == 0
    table = json.loads(capsys.readouterr().out)["table"]
    return [{name: row[name] for name, _, _ in TABLE_COLUMNS} for row in table]


def test_a_bag_of_env1_plans_the_steps_of_env1_yaml(env1_map_bag, capsys):
    """The acceptance test: env1's map as an OccupancyGrid (written by mcap_ros2), start and
    goal in metres, gives maps/env1.yaml's step table, every column."""
    from_png = _cli_table(capsys, MAPS / "env1.yaml")
    from_bag = _cli_table(capsys, env1_map_bag, *ENV1_M, *ENV1_REST)
    assert len(from_bag) == len(from_png) > 20
    assert from_bag == from_png
    scn, _ = _env1_scenario(env1_map_bag)
    want, got = plan(MAPS / "env1.yaml").table, plan(scn).table
    for name, col in want.columns().items():
        if col.dtype.kind == "f":
            np.testing.assert_allclose(getattr(got, name), col, rtol=0, atol=1e-9, err_msg=name)
        else:
            np.testing.assert_array_equal(getattr(got, name), col, err_msg=name)


@pytest.fixture(scope="module")
def env1_written(env1_map_bag, tmp_path_factory):
    """(plan result, the bag folder written from env1's map bag)."""
    scn, occ = _env1_scenario(env1_map_bag)
    res = plan(scn)
    out = write_plan_bag(
        tmp_path_factory.mktemp("out") / "env1_plan", res, occupancy=occ, start_ns=START
    )
    return res, out


def _decoded(folder) -> dict[str, list]:
    """topic -> [(log time, decoded message)] by mcap + mcap_ros2, not rosbags."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    files = list(folder.glob("*.mcap"))
    assert [f.name for f in files] == [f"{folder.name}.mcap"]
    out: dict[str, list] = {}
    with open(files[0], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, message, msg in reader.iter_decoded_messages():
            assert (schema.encoding, channel.message_encoding) == ("ros2msg", "cdr")
            assert schema.name == TOPICS[channel.topic]
            out.setdefault(channel.topic, []).append((message.log_time, msg))
    return out


def _ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


def _xy_yaw(pose):
    q = pose.orientation
    assert (q.x, q.y) == (0.0, 0.0)
    return pose.position.x, pose.position.y, 2 * math.atan2(q.z, q.w)


def test_written_bag_read_back_by_the_other_library(env1_written):
    res, out = env1_written
    got = _decoded(out)
    n = len(res.table)
    assert {t: len(v) for t, v in got.items()} == {
        "/clock": n + 1,
        "/tf_static": 1,
        "/map": 1,
        "/plan": 1,
        "/guide": 1,
        "/markers": 1,
        "/robot_pose": n,
        "/odom": n,
        "/cmd_vel": n + 1,
        "/tf": n,
        "/rosout": 1,
        "/diagnostics": 1,
    }
    step = 100_000_000  # the robot's period, 0.1 s
    end = START + n * step  # a step after the last; step 1, the start, is at START
    frame = MapFrame(1.0, (0.0, 0.0, 0.0), 500)
    xy = cells_to_metres(frame, np.column_stack([res.table.x, res.table.y]))
    yaw = heading_to_yaw(frame, res.table.angle)
    # /map: the map as read, row 0 at the origin
    ((t, m),) = got["/map"]
    assert (t, m.header.frame_id, m.info.width, m.info.height) == (START, "map", 500, 500)
    assert _ns(m.header.stamp) == 0  # the input bag's stamp (0) kept, not START
    assert m.info.resolution == 1.0 and m.info.origin.position.x == 0.0
    np.testing.assert_array_equal(
        np.asarray(m.data, np.int8), grid_to_occupancy(res.scenario.map.grid)
    )
    # /plan and /robot_pose: every step in metres, yaw counter-clockwise
    plan_poses = [_xy_yaw(p.pose) for p in got["/plan"][0][1].poses]
    np.testing.assert_allclose(plan_poses, np.column_stack([xy, yaw]), atol=1e-12)
    for k, (t, p) in enumerate(got["/robot_pose"]):
        assert t == START + k * step == _ns(p.header.stamp)
        assert p.header.frame_id == "map"
        np.testing.assert_allclose(_xy_yaw(p.pose), [*xy[k], yaw[k]], atol=1e-12)
    # the start pose of env1 by hand: (10.5, 489.5) heading -30 deg
    assert _xy_yaw(got["/robot_pose"][0][1].pose) == pytest.approx((10.5, 489.5, math.radians(-30)))
    # /cmd_vel: m/s and rad/s over a 100 ms step, then zero: the robot stops
    for k, (_, tw) in enumerate(got["/cmd_vel"][:n]):
        assert tw.linear.x == pytest.approx(res.table.speed[k] * 10.0, abs=1e-12)
        assert tw.angular.z == pytest.approx(res.table.turn[k] * 10.0, abs=1e-12)
    t, stop = got["/cmd_vel"][-1]
    assert t == end and (stop.linear.x, stop.angular.z) == (0.0, 0.0)
    # /clock: each step, then the end, each equal to its log time
    clock = got["/clock"]
    assert [t for t, _ in clock] == [START + k * step for k in range(n + 1)]
    assert all(_ns(c.clock) == t for t, c in clock)
    # /tf_static: map -> odom, the identity; /tf: odom -> base_link at the poses (REP 105)
    ((t, static),) = got["/tf_static"]
    (tr,) = static.transforms
    assert (t, tr.header.frame_id, tr.child_frame_id) == (START, "map", "odom")
    r, q = tr.transform.translation, tr.transform.rotation
    assert (r.x, r.y, r.z, q.x, q.y, q.z, q.w) == (0, 0, 0, 0, 0, 0, 1)
    for k, (_, tf) in enumerate(got["/tf"]):
        (tr,) = tf.transforms
        assert (tr.header.frame_id, tr.child_frame_id) == ("odom", "base_link")
        assert (tr.transform.translation.x, tr.transform.translation.y) == pytest.approx(xy[k])
    # /odom: the pose in odom (= map) and the step's twist in base_link
    for k, (t, od) in enumerate(got["/odom"]):
        assert (od.header.frame_id, od.child_frame_id) == ("odom", "base_link")
        assert t == _ns(od.header.stamp) == START + k * step
        np.testing.assert_allclose(_xy_yaw(od.pose.pose), [*xy[k], yaw[k]], atol=1e-12)
        assert od.twist.twist.linear.x == pytest.approx(res.table.speed[k] * 10.0, abs=1e-12)
        assert od.twist.twist.angular.z == pytest.approx(res.table.turn[k] * 10.0, abs=1e-12)
    # /rosout and /diagnostics: the outcome, at the end
    ((t, log),) = got["/rosout"]
    assert (t, _ns(log.stamp), log.level, log.name) == (end, end, 20, "fuzzygk")  # INFO
    assert log.msg.startswith(f"plan succeeded: {res.reason}") and res.success
    ((t, diag),) = got["/diagnostics"]
    (status,) = diag.status
    assert (t, status.level, status.name) == (end, 0, "fuzzygk: plan")  # OK
    assert {kv.key: kv.value for kv in status.values}["steps"] == str(n)
    # /guide: the guide sequence in metres
    guide = [_xy_yaw(p.pose)[:2] for p in got["/guide"][0][1].poses]
    np.testing.assert_allclose(guide, cells_to_metres(frame, res.search.guide.points), atol=1e-12)


def test_markers_hold_every_stage(env1_written):
    res, out = env1_written
    ((_, arr),) = _decoded(out)["/markers"]
    by_ns = {m.ns: m for m in arr.markers}
    assert list(by_ns) == ["boundary_points", "markers", "graph", "footprints", "goal_region"]
    assert [m.id for m in arr.markers] == [0, 1, 2, 3, 4]
    s = res.search
    assert len(by_ns["boundary_points"].points) == len(s.boundary.points)
    assert by_ns["boundary_points"].type == 8  # POINTS
    assert len(by_ns["markers"].points) == len(s.markers.points)
    assert len(by_ns["graph"].points) == 2 * len(s.graph.edges)
    assert len(by_ns["footprints"].points) == 8 * len(res.table)
    goal = by_ns["goal_region"]
    assert (goal.pose.position.x, goal.pose.position.y) == (490.5, 9.5)
    assert goal.scale.x == 40.0  # the goal region's diameter in metres
    p = by_ns["markers"].points[0]
    want = cells_to_metres(MapFrame(1.0, (0.0, 0.0, 0.0), 500), s.markers.points[0])
    assert (p.x, p.y) == pytest.approx(tuple(want))


def test_metadata_and_our_own_reader(env1_written):
    from rosbags.rosbag2 import Reader

    res, out = env1_written
    with Reader(out) as r:
        assert {c.topic: c.msgtype for c in r.connections} == TOPICS
        assert r.message_count == 5 + 5 * len(res.table) + 4
        qos = {c.topic: c.ext.offered_qos_profiles for c in r.connections}
    assert qos["/map"][0].durability.name == "TRANSIENT_LOCAL"  # latched, as map_server's
    assert qos["/tf_static"][0].durability.name == "TRANSIENT_LOCAL"  # as static tf's
    assert qos["/tf"] == []
    names = sorted(p.name for p in out.iterdir())
    assert names == ["env1_plan.mcap", "env1_plan.rviz", "metadata.yaml"]
    assert [p.name for p in out.parent.iterdir()] == ["env1_plan"]  # no work folder left


def test_bag_info_lists_topics_types_counts(env1_written):
    res, out = env1_written
    text = format_info(out)
    n = len(res.table)
    assert f"Messages:          {5 + 5 * n + 4}" in text
    map_line = "Topic: /map         | Type: nav_msgs/msg/OccupancyGrid          | Count:    1"
    assert map_line in text
    tf_line = "Topic: /tf          | Type: tf2_msgs/msg/TFMessage              | Count: "
    assert f"{tf_line}{n:>4}" in text
    assert "Frame: map -> odom" in text and "Frame: odom -> base_link" in text


def test_plan_command_writes_a_bag_and_never_overwrites(tmp_path, capsys):
    out = tmp_path / "bags" / "env1"
    assert cli.main(["plan", str(MAPS / "env1.yaml"), "--rows", "0", "--ros2-bag", str(out)]) == 0
    got = _decoded(out)
    # a PNG map goes to /map as 0/100, its rows flipped to the OccupancyGrid's
    data = np.asarray(got["/map"][0][1].data, np.int8).reshape(500, 500)
    from fuzzygk.maps import load_map

    np.testing.assert_array_equal(data, np.flipud(load_map(MAPS / "env1.yaml").grid) * 100)
    # and our own bag folder, read back through rosbags, plans env1.yaml's steps
    capsys.readouterr()
    assert _cli_table(capsys, out, *ENV1_M, *ENV1_REST) == _cli_table(capsys, MAPS / "env1.yaml")
    before = sorted(p.name for p in out.iterdir())
    assert cli.main(["plan", str(MAPS / "env1.yaml"), "--ros2-bag", str(out)]) == 2
    err = capsys.readouterr()
    assert "already exists" in err.err and err.out == ""  # refused before planning
    assert sorted(p.name for p in out.iterdir()) == before


def test_ros2_flags_need_a_bag(capsys):
    assert cli.main(["plan", str(MAPS / "env1.yaml"), "--map-topic", "/map"]) == 2
    assert "--map-topic applies to a rosbag2 map only" in capsys.readouterr().err
    assert cli.main(["guide", str(MAPS / "env1.yaml"), "--map-time", "1"]) == 2
    assert "--map-time applies to a rosbag2 map only" in capsys.readouterr().err


def test_guide_on_a_bag(env1_map_bag, capsys):
    assert cli.main(["guide", str(env1_map_bag), *ENV1_M, *ENV1_REST, "--json"]) == 0
    on_bag = json.loads(capsys.readouterr().out)
    assert cli.main(["guide", str(MAPS / "env1.yaml"), "--json"]) == 0
    on_png = json.loads(capsys.readouterr().out)
    assert on_bag["guide_sequence"] == on_png["guide_sequence"]
    assert on_bag["cost"] == on_png["cost"]


def test_the_rviz_config_shows_the_topics_in_the_map_frame(env1_written):
    import yaml

    from fuzzygk.recorders.ros2_rviz import rviz_config
    from fuzzygk.scenario import load_scenario
    from tests.conftest import REPO

    text = (REPO / "docs" / "fuzzygk.rviz").read_text(encoding="utf-8")
    assert text == rviz_config(load_scenario(MAPS / "env1.yaml"))  # the shipped one is env1's
    res, out = env1_written
    assert (out / "env1_plan.rviz").read_text(encoding="utf-8") == rviz_config(res.scenario)
    doc = yaml.safe_load(text)
    manager = doc["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "map"
    shown = {d["Topic"]["Value"]: d["Class"] for d in manager["Displays"] if "Topic" in d}
    assert shown == {
        "/map": "rviz_default_plugins/Map",
        "/markers": "rviz_default_plugins/MarkerArray",
        "/guide": "rviz_default_plugins/Path",
        "/plan": "rviz_default_plugins/Path",
        "/robot_pose": "rviz_default_plugins/Pose",
    }
    assert set(shown) <= set(TOPICS)
    (map_display,) = [d for d in manager["Displays"] if d["Class"].endswith("/Map")]
    assert map_display["Topic"]["Durability Policy"] == "Transient Local"
    assert any(d["Class"] == "rviz_default_plugins/TF" for d in manager["Displays"])


def test_the_same_plan_gives_the_same_bytes(env1_written, env1_map_bag, tmp_path):
    res, out = env1_written
    _, occ = bag_scenario(env1_map_bag, (10.5, 489.5), (490.5, 9.5))
    again = write_plan_bag(tmp_path / out.name, res, occupancy=occ, start_ns=START)
    for name in (f"{out.name}.mcap", "metadata.yaml", f"{out.name}.rviz"):
        assert (again / name).read_bytes() == (out / name).read_bytes()
