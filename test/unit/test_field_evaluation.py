"""coop-landing evaluate on a field bag (no /sim topics): the touchdown from the drone's
odometry and its platform estimate, said so. A synthetic landing: the deck at 1 m/s,
level, the drone's gear descending onto it at 0.4 m/s and stopped by it."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"
GEAR = 0.15                     # config/quadrotor.yaml gear_height_m
CONTACT_T = 2.0                 # [s] the gear meets the deck


def cli(*args):
    return subprocess.run([sys.executable, str(CLI), *args], capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)


def write_field_bag(path: Path, pitch_deg: float = 3.0, estimates: bool = True,
                    extra=()) -> Path:
    import rosbag
    import rospy
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Header

    from coop_landing.estimation.estimate import Estimate, PlatformReport
    from coop_landing.link.frames import rot_to_quat, rot_zyx
    from coop_landing.ros.convert import estimate_to_msg

    q = rot_to_quat(rot_zyx(0.0, math.radians(pitch_deg), 0.0))
    with rosbag.Bag(str(path), "w") as bag:
        for i in range(1, 300):
            t = 0.01 * i
            stamp = rospy.Time.from_sec(t)
            deck = np.array([t, 0.0, 0.7])
            # gear above the deck: 0.4 m/s closing until contact, then on it
            h = max(0.4 * (CONTACT_T - t), 0.0)
            vz = -0.4 if t < CONTACT_T else 0.0
            msg = Odometry()
            msg.header.stamp = stamp
            p = deck + np.array([0.02, 0.0, GEAR + h])
            msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = p
            (msg.pose.pose.orientation.x, msg.pose.pose.orientation.y,
             msg.pose.pose.orientation.z, msg.pose.pose.orientation.w) = (float(c) for c in q)
            R = rot_zyx(0.0, math.radians(pitch_deg), 0.0)
            v_body = R.T @ np.array([1.0, 0.0, vz])
            msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = \
                (float(c) for c in v_body)
            bag.write("/drone/mavros/odometry", msg, stamp)
            report = PlatformReport(t, deck, np.array([1.0, 0.0, 0.0]), 0.0, 0.0, 0.0, 0.0,
                                    30.0, 1.5, 0.05)
            est = Estimate(t, deck, np.array([1.0, 0.0, 0.0]), 0.0, 0.01, 0.01, t)
            if estimates:
                bag.write("/drone/platform_estimate", estimate_to_msg(t, est, report), stamp)
            if i == 50:
                bag.write("/drone/landing_command", Header(stamp=stamp), stamp)
        for topic, msg in extra:
            bag.write(topic, msg, rospy.Time.from_sec(3.0))
    return path


def test_a_field_bag_is_scored_from_the_drones_own_estimates(tmp_path):
    bag = write_field_bag(tmp_path / "field.bag")
    result = cli("evaluate", str(bag), "--json", "-")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert "no ground truth" in out["evaluated_from"] and out["recorded"] is None
    ev = out["evaluated"]
    assert ev["contact_from"] == "the gear's impact in the odometry"
    assert ev["landing_time_s"] == pytest.approx(CONTACT_T - 0.5, abs=0.011)
    assert ev["touchdown_normal_speed_mps"] == pytest.approx(0.4, abs=1e-6)
    assert ev["touchdown_tangential_speed_mps"] == pytest.approx(0.0, abs=1e-6)
    assert ev["pitch_error_deg"] == pytest.approx(3.0, abs=1e-6)   # drone 3 deg, deck level
    assert ev["touchdown_offset_m"] == pytest.approx(0.02, abs=1e-6)
    text = cli("evaluate", str(bag))
    assert text.returncode == 0 and "no ground truth" in text.stdout


def test_fig6_needs_truth_one_line_exit_2(tmp_path):
    result = cli("evaluate", str(write_field_bag(tmp_path / "f.bag")), "--plot", str(tmp_path))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "no ground truth" in result.stderr


def test_field_bags_it_cannot_score_are_one_line_exit_2(tmp_path):
    from std_msgs.msg import Header

    for bag, said in ((write_field_bag(tmp_path / "a.bag", estimates=False),
                       "0 valid /drone/platform_estimate"),
                      (write_field_bag(tmp_path / "b.bag",
                                       extra=[("/drone/supervisor/status", Header())]),
                       "/drone/supervisor/status holds std_msgs/Header")):
        result = cli("evaluate", str(bag))
        assert result.returncode == 2, result
        assert len(result.stderr.strip().splitlines()) == 1 and said in result.stderr
