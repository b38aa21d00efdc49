"""The companion-computer side of MAVLink, as mavros speaks it to PX4.

The same code talks to the simulated flight controller and to a real PX4: `url` is any
pymavlink connection string ('udpout:127.0.0.1:14540', 'udpin:0.0.0.0:14540',
'/dev/ttyACM0,921600'). Everything this class hands out is ENU/FLU; NED/FRD exists only
on the wire, converted through coop_landing.link.frames.

Time is injected: every call that needs it takes `t` [s] from the caller's clock (sim
time in simulation, ROS time in the field). Nothing here blocks: the arming/offboard
handshake is a small state machine the caller ticks (`OffboardHandshake`).
"""
from __future__ import annotations

import enum
import math
import os
from collections import Counter, deque
from dataclasses import dataclass, field

import numpy as np

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402  (MAVLINK20 must be set first)

from coop_landing.link import frames  # noqa: E402
from coop_landing.link.fc_notices import (  # noqa: E402
    REPEAT_S,
    Notice,
    ack_notice,
    enum_name,
    odometry_frame_problem,
)
from coop_landing.link.timesync import TimeSync  # noqa: E402

mav = mavutil.mavlink
# PX4's custom_mode: main mode in bits 16-23, sub mode in bits 24-31 (both ends use these).
PX4_MAIN_AUTO, PX4_MAIN_OFFBOARD = 4, 6
PX4_SUB_LOITER, PX4_SUB_LAND = 3, 6
ATTITUDE_IGNORE = 128      # SET_ATTITUDE_TARGET type_mask: rates + thrust only


@dataclass(frozen=True)
class VehicleOdometry:
    """The vehicle's state from ODOMETRY, in ENU/FLU, valid at t [s] (caller's clock: the
    message's own stamp on our clock when the clock offset is known or TIMESYNC has
    estimated it, else its arrival time)."""

    t: float
    p: np.ndarray
    v: np.ndarray
    R: np.ndarray
    omega_body: np.ndarray


@dataclass
class VehicleStatus:
    armed: bool = False
    main_mode: int = 0
    sub_mode: int = 0
    landed_state: int = mav.MAV_LANDED_STATE_UNDEFINED
    last_heartbeat_t: float = -math.inf
    statustext: deque = field(default_factory=lambda: deque(maxlen=100))   # (t, text)

    @property
    def offboard(self) -> bool:
        return self.main_mode == PX4_MAIN_OFFBOARD

    @property
    def landing(self) -> bool:
        return self.main_mode == PX4_MAIN_AUTO and self.sub_mode == PX4_SUB_LAND

    @property
    def holding(self) -> bool:
        return self.main_mode == PX4_MAIN_AUTO and self.sub_mode == PX4_SUB_LOITER


