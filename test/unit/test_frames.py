"""ENU<->NED and FLU<->FRD: round trips and hand-worked cases."""
import math

import numpy as np
import pytest

from coop_landing.link.frames import (
    enu_to_ned,
    euler_zyx,
    flu_to_frd,
    frd_to_flu,
    ned_to_enu,
    quat_to_rot,
    rot_enu_flu_to_ned_frd,
    rot_ned_frd_to_enu_flu,
    rot_to_quat,
    rot_zyx,
)

RNG = np.random.default_rng(3)


def random_rotation():
    q = RNG.normal(size=4)
    return quat_to_rot(q / np.linalg.norm(q))


def test_hand_worked_vectors():
    # 1 m east, 2 m north, 3 m up -> 2 m north, 1 m east, 3 m down.
    np.testing.assert_array_equal(enu_to_ned([1.0, 2.0, 3.0]), [2.0, 1.0, -3.0])
    # 1 m forward, 2 m left, 3 m up -> 1 m forward, 2 m to the left = -2 right, -3 down.
    np.testing.assert_array_equal(flu_to_frd([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])


def test_round_trips():
    v = RNG.normal(size=(50, 3))
    np.testing.assert_allclose(ned_to_enu(enu_to_ned(v)), v)
    np.testing.assert_allclose(frd_to_flu(flu_to_frd(v)), v)
    for _ in range(20):
        R = random_rotation()
        np.testing.assert_allclose(rot_ned_frd_to_enu_flu(rot_enu_flu_to_ned_frd(R)), R,
                                   atol=1e-12)
        np.testing.assert_allclose(quat_to_rot(rot_to_quat(R)), R, atol=1e-12)


def test_attitude_conversion_is_consistent_with_vectors():
    # A body vector mapped to the world must agree in both conventions.
    for _ in range(20):
        R = random_rotation()
        b = RNG.normal(size=3)
        world_enu = R @ b
        world_ned = rot_enu_flu_to_ned_frd(R) @ flu_to_frd(b)
        np.testing.assert_allclose(world_ned, enu_to_ned(world_enu), atol=1e-12)


def test_hand_worked_attitudes():
    # Level, nose east in ENU (yaw 0): in NED nose east is yaw +90 deg.
    roll, pitch, yaw = euler_zyx(rot_enu_flu_to_ned_frd(np.eye(3)))
    assert (roll, pitch) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert yaw == pytest.approx(math.pi / 2)
    # Nose north in ENU (yaw +90) is yaw 0 in NED.
    R = rot_zyx(0.0, 0.0, math.pi / 2)
    assert euler_zyx(rot_enu_flu_to_ned_frd(R))[2] == pytest.approx(0.0, abs=1e-12)
    # Pitch +20 deg about FLU y (nose down) is pitch -20 deg in FRD (nose up positive).
    R = rot_zyx(0.0, math.radians(20), 0.0)
    assert euler_zyx(rot_enu_flu_to_ned_frd(R))[1] == pytest.approx(math.radians(-20))
    # Roll +10 deg about FLU x lifts the left side, i.e. right wing down: +10 deg in FRD.
    R = rot_zyx(math.radians(10), 0.0, 0.0)
    assert euler_zyx(rot_enu_flu_to_ned_frd(R))[0] == pytest.approx(math.radians(10))


def test_quaternion_hand_case():
    # 90 deg about z: (0, 0, sin 45, cos 45).
    q = rot_to_quat(rot_zyx(0.0, 0.0, math.pi / 2))
    np.testing.assert_allclose(q, [0, 0, math.sqrt(0.5), math.sqrt(0.5)], atol=1e-12)
    with pytest.raises(ValueError):
        quat_to_rot([0, 0, 0, 0])
