"""coop-landing replay: --set parsing and validation, bags it cannot replay, and a replay of a
small synthetic bag (a drone hovering behind a platform driving at 1 m/s, exact reports):
deterministic, plans made, and what a bag without flown answers cannot compare said so.
The replay of a real recorded landing against its flown plans is the record_replay rostest.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from coop_landing.config import ConfigError, load_config, parse_setting, with_setting

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(CLI), *args], capture_output=True, text=True,
                          timeout=300, stdin=subprocess.DEVNULL)


# -- --set ---------------------------------------------------------------------------------
def test_parse_setting_reads_yaml_values_and_keeps_brackets():
    assert parse_setting("estimator.sigma_px=1,2.5,4") == ("estimator.sigma_px", [1, 2.5, 4])
    assert parse_setting("x.y=[1, 2],[3,4]") == ("x.y", [[1, 2], [3, 4]])
    assert parse_setting("radio.z=true") == ("radio.z", [True])


@pytest.mark.parametrize("text", ["estimator.sigma_px", "sigma_px=1", "estimator.sigma_px=",
                                  "estimator.sigma_px=1,,2", "estimator.sigma_px=[1,"])
def test_parse_setting_refuses_malformed_text(text):
    with pytest.raises(ConfigError, match="--set"):
        parse_setting(text)


def test_with_setting_validates_as_the_yaml_would():
    config = load_config()
    changed = with_setting(config, "estimator.sigma_px", 4)
    assert changed.estimator.sigma_px == 4.0 and config.estimator.sigma_px != 4.0
    with pytest.raises(ConfigError, match="unknown subsystem 'estimatr'"):
        with_setting(config, "estimatr.sigma_px", 1)
    with pytest.raises(ConfigError, match="no key 'sigma_pix'"):
        with_setting(config, "estimator.sigma_pix", 1)
    with pytest.raises(ConfigError, match="sigma_px"):
        with_setting(config, "estimator.sigma_px", "abc")
    with pytest.raises(ConfigError, match="out of range"):
        with_setting(config, "estimator.sigma_px", 1e6)


# -- bags --------------------------------------------------------------------------------------
def _odometry(t, p, v):
    import rospy
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.stamp = rospy.Time.from_sec(t)
    msg.header.frame_id, msg.child_frame_id = "world", "base_link"
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = p
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = v
    return msg


def _deck(t, p, v):
    import rospy

    from coop_landing.msg import DeckState

    msg = DeckState(heading=0.0, mode=0, lane_known=True, lane_remaining=40.0 - p[0],
                    position_known=True, position_sigma=0.03, velocity_sigma=0.05)
    msg.header.stamp = rospy.Time.from_sec(t)
    msg.position.x, msg.position.y, msg.position.z = p
    msg.velocity.x, msg.velocity.y, msg.velocity.z = v
    return msg


PPC = 16                          # tag image: pixels per tag cell (8 black cells across)


def _image_messages(config, t):
    """A 640x480 mono8 image with the deck tag fronto-parallel at the centre, and its
    camera_info; the tag's depth, as the camera model puts it."""
    import rospy
    from sensor_msgs.msg import CameraInfo, Image

    from coop_landing.perception.tag_family import tag_texture

    image = np.full((480, 640), 128, np.uint8)
    tag = tag_texture(config.platform.tag_id, PPC)
    r0, c0 = 240 - tag.shape[0] // 2, 320 - tag.shape[1] // 2
    image[r0:r0 + tag.shape[0], c0:c0 + tag.shape[1]] = tag
    fx = 600.0
    msg = Image(height=480, width=640, encoding="mono8", step=640, data=image.tobytes())
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(t), "drone/camera_optical"
    info = CameraInfo(height=480, width=640, distortion_model="plumb_bob", D=[0.0] * 5,
                      K=[fx, 0, 319.5, 0, fx, 239.5, 0, 0, 1])
    info.header = msg.header
    return msg, info, fx * config.platform.tag_size_m / (8 * PPC)