class MavlinkClient:
    """Telemetry in, setpoints and commands out.

    thrust_max_m_s2: mass-normalised thrust at full throttle (TWR g): SET_ATTITUDE_TARGET's
    thrust is c / thrust_max (PX4's linear thrust model, hover at 1 / TWR).
    """

    def __init__(self, url: str, thrust_max_m_s2: float, vehicle_system_id: int = 1,
                 own_system_id: int = 1, own_component_id: int = 191,
                 vehicle_clock_offset_s: float | None = None) -> None:
        """vehicle_clock_offset_s: our clock minus the vehicle's (ODOMETRY.time_usec), when
        known (the simulated FC runs on the same clock: 0); None: estimated by TIMESYNC
        (link/timesync.py), odometry stamped with its arrival time until the first answer."""
        self.conn = mavutil.mavlink_connection(url, source_system=own_system_id,
                                               source_component=own_component_id,
                                               dialect="common")
        self.thrust_max = thrust_max_m_s2
        self.clock_offset = vehicle_clock_offset_s
        self.timesync = TimeSync()
        self.target_system = vehicle_system_id
        self.own_system, self.own_component = own_system_id, own_component_id
        self.target_component = 1
        self.odometry: VehicleOdometry | None = None
        self.status = VehicleStatus()
        self.acks: dict[int, int] = {}
        self.foreign_messages = 0
        self.bad_messages = 0
        self.rejected: Counter[str] = Counter()     # odometry not read, by reason
        self.odometry_resets = 0                    # ODOMETRY.reset_counter changes
        self._reset_counter: int | None = None
        # For the operator (the ROS bridge logs them): STATUSTEXT, COMMAND_ACK, resets.
        self.notices: deque[Notice] = deque(maxlen=200)
        self._said: dict[str, float] = {}
        self._next_heartbeat = -math.inf
        # Called with each new VehicleOdometry (the ROS bridge publishes every one).
        self.odometry_listeners: list = []

    # -- in -------------------------------------------------------------------------------
    def poll(self, t: float) -> int:
        """Read every pending message; returns how many were used."""
        used = 0
        while True:
            msg = self.conn.recv_match(blocking=False)
            if msg is None:
                return used
            kind = msg.get_type()
            if kind == "BAD_DATA":
                self.bad_messages += 1
                continue
            if msg.get_srcSystem() != self.target_system:
                self.foreign_messages += 1
                continue
            used += 1
            if kind == "ODOMETRY":
                self._odometry(msg, t)
            elif kind == "HEARTBEAT" and msg.get_srcComponent() == self.target_component:
                self.status.armed = bool(msg.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
                self.status.main_mode = (msg.custom_mode >> 16) & 0xFF
                self.status.sub_mode = (msg.custom_mode >> 24) & 0xFF
                self.status.last_heartbeat_t = t
            elif kind == "EXTENDED_SYS_STATE":
                self.status.landed_state = msg.landed_state
            elif kind == "COMMAND_ACK":
                # PX4 sends its ACKs on every link: one for a ground station is not ours.
                if getattr(msg, "target_system", 0) not in (0, self.own_system) or \
                        getattr(msg, "target_component", 0) not in (0, self.own_component):
                    continue
                self.acks[msg.command] = msg.result
                self._notice(ack_notice(t, msg.command, msg.result))
            elif kind == "TIMESYNC" and msg.get_srcComponent() == self.target_component:
                if msg.tc1 == 0:             # the FC syncing to us (PX4 does): answer
                    self.conn.mav.timesync_send(int(round(t * 1e9)), msg.ts1)
                else:
                    self.timesync.on_answer(t, msg.tc1, msg.ts1)
            elif kind == "STATUSTEXT":
                self.status.statustext.append((t, msg.text))
                self._notice(Notice(t, msg.severity, f"FCU: {msg.text}"))

    def _notice(self, notice: Notice) -> None:
        """Queue a notice for the operator, unless the same text was said under REPEAT_S ago
        (a refused command retried every half second)."""
        if notice.t - self._said.get(notice.text, -math.inf) >= REPEAT_S:
            self._said[notice.text] = notice.t
            self.notices.append(notice)

    def _odometry(self, msg, t: float) -> None:
        q = msg.q       # (w, x, y, z): NED <- FRD
        values = [msg.x, msg.y, msg.z, *q, msg.vx, msg.vy, msg.vz, msg.rollspeed,
                  msg.pitchspeed, msg.yawspeed]
        problem = odometry_frame_problem(msg.frame_id, msg.child_frame_id)
        if problem is None and not all(math.isfinite(v) for v in values):
            problem = "ODOMETRY with a non-finite value"
        if problem is not None:
            self.bad_messages += 1
            if not self.rejected[problem]:
                self._notice(Notice(t, mav.MAV_SEVERITY_ERROR, f"{problem}: odometry dropped"))
            self.rejected[problem] += 1
            return
        if self._reset_counter is not None and msg.reset_counter != self._reset_counter:
            self.odometry_resets += 1
            self._notice(Notice(t, mav.MAV_SEVERITY_WARNING,
                                f"ODOMETRY reset_counter {self._reset_counter} -> "
                                f"{msg.reset_counter}: the FC's estimate was reset"))
        self._reset_counter = msg.reset_counter
        R_ned_frd = frames.quat_to_rot([q[1], q[2], q[3], q[0]])
        R = frames.rot_ned_frd_to_enu_flu(R_ned_frd)
        v = np.array([msg.vx, msg.vy, msg.vz])
        v_ned = R_ned_frd @ v if msg.child_frame_id == mav.MAV_FRAME_BODY_FRD else v
        # With a known offset the vehicle's stamp is used as it is: in the ROS graph the FC
        # runs on the sim clock, which the companion's ROS clock may trail by a few steps.
        # TIMESYNC's estimate is good to half a round trip: never later than the arrival.
        offset = self.clock_offset if self.clock_offset is not None else self.timesync.offset_s
        stamp = t if offset is None else msg.time_usec * 1e-6 + offset
        if self.clock_offset is None:
            stamp = min(stamp, t)
        self.odometry = VehicleOdometry(
            stamp, frames.ned_to_enu([msg.x, msg.y, msg.z]), frames.ned_to_enu(v_ned), R,
            frames.frd_to_flu([msg.rollspeed, msg.pitchspeed, msg.yawspeed]))
        for listener in self.odometry_listeners:
            listener(self.odometry)

    # -- out ------------------------------------------------------------------------------
    def heartbeat(self, t: float) -> None:
        """Our own 1 Hz heartbeat (PX4 and mavros expect one from a companion computer), and
        the TIMESYNC requests while the vehicle's clock offset is not known."""
        if t >= self._next_heartbeat:
            self._next_heartbeat = t + 1.0
            self.conn.mav.heartbeat_send(mav.MAV_TYPE_ONBOARD_CONTROLLER,
                                         mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE)
        ts1 = self.timesync.request(t) if self.clock_offset is None else None
        if ts1 is not None:
            self.conn.mav.timesync_send(0, ts1)

    def send_rates_thrust(self, t: float, omega_flu: np.ndarray, thrust_m_s2: float,
                          motors_cut: bool = False) -> None:
        """Body rates [rad/s] FLU and mass-normalised collective thrust [m/s**2]. A
        non-finite value is never sent: zero rates at the same thrust go instead."""
        omega = np.asarray(omega_flu, dtype=float)
        if not (np.all(np.isfinite(omega)) and math.isfinite(thrust_m_s2)):
            raise ValueError(f"refusing non-finite setpoint rates={omega} "
                             f"thrust={thrust_m_s2}")
        w = frames.flu_to_frd(omega)
        u = min(max(thrust_m_s2 / self.thrust_max, 0.0), 1.0)
        self.conn.mav.set_attitude_target_send(
            int(t * 1000) & 0xFFFFFFFF, self.target_system, self.target_component,
            ATTITUDE_IGNORE, [1.0, 0.0, 0.0, 0.0], float(w[0]), float(w[1]), float(w[2]), u)

    def _command(self, command: int, *params: float) -> None:
        self.acks.pop(command, None)
        p = list(params) + [0.0] * (7 - len(params))
        self.conn.mav.command_long_send(self.target_system, self.target_component, command,
                                        0, *p)

    def arm(self, arm: bool = True, force: bool = False) -> None:
        """Arm or disarm; force: PX4's 21196 (disarm even where its land detector has not
        seen the vehicle land, e.g. on a deck that moves)."""
        self._command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1.0 if arm else 0.0,
                      FORCE_ARM_DISARM if force else 0.0)

    def set_offboard(self) -> None:
        self._command(mav.MAV_CMD_DO_SET_MODE, mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                      PX4_MAIN_OFFBOARD)

    def set_hold(self) -> None:
        self._command(mav.MAV_CMD_DO_SET_MODE, mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                      PX4_MAIN_AUTO, PX4_SUB_LOITER)

    def set_message_interval(self, message_id: int, rate_hz: float) -> None:
        """MAV_CMD_SET_MESSAGE_INTERVAL: `message_id` at `rate_hz` [Hz]."""
        self._command(mav.MAV_CMD_SET_MESSAGE_INTERVAL, float(message_id), 1e6 / rate_hz)

    def land(self) -> None:
        self._command(mav.MAV_CMD_DO_SET_MODE, mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                      PX4_MAIN_AUTO, PX4_SUB_LAND)

    def close(self) -> None:
        self.conn.close()


