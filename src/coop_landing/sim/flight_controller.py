"""A PX4-like flight controller for the simulated quadrotor, behind a MAVLink endpoint.

Inner loop as PX4's multicopter rate controller: body-rate PID (gains as angular
acceleration per rate error, so they scale with the inertia), a quad-X mixer with motor
limits, and collective thrust normalised so that 1.0 is full thrust (hover at 1 / TWR, the
linear thrust model). Modes as PX4's: OFFBOARD follows SET_ATTITUDE_TARGET (body rates +
thrust); HOLD (AUTO.LOITER) and LAND run an internal position controller. PX4's offboard
failsafe: a setpoint older than `offboard_timeout_s` switches to HOLD, and after
`hold_before_land_s` to LAND; LAND descends at `land_speed_m_s`, detects the landing and
disarms.

MAVLink (common dialect, v2) on UDP: HEARTBEAT with PX4's custom_mode encoding,
COMMAND_LONG (arm/disarm, DO_SET_MODE, NAV_LAND, SET_MESSAGE_INTERVAL for ODOMETRY: it
streams `telemetry_rate_hz` until asked, as PX4 does) with COMMAND_ACK, SET_ATTITUDE_TARGET in;
ODOMETRY (`telemetry_rate_hz`), ATTITUDE, ATTITUDE_QUATERNION, LOCAL_POSITION_NED
(`attitude_rate_hz`), EXTENDED_SYS_STATE, STATUSTEXT out.
Messages addressed to another system are ignored and counted. Frames are converted only
through coop_landing.link.frames.
"""
from __future__ import annotations

import enum
import math

import numpy as np

from coop_landing.config import FlightControllerConfig
from coop_landing.control.geometric import attitude_error, desired_attitude
from coop_landing.link import frames
from coop_landing.link.mavlink import (
    PX4_MAIN_AUTO,
    PX4_MAIN_OFFBOARD,
    PX4_SUB_LAND,
    PX4_SUB_LOITER,
    mav,
    mavutil,
)
from coop_landing.sim.odometry_error import OdometryError
from coop_landing.sim.quad_model import QuadModel

G = 9.81


class FCMode(enum.Enum):
    IDLE = "idle"            # armed or not, no mode giving setpoints: motors at idle / off
    OFFBOARD = "offboard"
    HOLD = "hold"
    LAND = "land"


def px4_custom_mode(mode: FCMode) -> int:
    """PX4's custom_mode field: main mode in bits 16-23, sub mode in bits 24-31."""
    if mode is FCMode.OFFBOARD:
        return PX4_MAIN_OFFBOARD << 16
    if mode is FCMode.HOLD:
        return (PX4_MAIN_AUTO << 16) | (PX4_SUB_LOITER << 24)
    if mode is FCMode.LAND:
        return (PX4_MAIN_AUTO << 16) | (PX4_SUB_LAND << 24)
    return 1 << 16   # MANUAL


def mode_from_custom(custom_mode: int) -> FCMode:
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    if main == PX4_MAIN_OFFBOARD:
        return FCMode.OFFBOARD
    if main == PX4_MAIN_AUTO and sub == PX4_SUB_LOITER:
        return FCMode.HOLD
    if main == PX4_MAIN_AUTO and sub == PX4_SUB_LAND:
        return FCMode.LAND
    return FCMode.IDLE