def write_bag(path: Path, command=True, odometry=True, truth=True, end_s=3.0,
              images=False, camera_info=True, extra=()) -> Path:
    """Drone hovering at (-5, 0, 5); platform from (0, 0, 0.7) at 1 m/s; the landing command
    at 1 s. Odometry 100 Hz, platform state 20 Hz (the radio's rate), truth 100 Hz."""
    import rosbag
    import rospy
    from std_msgs.msg import Header

    with rosbag.Bag(str(path), "w") as bag:
        for i in range(1, int(end_s * 100)):
            t = 0.01 * i
            stamp = rospy.Time.from_sec(t)
            deck_p, deck_v = (t, 0.0, 0.7), (1.0, 0.0, 0.0)
            if odometry:
                bag.write("/drone/mavros/odometry", _odometry(t, (-5.0, 0.0, 5.0), (0, 0, 0)),
                          stamp)
            if i % 5 == 0:
                bag.write("/drone/radio/platform_state", _deck(t, deck_p, deck_v), stamp)
            if truth:
                bag.write("/sim/deck/state", _deck(t, deck_p, deck_v), stamp)
            if command and i == 100:
                bag.write("/drone/landing_command", Header(stamp=stamp), stamp)
            if images and i % 10 == 0:
                image, info, _ = _image_messages(load_config(), t)
                bag.write("/drone/camera/image_raw", image, stamp)
                if camera_info:
                    bag.write("/drone/camera/camera_info", info, stamp)
        for topic, msg in extra:
            bag.write(topic, msg, rospy.Time.from_sec(end_s))
    return path


def test_a_bag_without_the_needed_topics_is_one_line_exit_2(tmp_path):
    bag = write_bag(tmp_path / "no_odometry.bag", odometry=False)
    result = cli("replay", str(bag))
    assert result.returncode == 2, result
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "/drone/mavros/odometry" in result.stderr and "Traceback" not in result.stderr
    for args, said in ((["replay", str(tmp_path / "none.bag")], "no such bag file"),
                       (["replay", str(write_bag(tmp_path / "c.bag", command=False))],
                        "/drone/landing_command"),
                       (["replay", str(bag.with_name("c.bag")), "--set", "estimator.sigma_pix=1"],
                        "sigma_pix"),
                       (["replay", str(bag), "--set", "estimator.sigma_px=1,two"], "sigma_px")):
        result = cli(*args)
        assert result.returncode == 2, (args, result)
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert said in result.stderr and "Traceback" not in result.stderr, result.stderr


def test_a_text_file_is_not_a_bag(tmp_path):
    (tmp_path / "x.bag").write_text("not a bag\n")
    result = cli("replay", str(tmp_path / "x.bag"))
    assert result.returncode == 2 and "not a readable bag" in result.stderr, result.stderr


def test_replay_of_a_synthetic_bag_plans_deterministically_and_says_what_it_lacks(tmp_path):
    from coop_landing.replay.drone_replay import replay
    from coop_landing.replay.report import compare
    from coop_landing.ros.bag_inputs import read_inputs

    config = load_config()
    inputs = read_inputs(write_bag(tmp_path / "s.bag"))
    assert inputs.command_t == pytest.approx(1.0)
    runs = [compare(inputs, replay(config, inputs), config.planner.replan_period_s)
            for _ in range(2)]
    for r in runs:
        r.pop("speed")
    assert json.dumps(runs[0], sort_keys=True) == json.dumps(runs[1], sort_keys=True)
    report = runs[0]
    ok = [p["replayed"] for p in report["plans"] if p["replayed"]["status"] == "ok"]
    assert len(ok) >= 10
    starts = np.array([p["t0"] for p in ok])
    assert np.all(np.diff(starts) >= config.planner.replan_period_s - 0.011)
    assert [p[1] for p in report["phases"]["replayed"]][:2] == ["ACQUIRE", "APPROACH"]
    # The reports are exact: the estimate stays on the truth.
    assert report["estimate"]["replayed"]["max_m"] < 0.01
    assert report["phases"]["same_sequence"] is None     # no flown phases to compare
    lacks = " ".join(report["cannot_compare"])
    assert "/drone/landing_plan" in lacks and "/drone/supervisor/status" in lacks
    assert "the drone camera" in lacks


