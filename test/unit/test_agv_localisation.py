"""What the AGV knows of its own motion (sim/agv_localisation.py) against closed forms:
wheel slip and heading error on the velocity, dead reckoning in its own frame, the GNSS
error's stationary spread, the same draws however often it is asked, and the known pose
carrying the heading error into z^p."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import (
    AgvConfig,
    ConfigError,
    from_dict,
    load_config,
    load_sim_config,
    to_dict,
)
from coop_landing.estimation.ekf import observation_covariance
from coop_landing.platform.reports import relative_observation
from coop_landing.sim.agv_localisation import STEP_S, AgvLocalisation

AGV = load_sim_config().agv
ESTIMATOR = load_config().estimator


def quiet(mode="none", slip=0.02, heading_error=0.0):
    """No noise, no drift: a fixed slip, an optional fixed heading error (as a drawn one)."""
    return dataclasses.replace(AGV, platform_localisation=mode, wheel_slip_min=slip,
                               wheel_slip_max=slip, wheel_speed_noise_m_s=0.0,
                               heading_error_rad=heading_error, heading_drift_rad_sqrt_s=0.0)


def drive(agv, speed, heading, seconds, dt=0.05):
    fix = None
    for k in range(round(seconds / dt) + 1):
        t = k * dt
        centre = np.array([speed * math.cos(heading) * t, speed * math.sin(heading) * t, 0.61])
        fix = agv.update(t, centre, speed * np.array([math.cos(heading), math.sin(heading),
                                                      0.0]), heading)
    return fix


def test_slip_reads_the_wheel_speed_high_and_the_own_frame_drifts_with_it():
    agv = AgvLocalisation(quiet("none", slip=0.02), np.random.default_rng(0))
    fix = drive(agv, 2.0, 0.3, 10.0)
    np.testing.assert_allclose(fix.v, 2.04 * np.array([math.cos(0.3), math.sin(0.3), 0.0]))
    # Dead reckoning from its start: 2 % long over the 10 s driven (one step of lag).
    np.testing.assert_allclose(fix.p, 2.04 * 10.0 * np.array([math.cos(0.3), math.sin(0.3),
                                                               0.0]), atol=2.04 * STEP_S)
    assert fix.position_sigma_m is None                       # no absolute fix
    assert fix.velocity_sigma_m_s == pytest.approx(math.hypot(
        AGV.reported_velocity_sigma_m_s, AGV.reported_speed_fraction * 2.04))


def test_a_heading_error_turns_the_velocity_and_z_p_alike():
    cfg = quiet("gps", slip=0.0, heading_error=1.0)     # sigma 1 rad: a drawn error
    agv = AgvLocalisation(cfg, np.random.default_rng(3))
    err = agv.heading_error
    assert abs(err) > 0.05
    fix = drive(agv, 1.0, 0.0, 1.0)
    assert fix.heading == pytest.approx(err)
    np.testing.assert_allclose(fix.v, [math.cos(err), math.sin(err), 0.0], atol=1e-12)
    # z^p from the known camera pose is the true one turned by the heading error.
    centre = np.array([1.0, 0.0, 0.61])
    p_cam, R_cam = centre + np.array([0.2, 0.1, 0.05]), np.eye(3)
    p_tag = np.array([0.3, -0.2, 3.0])
    true_rel, _ = relative_observation(ESTIMATOR, centre, p_cam, R_cam, p_tag, 400.0, 0.0)
    known_cam = agv.known_pose(fix, p_cam, R_cam)
    known_rel, _ = relative_observation(ESTIMATOR, fix.p, *known_cam, p_tag, 400.0, 0.0)
    c, s = math.cos(err), math.sin(err)
    np.testing.assert_allclose(known_rel, np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
                               @ true_rel, atol=1e-12)


def test_the_gnss_error_has_its_configured_spread_and_sigma():
    """Over many correlation times the Gauss-Markov error's spread is its sigma (500
    independent-ish samples: within 15 %)."""
    g = dataclasses.replace(AGV.gps, error_time_constant_s=0.05)    # 10 model steps
    agv = AgvLocalisation(dataclasses.replace(AGV, platform_localisation="gps", gps=g),
                          np.random.default_rng(7))
    samples, t = [], 0.0
    for _ in range(500):
        t += 2.0 * g.error_time_constant_s
        samples.append(agv.update(t, np.zeros(3), np.zeros(3), 0.0).p)
    spread = np.std(np.array(samples), axis=0)
    np.testing.assert_allclose(spread, [g.horizontal_error_m, g.horizontal_error_m,
                                        g.vertical_error_m], rtol=0.15)
    assert agv.update(t, np.zeros(3), np.zeros(3), 0.0).position_sigma_m == g.reported_sigma_m


def test_the_same_draws_however_often_it_is_asked():
    a = AgvLocalisation(dataclasses.replace(AGV, platform_localisation="gps"),
                        np.random.default_rng(11))
    b = AgvLocalisation(dataclasses.replace(AGV, platform_localisation="gps"),
                        np.random.default_rng(11))
    fa = drive(a, 1.5, 0.0, 4.0, dt=0.01)
    fb = drive(b, 1.5, 0.0, 4.0, dt=0.05)
    np.testing.assert_allclose(fa.p, fb.p)
    np.testing.assert_allclose(fa.v, fb.v)


def test_bad_agv_config_is_named():
    data = to_dict(AGV)
    with pytest.raises(ConfigError, match="platform_localisation"):
        from_dict(AgvConfig, {**data, "platform_localisation": "glonass"}, "agv.yaml")
    with pytest.raises(ConfigError, match="wheel_slip_min"):
        from_dict(AgvConfig, {**data, "wheel_slip_min": 0.05, "wheel_slip_max": 0.01},
                  "agv.yaml")


def test_z_p_carries_the_camera_covariance_only_and_the_agv_reports_its_heading_sigma():
    """The heading error is one error shared by every z^p: the drone's EKF carries it as a
    state (test_ekf), so R^p is the camera's Eq. 12 alone, and the AGV's own account of its
    heading (alignment plus drift) is on its fix."""
    centre, p_cam = np.array([0.0, 0.0, 0.61]), np.array([0.2, 0.0, 0.66])
    p_tag = np.array([0.0, 0.0, 3.0])
    z, R = relative_observation(ESTIMATOR, centre, p_cam, np.eye(3), p_tag, 400.0, 0.0)
    np.testing.assert_allclose(z, centre - p_cam - p_tag)
    np.testing.assert_allclose(R, observation_covariance(ESTIMATOR, "platform_camera",
                                                         np.eye(3), 3.0, 400.0))
    fix = drive(AgvLocalisation(AGV, np.random.default_rng(0)), 1.0, 0.0, 4.0)
    assert fix.heading_sigma_rad == pytest.approx(math.sqrt(
        AGV.heading_error_rad**2 + AGV.heading_drift_rad_sqrt_s**2 * 4.0))
