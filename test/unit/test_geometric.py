"""The Eq. 8-10 controller against hand-computed values at 0, 45 and 80 deg of tilt."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.geometric import GeometricController, attitude_error
from coop_landing.link.frames import rot_zyx

CONFIG = load_config().controller
G = 9.81
ZERO = np.zeros(3)


@pytest.fixture
def controller():
    return GeometricController(CONFIG, G)


def ff(controller, R, a_ref, v=ZERO, j_ref=ZERO, yaw=0.0):
    """Pure feed-forward: on the reference, so a_des = a_ref + g e_z."""
    return controller.compute(ZERO, v, R, ZERO, v, np.asarray(a_ref, float),
                              np.asarray(j_ref, float), yaw)


@pytest.mark.parametrize("tilt_deg", [0.0, 45.0, 80.0])
def test_level_drone_asked_to_tilt(controller, tilt_deg):
    th = math.radians(tilt_deg)
    out = ff(controller, np.eye(3), [G * math.tan(th), 0.0, 0.0])
    # R_des = Ry(th); e_R = 1/2 (R_des^T - R_des)^vee = (0, -sin th, 0) for R = I.
    np.testing.assert_allclose(out.R_des, rot_zyx(0, th, 0), atol=1e-12)
    np.testing.assert_allclose(out.attitude_error, [0.0, -math.sin(th), 0.0], atol=1e-12)
    # c = a_des . e3 with e3 the current (vertical) body axis: exactly g.
    assert out.thrust_m_s2 == pytest.approx(G, abs=1e-12)
    # The rate command turns the nose down (positive about FLU y), gain K_R[1].
    expected = min(CONFIG.k_att_1_s[1] * math.sin(th), CONFIG.body_rate_max_rad_s)
    assert out.body_rates[1] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("tilt_deg", [0.0, 45.0, 80.0])
def test_drone_already_at_the_tilt(controller, tilt_deg):
    th = math.radians(tilt_deg)
    R = rot_zyx(0, th, 0)
    out = ff(controller, R, [G * math.tan(th), 0.0, 0.0])
    np.testing.assert_allclose(out.attitude_error, 0.0, atol=1e-12)
    np.testing.assert_allclose(out.body_rates, 0.0, atol=1e-12)
    # c = |a_des| = g / cos th, clipped to the configured maximum (80 deg: 56.5 > 22).
    assert out.thrust_m_s2 == pytest.approx(min(G / math.cos(th), CONFIG.thrust_max_m_s2))


def test_tilted_drone_asked_to_level(controller):
    out = ff(controller, rot_zyx(0, math.radians(45), 0), ZERO)
    np.testing.assert_allclose(out.attitude_error, [0.0, math.sin(math.radians(45)), 0.0],
                               atol=1e-12)
    assert out.thrust_m_s2 == pytest.approx(G * math.cos(math.radians(45)))
    assert out.body_rates[1] < 0      # pitch back up


def test_attitude_error_is_the_sine_of_the_angle_for_any_axis():
    rng = np.random.default_rng(1)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, math.pi * 0.99)
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R_rel = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
        e = attitude_error(R_rel, np.eye(3))
        np.testing.assert_allclose(e, math.sin(angle) * axis, atol=1e-12)


def test_upside_down_still_turns_the_right_way(controller):
    # 170 deg off: e_R is small (sin), but the command keeps full gain towards R_des.
    out = ff(controller, rot_zyx(math.radians(170), 0, 0), ZERO)
    assert abs(out.body_rates[0]) == pytest.approx(
        min(CONFIG.k_att_1_s[0], CONFIG.body_rate_max_rad_s), rel=1e-6)
    assert out.thrust_m_s2 == CONFIG.thrust_min_m_s2


def test_rotor_drag_term_and_jerk_feedforward(controller):
    v = np.array([3.0, 1.0, 0.0])
    out = ff(controller, np.eye(3), ZERO, v=v)
    assert out.thrust_m_s2 == pytest.approx(G - CONFIG.k_h * (3.0 + 1.0) ** 2)
    # Jerk along x at hover: feed-forward pitch rate j / g (differential flatness).
    out = ff(controller, np.eye(3), ZERO, j_ref=[2.0, 0.0, 0.0])
    np.testing.assert_allclose(out.body_rates, [0.0, 2.0 / G, 0.0], atol=1e-12)


def test_yaw_heading_projection(controller):
    out = ff(controller, np.eye(3), ZERO, yaw=math.radians(30))
    np.testing.assert_allclose(out.R_des, rot_zyx(0, 0, math.radians(30)), atol=1e-12)
    # Heading straight along the thrust axis (90 deg pitch) does not produce NaN.
    out = ff(controller, np.eye(3), [1e6, 0.0, 0.0])
    assert np.all(np.isfinite(out.R_des)) and np.all(np.isfinite(out.body_rates))