def test_without_truth_the_estimate_is_compared_with_nothing_and_said_so(tmp_path):
    result = cli("replay", str(write_bag(tmp_path / "f.bag", truth=False)), "--json", "-")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)["report"]
    assert report["estimate"]["replayed"] is None
    assert any("no /sim/deck/state" in c for c in report["cannot_compare"])


def test_several_values_give_one_row_each(tmp_path):
    result = cli("replay", str(write_bag(tmp_path / "s.bag")), "--set",
                 "planner.replan_period_s=0.1,0.2", "--json", "-")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)["rows"]
    assert [r["planner.replan_period_s"] for r in rows] == [0.1, 0.2]
    assert rows[0]["plans_ok"] > rows[1]["plans_ok"]        # half the replans


def test_a_bag_with_images_and_no_detections_is_detected_again(tmp_path):
    from coop_landing.replay.drone_replay import DroneReplay
    from coop_landing.ros.bag_inputs import read_inputs

    config = load_config()
    inputs = read_inputs(write_bag(tmp_path / "i.bag", images=True))
    assert inputs.detections_from == "images through the detector"
    seen = []
    replay = DroneReplay(config)
    replay.front.on_detection = lambda t, p: seen.append((t, p))
    replay.run(inputs)
    depth = _image_messages(config, 0.0)[2]
    assert len(seen) == sum(e.kind == "image" for e in inputs.events) == 29
    for _, p in seen:
        assert abs(p[0]) < 0.02 and abs(p[1]) < 0.02 and p[2] == pytest.approx(depth, rel=0.02)


def test_images_without_camera_info_are_not_replayed_and_said_so(tmp_path):
    result = cli("replay", str(write_bag(tmp_path / "n.bag", images=True, camera_info=False)),
                 "--json", "-")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)["report"]
    assert report["inputs"]["detections_from"] == "none"
    assert any("the drone camera" in c for c in report["cannot_compare"])


def test_a_topic_of_another_type_is_one_line_exit_2(tmp_path):
    from std_msgs.msg import Header

    bag = write_bag(tmp_path / "t.bag", extra=[("/drone/landing_plan", Header())])
    result = cli("replay", str(bag))
    assert result.returncode == 2, result
    assert "/drone/landing_plan holds std_msgs/Header" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_malformed_messages_are_dropped_and_counted(tmp_path):
    from coop_landing.ros.bag_inputs import read_inputs

    bad = _odometry(2.5, (float("nan"), 0.0, 5.0), (0, 0, 0))
    inputs = read_inputs(write_bag(tmp_path / "m.bag", extra=[("/drone/mavros/odometry", bad)]))
    assert inputs.dropped["/drone/mavros/odometry"] == 1


def test_the_last_landing_command_is_replayed(tmp_path):
    import rospy
    from std_msgs.msg import Header

    from coop_landing.ros.bag_inputs import read_inputs

    later = Header(stamp=rospy.Time.from_sec(2.0))
    inputs = read_inputs(write_bag(tmp_path / "two.bag", extra=[("/drone/landing_command",
                                                                 later)]))
    assert inputs.command_t == 2.0
    assert [e.value for e in inputs.events if e.kind == "command"] == [2.0]


def test_a_setting_the_replay_does_not_use_is_said(tmp_path):
    result = cli("replay", str(write_bag(tmp_path / "s.bag")), "--set",
                 "controller.k_integral_1_s=0.5", "--json", "-")
    assert result.returncode == 0, result.stderr
    assert "changes nothing here: no controller is replayed" in result.stderr
