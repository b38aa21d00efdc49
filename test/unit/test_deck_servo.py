"""Eq. 17-24 on a kinematic deck with a moving drone: the image error goes to zero from an
offset, the joint rates respect the limit, and the tracking switch honours Eq. 2i."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.deck import DeckMode, DeckTiltController, ServoGeometry
from coop_landing.link.frames import rot_zyx

CONFIG = load_config()
# z_d facing the camera (the default turns the tag only to servo_view_max_rad)
FACING = dataclasses.replace(CONFIG.deck_control, servo_view_max_rad=0.0)
K = np.array([[615.0, 0, 320.0], [0, 615.0, 240.0], [0, 0, 1]])
H = CONFIG.platform.tag_size_m / 2
CORNERS = np.array([[H, H, 0.03], [H, -H, 0.03], [-H, -H, 0.03], [-H, H, 0.03]])
R_BODY_CAM = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def look_at(p_cam, target):
    """R_world_body for a drone whose downward camera looks at target (no roll)."""
    d = target - p_cam
    d /= np.linalg.norm(d)
    z_body = -d
    x_body = np.cross([0.0, 1.0, 0.0], z_body)
    x_body /= np.linalg.norm(x_body)
    return np.column_stack([x_body, np.cross(z_body, x_body), z_body])


def run(drone_start, drone_v, platform_v, seconds=4.0, dt=0.01):
    ctrl = DeckTiltController(FACING, CONFIG.platform)
    pitch = roll = 0.0
    p_deck = np.array([0.0, 0.0, 0.6])
    p_drone = np.array(drone_start, float)
    errors, rates, misalignment = [], [], []
    R_prev = None
    for _ in range(int(seconds / dt)):
        R_body = look_at(p_drone, p_deck)
        R_cam = R_body @ R_BODY_CAM
        if R_prev is None:
            omega_cam = np.zeros(3)
        else:
            dR = R_prev.T @ R_cam
            omega_cam = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0],
                                  dR[1, 0] - dR[0, 1]]) / (2 * dt)
        R_prev = R_cam
        R_deck = rot_zyx(roll, pitch, 0.0)
        g = ServoGeometry(K, R_cam, p_drone, omega_cam, np.asarray(drone_v, float), R_deck,
                          p_deck, np.asarray(platform_v, float), CORNERS)
        out = ctrl.servo(g)
        errors.append(float(np.linalg.norm(out.error_px)))
        rates.append(out.rates.copy())
        sight = p_drone - (p_deck + R_deck @ [0.0, 0.0, 0.03])
        cos = float(R_deck[:, 2] @ sight) / float(np.linalg.norm(sight))
        misalignment.append(math.degrees(math.acos(min(1.0, cos))))
        roll += out.rates[0] * dt
        pitch += out.rates[1] * dt / math.cos(roll)
        p_drone = p_drone + np.asarray(drone_v, float) * dt
        p_deck = p_deck + np.asarray(platform_v, float) * dt
    return np.array(errors), np.array(rates), np.array(misalignment)


def test_image_error_converges_from_an_offset():
    errors, rates, tilt_off = run([-2.0, 0.6, 4.6], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert tilt_off[0] > 25.0                  # the level deck is 27 deg from facing the drone
    assert errors[-1] < 0.1 * errors[0]
    # Facing is a flat optimum of the corner error (foreshortening is second order in the
    # tilt), so the last degrees close slowly: a few degrees left, 0.3 px of 8 coordinates.
    assert tilt_off[-1] < 6.0
    assert np.max(np.abs(rates)) <= CONFIG.platform.tilt_rate_max_rad_s + 1e-12


def test_image_error_stays_small_with_a_moving_drone():
    errors, rates, tilt_off = run([-2.0, 0.6, 4.6], [1.3, 0.0, -0.4], [1.0, 0.0, 0.0])
    assert errors[-1] < 0.4 * errors[0]
    assert np.max(errors[100:]) < 0.4 * errors[0]
    assert np.max(tilt_off[100:]) < 12.0       # keeps facing it (28 deg off when level)
    assert np.max(np.abs(rates)) <= CONFIG.platform.tilt_rate_max_rad_s + 1e-12


def test_rates_saturate_but_never_exceed_the_limit():
    slow = CONFIG.platform.tilt_rate_max_rad_s
    errors, rates, _ = run([-1.5, 0.0, 3.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], seconds=1.0)
    assert np.max(np.abs(rates)) == pytest.approx(slow)     # it did saturate
    assert np.all(np.abs(rates) <= slow + 1e-12)
    assert errors[-1] < errors[0]


def test_switch_to_tracking_leaves_enough_time():
    ctrl = DeckTiltController(CONFIG.deck_control, CONFIG.platform)
    phi = -0.35
    need = CONFIG.platform.actuation_delay_s + 0.35 / CONFIG.platform.tilt_rate_max_rad_s
    assert ctrl.time_to_reach(0.0, phi) == pytest.approx(need)
    touchdown = 10.0
    margin = CONFIG.deck_control.track_margin_s
    assert ctrl.mode_for(touchdown - need - margin - 0.01, touchdown, 0.0, phi) is DeckMode.SERVO
    assert ctrl.mode_for(touchdown - need - margin + 0.01, touchdown, 0.0, phi) is DeckMode.TRACK
    assert ctrl.mode_for(0.0, None, 0.0, None) is DeckMode.LEVEL
