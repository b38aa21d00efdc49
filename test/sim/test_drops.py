"""Scripted drops (motors off) onto the deck: level, tilted 20 deg with the drone's
attitude matched, and tilted 20 deg with a 20 deg mismatch. Contact physics decides."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.link.frames import rot_zyx
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.world import World

CONFIG = load_config()
SIM = load_sim_config()


def drop(deck_deg, quad_deg, normal_speed, platform_speed=1.0):
    """Release the drone 12 cm above the deck (gear to deck, along the normal), moving
    with the platform and towards the deck at normal_speed [m/s]."""
    with World(SIM.sim, CONFIG.platform) as w:
        w.set_platform_speed(platform_speed)
        w.set_deck_angles_now(math.radians(deck_deg))
        for _ in range(5):
            w.step()
        d = w.deck_truth()
        start = d.centre + d.normal * (CONFIG.quadrotor.gear_height_m + 0.12)
        w.place_quad(start, rot_zyx(0, math.radians(quad_deg), 0),
                     velocity=d.platform_velocity - normal_speed * d.normal, hover_thrust=False)
        w.set_rotor_commands(np.zeros(4))
        monitor = TouchdownMonitor(CONFIG.platform.deck_size_m, CONFIG.quadrotor.gear_height_m,
                                   SIM.sim.landed_dwell_s, SIM.sim.tip_over_angle_rad)
        peak_rate = 0.0
        for _ in range(int(3.0 / w.dt)):
            w.step()
            q = w.quad_state()
            monitor.update(w.t, q, w.deck_truth(), w.contacts())
            if monitor.figures is not None:
                peak_rate = max(peak_rate, float(np.linalg.norm(q.omega_body)))
            if monitor.done:
                break
        return monitor, peak_rate


def test_level_deck_level_drone_lands_flat():
    monitor, peak = drop(0.0, 0.0, 1.0)
    assert monitor.outcome is Outcome.LANDED, monitor.reason
    f = monitor.figures
    assert f.pitch_error == pytest.approx(0.0, abs=math.radians(0.5))
    assert f.tangential_speed < 0.1
    assert peak < 1.0


def test_tilted_deck_with_matched_attitude_lands_without_rotation():
    monitor, peak = drop(-20.0, -20.0, 2.5)
    assert monitor.outcome is Outcome.LANDED, monitor.reason
    f = monitor.figures
    assert f.deck_pitch == pytest.approx(math.radians(-20), abs=math.radians(0.5))
    assert f.pitch_error < math.radians(0.5)
    assert peak < 1.0       # both skids touch at once: nothing to rotate about


def test_tilted_deck_with_20_deg_mismatch_tips_at_the_same_speed():
    monitor, peak = drop(-20.0, 0.0, 2.5)
    f = monitor.figures
    assert f.pitch_error == pytest.approx(math.radians(20), abs=math.radians(0.5))
    # One end of the skids strikes first: the impulse pitches the body hard...
    assert peak > 4.0
    # ...and at this speed it goes over.
    assert monitor.outcome is Outcome.TIPPED, monitor.reason


def test_mismatch_survives_a_gentle_touchdown_but_still_rotates():
    monitor, peak = drop(-20.0, 0.0, 1.0)
    assert monitor.outcome is Outcome.LANDED, monitor.reason
    assert monitor.figures.pitch_error == pytest.approx(math.radians(20), abs=math.radians(0.5))
    assert peak > 3.0
