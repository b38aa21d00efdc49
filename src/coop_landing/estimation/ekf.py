"""Bidirectional EKF of the paper's relative state estimation (Sec. IV-A.3, Eq. 11-12).

State x = [p_b, p_p, v_p, b_v, psi_e, a_p] in the world frame (ENU) [m, m, m/s, m/s, rad,
m/s^2]: the drone's and the platform's positions, and (beyond the paper) the platform's
velocity and acceleration, the
bias of the velocity the platform reports over the radio (its wheel slip and heading error:
slow, so a report is v_p + b_v + white noise; b_v a random walk, q_report_bias_m2_s3, in the
horizontal only: an AGV on the ground knows it does not climb), and the error of the AGV's
own heading, psi_e = the heading it believes minus the true one (its IMU's alignment error
and drift: a random walk, q_heading_error_rad2_s, from a prior of heading_error_sigma_rad).
The platform moves as a constant-acceleration body: a_p is a random walk
(q_platform_jerk_m2_s5, from a prior of platform_accel_sigma_m_s2; horizontal only, like
b_v), with a white acceleration (q_platform_accel_m2_s3) on top for what it does not model
(the suspension's heave on a rough lane). An AGV that speeds up or brakes is then predicted
so: without a_p the drone saw it at a constant velocity and lagged every change of speed.
Without b_v, 20 reports a second at their own sigma would pin v_p to the AGV's biased figure
and overrule the cameras. The AGV turns z^p into the world with the heading it believes, so
z^p = R_z(psi_e) (p_p - p_b): a bias shared by every z^p, which z^b (turned with the drone's
own attitude) does not have; with both cameras the filter sees the two disagree and learns
psi_e (without it the shared bias averaged down as if it were white). Prediction is driven
by the drone's odometry velocity u = v_b and the platform velocity state; updates fuse the
two relative observations of z = p_p - p_b:

    z^b  the drone camera sees the deck tag        R^b = R_wc Sigma_cam(Z) R_wc^T + rho(omega) I
    z^p  the platform camera sees the drone's tag  R^p = R_wc Sigma_cam(Z) R_wc^T + k_vib |a_p| I
         (modelled as R_z(psi_e) z: linearised at the state, re-linearised on replay)

with Sigma_cam(Z) = diag((sigma_px Z / f)^2, (sigma_px Z / f)^2, k_z Z^2) in the camera frame
(the paper's diag(sigma_pix^2, sigma_pix^2, k_z z^2), pixels turned into metres at depth
Z), rho(omega) = k_blur tanh(|omega|). The fusion weight alpha = tr(R^p) / (tr(R^b) +
tr(R^p)) is reported. Also fused when available: the drone's own position (RTK/odometry)
and the platform's reported velocity.

Measurements carry their capture time: a late one (over the radio) is fused at its own
time by rolling back to the last snapshot before it and replaying what came after.
Innovations are chi-square gated; non-finite input is refused without touching the state.
Time is the caller's (seconds, any epoch, monotonic).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from coop_landing.config import EstimatorConfig

N = 16
PSI = 12                      # index of psi_e, the AGV's heading error
ACC = slice(13, 16)           # a_p, the platform's acceleration
I3 = np.eye(3)
Z3 = np.zeros((3, 3))
Z31 = np.zeros((3, 1))
H_RELATIVE = np.hstack([-I3, I3, Z3, Z3, Z31, Z3])
H_DRONE_POSITION = np.hstack([I3, Z3, Z3, Z3, Z31, Z3])
H_PLATFORM_VELOCITY = np.hstack([Z3, Z3, I3, I3, Z31, Z3])
HORIZONTAL = np.diag([1.0, 1.0, 0.0])
# Chi-square quantiles for 3 degrees of freedom.
CHI2_3 = {0.95: 7.815, 0.99: 11.345, 0.999: 16.266, 0.9999: 21.108}


def camera_covariance(R_world_cam: np.ndarray, depth_m: float, focal_px: float,
                      sigma_px: float, k_z: float) -> np.ndarray:
    """R_wc Sigma_cam(Z) R_wc^T [m^2] (Eq. 11-12 without the blur/vibration term)."""
    lateral = (sigma_px * depth_m / focal_px) ** 2
    sigma = np.diag([lateral, lateral, k_z * depth_m**2])
    return R_world_cam @ sigma @ R_world_cam.T


def observation_covariance(cfg: EstimatorConfig, source: str, R_world_cam, depth_m: float,
                           focal_px: float, omega_b=(0.0, 0.0, 0.0),
                           accel_platform_norm: float = 0.0) -> np.ndarray | None:
    """R^b (Eq. 11) or R^p (Eq. 12) [m^2]; None if an input is not finite."""
    R_cam = np.asarray(R_world_cam, dtype=float)
    if not (np.all(np.isfinite(R_cam)) and math.isfinite(depth_m) and depth_m > 0
            and np.all(np.isfinite(omega_b)) and math.isfinite(accel_platform_norm)):
        return None
    R = camera_covariance(R_cam, depth_m, focal_px, cfg.sigma_px, cfg.k_z)
    if source == "drone_camera":
        return R + cfg.k_blur_m2 * math.tanh(float(np.linalg.norm(omega_b))) * I3
    if source == "platform_camera":
        return R + cfg.k_vib_m2_per_m_s2 * abs(accel_platform_norm) * I3
    raise ValueError(f"unknown observation source {source!r}")


@dataclass
class Event:
    t: float
    order: int
    kind: str                  # "input" | "measurement"
    z: np.ndarray | None = None
    H: np.ndarray | None = None
    R: np.ndarray | None = None
    v_b: np.ndarray | None = None
    label: str = ""
    turned: bool = False       # z = R_z(psi_e) H x (z^p), linearised where it is applied


@dataclass
class UpdateResult:
    accepted: bool
    reason: str = ""
    nis: float = 0.0
    late_s: float = 0.0


@dataclass
class Counters:
    fused: int = 0
    fused_late: int = 0
    rejected_non_finite: int = 0
    rejected_gate: int = 0
    rejected_too_old: int = 0
    by_label: dict = field(default_factory=dict)


class BidirectionalEKF:
    def __init__(self, cfg: EstimatorConfig) -> None:
        self.cfg = cfg
        self.gate = CHI2_3[cfg.gate_probability]
        self.counters = Counters()
        self.alpha = 0.5
        self._last_trace = {"drone_camera": None, "platform_camera": None}
        self._events: list[Event] = []
        self._snapshots: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self._order = 0
        self.t: float | None = None
        self.x = np.zeros(N)
        self.P = np.eye(N)
        self.u = np.zeros(3)

    # -- set-up ---------------------------------------------------------------------------
    def initialise(self, t: float, p_b, p_p, v_p, sigma_p_m: float, sigma_v_m_s: float,
                   v_b=(0.0, 0.0, 0.0), sigma_platform_m: float | None = None,
                   relative_covariance=None, turned: bool = False) -> None:
        """The state at t [s]; sigma_p_m [m] for both positions unless sigma_platform_m
        gives the platform's own, independent of the drone's; or, relative_covariance
        [m^2] given (p_p started as p_b plus a relative observation of that covariance),
        p_p = p_b + z: the platform as uncertain as the drone plus the observation and
        correlated with it, so that the relative covariance is the observation's. The
        report bias starts at zero with sigma_v_m_s in the horizontal (v_p's: a report is
        all it knows), none in the vertical; the AGV's heading error at zero with
        heading_error_sigma_rad (config). turned: the relative observation is a z^p, turned
        into the world by the AGV's heading, so p_p = p_b + R_z(-psi_e) z: p_p carries the
        heading error's share, sigma_psi^2 (e_z x z)(e_z x z)^T, correlated with psi_e by
        -sigma_psi^2 (e_z x z). The platform's acceleration starts at zero with
        platform_accel_sigma_m_s2 in the horizontal."""
        values = np.concatenate([np.asarray(p_b, float), np.asarray(p_p, float),
                                 np.asarray(v_p, float), np.asarray(v_b, float)])
        if not (math.isfinite(t) and np.all(np.isfinite(values))):
            raise ValueError(f"initial state must be finite, got t={t} {values.tolist()}")
        self.t = t
        self.x = np.concatenate([values[:9], np.zeros(N - 9)])
        self.u = values[9:].copy()
        sigma_pp = sigma_p_m if sigma_platform_m is None else sigma_platform_m
        if not (math.isfinite(sigma_pp) and sigma_pp > 0 and math.isfinite(sigma_v_m_s)):
            raise ValueError(f"initial sigmas must be finite and > 0, got {sigma_pp}, "
                             f"{sigma_v_m_s}")
        self.P = np.diag([sigma_p_m**2] * 3 + [sigma_pp**2] * 3 + [sigma_v_m_s**2] * 5
                         + [0.0, self.cfg.heading_error_sigma_rad**2]
                         + [self.cfg.platform_accel_sigma_m_s2**2] * 2 + [0.0])
        if relative_covariance is not None:
            C = np.asarray(relative_covariance, float)
            if C.shape != (3, 3) or not np.all(np.isfinite(C)):
                raise ValueError(f"relative_covariance must be a finite 3x3, got {C.tolist()}")
            Pb = sigma_p_m**2 * I3
            self.P[0:3, 3:6] = self.P[3:6, 0:3] = Pb
            self.P[3:6, 3:6] = Pb + 0.5 * (C + C.T)
            if turned:
                d = self.x[3:6] - self.x[0:3]
                w = np.array([-d[1], d[0], 0.0])                  # e_z x z
                var = self.cfg.heading_error_sigma_rad**2
                self.P[3:6, 3:6] += var * np.outer(w, w)
                self.P[3:6, PSI] = self.P[PSI, 3:6] = -var * w
        self._events.clear()
        self._snapshots = [(t, self.x.copy(), self.P.copy(), self.u.copy())]

    @property
    def initialised(self) -> bool:
        return self.t is not None

    @property
    def p_b(self) -> np.ndarray:
        return self.x[0:3].copy()

    @property
    def p_p(self) -> np.ndarray:
        return self.x[3:6].copy()

    @property
    def v_p(self) -> np.ndarray:
        return self.x[6:9].copy()

    @property
    def a_p(self) -> np.ndarray:
        return self.x[ACC].copy()

    @property
    def heading_error(self) -> float:
        """psi_e [rad]: the heading the AGV believes minus its true heading."""
        return float(self.x[PSI])

    def relative(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_p - p_b [m], its covariance [m^2])."""
        return H_RELATIVE @ self.x, H_RELATIVE @ self.P @ H_RELATIVE.T

    # -- core maths -----------------------------------------------------------------------
    def _predict(self, x, P, u, dt: float):
        if dt <= 0.0:
            return x, P
        cfg = self.cfg
        F = np.eye(N)
        F[3:6, 6:9] = F[6:9, ACC] = dt * I3
        F[3:6, ACC] = dt**2 / 2 * I3
        x = F @ x
        x[0:3] += u * dt
        Q = np.zeros((N, N))
        Q[0:3, 0:3] = cfg.q_drone_velocity_m2_s * dt * I3
        q = cfg.q_platform_accel_m2_s3
        Q[3:6, 3:6] = q * dt**3 / 3 * I3
        Q[3:6, 6:9] = Q[6:9, 3:6] = q * dt**2 / 2 * I3
        Q[6:9, 6:9] = q * dt * I3
        Q[9:12, 9:12] = cfg.q_report_bias_m2_s3 * dt * HORIZONTAL
        Q[PSI, PSI] = cfg.q_heading_error_rad2_s * dt
        # a_p's random walk through the triple integrator (p_p, v_p, a_p), horizontal
        j = cfg.q_platform_jerk_m2_s5 * HORIZONTAL
        Q[3:6, 3:6] += j * dt**5 / 20
        Q[3:6, 6:9] += j * dt**4 / 8
        Q[6:9, 3:6] += j * dt**4 / 8
        Q[6:9, 6:9] += j * dt**3 / 3
        Q[3:6, ACC] = Q[ACC, 3:6] = j * dt**3 / 6
        Q[6:9, ACC] = Q[ACC, 6:9] = j * dt**2 / 2
        Q[ACC, ACC] = j * dt
        return x, F @ P @ F.T + Q

    @staticmethod
    def _turned(x, z):
        """Innovation and Jacobian of z^p = R_z(psi_e) (p_p - p_b) at the state x."""
        d = x[3:6] - x[0:3]
        c, s = math.cos(x[PSI]), math.sin(x[PSI])
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        H = np.zeros((3, N))
        H[:, 0:3], H[:, 3:6] = -Rz, Rz
        H[:, PSI] = Rz @ np.array([-d[1], d[0], 0.0])       # d R_z / d psi = R_z [e_z]x
        return z - Rz @ d, H

    def _update(self, x, P, nu, H, R):
        S = H @ P @ H.T + R
        try:
            S_inv = np.linalg.inv(S)
        except np.linalg.LinAlgError:
            return x, P, math.inf
        nis = float(nu @ S_inv @ nu)
        if nis > self.gate:
            return x, P, nis
        K = P @ H.T @ S_inv
        IKH = np.eye(N) - K @ H
        P_new = IKH @ P @ IKH.T + K @ R @ K.T     # Joseph form: stays symmetric PSD
        return x + K @ nu, 0.5 * (P_new + P_new.T), nis

    # -- the event log --------------------------------------------------------------------
    def _apply(self, event: Event, x, P, u, t):
        x, P = self._predict(x, P, u, event.t - t)
        result = None
        if event.kind == "input":
            u = event.v_b
        else:
            nu, H = self._turned(x, event.z) if event.turned else \
                (event.z - event.H @ x, event.H)
            x_new, P_new, nis = self._update(x, P, nu, H, event.R)
            gated = nis > self.gate
            result = UpdateResult(not gated, "innovation gated" if gated else "", nis)
            if not gated:
                x, P = x_new, P_new
        return x, P, u, result

    def _add(self, event: Event) -> UpdateResult | None:
        if self.t is None:
            return UpdateResult(False, "filter not initialised")
        horizon = self.t - self.cfg.history_s
        if event.t < horizon or event.t < self._snapshots[0][0]:
            self.counters.rejected_too_old += 1
            return UpdateResult(False, f"older than the {self.cfg.history_s} s history",
                                late_s=self.t - event.t)
        self._order += 1
        event.order = self._order
        keys = [(e.t, e.order) for e in self._events]
        index = bisect.bisect_right(keys, (event.t, event.order))
        self._events.insert(index, event)
        # Roll back to the state before this event and replay from there.
        base = index
        t, x, P, u = self._snapshots[base]
        del self._snapshots[base + 1:]
        result = None
        for e in self._events[base:]:
            x, P, u, r = self._apply(e, x, P, u, t)
            t = max(t, e.t)
            self._snapshots.append((t, x.copy(), P.copy(), u.copy()))
            if e is event:
                result = r
        self.t, self.x, self.P, self.u = t, x, P, u
        self._prune()
        return result

    def _prune(self) -> None:
        keep_after = self.t - self.cfg.history_s
        drop = 0
        while drop < len(self._events) and self._events[drop].t < keep_after:
            drop += 1
        if drop:
            del self._events[:drop]
            del self._snapshots[:drop]

    # -- public inputs --------------------------------------------------------------------
    def predict_to(self, t: float, v_b) -> bool:
        """Drone odometry velocity v_b [m/s] from time t on (zero-order hold)."""
        v_b = np.asarray(v_b, dtype=float)
        if not (math.isfinite(t) and v_b.shape == (3,) and np.all(np.isfinite(v_b))):
            self.counters.rejected_non_finite += 1
            return False
        self._add(Event(t, 0, "input", v_b=v_b.copy()))
        return True

    def _measure(self, t, z, H, R, label, turned: bool = False) -> UpdateResult:
        z, R = np.asarray(z, dtype=float), np.asarray(R, dtype=float)
        if not (math.isfinite(t) and z.shape == (3,) and R.shape == (3, 3)
                and np.all(np.isfinite(z)) and np.all(np.isfinite(R))):
            self.counters.rejected_non_finite += 1
            return UpdateResult(False, f"{label}: non-finite or malformed measurement")
        late = (self.t - t) if self.t is not None else 0.0
        result = self._add(Event(t, 0, "measurement", z=z.copy(), H=H, R=R.copy(),
                                 label=label, turned=turned))
        if result is None:
            return UpdateResult(False, "not applied")
        result.late_s = max(late, 0.0)
        if result.accepted:
            self.counters.fused += 1
            if late > 0:
                self.counters.fused_late += 1
            self.counters.by_label[label] = self.counters.by_label.get(label, 0) + 1
        elif result.reason == "innovation gated":
            self.counters.rejected_gate += 1
        return result

    def update_relative(self, t: float, z, R_world_cam, depth_m: float, focal_px: float,
                        source: str, omega_b=(0.0, 0.0, 0.0), accel_platform_norm=0.0
                        ) -> UpdateResult:
        """Relative observation z = p_p - p_b [m] (world) captured at t by `source`
        ('drone_camera': Eq. 11, 'platform_camera': Eq. 12)."""
        R = observation_covariance(self.cfg, source, R_world_cam, depth_m, focal_px, omega_b,
                                   accel_platform_norm)
        if R is None:
            self.counters.rejected_non_finite += 1
            return UpdateResult(False, f"{source}: non-finite camera pose, depth or rates")
        return self.update_relative_covariance(t, z, R, source)

    def update_relative_covariance(self, t: float, z, R, source: str) -> UpdateResult:
        """Relative observation with its covariance already computed (the platform sends
        z^p with R^p over the radio); z^p turned by the AGV's heading error (module doc)."""
        R = np.asarray(R, dtype=float)
        if source not in self._last_trace:
            raise ValueError(f"unknown observation source {source!r}")
        if R.shape == (3, 3) and np.all(np.isfinite(R)):
            self._last_trace[source] = float(np.trace(R))
        tb, tp = self._last_trace["drone_camera"], self._last_trace["platform_camera"]
        if tb is not None and tp is not None:
            self.alpha = tp / (tb + tp)
        return self._measure(t, z, H_RELATIVE, R, source, turned=source == "platform_camera")

    def update_drone_position(self, t: float, p, sigma_m: float) -> UpdateResult:
        return self._measure(t, p, H_DRONE_POSITION, sigma_m**2 * I3, "drone_position")

    def update_platform_velocity(self, t: float, v, sigma_m_s: float) -> UpdateResult:
        """The platform's own velocity report v [m/s] = v_p + b_v, white noise sigma_m_s."""
        return self._measure(t, v, H_PLATFORM_VELOCITY, sigma_m_s**2 * I3,
                             "platform_velocity")
