"""The environment: rough ground jolts the deck, gusts have their configured size, and
MAVLink from another system is ignored on both ends."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.control.offboard import Reference
from coop_landing.sim.world import World

CONFIG = load_config()
SIM = load_sim_config()


def deck_heights(world, seconds):
    out = []
    for _ in range(int(seconds / world.dt)):
        world.step()
        d = world.deck_truth()
        out.append((d.centre[2], math.atan2(d.normal[0], d.normal[2])))
    return np.array(out)


def test_rough_ground_jolts_the_deck_and_flat_ground_does_not():
    cfg = dataclasses.replace(SIM.sim, flat_length_m=8.0, lane="flat", deck_stabilised=False)
    with World(cfg, CONFIG.platform) as world:
        world.set_platform_speed(2.0)
        flat = deck_heights(world, 2.0)          # x from 0 to 4 m: flat lane
        world.move_platform(9.0)                 # past the end of the lane, at rest there
        rough = deck_heights(world, 2.0)
    assert np.ptp(flat[:, 0]) < 1e-3 and np.ptp(flat[:, 1]) < 1e-3
    assert np.ptp(rough[:, 0]) > 0.03            # bumps of 5 cm amplitude
    assert np.ptp(rough[:, 1]) > math.radians(2)
    assert world.terrain.is_rough(9.0, 0.0) and not world.terrain.is_rough(3.0, 0.0)


def deck_pitch_error_rms(lane, stabilised, target, seconds=5.0):
    from coop_landing.sim.touchdown import plane_pitch

    cfg = dataclasses.replace(SIM.sim, lane=lane, deck_stabilised=stabilised)
    errors, chassis = [], []
    with World(cfg, CONFIG.platform, seed=1) as world:
        world.set_platform_speed(2.0)
        world.deck.command(0.0, target, 0.0)
        for _ in range(int(seconds / world.dt)):
            world.step()
            if world.t > 2.0:                      # the deck has reached its target
                deck = world.deck_truth()
                errors.append(plane_pitch(deck.normal, 0.0) - target)
                chassis.append(world.suspension.q[1])
                # Its reported world pitch (joints + chassis, first order) is the plane's.
                assert deck.pitch == pytest.approx(errors[-1] + target, abs=math.radians(0.2))
    return math.sqrt(np.mean(np.square(errors))), math.sqrt(np.mean(np.square(chassis)))


def test_the_stabilised_deck_holds_its_world_attitude_on_a_class_d_lane():
    # Unstabilised, the deck rides the chassis (ISO 8608 class D at 2 m/s: about 0.8 deg
    # RMS pitch); stabilised, what is left is the delay, the joints' servo lag and the
    # chassis IMU's error (0.1 deg per axis).
    riding, chassis = deck_pitch_error_rms("D", False, -0.3)
    held, _ = deck_pitch_error_rms("D", True, -0.3)
    assert riding == pytest.approx(chassis, rel=0.05) and chassis > math.radians(0.4)
    assert held < 0.2 * riding


def test_gusts_have_the_configured_standard_deviation():
    cfg = dataclasses.replace(SIM.sim, gust_std_m_s=2.0, gust_time_constant_s=0.5)
    with World(cfg, CONFIG.platform, seed=4) as world:
        samples = []
        for _ in range(int(60.0 / world.dt)):
            world._update_wind()
            samples.append(world.wind.copy())
    samples = np.array(samples)
    assert abs(samples[:, 0].std() - 2.0) < 0.4
    assert abs(samples[:, 1].std() - 2.0) < 0.4
    assert samples[:, 2].std() < 1.0


def test_messages_for_another_system_are_ignored(flight_at):
    f = flight_at([-5.0, 0.0, 5.0])
    f.loop.start(f.vehicle.t)
    f.fly(1.5, lambda t: Reference.hold([-5.0, 0.0, 5.0]))
    assert f.client.status.offboard
    # A disarm command addressed to system 7 must not disarm vehicle 1.
    f.client.conn.mav.command_long_send(7, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0)
    f.fly(0.2, lambda t: Reference.hold([-5.0, 0.0, 5.0]))
    assert f.vehicle.fc.armed
    assert f.vehicle.fc.rejected_messages >= 1
