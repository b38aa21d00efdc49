"""control/offboard_entry.py and the integral's freeze: entering OFFBOARD changes nothing."""
import math

import numpy as np
import pytest

from coop_landing.control.offboard import OffboardLoop
from coop_landing.control.offboard_entry import OffboardEntry, yaw_of
from coop_landing.link.frames import rot_zyx


def test_yaw_of_a_rotation_about_up():
    for yaw in (-3.0, -1.2, 0.0, 0.7, 2.9):
        assert yaw_of(rot_zyx(0.0, 0.1, yaw)) == pytest.approx(yaw, abs=1e-9)


def test_before_offboard_the_hold_follows_the_drone_at_its_yaw():
    entry = OffboardEntry()
    R = rot_zyx(0.0, 0.0, 2.3)
    for p in ([1.0, 2.0, 3.0], [4.0, -1.0, 6.0]):
        assert not entry.update(False, np.array(p), R)
        ref = entry.reference(np.array(p), R)
        np.testing.assert_allclose(ref.p, p)
        assert ref.yaw == pytest.approx(2.3)
        assert not np.any(ref.v) and not entry.integrating


def test_entry_holds_the_point_and_yaw_of_that_moment_until_it_is_left():
    entry = OffboardEntry()
    R0 = rot_zyx(0.0, 0.0, -1.1)
    assert entry.update(True, np.array([-3.7, 1.9, 4.2]), R0)
    assert entry.integrating and entry.entries == 1
    # The drone drifts and turns: the hold stays where OFFBOARD began.
    assert not entry.update(True, np.array([-3.5, 2.0, 4.0]), rot_zyx(0.0, 0.0, 0.4))
    ref = entry.reference(np.array([-3.5, 2.0, 4.0]), rot_zyx(0.0, 0.0, 0.4))
    np.testing.assert_allclose(ref.p, [-3.7, 1.9, 4.2])
    assert ref.yaw == pytest.approx(-1.1)
    # Out of OFFBOARD (pilot's switch, disarm): following again, integral frozen; a new
    # entry takes the new point.
    assert not entry.update(False, np.array([0.0, 0.0, 2.0]), R0)
    assert not entry.integrating
    assert entry.update(True, np.array([0.0, 0.0, 2.0]), R0)
    assert entry.entries == 2
    np.testing.assert_allclose(entry.reference(np.zeros(3), R0).p, [0.0, 0.0, 2.0])


def test_the_integral_is_frozen_without_integrate_and_zero_after_reset():
    loop = OffboardLoop(client=None, controller=None, k_integral_1_s=1.0,
                        integral_max_m_s2=3.0)
    loop._update_bias(0.0, np.array([1.0, 0.0, 0.0]))
    loop._update_bias(0.5, np.array([1.0, 0.0, 0.0]), integrate=False)
    assert not np.any(loop.integral)
    loop._update_bias(1.0, np.array([1.0, 0.0, 0.0]))
    assert loop.integral[0] == pytest.approx(0.5)
    loop._update_bias(9.0, np.array([1.0, 0.0, 0.0]))
    assert float(np.linalg.norm(loop.integral)) == pytest.approx(3.0)   # clamped
    loop.reset_integral()
    assert not np.any(loop.integral) and math.isfinite(loop.feedback_bias[0])
