#!/usr/bin/env python3
"""rostest: config_check publishes the loaded configuration; a bad file makes it exit."""
import os
import subprocess
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rostest_helpers import LatestMessage, wait_for

from coop_landing.config import load_config, to_dict
from coop_landing.ros.config_check import flatten


class ConfigCheckTest(unittest.TestCase):
    def test_publishes_loaded_values(self):
        status = LatestMessage("/config_check/status", DiagnosticArray)
        wait_for(lambda: status.msg is not None, lambda: f"{status.count} messages",
                 timeout_s=20.0, what="a status message on /config_check/status")
        report = status.msg.status[0]
        self.assertEqual(report.level, DiagnosticStatus.OK, report.message)
        published = {kv.key: kv.value for kv in report.values}
        expected = dict(flatten(load_config().to_dict()))
        self.assertGreater(len(expected), 40)
        for key, value in expected.items():
            self.assertEqual(published[key], value, key)
        self.assertEqual(set(published), set(expected))
        self.assertEqual(to_dict(load_config().platform)["tilt_rate_max_rad_s"],
                         float(published["platform/tilt_rate_max_rad_s"]))

    def test_bad_parameter_exits_naming_the_key(self):
        # Same node, started in /bad where platform.yaml has a negative tilt rate.
        result = subprocess.run(
            ["rosrun", "coop_landing", "config_check", "__ns:=/bad"],
            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30.0,
            env=dict(os.environ))
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 1, output)
        self.assertIn("tilt_rate_max_rad_s", output)
        self.assertIn("-0.5", output)
        self.assertIn("out of range", output)
        self.assertNotIn("Traceback", output)


if __name__ == "__main__":
    rospy.init_node("test_config_check")
    rostest.rosrun("coop_landing", "config_check", ConfigCheckTest)
