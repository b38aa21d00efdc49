#!/usr/bin/env python3
"""rostest: a pilot's switch to OFFBOARD changes nothing. The drone hovers in HOLD at an
arbitrary point and heading (offboard_entry.test), the graph streams setpoints, the pilot's
switch (/sim/pilot/mode) enters OFFBOARD: for HOLD_S of sim time the drone stays within
MAX_OFFSET_M of where it was and MAX_YAW_DEG of its heading, and the controller reports one
OFFBOARD entry with its integral reset (no landing command is given)."""
import math
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rostest_helpers import LatestMessage, wait_for
from std_msgs.msg import String

from coop_landing.msg import FlightStatus

HOLD_S = 5.0
MAX_OFFSET_M = 0.3
MAX_YAW_DEG = 5.0
MAX_INTEGRAL_M_S2 = 0.3      # what 5 s of hovering may integrate from zero
WALL_TIMEOUT_S = 400.0      # [s] a hang guard (lockstep: a slow machine only runs slower)


def yaw_of(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class OffboardEntryTest(unittest.TestCase):
    def test_entry_holds_where_the_drone_is(self):
        rospy.init_node("offboard_entry_test")
        flight = LatestMessage("/drone/mavros/state", FlightStatus)
        truth = LatestMessage("/sim/quad/odometry", Odometry)
        diag = LatestMessage("/drone/controller/diagnostics", DiagnosticArray)
        pilot = rospy.Publisher("/sim/pilot/mode", String, queue_size=1, latch=True)

        def state():
            f = flight.msg
            return (f"FC {f.mode if f else None}, setpoints {f.setpoints if f else 0}; "
                    f"truth {truth.msg.pose.pose.position if truth.msg else None}")

        wait_for(lambda: flight.msg is not None and flight.msg.holding and
                 flight.msg.setpoints > 100 and truth.msg is not None, state, WALL_TIMEOUT_S,
                 "the FC holding and the controller streaming setpoints")
        start = truth.msg.pose.pose
        t0 = truth.msg.header.stamp.to_sec()
        yaw0 = yaw_of(start.orientation)
        pilot.publish(String(data="OFFBOARD"))
        wait_for(lambda: flight.msg.offboard, state, 30.0, "the FC in OFFBOARD")
        worst = {"offset": 0.0, "yaw": 0.0, "samples": 0}

        def watch(msg):
            p = msg.pose.pose.position
            offset = math.dist((p.x, p.y, p.z), (start.position.x, start.position.y,
                                                 start.position.z))
            d_yaw = abs(math.remainder(yaw_of(msg.pose.pose.orientation) - yaw0, math.tau))
            worst["offset"] = max(worst["offset"], offset)
            worst["yaw"] = max(worst["yaw"], math.degrees(d_yaw))
            worst["samples"] += 1

        sub = rospy.Subscriber("/sim/quad/odometry", Odometry, watch, queue_size=50)
        t_entry = truth.msg.header.stamp.to_sec()
        wait_for(lambda: truth.msg.header.stamp.to_sec() > t_entry + HOLD_S + 1.0,
                 lambda: f"{state()}; worst {worst}", WALL_TIMEOUT_S,
                 f"{HOLD_S} s of sim time in OFFBOARD")
        sub.unregister()
        self.assertTrue(flight.msg.offboard, state())
        values = {kv.key: kv.value for kv in diag.msg.status[0].values}
        print(f"[offboard entry] switched at {t0:.2f} s; over {HOLD_S} s in OFFBOARD "
              f"({worst['samples']} samples): worst "
              f"offset {worst['offset']:.3f} m, worst yaw change {worst['yaw']:.2f} deg; "
              f"controller: {values.get('offboard_entries')} entry, integral "
              f"{values.get('integral_m_s2')} m/s^2")
        self.assertGreater(worst["samples"], 100 * HOLD_S, worst)      # truth at 240 Hz
        self.assertLessEqual(worst["offset"], MAX_OFFSET_M, worst)
        self.assertLessEqual(worst["yaw"], MAX_YAW_DEG, worst)
        self.assertEqual(values.get("offboard_entries"), "1", values)
        self.assertLessEqual(float(values["integral_m_s2"]), MAX_INTEGRAL_M_S2, values)


if __name__ == "__main__":
    rostest.rosrun("coop_landing", "offboard_entry", OffboardEntryTest)
