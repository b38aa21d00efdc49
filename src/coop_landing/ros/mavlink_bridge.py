"""Node `mavlink_bridge` (drone): ROS topics <-> MAVLink through pymavlink, the way mavros
does it. Everything on the ROS side is ENU/FLU; NED/FRD stays on the wire.

- out: `mavros/odometry` (nav_msgs/Odometry: pose in the world, twist in the body frame,
  REP-105), `mavros/state` (FlightStatus, 20 Hz);
- in: `mavros/setpoint_raw/rates_thrust` (RatesThrust) -> SET_ATTITUDE_TARGET.
It asks the FC for ODOMETRY at `controller/odometry_rate_hz` (SET_MESSAGE_INTERVAL; PX4
streams 30 Hz on an Onboard link unless asked; `~request_odometry_rate: false` does not
ask). What the FC says goes to rosout (link/fc_notices.py): STATUSTEXT as `FCU: ...` lines at
their severity, every COMMAND_ACK by command and result name, estimator resets and odometry
in frames the client does not read (dropped, counted on ~diagnostics). With
`~auto_offboard` (simulation) it arms and switches to OFFBOARD once setpoints stream; in
the field the pilot does that. Non-finite setpoints are dropped and counted;
so are MAVLink messages from another system id (the client's count, on ~diagnostics).
Fault `mavlink_stall=T0`: setpoints stop reaching the FC T0 s after the landing command
(`landing_command`), as in the in-process runner.
"""
from __future__ import annotations

import math
import select
import threading

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.link.fc_notices import log_level
from coop_landing.link.frames import rot_to_quat
from coop_landing.link.mavlink import (
    HandshakePhase,
    MavlinkClient,
    OffboardHandshake,
    RateRequest,
    TouchdownDisarm,
)
from coop_landing.msg import FlightStatus, RatesThrust
from coop_landing.ros import node
from coop_landing.ros.convert import MessageError

STATUS_RATE_HZ = 20.0
LANDED_ON_GROUND = 1       # MAV_LANDED_STATE_ON_GROUND
LOG = {"error": rospy.logerr, "warn": rospy.logwarn, "info": rospy.loginfo,
       "debug": rospy.logdebug}


