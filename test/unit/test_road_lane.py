"""The lane's ISO 8608 road and the AGV's suspension, against their closed forms."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_sim_config
from coop_landing.sim.deck_stabiliser import DeckStabiliser
from coop_landing.sim.road_profile import (
    ISO_CLASSES,
    N0,
    N_MAX,
    N_MIN,
    RoadProfile,
    band_power,
    track_variance,
)
from coop_landing.sim.suspension import Suspension

SIM = load_sim_config()
HALF_TRACK = 0.38


def profile(lane, seed=0, coherence=0.3):
    return RoadProfile(lane, HALF_TRACK, coherence, np.random.default_rng(seed))


def test_band_powers_sum_to_the_iso_integral():
    edges = np.geomspace(N_MIN, N_MAX, 9)
    g = ISO_CLASSES["C"]
    assert band_power(g, edges[:-1], edges[1:]).sum() == pytest.approx(
        g * N0**2 * (1 / N_MIN - 1 / N_MAX), rel=1e-12)
    # ISO 8608's class C at n0: G_d = 256e-6 m^3, so the band [0.1, 0.2] holds
    # G_d(n0) n0^2 (1/0.1 - 1/0.2) = 1.28e-5 m^2.
    assert band_power(g, 0.1, 0.2) == pytest.approx(1.28e-5, rel=1e-12)


@pytest.mark.parametrize("lane", ["A", "B", "C", "D", "E"])
def test_each_track_has_the_class_variance(lane):
    # The amplitudes carry the band powers exactly: the variance of a track is
    # sum(a^2)/2 = the closed form, whatever the coherence split.
    road = profile(lane)
    per_band = (road.a_common**2 + road.a_diff**2) / 2
    assert per_band.sum() == pytest.approx(track_variance(lane), rel=1e-12)
    # And a long sample of the left track has it (the 90 m wave needs a few km).
    x = np.arange(0.0, 5000.0, 0.05)
    h = road.height(x, HALF_TRACK)
    assert np.var(h) == pytest.approx(track_variance(lane), rel=0.15)


def test_classes_step_by_a_factor_of_four_in_power():
    ratios = [track_variance(b) / track_variance(a) for a, b in zip("ABCD", "BCDE", strict=True)]
    assert ratios == pytest.approx([4.0] * 4)
    assert math.sqrt(track_variance("B")) == pytest.approx(7.6e-3, rel=0.01)


def test_tracks_are_coherent_at_long_wavelengths_only():
    road = profile("C", seed=3)
    x = np.arange(0.0, 4000.0, 0.05)
    left, right = road.height(x, HALF_TRACK), road.height(x, -HALF_TRACK)
    # Cross-covariance = sum of the common part's power minus the difference part's.
    expected = ((road.a_common**2 - road.a_diff**2) / 2).sum()
    assert np.mean(left * right) - left.mean() * right.mean() == pytest.approx(
        expected, rel=0.15)
    # Between the tracks the height is their mean; beyond them it is held.
    assert road.height(7.0, 0.0) == pytest.approx(
        (road.height(7.0, HALF_TRACK) + road.height(7.0, -HALF_TRACK)) / 2, abs=1e-12)
    assert road.height(7.0, 3.0) == pytest.approx(road.height(7.0, HALF_TRACK), abs=1e-12)


def test_flat_lane_is_level_and_a_bad_class_is_refused():
    assert not profile("flat").height(np.linspace(0, 50, 101), 0.2).any()
    with pytest.raises(ValueError, match="lane 'F' is not one of flat, A, B, C, D, E"):
        profile("F")


def suspension(**changes):
    cfg = dataclasses.replace(SIM.sim.suspension, **changes)
    return Suspension(cfg, 0.35, HALF_TRACK)


def test_free_vibration_has_the_closed_form_frequencies():
    s = suspension(corner_damping_n_s_m=0.0)
    k, cfg = s.cfg.corner_stiffness_n_m, s.cfg
    expected = np.sqrt(4 * k * np.array([1.0, 0.35**2, HALF_TRACK**2])
                       / np.array([cfg.sprung_mass_kg, cfg.pitch_inertia_kg_m2,
                                   cfg.roll_inertia_kg_m2])) / (2 * math.pi)
    assert s.natural_frequencies_hz() == pytest.approx(expected, rel=1e-12)
    for mode in range(3):
        s.settle(np.zeros(4))
        s.q[mode] = 0.01
        dt, zero = 1.0 / 2000.0, np.zeros(4)
        trace = [s.step(dt, zero, zero)[mode] for _ in range(4000)]
        crossings = np.flatnonzero(np.diff(np.sign(trace)) != 0)
        period = 2 * np.mean(np.diff(crossings)) * dt
        assert 1.0 / period == pytest.approx(expected[mode], rel=0.01)


def test_settles_on_a_tilted_plane_and_rests_on_the_flat():
    s = suspension()
    a, b = 0.35, HALF_TRACK
    # A plane rising 2 % forward and 1 % to the left, 5 cm up.
    road = 0.05 + 0.02 * np.array([a, a, -a, -a]) + 0.01 * np.array([b, -b, b, -b])
    s.settle(road)
    assert s.q == pytest.approx([0.05, -0.02, 0.01], abs=1e-12)
    # Held there by the road, nothing moves.
    for _ in range(100):
        s.step(0.004, road, np.zeros(4))
    assert s.q == pytest.approx([0.05, -0.02, 0.01], abs=1e-12)


def test_a_step_up_under_all_wheels_is_followed_with_the_damped_overshoot():
    s = suspension()
    cfg = s.cfg
    zeta = 4 * cfg.corner_damping_n_s_m / (2 * math.sqrt(4 * cfg.corner_stiffness_n_m
                                                          * cfg.sprung_mass_kg))
    s.settle(np.zeros(4))
    dt, step = 1.0 / 2000.0, np.full(4, 0.02)
    s.step(dt, step, np.full(4, 0.02 / dt))          # the step's rate in its one step
    heave = [s.step(dt, step, np.zeros(4))[0] for _ in range(6000)]
    assert heave[-1] == pytest.approx(0.02, abs=1e-5)
    # A base step with damping feeds the road rate: the overshoot of x'' + 2 zeta w x' +
    # w^2 x = 2 zeta w r' + w^2 r is larger than the mass step's exp(-pi zeta/sqrt(1-z^2)).
    mass_step = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert max(heave) / 0.02 - 1 > mass_step
    assert max(heave) / 0.02 - 1 < 1.0


def stabiliser(enabled=True, delay=0.01, error=0.0):
    return DeckStabiliser(enabled, delay, 0.5, error, np.random.default_rng(0))


def test_stabiliser_subtracts_the_chassis_attitude_measured_one_delay_ago():
    s = stabiliser(delay=0.01)
    dt = 1.0 / 240.0
    for i in range(10):
        t = i * dt
        s.measure(t, [0.01 * i, -0.02 * i], [0.1 * i, 0.0])
    # Now t = 9 dt = 0.0375 s: the sample of 0.0275 s or before is the one of i = 6.
    joints, rates = s.joints([0.3, 0.0], [0.5, 0.0])
    assert joints == pytest.approx([0.3 - 0.06, 0.12])
    assert rates == pytest.approx([0.5 - 0.6, 0.0])
    # Beyond the tilt limit the joint stops there.
    assert s.joints([0.49, 0.0], [0.0, 0.0])[0][1] == pytest.approx(0.12)
    s.measure(1.0, [-0.2, 0.0], [0.0, 0.0])
    assert s.joints([0.49, 0.0], [0.0, 0.0])[0][0] == pytest.approx(0.49 - 0.09)
    s.measure(1.02, [-0.2, 0.0], [0.0, 0.0])          # the 1.0 s sample is one delay old
    assert s.joints([0.49, 0.0], [0.0, 0.0])[0][0] == pytest.approx(0.5)


def test_unstabilised_joints_take_the_setpoint_and_the_imu_error_is_drawn_per_axis():
    s = stabiliser(enabled=False)
    s.measure(0.0, [0.1, 0.1], [1.0, 1.0])
    assert s.joints([0.3, 0.0], [0.5, 0.0]) == ([0.3, 0.0], [0.5, 0.0])
    errors = np.array([DeckStabiliser(True, 0.0, 0.5, 0.002, np.random.default_rng(k))
                       .tilt_error for k in range(400)])
    assert np.std(errors, axis=0) == pytest.approx([0.002, 0.002], rel=0.15)
    s = stabiliser(error=0.002)
    s.measure(0.0, [0.0, 0.0], [0.0, 0.0])
    assert s.measured[:2] == pytest.approx(s.tilt_error)


def motion(profile, cruise=1.5, **changes):
    from coop_landing.sim.platform_motion import PlatformMotion

    cfg = dataclasses.replace(SIM.sim.platform_motion, **changes)
    return PlatformMotion(cfg, profile, cruise, t_command=2.0)


def drive(m, seconds, dt=1.0 / 240.0):
    t, out = m.t_command, []
    for _ in range(round(seconds / dt)):
        t += dt
        out.append((t, m.step(t, dt), m.accel))
    return np.array(out)


def test_constant_profile_is_at_speed_from_the_command():
    trace = drive(motion("constant"), 3.0)
    assert np.all(trace[:, 1] == 1.5) and np.all(trace[:, 2] == 0.0)


def test_accelerate_ramps_from_rest_at_the_acceleration_limit_then_settles():
    # Far from the setpoint the speed loop saturates: v = a t until (v_set - v)/tau < a,
    # i.e. up to v_set - a tau, then the lag closes the rest exponentially.
    m = motion("accelerate", accel_m_s2=0.5, speed_time_constant_s=0.5)
    trace = drive(m, 10.0)
    t = trace[:, 0] - 2.0
    ramp = t < (1.5 - 0.5 * 0.5) / 0.5 - 0.05
    assert trace[ramp, 1] == pytest.approx(0.5 * t[ramp], abs=1e-9)
    assert trace[:, 2].max() <= 0.5 + 1e-12
    assert trace[-1, 1] == pytest.approx(1.5, abs=1e-3)


def test_stop_and_go_stops_for_its_duration_within_the_braking_limit():
    m = motion("stop-and-go", brake_m_s2=1.0, stop_after_s=1.5, stop_duration_s=3.0,
               speed_time_constant_s=0.2)
    trace = drive(m, 10.0)
    t = trace[:, 0] - 2.0
    assert np.all(trace[t < 1.5, 1] == 1.5)
    assert trace[:, 2].min() >= -1.0 - 1e-12
    # Braking at the limit from 1.5 m/s takes 1.5 s (and the lag a little more): standing
    # still before the setpoint comes back at 4.5 s.
    stopped = (t > 3.6) & (t < 4.5)
    assert np.all(trace[stopped, 1] < 0.01)
    assert np.all(trace[:, 1] >= 0.0)                          # never backwards
    assert trace[-1, 1] == pytest.approx(1.5, abs=1e-3)        # and going again
