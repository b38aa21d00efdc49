"""The estimator front (estimation/front.py) with no world and no ROS: when the EKF starts
(bidirectional: the first platform report at or after the landing command; unilateral:
the first deck-tag detection after it), and what the estimate carries from the report."""
import math

import cv2
import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.estimation.estimate import PlatformReport
from coop_landing.estimation.front import EstimatorFront
from coop_landing.link.mavlink import VehicleOdometry

CONFIG = load_config()


def front(bidirectional=True):
    c = CONFIG          # the unilateral front is the baselines': their camera mount
    tilt = c.camera.drone_camera_tilt_rad if bidirectional else c.baselines.drone_camera_tilt_rad
    return EstimatorFront(c.estimator, c.supervisor, tilt,
                          c.camera.drone.fx_px, bidirectional=bidirectional)


def report(t, lane=12.0, sigma_p=0.3):
    """A report with an absolute fix of sigma_p [m] (None: the AGV's own frame only)."""
    return PlatformReport(t, np.array([t, 0.0, 0.6]), np.array([1.0, 0.0, 0.0]), 0.0,
                          math.radians(-10.0), 0.1, math.radians(-15.0), lane, sigma_p, 0.05)


def odometry(t):
    return VehicleOdometry(t, np.array([t - 5.0, 0.0, 5.0]), np.array([1.0, 0.0, 0.0]),
                           np.eye(3), np.zeros(3))


def test_nothing_starts_before_the_landing_command():
    f = front()
    f.on_platform_report(report(0.5))
    f.on_odometry(odometry(0.51))
    assert f.estimate() is None                        # no command yet
    f.start(1.0)
    f.on_odometry(odometry(1.01))
    assert f.estimate() is None                        # the report predates the command
    f.on_platform_report(report(1.05))
    f.on_odometry(odometry(1.06))
    est = f.estimate()
    assert est is not None and est.report_t == 1.05 and est.lane_remaining_m == 12.0
    assert est.deck_pitch == report(1.05).pitch and est.sigma_relative > 0.0
    np.testing.assert_allclose(est.p, [1.05 + 0.01, 0.0, 0.6], atol=0.05)


def test_unilateral_sensing_starts_at_the_first_detection_after_the_command():
    f = front(bidirectional=False)
    f.start(1.0)
    f.on_odometry(odometry(1.01))
    assert f.estimate() is None
    f.on_detection(1.02, np.array([0.0, 0.0, 5.0]))
    est = f.estimate()
    assert est is not None and est.report_t is None and est.deck_pitch == 0.0


def test_unilateral_sensing_tracks_the_platform_at_a_constant_velocity():
    """The baselines' EKF has no acceleration: a_p stays zero with zero covariance however
    its fixes move; the bidirectional one learns it."""
    for bidirectional in (False, True):
        f = front(bidirectional)
        f.start(1.0)
        if bidirectional:
            f.on_platform_report(report(1.0))
        for k in range(1, 121):                      # the deck braking at 1 m/s^2 for 1.2 s
            t = 1.0 + 0.01 * k
            f.on_odometry(odometry(t))
            if k % 3 == 0:
                x = (t - 1.0) - 0.5 * (t - 1.0)**2      # deck minus drone along x
                f.on_detection(t, np.array([0.0, 0.0, 5.0]) + np.array([-0.0, -x, 0.0]))
        est = f.estimate()
        if bidirectional:
            assert f.ekf.P[13, 13] > 0.0
        else:
            np.testing.assert_array_equal(est.a, 0.0)
            assert f.ekf.P[13, 13] == 0.0 and f.ekf.P[14, 14] == 0.0


def test_the_tag_prediction_inverts_the_drone_camera_measurement():
    f = front()
    assert f.tag_prediction(1.0, 0) is None                  # no EKF yet
    f.start(1.0)
    f.on_platform_report(report(1.05))
    f.on_odometry(odometry(1.06))
    pred = f.tag_prediction(f.ekf.t, 7)
    assert pred.tag_id == 7 and pred.p_cam[2] > 0.0          # the camera looks at the deck
    # Detected exactly where predicted: no innovation, the estimate does not move.
    rel_before = f.ekf.relative()[0]
    f.on_detection(f.ekf.t, pred.p_cam)
    np.testing.assert_allclose(f.ekf.relative()[0], rel_before, atol=1e-9)
    # The covariance is the relative one in the camera; the normal is the deck's.
    od = odometry(1.06)
    R_wc = od.R @ f.R_body_optical
    S = f.ekf.relative()[1]
    pred = f.tag_prediction(f.ekf.t, 7)
    np.testing.assert_allclose(pred.covariance_cam, R_wc.T @ S @ R_wc, atol=1e-12)
    normal_world = R_wc @ pred.normal_cam
    assert math.degrees(math.acos(normal_world[2])) == pytest.approx(10.0)   # deck at -10 deg
    # Carried forward at the relative velocity: the drone flying 2 m/s faster than the
    # platform sees the tag come 0.4 m closer along x (world) in 0.2 s.
    f.od = VehicleOdometry(f.ekf.t, od.p, np.array([3.0, 0.0, 0.0]), od.R, np.zeros(3))
    pred = f.tag_prediction(f.ekf.t, 7)
    later = f.tag_prediction(f.ekf.t + 0.2, 7)
    v_rel = f.ekf.v_p - f.od.v
    np.testing.assert_allclose(R_wc @ (later.p_cam - pred.p_cam), 0.2 * v_rel, atol=1e-9)
    np.testing.assert_allclose(pred.carried(0.2).p_cam, later.p_cam, atol=1e-9)
    assert v_rel[0] < -1.9


