"""What sim_world's simulated hardware publishes, on its schedule, from the physics loop:
the two cameras (images at their rates, camera_info, the platform camera's pose), the
deck and AGV state (STATE_RATE_HZ), ground truth (every physics step; TF at TF_RATE_HZ),
`/clock` (every CLOCK_EVERY steps) and the touchdown report. Small messages at 50-240 Hz
go out synchronously (node.synchronous_publisher); images keep rospy's queued publisher
(newest only)."""
from __future__ import annotations

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

from coop_landing.control.deck import DeckMode
from coop_landing.msg import TouchdownReport
from coop_landing.ros import node
from coop_landing.ros.convert import deck_state_to_msg
from coop_landing.ros.sim_messages import (
    image_msg,
    info_msg,
    set_pose,
    stamp,
    tf_msg,
    truth_odometry_msg,
)

STATE_RATE_HZ = 100.0        # platform deck/AGV state and ground truth
TF_RATE_HZ = 50.0
CLOCK_EVERY = 2              # /clock every 2nd physics step (120 Hz): a dozen nodes read it


class SimSensors:
    def __init__(self, harness, link) -> None:
        """harness: sim/harness.py's SimHarness; link: the lockstep link (told of each
        frame sent) or None."""
        self.harness, self.link = harness, link
        sync = node.synchronous_publisher
        deck_msg = type(deck_state_to_msg(0.0, harness.world.deck_truth(), 0.0, DeckMode.LEVEL))
        self.pub = {
            "clock": sync("/clock", Clock),
            "drone_image": rospy.Publisher("/drone/camera/image_raw", Image, **node.FAST),
            "drone_info": sync("/drone/camera/camera_info", CameraInfo),
            "platform_image": rospy.Publisher("/platform/camera/image_raw", Image, **node.FAST),
            "platform_info": sync("/platform/camera/camera_info", CameraInfo),
            "platform_pose": sync("/platform/camera/pose", PoseStamped),
            "deck": sync("/platform/deck/state", deck_msg),
            "truth_quad": sync("/sim/quad/odometry", Odometry),
            "truth_deck": sync("/sim/deck/state", deck_msg),
            "tf": sync("/tf", TFMessage),
            "touchdown": rospy.Publisher("/sim/touchdown", TouchdownReport, queue_size=1,
                                         latch=True),
        }
        self._next = {"drone_cam": 0.0, "platform_cam": 0.0, "state": 0.0, "tf": 0.0}
        self.set_own_time = node.own_clock()

    def due(self, name: str, t: float, period: float) -> bool:
        if t + 1e-9 >= self._next[name]:
            self._next[name] = max(self._next[name] + period, t)
            return True
        return False

    def clock(self, t: float) -> None:
        self.pub["clock"].publish(Clock(clock=stamp(t)))
        if self.link:
            self.link.clock_sent(t)
        if self.set_own_time is not None:
            self.set_own_time(t)

    def publish(self, t: float) -> None:
        h, cams = self.harness, self.harness.config.camera
        if self.due("drone_cam", t, 1.0 / cams.drone.rate_hz):
            frame = h.capture("drone", t)
            self.pub["drone_image"].publish(image_msg(frame, "drone/camera_optical"))
            if self.link:
                self.link.frame_sent("drone", frame.stamp)
            self.pub["drone_info"].publish(info_msg(frame, "drone/camera_optical"))
        if self.due("platform_cam", t, 1.0 / cams.platform.rate_hz):
            frame = h.capture("platform", t)
            pose = PoseStamped(header=Header(stamp=stamp(frame.stamp), frame_id="world"))
            set_pose(pose.pose, *h.platform_camera_pose(t, frame))
            self.pub["platform_pose"].publish(pose)
            self.pub["platform_image"].publish(image_msg(frame, "platform/camera_optical"))
            if self.link:
                self.link.frame_sent("platform", frame.stamp)
            self.pub["platform_info"].publish(info_msg(frame, "platform/camera_optical"))
        if self.due("state", t, 1.0 / STATE_RATE_HZ):
            deck, lane, accel, fix = h.deck_state(t)
            self.pub["deck"].publish(deck_state_to_msg(
                t, deck, h.deck_target, h.deck_mode, lane, accel, fix.position_sigma_m,
                fix.velocity_sigma_m_s, fix.heading_sigma_rad))
            if self.link:
                self.link.deck_state_sent(t)
            self.pub["truth_deck"].publish(deck_state_to_msg(
                t, h.world.deck_truth(), h.deck_target, h.deck_mode, lane, accel))
        # Ground truth every physics step (evaluation from a bag), TF at TF_RATE_HZ.
        self.pub["truth_quad"].publish(truth_odometry_msg(t, h.world.quad_state()))
        if self.due("tf", t, 1.0 / TF_RATE_HZ):
            self.pub["tf"].publish(tf_msg(t, h.world, h.rig))
