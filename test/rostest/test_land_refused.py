#!/usr/bin/env python3
"""rostest: the operator's landing command (/drone/land) refused with a named reason once
the drone is otherwise ready (FC armed in OFFBOARD, planner warm): ~reason must be in the
answer (a regular expression), the supervisor stays IDLE and no landing_command is published."""
import unittest

import rospy
import rostest
from rostest_helpers import LatestMessage, wait_for
from std_msgs.msg import Header

from coop_landing.msg import FlightStatus, SupervisorStatus
from coop_landing.srv import Land

WALL_TIMEOUT_S = 400.0       # [s] a hang guard (lockstep: a slow machine only runs slower)


class LandRefusedTest(unittest.TestCase):
    def test_refused_with_the_reason(self):
        rospy.init_node("land_refused_test")
        expected = rospy.get_param("~reason")
        flight = LatestMessage("/drone/mavros/state", FlightStatus)
        status = LatestMessage("/drone/supervisor/status", SupervisorStatus)
        command = LatestMessage("/drone/landing_command", Header)

        def state():
            return (f"FC {flight.msg.mode if flight.msg else None}; supervisor "
                    f"{status.msg.phase_name if status.msg else None}, ready "
                    f"{status.msg.ready if status.msg else None}")

        wait_for(lambda: flight.msg is not None and flight.msg.offboard and
                 status.msg is not None and status.msg.ready, state, WALL_TIMEOUT_S,
                 "the FC in OFFBOARD and the planner warm")
        rospy.wait_for_service("/drone/land", timeout=30.0)
        land = rospy.ServiceProxy("/drone/land", Land)
        t_ready = rospy.Time.now().to_sec()
        # The odometry rate is counted over a second: ask until the answer is settled.
        wait_for(lambda: rospy.Time.now().to_sec() > t_ready + 1.5, state, WALL_TIMEOUT_S,
                 "1.5 s of sim time after the drone was ready")
        answer = land()
        print(f"[land refused] accepted={answer.accepted}: {answer.reason}")
        self.assertFalse(answer.accepted, answer)
        self.assertRegex(answer.reason, expected)
        self.assertEqual(status.msg.phase_name, "IDLE", state())
        self.assertIsNone(command.msg, "a landing_command was published")


if __name__ == "__main__":
    rostest.rosrun("coop_landing", "land_refused", LandRefusedTest)