class RateController:
    """Body-rate PID + mixer: (rates FLU [rad/s], collective [N]) -> rotor thrusts [N]."""

    def __init__(self, cfg: FlightControllerConfig, model: QuadModel, inertia: np.ndarray):
        self.cfg = cfg
        self.model = model
        self.J = np.asarray(inertia, dtype=float)
        self.kp = np.asarray(cfg.rate_kp_1_s)
        self.ki = np.asarray(cfg.rate_ki_1_s2)
        self.kd = np.asarray(cfg.rate_kd)
        self.A = model.allocation()
        self.A_inv = np.linalg.inv(self.A)
        self.integral = np.zeros(3)
        self._omega_prev: np.ndarray | None = None

    def reset(self) -> None:
        self.integral[:] = 0.0
        self._omega_prev = None

    def step(self, omega_des: np.ndarray, omega: np.ndarray, collective_n: float,
             dt: float) -> np.ndarray:
        error = omega_des - omega
        limit = self.cfg.rate_integral_max_rad_s2
        self.integral = np.clip(self.integral + self.ki * error * dt, -limit, limit)
        d_omega = np.zeros(3) if self._omega_prev is None else (omega - self._omega_prev) / dt
        self._omega_prev = omega.copy()
        alpha = self.kp * error + self.integral - self.kd * d_omega
        torque = self.J * alpha + np.cross(omega, self.J * omega)
        return self.mix(collective_n, torque)

    def mix(self, collective_n: float, torque: np.ndarray) -> np.ndarray:
        """Rotor thrusts for a collective and torques; on saturation yaw goes first, then
        the collective moves to keep roll/pitch authority, then roll/pitch are scaled."""
        f_max = self.model.max_thrust_per_rotor_n
        f = self.A_inv @ np.array([collective_n, *torque])
        if f.min() >= 0.0 and f.max() <= f_max:
            return f
        f_att = self.A_inv @ np.array([0.0, torque[0], torque[1], 0.0])
        span = f_att.max() - f_att.min()
        if span > f_max:
            f_att *= f_max / span
        f_col = self.A_inv @ np.array([collective_n, 0.0, 0.0, 0.0])
        lo, hi = -f_att.min(), f_max - f_att.max()
        per_rotor = min(max(f_col[0], lo), hi)
        f = np.full(4, per_rotor) + f_att
        f_yaw = self.A_inv @ np.array([0.0, 0.0, 0.0, torque[2]])
        room = np.where(f_yaw > 0, (f_max - f) / np.maximum(f_yaw, 1e-12),
                        f / np.maximum(-f_yaw, 1e-12))
        scale = float(np.clip(room.min(), 0.0, 1.0))
        return np.clip(f + scale * f_yaw, 0.0, f_max)