def test_the_tag_prediction_velocity_is_the_rate_of_its_position_as_the_drone_turns():
    f = front()
    f.start(1.0)
    f.on_platform_report(report(1.05))
    f.on_odometry(odometry(1.06))
    od, t, dt = f.od, f.ekf.t, 1e-5
    omega = np.array([0.4, -0.8, 0.3])                           # [rad/s] body rates
    v_b = f.ekf.v_p + np.array([0.7, 0.0, -0.4])                  # and a relative velocity

    def at(seconds):
        R = od.R @ cv2.Rodrigues(omega * seconds)[0]
        f.od = VehicleOdometry(od.t, od.p, v_b, R, omega)
        return f.tag_prediction(t + seconds, 7)

    now, later = at(0.0), at(dt)
    np.testing.assert_allclose((later.p_cam - now.p_cam) / dt, now.v_cam, atol=1e-4)
    assert np.linalg.norm(now.v_cam) > 1.0



def test_without_a_fix_the_ekf_starts_at_the_first_camera_observation():
    """The AGV's own odometry frame says nothing of where it is: no estimate from reports
    alone; the first z^p starts the EKF at the drone plus the observation, with the
    observation's covariance (and the heading error's share) as the relative one, and the
    AGV's velocity at its sigma."""
    f = front()
    f.start(1.0)
    for t in (1.05, 1.10, 1.15):
        f.on_platform_report(report(t, sigma_p=None))
        f.on_odometry(odometry(t + 0.01))
    assert f.estimate() is None and not f.ekf.initialised
    C = np.diag([0.01, 0.02, 0.04])
    od = f.od
    z_tag = np.array([4.9, 0.1, -4.4])                  # deck centre from the drone's tag
    f.on_relative(1.17, z_tag, C)
    est = f.estimate()
    assert est is not None
    from coop_landing.perception.extrinsics import DRONE_TAG_IN_BODY
    rel, S = f.ekf.relative()
    np.testing.assert_allclose(rel, z_tag + od.R @ DRONE_TAG_IN_BODY, atol=1e-9)
    # z^p comes through the AGV's heading: its error's share across the line of sight too
    w = np.array([-rel[1], rel[0], 0.0])
    sigma_psi = CONFIG.estimator.heading_error_sigma_rad
    np.testing.assert_allclose(S, C + sigma_psi**2 * np.outer(w, w), atol=1e-12)
    np.testing.assert_allclose(f.ekf.P[3:6, 12], -sigma_psi**2 * w, atol=1e-12)
    np.testing.assert_allclose(f.ekf.P[6:9, 6:9], 0.05**2 * np.eye(3), atol=1e-12)


def test_a_gnss_fix_starts_the_ekf_at_its_own_sigma():
    f = front()
    f.start(1.0)
    f.on_platform_report(report(1.05, sigma_p=1.5))
    f.on_odometry(odometry(1.06))
    P = f.ekf.P
    assert P[3, 3] == pytest.approx(1.5**2) and P[0, 3] == 0.0
    assert f.estimate().sigma_relative > 1.5                 # not a camera's fix


def test_a_relative_observation_with_a_broken_covariance_is_refused():
    """The radio's quantised correlations could make a covariance indefinite: refused and
    counted (both hosts go through the front), the EKF not started on it."""
    f = front()
    f.start(1.0)
    f.on_platform_report(report(1.05, sigma_p=None))
    f.on_odometry(odometry(1.06))
    bad = np.array([[0.01, 0.011, 0.0], [0.011, 0.01, 0.0], [0.0, 0.0, 0.01]])  # rho 1.1
    f.on_relative(1.07, np.array([5.0, 0.0, -4.4]), bad)
    f.on_relative(1.07, np.array([5.0, 0.0, -4.4]), np.full((3, 3), np.nan))
    assert not f.ekf.initialised and f.ekf.counters.rejected_non_finite == 2


def test_the_platform_is_reported_at_the_odometry_plus_the_relative_estimate():
    """The odometry wanders between the EKF's position fixes (a GNSS-grade estimator's slow
    error): every consumer takes the relative position as the estimate minus the odometry,
    so the estimate is shifted to make that the EKF's own p_p - p_b; off in config, the
    EKF's p_p as it is."""
    import dataclasses

    from coop_landing.link.mavlink import VehicleOdometry
    for anchored in (True, False):
        cfg = dataclasses.replace(CONFIG.estimator, anchor_to_odometry=anchored)
        f = EstimatorFront(cfg, CONFIG.supervisor, CONFIG.camera.drone_camera_tilt_rad,
                           CONFIG.camera.drone.fx_px)
        f.start(1.0)
        f.on_platform_report(report(1.05, sigma_p=0.3))
        f.on_odometry(odometry(1.06))
        drifted = VehicleOdometry(1.07, odometry(1.07).p + [0.0, 0.0, 0.2],
                                  np.array([1.0, 0.0, 0.0]), np.eye(3), np.zeros(3))
        f.on_odometry(drifted)           # 20 cm up in 10 ms
        est = f.estimate()
        rel = f.ekf.relative()[0]
        shift = drifted.p + drifted.v * (f.ekf.t - drifted.t) - f.ekf.p_b
        assert np.linalg.norm(shift) > 0.05          # the EKF took part of it, not all
        if anchored:
            np.testing.assert_allclose(est.p - (drifted.p + drifted.v * (
                f.ekf.t - drifted.t)), rel, atol=1e-9)
            assert est.odometry_offset_m == 0.0               # carried in est.p
        else:
            np.testing.assert_allclose(est.p, f.ekf.p_p, atol=1e-12)
            assert est.odometry_offset_m == pytest.approx(np.linalg.norm(shift))
