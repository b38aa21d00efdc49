"""The estimator's front: what feeds the bidirectional EKF (Eq. 11-12) on the drone, from
what the drone really receives, in one object for the in-process runner and the `ekf` node.

- odometry (the FC's, world ENU): drives the prediction with the drone's velocity, and its
  position goes in as a pseudo-measurement every odom_position_period_s (sigma
  odom_position_sigma_m, config/supervisor.yaml);
- the radio's platform reports (what the AGV knows of itself, never the truth): the
  platform velocity at the sigma the AGV gives it, and the deck figures the estimate
  carries. Where the platform is, relative to the drone, comes from the cameras: the EKF
  starts at the first relative observation after the landing command (z^b or z^p: the
  platform at the drone plus it, the relative covariance the observation's), or -
  when the AGV has an absolute fix (its own GNSS) - at the first report after the command,
  at the fix's sigma (metre-level for plain GNSS: the cameras still have to find the
  deck). A fix is used to start the EKF only: its error is slow, fusing it every frame
  would make the filter believe it far more than it is worth;
- z^p from the platform's upward camera (over the radio, deck centre relative to the drone's
  tag, world frame, with its covariance): the tag's offset in the body is added;
- z^b from the drone's downward camera (the tag in the camera frame): rotated into the
  world with the drone's own attitude (odometry, not the simulator's). Unilateral sensing
  (the baselines, no radio) starts the EKF at the first such detection, platform velocity
  unknown, and takes the heading from the estimated velocity. Their papers track the
  platform at a constant velocity, and so does their EKF: no acceleration state (a_p held
  at zero, its prior and random walk zeroed). A drone camera alone would give a_p only from
  the second difference of its fixes: session 20 measured falanga's 1.0 m/s landing turn
  unsafe with it.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.config import EstimatorConfig, SupervisorConfig
from coop_landing.estimation.ekf import BidirectionalEKF, observation_covariance
from coop_landing.estimation.estimate import (
    Estimate,
    PlatformReport,
    deck_normal,
    largest_sigma,
)
from coop_landing.perception.extrinsics import (
    DRONE_TAG_IN_BODY,
    T_BODY_DRONE_CAMERA,
    drone_camera_rotation,
)
from coop_landing.perception.roi import TagPrediction
from coop_landing.platform.servo_aid import ServoAid, servo_aid


def positive_definite(C: np.ndarray) -> bool:
    """A finite, symmetric, positive-definite 3x3 matrix."""
    if C.shape != (3, 3) or not np.all(np.isfinite(C)) or \
            not np.allclose(C, C.T, rtol=1e-6, atol=1e-12):
        return False
    return bool(np.all(np.linalg.eigvalsh(0.5 * (C + C.T)) > 0.0))


START_SIGMA_M = 0.3              # [m] position sigma at the start (beyond a camera's own)
START_SIGMA_V_UNKNOWN = 2.0      # [m/s] platform velocity sigma when no report has come
HEADING_FROM_SPEED_M_S = 0.3     # unilateral: heading from the velocity above this speed


class EstimatorFront:
    def __init__(self, config: EstimatorConfig, rules: SupervisorConfig,
                 drone_camera_tilt_rad: float, fx_px: float, bidirectional: bool = True) -> None:
        if not bidirectional:
            config = dataclasses.replace(config, q_platform_jerk_m2_s5=0.0,
                                         platform_accel_sigma_m_s2=0.0)
        self.config, self.rules = config, rules
        self.R_body_optical = drone_camera_rotation(drone_camera_tilt_rad)
        self.fx_px = fx_px
        self.bidirectional = bidirectional
        self.report: PlatformReport | None = None
        self.start(math.inf)          # nothing starts the EKF before a landing command

    def start(self, t_command: float) -> None:
        """A fresh estimate for one landing, from the landing command at t_command [s] (the
        platform's last report stays: it starts the EKF if it is not older)."""
        self.ekf = BidirectionalEKF(self.config)
        self.t_command = t_command
        self.od = None
        self._next_position = -math.inf

    # -- inputs ------------------------------------------------------------------------------
    def on_odometry(self, od) -> None:
        self.od = od
        ekf, r = self.ekf, self.report
        if self.bidirectional and not ekf.initialised and r is not None and \
                r.position_sigma_m is not None and r.t >= self.t_command:
            ekf.initialise(min(r.t, od.t), od.p, r.p, r.v, START_SIGMA_M, r.velocity_sigma_m_s,
                           od.v, sigma_platform_m=r.position_sigma_m)
        if not ekf.initialised:
            return
        ekf.predict_to(od.t, od.v)
        if od.t + 1e-9 >= self._next_position:
            self._next_position = max(self._next_position + self.rules.odom_position_period_s,
                                      od.t)
            ekf.update_drone_position(od.t, od.p, self.rules.odom_position_sigma_m)

    def on_platform_report(self, report: PlatformReport) -> None:
        self.report = report
        if self.ekf.initialised:
            self.ekf.update_platform_velocity(report.t, report.v, report.velocity_sigma_m_s)

    def _start_from_camera(self, t: float, z: np.ndarray, covariance: np.ndarray,
                           turned: bool = False) -> None:
        """Start the EKF at a first relative observation z [m] at t [s] (bidirectional, no
        absolute fix of the platform): the platform at the drone plus z, the velocity from
        the last report (none yet: unknown); turned: z is a z^p (through the AGV's
        heading, whose error the start then carries)."""
        od, r = self.od, self.report
        C = np.asarray(covariance, float)
        if not (C.shape == (3, 3) and np.all(np.isfinite(C)) and np.all(np.isfinite(z))):
            return
        v, sigma_v = (np.zeros(3), START_SIGMA_V_UNKNOWN) if r is None else \
            (r.v, r.velocity_sigma_m_s)
        self.ekf.initialise(min(t, od.t), od.p, od.p + z, v, START_SIGMA_M, sigma_v, od.v,
                            relative_covariance=C, turned=turned)

    def on_relative(self, t: float, p_rel: np.ndarray, covariance: np.ndarray) -> None:
        """z^p at t [s]: the deck centre relative to the drone's tag [m, world]; refused
        (counted as non-finite) unless its covariance is finite, symmetric and positive
        definite (the radio's quantised correlations could break that)."""
        if self.od is None:
            return
        if not positive_definite(np.asarray(covariance, float)):
            self.ekf.counters.rejected_non_finite += 1
            return
        z = np.asarray(p_rel, float) + self.od.R @ DRONE_TAG_IN_BODY
        if not self.ekf.initialised:
            if self.bidirectional and t >= self.t_command:
                self._start_from_camera(t, z, covariance, turned=True)
            return
        self.ekf.update_relative_covariance(t, z, covariance, "platform_camera")

    def on_detection(self, t: float, p_cam_tag: np.ndarray) -> None:
        """z^b at t [s]: the deck tag in the drone camera's optical frame [m]."""
        od = self.od
        if od is None:
            return
        p_cam_tag = np.asarray(p_cam_tag, float)
        R_wc = od.R @ self.R_body_optical
        z = od.R @ T_BODY_DRONE_CAMERA + R_wc @ p_cam_tag
        if not self.ekf.initialised:
            if t < self.t_command:
                return
            if self.bidirectional:
                R = observation_covariance(self.config, "drone_camera", R_wc,
                                           float(p_cam_tag[2]), self.fx_px,
                                           od.R @ od.omega_body)
                if R is not None:
                    self._start_from_camera(t, z, R)
            else:
                self.ekf.initialise(min(t, od.t), od.p, od.p + z, np.zeros(3), START_SIGMA_M,
                                    START_SIGMA_V_UNKNOWN, od.v)
            return
        self.ekf.update_relative(t, z, R_wc, float(p_cam_tag[2]), self.fx_px, "drone_camera",
                                 omega_b=od.R @ od.omega_body)

    # -- output ------------------------------------------------------------------------------
    def tag_prediction(self, t: float, tag_id: int) -> TagPrediction | None:
        """Where the deck tag should be in the drone camera's optical frame at t [s]: z^b's
        model inverted, the EKF's relative position carried from its time to t at the
        relative velocity, the drone's attitude from odometry; the covariance is the
        relative one rotated into the camera; the tag's normal from the deck's reported
        pitch and heading (none without a report); the velocity is the rate of that position
        in the camera, from the relative velocity and the drone's body rates. None before the
        EKF has started."""
        od, ekf, r = self.od, self.ekf, self.report
        if od is None or not ekf.initialised:
            return None
        rel, v_rel, S = self._relative_at(t)
        R_wc = od.R @ self.R_body_optical
        normal = None if r is None else R_wc.T @ deck_normal(r.pitch, r.heading)
        p_cam = R_wc.T @ (rel - od.R @ T_BODY_DRONE_CAMERA)
        # d p_cam/dt = R_wc^T v_rel - omega_cam x (p_cam + R_body_optical^T T_body_camera)
        omega_cam = self.R_body_optical.T @ od.omega_body
        v_cam = R_wc.T @ v_rel - np.cross(omega_cam,
                                          p_cam + self.R_body_optical.T @ T_BODY_DRONE_CAMERA)
        return TagPrediction(tag_id, p_cam, R_wc.T @ S @ R_wc, normal, v_cam)

    def _relative_at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(deck centre minus drone [m], its rate [m/s], the EKF's relative covariance) at t
        [s]: the EKF's relative position carried from its time at the relative velocity
        (the platform's estimate less the drone's odometry velocity)."""
        rel, S = self.ekf.relative()
        v_rel = self.ekf.v_p - self.od.v
        return rel + v_rel * (t - self.ekf.t), v_rel, S

    def servo_aid(self, t: float) -> ServoAid | None:
        """The drone camera's pose and motion relative to the deck at t [s] for the deck's
        visual servo (platform/servo_aid.py): the EKF's relative position carried to t at the
        relative velocity, attitude and rates from odometry, in the yaw frame of the AGV's
        chassis: its reported heading less the EKF's estimate of that heading's error
        psi_e (the deck's joints turn about the chassis axes). None before the EKF has
        started or without a report."""
        od, ekf, r = self.od, self.ekf, self.report
        if od is None or r is None or not ekf.initialised:
            return None
        rel, v_rel, _ = self._relative_at(t)
        return servo_aid(t, rel, v_rel, od.R, od.omega_body,
                         r.heading - ekf.heading_error, self.R_body_optical,
                         T_BODY_DRONE_CAMERA)

    def _odometry_minus_p_b(self) -> np.ndarray:
        """[m] The latest odometry (carried to the EKF's time) minus the EKF's drone
        position. With anchor_to_odometry the platform estimate is shifted by it: every
        consumer takes the relative position as the platform estimate minus the odometry,
        which is then the EKF's own p_p - p_b, whatever the odometry's error has done
        between its position fixes (the EKF fuses them at odom_position_sigma_m, every
        odom_position_period_s, and follows the odometry's velocity in between). Without,
        its norm is the estimate's odometry_offset_m."""
        od, ekf = self.od, self.ekf
        if od is None or not ekf.initialised:
            return np.zeros(3)
        return od.p + od.v * (ekf.t - od.t) - ekf.p_b

    def estimate(self) -> Estimate | None:
        """None until the EKF has started (and, bidirectional, a report has come) or when
        its state is not finite."""
        ekf, r = self.ekf, self.report
        if not ekf.initialised or (self.bidirectional and r is None):
            return None
        shift = self._odometry_minus_p_b()
        anchored = self.config.anchor_to_odometry
        p, v, a = ekf.p_p + (shift if anchored else 0.0), ekf.v_p, ekf.a_p
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
            return None
        sigma_rel = largest_sigma(ekf.relative()[1])
        sigma_v = largest_sigma(ekf.P[6:9, 6:9])
        offset = 0.0 if anchored else float(np.linalg.norm(shift))
        offset = offset if math.isfinite(offset) else math.inf
        if r is None:
            heading = math.atan2(v[1], v[0]) if math.hypot(v[0], v[1]) > \
                HEADING_FROM_SPEED_M_S else 0.0
            return Estimate(ekf.t, p, v, heading, sigma_rel, sigma_v, None,
                            odometry_offset_m=offset, a=a)
        return Estimate(ekf.t, p, v, r.heading, sigma_rel, sigma_v, r.t, r.pitch, r.pitch_rate,
                        r.pitch_target, r.lane_remaining_m, odometry_offset_m=offset, a=a)