class SimFlightController:
    """The vehicle side of MAVLink plus the inner loop. `service()` reads pending
    messages, `step()` runs the controller for one physics step and streams telemetry."""

    def __init__(self, cfg: FlightControllerConfig, model: QuadModel, inertia: np.ndarray,
                 url: str = "udpin:127.0.0.1:0",
                 odometry_rng: np.random.Generator | None = None) -> None:
        self.cfg = cfg
        # What its estimator gets wrong (config odometry: rtk | gps | truth)
        self.odometry_error = OdometryError(
            cfg.odometry_quality,
            odometry_rng if odometry_rng is not None else np.random.default_rng(0))
        self.model = model
        self.rates = RateController(cfg, model, inertia)
        self.conn = mavutil.mavlink_connection(url, source_system=cfg.system_id,
                                               source_component=cfg.component_id,
                                               dialect="common")
        self.mode = FCMode.IDLE
        self.armed = False
        self.landed = True
        self.t = 0.0
        self.failsafe_reason = ""
        self.rejected_messages = 0
        self.setpoint_time = -math.inf
        self.setpoint_rates = np.zeros(3)
        self.setpoint_thrust = 0.0
        # [s] lockstep (sim/lockstep.py): a setpoint takes effect this long after the stamp
        # it carries (the odometry it answers); None: on arrival, as a real FC does.
        self.setpoint_latency_s: float | None = None
        self._pending: list[tuple[float, np.ndarray, float]] = []
        self.setpoint_listeners = []      # callables(stamp [s]) on every setpoint received
        self.odometry_sent_t: float | None = None    # [s] the newest ODOMETRY's stamp
        # [s] the oldest setpoint flown in OFFBOARD so far (how close the stream came to
        # the offboard timeout)
        self.max_setpoint_age_s = 0.0
        self.max_setpoint_age_at_s = 0.0
        self._hold_since = 0.0
        self._hold_point = np.zeros(3)
        self._hold_yaw = 0.0
        self._land_ref_z = 0.0
        self._land_still_since: float | None = None
        self._next_telemetry = 0.0
        self._next_attitude = 0.0
        self.odometry_rate_hz = cfg.telemetry_rate_hz      # [Hz] (SET_MESSAGE_INTERVAL)
        self._next_heartbeat = 0.0
        self._next_ext_state = 0.0
        self._state = None
        self._peer_known = False     # telemetry starts once a companion has spoken
        self._service_t = 0.0        # [s] the clock of the messages being handled
        # [m] added to the reported position (fault injection: an estimator reset jump)
        self.position_offset = np.zeros(3)

    @property
    def port(self) -> int:
        """The UDP port the endpoint listens on (url 'udpin:127.0.0.1:0' picks one)."""
        return self.conn.port.getsockname()[1]

    # -- MAVLink in -----------------------------------------------------------------------
    def service(self, t: float | None = None) -> int:
        """Handle every pending message at time t [s] (the world's clock, for TIMESYNC's
        answer; None: the last step's); returns how many were read."""
        self._service_t = self.t if t is None else t
        count = 0
        while True:
            msg = self.conn.recv_match(blocking=False)
            if msg is None:
                return count
            count += 1
            self._peer_known = True
            self._handle(msg)

    def _ours(self, msg) -> bool:
        target = getattr(msg, "target_system", self.cfg.system_id)
        if target not in (0, self.cfg.system_id):
            self.rejected_messages += 1
            return False
        return True

    def _handle(self, msg) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA" or not self._ours(msg):
            return
        if kind == "SET_ATTITUDE_TARGET":
            rates = np.array([msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate])
            if not (np.all(np.isfinite(rates)) and math.isfinite(msg.thrust)):
                self.rejected_messages += 1
                return
            rates, thrust = frames.frd_to_flu(rates), min(max(float(msg.thrust), 0.0), 1.0)
            stamp = msg.time_boot_ms * 1e-3
            if self.setpoint_latency_s is None:
                self._apply_setpoint(rates, thrust)
            else:
                self._pending.append((stamp, rates, thrust))
            for listener in self.setpoint_listeners:
                listener(stamp)
        elif kind == "COMMAND_LONG":
            self._command(msg)
        elif kind == "TIMESYNC" and msg.tc1 == 0:     # as PX4: answer with our clock [ns]
            self.conn.mav.timesync_send(max(1, int(round(self._service_t * 1e9))), msg.ts1)

    def _apply_setpoint(self, rates: np.ndarray, thrust: float) -> None:
        self.setpoint_rates, self.setpoint_thrust, self.setpoint_time = rates, thrust, self.t

    def _apply_due_setpoints(self, t: float) -> None:
        """Lockstep: the setpoints whose stamp + latency has come, in order."""
        while self._pending and self._pending[0][0] + self.setpoint_latency_s <= t + 1e-9:
            _, rates, thrust = self._pending.pop(0)
            self._apply_setpoint(rates, thrust)

    def _ack(self, command: int, result: int) -> None:
        self.conn.mav.command_ack_send(command, result)

    def _command(self, msg) -> None:
        cmd = msg.command
        if cmd == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            arm = msg.param1 > 0.5
            if arm and not self.armed:
                self.armed = True
                self.rates.reset()
            elif not arm:
                self.armed = False
                self.mode = FCMode.IDLE
            self._ack(cmd, mav.MAV_RESULT_ACCEPTED)
        elif cmd == mav.MAV_CMD_DO_SET_MODE:
            main, sub = int(msg.param2), int(msg.param3)
            if main == PX4_MAIN_OFFBOARD:
                # PX4 refuses OFFBOARD until setpoints are streaming.
                if self.t - self.setpoint_time > self.cfg.offboard_timeout_s:
                    self._ack(cmd, mav.MAV_RESULT_DENIED)
                    return
                self._enter(FCMode.OFFBOARD)
            elif main == PX4_MAIN_AUTO and sub == PX4_SUB_LOITER:
                self._enter(FCMode.HOLD)
            elif main == PX4_MAIN_AUTO and sub == PX4_SUB_LAND:
                self._enter(FCMode.LAND)
            else:
                self._ack(cmd, mav.MAV_RESULT_UNSUPPORTED)
                return
            self._ack(cmd, mav.MAV_RESULT_ACCEPTED)
        elif cmd == mav.MAV_CMD_NAV_LAND:
            self._enter(FCMode.LAND)
            self._ack(cmd, mav.MAV_RESULT_ACCEPTED)
        elif cmd == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            self._ack(cmd, self._message_interval(int(msg.param1), msg.param2))
        else:
            self._ack(cmd, mav.MAV_RESULT_UNSUPPORTED)

    def _message_interval(self, message_id: int, interval_us: float) -> int:
        """SET_MESSAGE_INTERVAL: ODOMETRY only (the rest has fixed rates here); interval
        0 restores the default, > 0 sets it [us]; -1 (off) is refused: the companion needs
        it."""
        if message_id != mav.MAVLINK_MSG_ID_ODOMETRY:
            return mav.MAV_RESULT_UNSUPPORTED
        if not math.isfinite(interval_us) or interval_us < 0.0 or 0.0 < interval_us < 1e3:
            return mav.MAV_RESULT_DENIED
        self.odometry_rate_hz = (self.cfg.telemetry_rate_hz if interval_us == 0.0
                                 else 1e6 / interval_us)
        return mav.MAV_RESULT_ACCEPTED

    def _enter(self, mode: FCMode, reason: str = "") -> None:
        state = self._state
        if state is not None:
            if mode is FCMode.HOLD:
                self._hold_point = state.p.copy()
                self._hold_yaw = math.atan2(state.R[1, 0], state.R[0, 0])
                self._hold_since = self.t
            elif mode is FCMode.LAND:
                if self.mode is not FCMode.HOLD:
                    self._hold_point = state.p.copy()
                    self._hold_yaw = math.atan2(state.R[1, 0], state.R[0, 0])
                self._land_ref_z = state.p[2]
                self._land_still_since = None
        if reason:
            self.failsafe_reason = reason
            self.conn.mav.statustext_send(mav.MAV_SEVERITY_CRITICAL,
                                          f"Failsafe: {reason}"[:50].encode())
        self.mode = mode

    def pilot_switch(self, mode: FCMode) -> bool:
        """The pilot's RC mode switch (not MAVLink): as PX4, OFFBOARD is refused while no
        setpoint stream is coming in (said in a STATUSTEXT). True if the mode was taken."""
        if mode is FCMode.OFFBOARD and self.t - self.setpoint_time > self.cfg.offboard_timeout_s:
            self.conn.mav.statustext_send(mav.MAV_SEVERITY_WARNING,
                                          b"Switching to Offboard is currently not available")
            return False
        self._enter(mode)
        return True

    def start_hovering(self, state) -> None:
        """Armed and holding position at `state` (BodyState): the sim's stand-in for a
        take-off flown by the pilot or PX4 before the companion computer takes over."""
        self._state = state
        self.armed = True
        self.landed = False
        self.rates.reset()
        self._enter(FCMode.HOLD)

    # -- control --------------------------------------------------------------------------
    def step(self, t: float, dt: float, state) -> np.ndarray:
        """Rotor thrust commands [N] for one physics step; `state` is the vehicle's
        BodyState (ENU/FLU), as PX4's own estimator would give it."""
        self.t = t
        self._state = state
        if self._pending:
            self._apply_due_setpoints(t)
        if self.mode is FCMode.OFFBOARD and t - self.setpoint_time > self.max_setpoint_age_s:
            self.max_setpoint_age_s, self.max_setpoint_age_at_s = t - self.setpoint_time, t
        if (self.mode is FCMode.OFFBOARD
                and t - self.setpoint_time > self.cfg.offboard_timeout_s):
            self._enter(FCMode.HOLD, "offboard lost")
        if (self.mode is FCMode.HOLD and self.failsafe_reason
                and t - self._hold_since > self.cfg.hold_before_land_s):
            self._enter(FCMode.LAND, "offboard lost, landing")
        commands = np.zeros(4)
        if self.armed:
            full = 4.0 * self.model.max_thrust_per_rotor_n
            if self.mode is FCMode.OFFBOARD:
                omega_des, collective = self.setpoint_rates, self.setpoint_thrust * full
            elif self.mode in (FCMode.HOLD, FCMode.LAND):
                omega_des, collective = self._position_hold(state, dt)
            else:
                omega_des, collective = np.zeros(3), 0.05 * full   # armed idle spin
            commands = self.rates.step(omega_des, state.omega_body, collective, dt)
            if collective <= 0.05 * full and self.mode is FCMode.IDLE:
                self.rates.reset()
        self.landed = self._landed_detector(state, t)
        self._telemetry(t, state)
        return commands

    def _position_hold(self, state, dt: float) -> tuple[np.ndarray, float]:
        cfg = self.cfg
        ref = self._hold_point.copy()
        v_ref = np.zeros(3)
        if self.mode is FCMode.LAND:
            self._land_ref_z -= cfg.land_speed_m_s * dt
            ref[2] = self._land_ref_z
            v_ref[2] = -cfg.land_speed_m_s
        a_des = (np.asarray(cfg.hold_kp_1_s2) * (ref - state.p)
                 + np.asarray(cfg.hold_kv_1_s) * (v_ref - state.v))
        a_des = np.clip(a_des, -4.0, 4.0) + np.array([0.0, 0.0, G])
        R_des = desired_attitude(a_des, self._hold_yaw, state.R)
        omega = -cfg.hold_attitude_gain_1_s * attitude_error(state.R, R_des)
        collective = max(float(a_des @ state.R[:, 2]), 0.0) * self.model.mass
        return omega, collective

    def _landed_detector(self, state, t: float) -> bool:
        """PX4-like: in LAND, no vertical motion for 1 s while the reference keeps going
        down means the ground holds the vehicle: landed, and disarm."""
        if self.mode is FCMode.LAND and self.armed:
            still = abs(state.v[2]) < 0.1 and self._land_ref_z < state.p[2] - 0.3
            if still:
                if self._land_still_since is None:
                    self._land_still_since = t
                elif t - self._land_still_since > 1.0:
                    self.armed = False
                    self.mode = FCMode.IDLE
                    return True
            else:
                self._land_still_since = None
            return False
        if not self.armed:
            return self.landed or abs(state.v[2]) < 0.05
        return False

    # -- MAVLink out ----------------------------------------------------------------------
    def _telemetry(self, t: float, state) -> None:
        if not self._peer_known:
            return
        boot_ms = int(t * 1000) & 0xFFFFFFFF
        if t >= self._next_heartbeat:
            self._next_heartbeat = t + 1.0 / self.cfg.heartbeat_rate_hz
            base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            if self.armed:
                base |= mav.MAV_MODE_FLAG_SAFETY_ARMED
            self.conn.mav.heartbeat_send(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, base,
                                         px4_custom_mode(self.mode),
                                         mav.MAV_STATE_ACTIVE if self.armed
                                         else mav.MAV_STATE_STANDBY)
        if t >= self._next_ext_state:
            self._next_ext_state = t + 0.1
            landed = (mav.MAV_LANDED_STATE_ON_GROUND if self.landed else
                      mav.MAV_LANDED_STATE_LANDING if self.mode is FCMode.LAND else
                      mav.MAV_LANDED_STATE_IN_AIR)
            self.conn.mav.extended_sys_state_send(mav.MAV_VTOL_STATE_MC, landed)
        if t < self._next_telemetry:
            return
        # Scheduled, not restarted: 100 Hz on a 240 Hz physics clock stays 100 Hz on
        # average (every 2 or 3 steps) instead of falling to 80 Hz.
        self._next_telemetry = max(self._next_telemetry + 1.0 / self.odometry_rate_hz, t)
        R_ned_frd = frames.rot_enu_flu_to_ned_frd(state.R)
        qx, qy, qz, qw = frames.rot_to_quat(R_ned_frd)
        w = frames.flu_to_frd(state.omega_body)
        dp, dv = self.odometry_error.sample(t)
        p_ned = frames.enu_to_ned(state.p + dp + self.position_offset)
        v_ned = frames.enu_to_ned(state.v + dv)
        v_frd = R_ned_frd.T @ v_ned
        roll, pitch, yaw = frames.euler_zyx(R_ned_frd)
        if t >= self._next_attitude:
            # For a ground station: no companion node reads them, and each datagram costs
            # the world a socket write (10 % of sim_world's wall time at 120 Hz).
            self._next_attitude = max(self._next_attitude + 1.0 / self.cfg.attitude_rate_hz, t)
            self.conn.mav.attitude_send(boot_ms, roll, pitch, yaw, *w)
            self.conn.mav.attitude_quaternion_send(boot_ms, qw, qx, qy, qz, *w)
            self.conn.mav.local_position_ned_send(boot_ms, *p_ned, *v_ned)
        nan21 = [float("nan")] * 21
        self.conn.mav.odometry_send(int(t * 1e6), mav.MAV_FRAME_LOCAL_NED,
                                    mav.MAV_FRAME_BODY_FRD, *p_ned, [qw, qx, qy, qz],
                                    *v_frd, *w, nan21, nan21,
                                    reset_counter=self.odometry_error.resets % 256)
        self.odometry_sent_t = int(t * 1e6) * 1e-6

    def close(self) -> None:
        self.conn.close()
