"""Pieces of the simulator that are pure maths: rotor model, deck servo, touchdown logic,
the flight controller's mixer and mode encoding."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.sim.deck_actuator import DeckActuator
from coop_landing.sim.flight_controller import (
    FCMode,
    RateController,
    mode_from_custom,
    px4_custom_mode,
)
from coop_landing.sim.quad_model import QuadModel
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.world import BodyState, Contacts, DeckTruth

CONFIG = load_config()
SIM = load_sim_config()
AIRFRAME = SIM.sim.selected_airframe


def test_allocation_hover_and_torques():
    model = QuadModel(AIRFRAME, 1.86)
    A = model.allocation()
    hover = np.full(4, 1.86 * 9.81 / 4)
    np.testing.assert_allclose(A @ hover, [1.86 * 9.81, 0, 0, 0], atol=1e-12)
    # More thrust on the front rotors (1 and 3) pitches the nose up: negative about FLU y.
    front = hover + np.array([1.0, 0.0, 1.0, 0.0])
    assert (A @ front)[2] < 0 and abs((A @ front)[1]) < 1e-12
    # Max total thrust is TWR m g.
    full = AIRFRAME.thrust_to_weight * 1.86 * 9.81
    assert 4 * model.max_thrust_per_rotor_n == pytest.approx(full)


def test_motor_lag_is_first_order_with_its_time_constant():
    model = QuadModel(AIRFRAME, 1.86)
    tau = AIRFRAME.motor_time_constant_s
    dt = tau / 100
    for _ in range(100):
        model.step_motors(np.full(4, 5.0), dt)
    np.testing.assert_allclose(model.state.thrust_n, 5.0 * (1 - math.exp(-1)), rtol=1e-9)


def test_deck_actuator_delay_and_rate_limit():
    deck = DeckActuator(rate_limit_rad_s=0.5, delay_s=0.2, tilt_max_rad=0.5)
    deck.command(0.0, -0.3, 0.1)
    dt = 0.01
    trace = []
    for k in range(1, 150):
        trace.append(deck.step(k * dt, dt))
    trace = np.array(trace)
    # Nothing moves before the delay.
    assert np.all(trace[:19] == 0.0)
    # Never faster than the rate limit, and it arrives.
    assert np.max(np.abs(np.diff(trace, axis=0))) <= 0.5 * dt + 1e-12
    np.testing.assert_allclose(trace[-1], [-0.3, 0.1], atol=1e-12)
    # Time to reach the target: delay + |target| / rate = 0.2 + 0.6 s.
    reached = np.argmax(np.isclose(trace[:, 0], -0.3)) * dt + dt
    assert reached == pytest.approx(0.8, abs=1.5 * dt)
    # Clipped to the tilt limit; NaN refused.
    deck.command(2.0, 3.0, 0.0)
    assert deck._queue[-1][1] == 0.5
    with pytest.raises(ValueError):
        deck.command(2.0, float("nan"), 0.0)


def body(p, v=(0, 0, 0), R=None):
    return BodyState(np.array(p, float), np.array(v, float), np.eye(3) if R is None else R,
                     np.zeros(3))


def deck_state(pitch=0.0):
    c, s = math.cos(pitch), math.sin(pitch)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return DeckTruth(np.array([0.0, 0.0, 0.6]), np.array([1.0, 0, 0]), np.zeros(3), R[:, 2],
                     R, pitch, 0.0, 0.0, 0.0, 0.0, np.array([1.0, 0, 0]))


def contacts(deck=False, agv=False, ground=False):
    return Contacts(deck, agv, ground, np.zeros((0, 3)), 0.0)


def monitor():
    return TouchdownMonitor(CONFIG.touchdown, CONFIG.quadrotor, 0.58)


def test_touchdown_figures_use_the_state_before_contact():
    m = monitor()
    m.update(0.0, body([0.05, 0, 0.80], v=[1.2, 0, -0.5]), deck_state(), contacts())
    m.update(0.01, body([0.06, 0, 0.75], v=[1.0, 0, 0.0]), deck_state(), contacts(deck=True))
    f = m.figures
    assert f.normal_speed == pytest.approx(0.5)
    assert f.tangential_speed == pytest.approx(0.2)
    assert f.offset == pytest.approx(0.05)
    assert f.pitch_error == 0.0
    for k in range(2, 110):
        m.update(0.01 * k, body([0.06, 0, 0.75], v=[1.0, 0, 0]), deck_state(),
                 contacts(deck=True))
    assert m.outcome is Outcome.LANDED


@pytest.mark.parametrize("kind, expected", [("ground", Outcome.MISSED),
                                            ("agv", Outcome.CRASHED)])
def test_wrong_contacts(kind, expected):
    m = monitor()
    m.update(0.0, body([2.0, 0, 0.15]), deck_state(), contacts(**{kind: True}))
    assert m.outcome is expected


def test_bounce_and_tip():
    m = monitor()
    m.update(0.0, body([0, 0, 0.75], v=[1, 0, 0]), deck_state(), contacts(deck=True))
    for k in range(1, 40):
        m.update(0.01 * k, body([0, 0, 0.75 + 0.01 * k], v=[1, 0, 0]), deck_state(), contacts())
    assert m.outcome is Outcome.BOUNCED
    m = monitor()
    tilt = math.radians(60)
    R = np.array([[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt),
                                                                   math.cos(tilt)]])
    m.update(0.0, body([0, 0, 0.75], v=[1, 0, 0]), deck_state(), contacts(deck=True))
    m.update(0.01, body([0, 0, 0.70], v=[1, 0, 0], R=R), deck_state(), contacts(deck=True))
    assert m.outcome is Outcome.TIPPED


def test_px4_custom_mode_round_trip():
    for mode in FCMode:
        assert mode_from_custom(px4_custom_mode(mode)) is mode
    assert px4_custom_mode(FCMode.OFFBOARD) == 6 << 16


def test_mixer_keeps_roll_pitch_authority_when_saturated():
    model = QuadModel(AIRFRAME, 1.86)
    rc = RateController(SIM.flight_controller, model, np.array([0.024, 0.024, 0.043]))
    f_max = model.max_thrust_per_rotor_n
    # Full collective plus a pitch torque: the collective gives way, the torque stays.
    f = rc.mix(4 * f_max, np.array([0.0, 0.5, 0.0]))
    assert f.max() <= f_max + 1e-12 and f.min() >= 0.0
    np.testing.assert_allclose((model.allocation() @ f)[2], 0.5, rtol=1e-9)
    # Unsaturated: exact.
    target = np.array([15.0, 0.1, -0.1, 0.02])
    f = rc.mix(target[0], target[1:])
    np.testing.assert_allclose(model.allocation() @ f, target, atol=1e-9)
