"""Node `controller` (drone): the Eq. 8-10 tracking controller on every odometry message
(the FC streams it at 100 Hz, `controller/rate_hz`), carried forward to now -> collective
thrust + body rates to the MAVLink bridge.

What it flies follows the supervisor's phase by the landing sequencer's FlightCommand
(guidance/sequencer.py, the in-process runner's too); before a plan it holds where the FC
entered OFFBOARD, at the yaw it had then (before OFFBOARD the setpoints follow the drone;
the integral runs only while the FC is armed and in OFFBOARD, from zero at each entry:
control/offboard_entry.py). Stale odometry sends nothing (the FC's offboard failsafe takes
over).
"""
from __future__ import annotations

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.control.offboard_entry import OffboardEntry
from coop_landing.guidance.sequencer import FlightCommand
from coop_landing.guidance.supervisor import Phase
from coop_landing.link.mavlink import VehicleStatus
from coop_landing.msg import (
    FlightStatus,
    LandingPlan,
    PlatformEstimate,
    RatesThrust,
    SupervisorStatus,
)
from coop_landing.ros import node
from coop_landing.ros.convert import estimate_from_msg, odometry_from_msg, plan_from_msg


class RosSetpointClient:
    """What OffboardLoop needs of a MAVLink client, over ROS: the odometry the bridge
    published, and setpoints out on the bridge's topic (it does heartbeat and handshake)."""

    def __init__(self, publisher) -> None:
        self.odometry = None
        self.status = VehicleStatus()
        self.publisher = publisher
        self.bias = np.zeros(3)

    def heartbeat(self, t: float) -> None:
        pass

    def poll(self, t: float) -> int:
        return 0

    def send_rates_thrust(self, t: float, omega_flu, thrust_m_s2: float,
                          motors_cut: bool = False) -> None:
        msg = RatesThrust(header=Header(stamp=rospy.Time.from_sec(t)), thrust=float(thrust_m_s2))
        msg.body_rate.x, msg.body_rate.y, msg.body_rate.z = (float(c) for c in omega_flu)
        msg.motors_cut = bool(motors_cut)       # the flight rules' cut, as OffboardLoop says
        msg.feedback_bias.x, msg.feedback_bias.y, msg.feedback_bias.z = (float(c)
                                                                         for c in self.bias)
        self.publisher.publish(msg)


class ControllerNode:
    def __init__(self) -> None:
        self.cfg = node.start("controller")
        c = self.cfg.controller
        pub = rospy.Publisher("mavros/setpoint_raw/rates_thrust", RatesThrust, queue_size=10,
                              tcp_nodelay=True)
        self.client = RosSetpointClient(pub)
        self.loop = OffboardLoop(self.client, GeometricController(c),
                                 bias_time_constant_s=c.feedback_bias_time_constant_s,
                                 k_integral_1_s=c.k_integral_1_s,
                                 integral_max_m_s2=c.integral_max_m_s2)
        self.entry = OffboardEntry()
        self.fc_active = False          # the FC armed and in OFFBOARD (mavros/state)
        self.flight = FlightCommand(self.cfg)
        self.plan = None
        self.estimate = None
        self.phase = Phase.IDLE
        self.guard = node.InputGuard(self.cfg)
        for topic, kind, callback in (
                ("supervisor/status", SupervisorStatus, self.on_status),
                ("platform_estimate", PlatformEstimate, self.on_estimate),
                ("landing_plan", LandingPlan, self.on_plan),
                ("mavros/state", FlightStatus, self.on_flight)):
            rospy.Subscriber(topic, kind, self.guard.wrap(topic, callback), queue_size=10,
                             tcp_nodelay=True)
        rospy.Subscriber("mavros/odometry", Odometry,
                         self.guard.wrap("mavros/odometry", self.on_odometry), queue_size=5,
                         tcp_nodelay=True)

    def on_status(self, msg) -> None:
        self.phase = Phase(msg.phase)

    def on_flight(self, msg) -> None:
        self.fc_active = bool(msg.offboard and msg.armed)

    def on_estimate(self, msg) -> None:
        self.estimate = estimate_from_msg(msg)

    def on_plan(self, msg) -> None:
        if msg.status in (LandingPlan.STATUS_OK, LandingPlan.STATUS_HOLD):
            self.plan = plan_from_msg(msg)

    def reference(self, t: float, od) -> tuple[Reference, bool]:
        """(reference, motors cut)."""
        return self.flight.reference(t, self.phase, od, self.plan, self.estimate,
                                     self.entry.reference(od.p, od.R))

    def on_odometry(self, msg) -> None:
        od = odometry_from_msg(msg)
        self.client.odometry = od
        t = node.control_time(od.t)    # the odometry is the freshest clock there is
        if self.entry.update(self.fc_active, od.p, od.R):
            self.loop.reset_integral()
            rospy.loginfo(f"controller: OFFBOARD entered: holding {np.round(od.p, 2).tolist()}"
                          f" m at yaw {np.degrees(self.entry.hold_yaw):.1f} deg, integral reset")
        reference, cut = self.reference(t, od)
        self.client.bias = self.loop.feedback_bias
        thrust = self.cfg.controller.thrust_min_m_s2 if cut else None
        self.loop.tick(t, reference, thrust_override_m_s2=thrust,
                       integrate=self.entry.integrating and not cut)
        self.guard.values.update(integral_m_s2=f"{np.linalg.norm(self.loop.integral):.4f}",
                                 offboard_entries=str(self.entry.entries))


def main() -> None:
    ControllerNode()
    rospy.spin()