FORCE_ARM_DISARM = 21196.0    # MAV_CMD_COMPONENT_ARM_DISARM param2: PX4's "force"


class TouchdownDisarm:
    """When the motors are cut at touchdown, disarm (forced), so that the rotors stop: at
    idle they still lift ~10 % of the weight off the skids, which on a deck tilted ~23 deg
    with skid friction 0.5 is the margin between holding and sliding (docs/RESULTS.md,
    "The touchdown standard"). Only for a cut that begins with the vehicle armed in
    OFFBOARD, retried every `retry_s` up to `attempts` times, and never again once the
    vehicle has reported disarmed: a pilot who re-arms (the cut setpoints may still be
    streaming after a landing) or took over in another mode is never disarmed."""

    def __init__(self, client: MavlinkClient, retry_s: float = 0.5, attempts: int = 6) -> None:
        self.client = client
        self.retry_s = retry_s
        self.attempts = attempts
        self.requests = 0
        self._cut = False            # the previous tick's cut
        self._active = False         # this cut is to be disarmed
        self._last = -math.inf

    def tick(self, t: float, motors_cut: bool) -> None:
        status = self.client.status
        if motors_cut and not self._cut:          # a cut begins
            self._active = status.armed and status.offboard
            self.requests = 0
        self._cut = motors_cut
        if not motors_cut or not self._active:
            self._active = False
            return
        if not status.armed or self.requests >= self.attempts:
            self._active = False                  # done (or given up): never again
            return
        if t - self._last >= self.retry_s:
            self.client.arm(False, force=True)
            self.requests += 1
            self._last = t


