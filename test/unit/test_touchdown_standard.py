"""The one touchdown standard (standard.py, config/touchdown.yaml): its bounds at first
contact, the gear footprint against closed-form geometry, what the monitor does after the
contact, and how Monte Carlo classes the outcomes."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.experiments.montecarlo import classify
from coop_landing.experiments.scenario import Result
from coop_landing.link.frames import rot_zyx
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.world import BodyState, Contacts, DeckTruth
from coop_landing.standard import footprint_margin, violations

CONFIG = load_config()
STD = CONFIG.touchdown
DECK = 0.58
GEAR = CONFIG.quadrotor.gear_height_m


def test_shipped_standard_is_the_designs():
    assert STD.max_normal_speed_m_s == 0.5 and STD.max_tangential_speed_m_s == 0.5
    assert math.degrees(STD.max_pitch_mismatch_rad) == pytest.approx(2.0)
    assert STD.dwell_s == 1.0
    assert tuple(CONFIG.quadrotor.gear_footprint_m) == (0.26, 0.24)


@pytest.mark.parametrize("yaw_deg, offset, expected", [
    (0.0, (0.0, 0.0), 0.29 - 0.13),                    # length along the deck's x
    (90.0, (0.0, 0.0), 0.29 - 0.13),                   # turned: the length along y
    (0.0, (0.10, 0.0), 0.29 - 0.13 - 0.10),
    (0.0, (0.0, -0.15), 0.29 - 0.12 - 0.15),
    (45.0, (0.0, 0.0), 0.29 - (0.13 + 0.12) * math.sqrt(0.5)),
    (0.0, (0.20, 0.0), 0.29 - 0.13 - 0.20),            # over the edge: negative
])
def test_footprint_margin_closed_form(yaw_deg, offset, expected):
    R = rot_zyx(0.0, 0.0, math.radians(yaw_deg))
    centre = np.array([3.0, 1.0, 0.6])
    p = centre + np.array([offset[0], offset[1], GEAR])
    margin = footprint_margin(p, R, GEAR, (0.26, 0.24), centre, np.eye(3), DECK)
    assert margin == pytest.approx(expected, abs=1e-12)


def test_footprint_on_a_tilted_deck_is_measured_in_its_plane():
    deck_R = rot_zyx(0.0, math.radians(-23.0), 0.0)
    centre = np.zeros(3)
    p = centre + deck_R @ np.array([0.05, 0.0, GEAR])     # body aligned with the deck
    margin = footprint_margin(p, deck_R, GEAR, (0.26, 0.24), centre, deck_R, DECK)
    assert margin == pytest.approx(0.29 - 0.13 - 0.05, abs=1e-12)


@pytest.mark.parametrize("figures, broken", [
    ((0.50, 0.50, math.radians(2.0), 0.0), []),
    ((0.51, 0.1, 0.0, 0.1), ["normal speed 0.51 m/s > 0.50"]),
    ((0.2, 0.55, 0.0, 0.1), ["tangential speed 0.55 m/s > 0.50"]),
    ((0.2, 0.1, math.radians(2.2), 0.1), ["pitch mismatch 2.20 deg > 2.00"]),
    ((0.2, 0.1, 0.0, -0.03), ["gear 3 cm over the deck's edge"]),
    ((float("nan"), 0.1, 0.0, 0.1), ["normal speed nan m/s > 0.50"]),
])
def test_each_bound_is_checked(figures, broken):
    assert violations(STD, *figures) == broken


def body(p, v=(0, 0, 0), R=None):
    return BodyState(np.array(p, float), np.array(v, float), np.eye(3) if R is None else R,
                     np.zeros(3))


def level_deck():
    return DeckTruth(np.array([0.0, 0.0, 0.6]), np.zeros(3), np.zeros(3),
                     np.array([0.0, 0.0, 1.0]), np.eye(3), 0.0, 0.0, 0.0, 0.0, 0.0,
                     np.zeros(3))


def touching(deck=True):
    return Contacts(deck, False, False, np.zeros((0, 3)), 0.0)


def touch_down(v_rel, R=None, x=0.0):
    """A monitor after a first contact at v_rel (relative to a still, level deck)."""
    m = TouchdownMonitor(STD, CONFIG.quadrotor, DECK)
    m.update(0.0, body([x, 0, 0.6 + GEAR + 0.01], v=v_rel, R=R), level_deck(), touching(False))
    m.update(0.004, body([x, 0, 0.6 + GEAR], R=R), level_deck(), touching())
    return m


def test_a_fast_first_contact_is_unsafe_at_once_with_the_reason():
    m = touch_down([0.0, 0.0, -0.7])
    assert m.outcome is Outcome.UNSAFE
    assert "normal speed 0.70 m/s > 0.50" in m.reason


def test_a_gentle_contact_that_stays_is_landed_after_the_dwell():
    m = touch_down([0.1, 0.0, -0.3])
    for k in range(1, 260):
        t = 0.004 + k * 0.004
        m.update(t, body([0.0, 0, 0.6 + GEAR]), level_deck(), touching())
        if t < STD.dwell_s:
            assert not m.done
    assert m.outcome is Outcome.LANDED


def test_sliding_over_the_deck_is_slid():
    m = touch_down([0.1, 0.0, -0.3])
    for k in range(1, 30):
        m.update(0.004 + 0.01 * k, body([0.003 * k, 0, 0.6 + GEAR]), level_deck(), touching())
    assert m.outcome is Outcome.SLID and "slid 5 cm" in m.reason


def test_leaving_the_deck_after_touching_it_is_bounced():
    m = touch_down([0.0, 0.0, -0.3])
    m.update(0.01, body([0.0, 0, 0.6 + GEAR + 0.015]), level_deck(), touching(False))
    assert not m.done
    m.update(0.02, body([0.0, 0, 0.6 + GEAR + 0.025]), level_deck(), touching(False))
    assert m.outcome is Outcome.BOUNCED


def test_a_gear_over_the_edge_is_unsafe():
    m = touch_down([0.0, 0.0, -0.2], x=0.2)
    assert m.outcome is Outcome.UNSAFE and "over the deck's edge" in m.reason


def test_a_tilted_body_is_tipped():
    m = touch_down([0.0, 0.0, -0.2])
    R = rot_zyx(math.radians(25.0), 0.0, 0.0)
    m.update(0.01, body([0.0, 0, 0.6 + GEAR], R=R), level_deck(), touching())
    assert m.outcome is Outcome.TIPPED


def result(outcome, normal_speed=None):
    return Result(outcome, "", None, None, None, None, None, normal_speed, None, None, 0)


@pytest.mark.parametrize("outcome, normal_speed, kind", [
    (Outcome.LANDED, 0.3, "success"),
    (Outcome.TARGET_LOST, None, "safe_abort"),
    (Outcome.ABORTED, None, "safe_abort"),
    (Outcome.WINDOW_MISSED, None, "safe_abort"),
    (Outcome.TIMEOUT, None, "failed"),           # a time-out is a failure, not a safe abort
    (Outcome.ERROR, None, "failed"),
    (Outcome.TIMEOUT, 0.3, "unsafe"),            # touched and never judged landed
    (Outcome.ABORTED, 0.3, "unsafe"),            # an abort after a contact
    (Outcome.UNSAFE, 0.7, "unsafe"),
    (Outcome.SLID, 0.3, "unsafe"),
    (Outcome.BOUNCED, 0.3, "unsafe"),
    (Outcome.MISSED, None, "unsafe"),
    (Outcome.CRASHED, None, "unsafe"),
])
def test_monte_carlo_classes(outcome, normal_speed, kind):
    assert classify(result(outcome, normal_speed)) == kind


def test_a_looser_standard_is_a_config_change_not_code():
    loose = dataclasses.replace(STD, max_normal_speed_m_s=1.0)
    assert violations(loose, 0.7, 0.1, 0.0, 0.1) == []


def test_every_outcome_has_its_touchdown_report_constant():
    """sim_world sends each outcome as TouchdownReport's constant of the same name."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "msg" / "TouchdownReport.msg").read_text()
    constants = dict(re.findall(r"^uint8 ([A-Z_]+)=(\d+)", text, flags=re.M))
    missing = [o.name for o in Outcome if o is not Outcome.PENDING and o.name not in constants]
    assert not missing
    assert len(set(constants.values())) == len(constants)


