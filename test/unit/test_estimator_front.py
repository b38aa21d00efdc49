"""The estimator front (estimation/front.py) with no world and no ROS: when the EKF starts
(bidirectional: the first platform report at or after the landing command; unilateral:
the first deck-tag detection after it), and what the estimate carries from the report."""
import math

import numpy as np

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


def report(t, lane=12.0):
    return PlatformReport(t, np.array([t, 0.0, 0.6]), np.array([1.0, 0.0, 0.0]), 0.0,
                          math.radians(-10.0), 0.1, math.radians(-15.0), lane)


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
