"""Scripted drops (motors off) onto the deck: level, tilted 20 deg with the drone's
attitude matched, and tilted 20 deg with a 20 deg mismatch. Contact physics decides what
the skids do: the monitor watches with the standard's bounds opened (speeds to 5 m/s,
mismatch to 0.5 rad, a bounce of 5 cm, a slide of 0.5 m) and the physical tip-over angle
(0.9 rad), so that these drops, all far outside the touchdown standard, show the physics
after the contact (does it turn over?); the standard's own verdict on each is asserted
beside it."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.link.frames import rot_zyx
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.world import World
from coop_landing.standard import violations

CONFIG = load_config()
SIM = load_sim_config()
PHYSICS = dataclasses.replace(CONFIG.touchdown, max_normal_speed_m_s=5.0,
                              max_tangential_speed_m_s=5.0, max_pitch_mismatch_rad=0.5,
                              max_tilt_rad=0.9, bounce_height_m=0.05, max_slide_m=0.5)


def verdict(figures) -> list[str]:
    """The real standard on a drop's first contact."""
    return violations(CONFIG.touchdown, figures.normal_speed, figures.tangential_speed,
                      figures.pitch_error, figures.footprint_margin)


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
        monitor = TouchdownMonitor(PHYSICS, CONFIG.quadrotor, CONFIG.platform.deck_size_m)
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
    assert [v.split(" ")[0:2] for v in verdict(f)] == [["normal", "speed"]]   # 1.8 m/s


def test_tilted_deck_with_matched_attitude_lands_without_rotation():
    monitor, peak = drop(-20.0, -20.0, 1.0)
    assert monitor.outcome is Outcome.LANDED, monitor.reason
    f = monitor.figures
    assert f.deck_pitch == pytest.approx(math.radians(-20), abs=math.radians(0.5))
    assert f.pitch_error < math.radians(0.5)
    assert peak < 1.0       # both skids touch at once: nothing to rotate about
    assert [v.split(" ")[0:2] for v in verdict(f)] == [["normal", "speed"]]   # 1.8 m/s
    # At 2.5 m/s (2.9 at contact) the hop of restitution 0.2 rocks it, but it stays up.
    monitor, peak = drop(-20.0, -20.0, 2.5)
    assert monitor.outcome is Outcome.LANDED, monitor.reason


def test_tilted_deck_with_20_deg_mismatch_tips_where_a_matched_one_stays_up():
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
    assert len(verdict(monitor.figures)) == 2     # the speed and the mismatch


def rest(deck_deg: float, skid_friction: float, seconds: float = 1.5) -> float:
    """[m] how far a drone set down at rest (motors off) on the still deck tilted
    deck_deg moves over it in `seconds`, after 0.2 s to settle."""
    world_cfg = dataclasses.replace(SIM.sim, skid_friction=skid_friction)
    with World(world_cfg, CONFIG.platform) as w:
        w.set_deck_angles_now(math.radians(deck_deg))
        for _ in range(5):
            w.step()
        d = w.deck_truth()
        w.place_quad(d.centre + d.normal * (CONFIG.quadrotor.gear_height_m + 0.002),
                     rot_zyx(0, math.radians(deck_deg), 0), velocity=d.platform_velocity,
                     hover_thrust=False)
        w.set_rotor_commands(np.zeros(4))

        def on_deck():
            d, q = w.deck_truth(), w.quad_state()
            return (d.R.T @ (q.p - d.centre))[:2]
        for _ in range(int(0.2 / w.dt)):
            w.step()
        start = on_deck()
        for _ in range(int(seconds / w.dt)):
            w.step()
        return float(np.linalg.norm(on_deck() - start))


def test_skid_friction_from_config_decides_whether_a_tilted_deck_holds():
    # Coulomb: a deck tilted beyond atan(mu) cannot hold it (26.6 deg at 0.5, 35.0 at 0.7).
    # Below it, Bullet's contacts let it creep ~1.5 cm/s at 20-23 deg (measured, session 14).
    assert rest(-22.0, 0.5) < 0.05
    assert rest(-29.0, 0.5) > 0.3
    assert rest(-29.0, 0.7) < 0.05