class RecordingClient:
    """What OffboardLoop needs of a client; records each setpoint's motors_cut flag."""

    def __init__(self):
        from coop_landing.link.mavlink import PX4_MAIN_OFFBOARD, VehicleStatus

        self.status = VehicleStatus(armed=True, main_mode=PX4_MAIN_OFFBOARD)
        self.odometry = None
        self.cuts, self.disarms = [], 0

    def heartbeat(self, t):
        pass

    def poll(self, t):
        return 0

    def send_rates_thrust(self, t, omega, thrust, motors_cut=False):
        self.cuts.append(motors_cut)

    def arm(self, arm=True, force=False):
        self.disarms += (not arm) and force


def test_the_loop_flags_only_the_cut_and_disarms_only_then():
    from coop_landing.control.geometric import GeometricController
    from coop_landing.control.offboard import OffboardLoop, Reference
    from coop_landing.link.mavlink import VehicleOdometry as Odometry

    client = RecordingClient()
    loop = OffboardLoop(client, GeometricController(CONFIG.controller),
                        disarm_at_touchdown=True)
    hold = Reference.hold([0.0, 0.0, 2.0])
    for k in range(50):                  # flying, thrust clamped at its minimum: no cut
        t = 0.01 * k
        client.odometry = Odometry(t, np.array([0.0, 0.0, 40.0]), np.zeros(3), np.eye(3),
                                   np.zeros(3))
        loop.tick(t, hold)
    assert not any(client.cuts) and client.disarms == 0
    client.odometry = Odometry(0.5, np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    loop.tick(0.5, hold, thrust_override_m_s2=CONFIG.controller.thrust_min_m_s2)
    assert client.cuts[-1] is True and client.disarms == 1