class HandshakePhase(enum.Enum):
    STREAM = "stream"
    ARM = "arm"
    OFFBOARD = "offboard"
    DONE = "done"
    FAILED = "failed"


class OffboardHandshake:
    """Arm and enter OFFBOARD the way PX4 wants it: stream setpoints first, then arm, then
    switch mode, each confirmed by the vehicle's heartbeat, retried every `retry_s`.
    The caller keeps sending setpoints and calls `tick(t)` at its own rate."""

    def __init__(self, client: MavlinkClient, t_start: float, stream_s: float = 0.3,
                 retry_s: float = 0.5, timeout_s: float = 10.0) -> None:
        self.client = client
        self.phase = HandshakePhase.STREAM
        self.reason = ""
        self._t0 = t_start
        self._stream_s, self._retry_s, self._timeout = stream_s, retry_s, timeout_s
        self._last_try = -math.inf

    def tick(self, t: float) -> HandshakePhase:
        status = self.client.status
        if self.phase in (HandshakePhase.DONE, HandshakePhase.FAILED):
            return self.phase
        if t - self._t0 > self._timeout:
            self.reason = (f"no {self.phase.value} confirmation within {self._timeout} s "
                           f"(armed={status.armed}, main_mode={status.main_mode})")
            self.phase = HandshakePhase.FAILED
            return self.phase
        if self.phase is HandshakePhase.STREAM and t - self._t0 >= self._stream_s:
            self.phase = HandshakePhase.ARM
        if self.phase is HandshakePhase.ARM:
            if status.armed:
                self.phase = HandshakePhase.OFFBOARD
                self._last_try = -math.inf
            elif t - self._last_try >= self._retry_s:
                self.client.arm(True)
                self._last_try = t
        if self.phase is HandshakePhase.OFFBOARD:
            if status.offboard and status.armed:
                self.phase = HandshakePhase.DONE
            elif t - self._last_try >= self._retry_s:
                self.client.set_offboard()
                self._last_try = t
        return self.phase


def result_name(result: int) -> str:
    """MAV_RESULT_ACCEPTED, MAV_RESULT_DENIED, ... for a COMMAND_ACK result code."""
    return enum_name("MAV_RESULT", result)


class RateRequest:
    """Ask the vehicle to stream ODOMETRY at `rate_hz` (PX4 sends 30 Hz on an Onboard link
    unless asked), retried every `retry_s` until its COMMAND_ACK comes; `outcome` then names
    the result. The caller calls `tick(t)` at its own rate."""

    def __init__(self, client: MavlinkClient, rate_hz: float, retry_s: float = 0.5,
                 tries: int = 10) -> None:
        self.client = client
        self.rate_hz = rate_hz
        self.retry_s, self.tries = retry_s, tries
        self.sent = 0
        self.outcome: str | None = None      # None while waiting for the answer
        self._last = -math.inf

    @property
    def accepted(self) -> bool:
        return self.outcome == "MAV_RESULT_ACCEPTED"

    def tick(self, t: float) -> str | None:
        if self.outcome is not None:
            return self.outcome
        # Only an answer to our own request counts (_command drops the older one).
        result = self.client.acks.get(mav.MAV_CMD_SET_MESSAGE_INTERVAL) if self.sent else None
        if result is not None:
            self.outcome = result_name(result)
        elif t - self._last >= self.retry_s:
            if self.sent >= self.tries:
                self.outcome = f"no COMMAND_ACK after {self.sent} requests"
            else:
                self.client.set_message_interval(mav.MAVLINK_MSG_ID_ODOMETRY, self.rate_hz)
                self.sent += 1
                self._last = t
        return self.outcome