class MavlinkBridgeNode:
    def __init__(self) -> None:
        self.cfg = node.start("mavlink_bridge")
        url = node.param("fcu_url", "udpout:127.0.0.1:14580", str, lambda v: ":" in v or
                         v.startswith("/dev/"), "a pymavlink connection string")
        twr = node.param("thrust_to_weight", 2.33, float, lambda v: 1.05 <= v <= 10.0,
                         "in [1.05, 10]")
        self.auto_offboard = node.param("auto_offboard", False, bool)
        ask_rate = node.param("request_odometry_rate", True, bool)
        sim_clock = node.param("vehicle_clock_is_ros_time", False, bool)
        system_id = node.param("system_id", 1, int, lambda v: 1 <= v <= 255, "in 1..255")
        self.faults = node.faults_param()
        try:
            self.client = MavlinkClient(url, twr * 9.81, vehicle_system_id=system_id,
                                        vehicle_clock_offset_s=0.0 if sim_clock else None)
        except OSError as exc:
            node.fail_start(f"parameter ~fcu_url: cannot open {url}: {exc}")
        self.lock = threading.Lock()
        self.rates = (RateRequest(self.client, self.cfg.controller.odometry_rate_hz)
                      if ask_rate else None)
        self.guard = node.InputGuard()
        # The controller cuts the motors at touchdown (RatesThrust.motors_cut): disarm then.
        self.disarm = (TouchdownDisarm(self.client) if self.cfg.controller.disarm_at_touchdown
                       else None)
        self.handshake: OffboardHandshake | None = None
        self.setpoints = 0
        self.t_command: float | None = None
        self.client.odometry_listeners.append(self.publish_odometry)
        self.pub_odom = rospy.Publisher("mavros/odometry", Odometry, queue_size=10,
                                        tcp_nodelay=True)
        self.pub_state = rospy.Publisher("mavros/state", FlightStatus, queue_size=1,
                                         tcp_nodelay=True)
        rospy.Subscriber("mavros/setpoint_raw/rates_thrust", RatesThrust,
                         self.guard.wrap("mavros/setpoint_raw/rates_thrust", self.on_setpoint),
                         queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("landing_command", Header,
                         self.guard.wrap("landing_command", self.on_command), queue_size=1)
        node.timer(1.0 / STATUS_RATE_HZ, lambda _: self.publish_state())

    def on_command(self, msg) -> None:
        if self.t_command is None:
            self.t_command = msg.stamp.to_sec()

    def on_setpoint(self, msg) -> None:
        rates = np.array([msg.body_rate.x, msg.body_rate.y, msg.body_rate.z])
        if not (np.all(np.isfinite(rates)) and math.isfinite(msg.thrust)):
            raise MessageError("RatesThrust: non-finite body rate or thrust")
        if msg.thrust < 0.0 or float(np.max(np.abs(rates))) > 20.0:
            raise MessageError(f"RatesThrust: thrust {msg.thrust:.2f} m/s^2 or rates "
                               f"{np.abs(rates).max():.1f} rad/s out of range")
        t = node.now()
        stall = self.faults.get("mavlink_stall")
        if stall is not None and self.t_command is not None and t - self.t_command >= stall:
            return                       # fault: nothing reaches the FC any more
        with self.lock:
            # Stamped with the odometry it answers (SET_ATTITUDE_TARGET.time_boot_ms): the
            # lockstep world waits for that answer (sim/lockstep.py); PX4 ignores the field.
            self.client.send_rates_thrust(msg.header.stamp.to_sec(), rates, float(msg.thrust))
            if self.disarm is not None:
                self.disarm.tick(t, msg.motors_cut)
            self.setpoints += 1
            if self.auto_offboard and self.handshake is None:
                self.handshake = OffboardHandshake(self.client, t)

    def publish_state(self) -> None:
        s = self.client.status
        t = node.now()
        msg = FlightStatus(connected=t - s.last_heartbeat_t < 3.0, armed=s.armed,
                           offboard=s.offboard, holding=s.holding, landing=s.landing,
                           landed=s.landed_state == LANDED_ON_GROUND,
                           mode=("OFFBOARD" if s.offboard else "AUTO.LAND" if s.landing else
                                 "AUTO.LOITER" if s.holding else f"main {s.main_mode}"),
                           setpoints=self.setpoints,
                           rejected=sum(self.guard.dropped.values())
                           + self.client.foreign_messages + self.client.bad_messages)
        msg.header = Header(stamp=rospy.Time.now())
        self.pub_state.publish(msg)
        self.guard.values.update({"foreign system id messages": str(self.client.foreign_messages),
                                  "bad MAVLink messages": str(self.client.bad_messages),
                                  "setpoints forwarded": str(self.setpoints)})

    def publish_odometry(self, od) -> None:
        msg = Odometry(header=Header(stamp=rospy.Time.from_sec(od.t), frame_id="world"),
                       child_frame_id="drone/base_link")
        pose, twist = msg.pose.pose, msg.twist.twist
        pose.position.x, pose.position.y, pose.position.z = (float(c) for c in od.p)
        q = rot_to_quat(od.R)
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
            float(c) for c in q)
        v_body = od.R.T @ od.v
        twist.linear.x, twist.linear.y, twist.linear.z = (float(c) for c in v_body)
        twist.angular.x, twist.angular.y, twist.angular.z = (float(c) for c in od.omega_body)
        self.pub_odom.publish(msg)

    def log_notices(self) -> None:
        while self.client.notices:
            n = self.client.notices.popleft()
            text = n.text if n.text.startswith("FCU: ") else f"mavlink_bridge: {n.text}"
            LOG[log_level(n.severity)](text)
        self.guard.values.update({f"dropped: {k}": str(v) for k, v in self.client.rejected.items()})
        self.guard.values["odometry resets"] = str(self.client.odometry_resets)
        ts = self.client.timesync
        if self.client.clock_offset is None:         # the field: TIMESYNC stamps odometry
            self.guard.values["timesync"] = (
                f"offset {ts.offset_s:.6f} s, round trip {ts.rtt_s * 1e3:.1f} ms"
                if ts.offset_s is not None else "no usable answer yet: odometry stamped on "
                "arrival") + f"; {ts.answers} answers, {ts.too_slow} too slow, {ts.steps} steps"

    def run(self) -> None:
        sock = self.client.conn.port if hasattr(self.client.conn, "port") else None
        while not rospy.is_shutdown():
            if sock is not None:
                select.select([sock], [], [], 0.005)
            else:
                rospy.sleep(0.002)
            t = node.now()
            with self.lock:
                self.client.heartbeat(t)
                self.client.poll(t)
                self.log_notices()
                if self.rates is not None and self.rates.outcome is None and \
                        math.isfinite(self.client.status.last_heartbeat_t):   # FC heard
                    outcome = self.rates.tick(t)
                    if outcome is not None:
                        log = rospy.loginfo if self.rates.accepted else rospy.logerr
                        log(f"mavlink_bridge: ODOMETRY at {self.rates.rate_hz:.0f} Hz asked "
                            f"of the FC: {outcome}")
                        self.guard.values["odometry rate request"] = outcome
                if self.handshake is not None and self.handshake.phase is not HandshakePhase.DONE:
                    phase = self.handshake.tick(t)
                    if phase is HandshakePhase.FAILED:
                        rospy.logerr(f"mavlink_bridge: offboard handshake failed: "
                                     f"{self.handshake.reason}")
                        self.handshake = OffboardHandshake(self.client, t)
        self.client.close()


def main() -> None:
    node.quiet_at_shutdown(lambda: MavlinkBridgeNode().run())()
