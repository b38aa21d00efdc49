"""A whole cooperative landing in process (true platform state): the planner's phi_opt,
the deck tilted to it within its limits, and the drone touching down on it.

The mechanics tests (the truth camera, the baselines' own logic) fly on the FC's true
odometry (`odometry: truth`, SENSED_TRUTH): they test the planning, control and the
baselines' state machines, not the sensing, whatever the configured odometry (truth for
now, rtk once [honest-world] holds on it) flies elsewhere; what rtk costs each method is
measured in docs/RESULTS.md, session 14."""
import dataclasses
import math

import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.experiments.runner import run_landing
from coop_landing.experiments.scenario import Scenario
from coop_landing.sim.cameras import CameraMode
from coop_landing.sim.touchdown import Outcome

CONFIG = load_config()
SIM = load_sim_config()
SENSED_TRUTH = dataclasses.replace(
    SIM, flight_controller=dataclasses.replace(SIM.flight_controller, odometry="truth"))


@pytest.mark.parametrize("speed", [0.8, 1.3])
def test_cooperative_landing_on_the_tilted_deck(speed):
    result = run_landing(CONFIG, SENSED_TRUTH, Scenario(speed, (-5.0, 0.0, 5.0),
                                                        CameraMode.TRUTH))
    assert result.outcome is Outcome.LANDED, result.reason
    # Braking at touchdown: nose up, the deck tilted back towards the drone to match.
    assert -30.0 < result.desired_pitch_deg < -15.0
    # The deck's target is phi_opt plus the measured drag and feedback effort (~1 deg
    # here); the drone flies that attitude too (pitch_error, below, is the real check).
    assert result.deck_pitch_deg == pytest.approx(result.desired_pitch_deg, abs=1.5)
    assert result.pitch_error_deg < 1.0
    assert result.touchdown_tangential_speed_mps < 0.4
    assert result.touchdown_offset_m < 0.1
    assert result.landing_time_s < 4.0


def test_deck_stays_within_its_rate_limit_during_the_landing():
    result = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.TRUTH))
    t, pitch = result.trace["t"], result.trace["deck_pitch"]
    rates = [abs(pitch[k + 1] - pitch[k]) / (t[k + 1] - t[k]) for k in range(len(t) - 1)]
    assert max(rates) <= CONFIG.platform.tilt_rate_max_rad_s * 1.05
    assert min(pitch) > -CONFIG.platform.tilt_max_rad - math.radians(0.5)


def test_landing_with_fast_camera_detection_ekf_and_radio():
    """The whole drone/platform split: tag detections (real AprilTag detector on the fast
    images), the EKF, the emulated radio carrying the platform state, z^p and the plan."""
    result = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST))
    assert result.outcome is Outcome.LANDED, result.reason
    assert result.detections > 10
    assert -30.0 < result.desired_pitch_deg < -15.0
    assert result.touchdown_offset_m < 0.2


def test_falanga_baseline_lands_level_and_loses_a_far_tag():
    """The unilateral baseline: drone-only sensing, level deck, zero relative terminal
    acceleration. At 1.0 m/s it lands level after watching the platform to learn its
    velocity. From 16 m the 0.40 m tag is too small for its drone-only sensing: no detection,
    and whatever the outcome, a landing or a named loss of the target (no test asserts
    that a baseline fails)."""
    near = run_landing(CONFIG, SENSED_TRUTH, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                                      method="falanga"))
    assert near.outcome is Outcome.LANDED, near.reason
    assert abs(near.deck_pitch_deg) < 0.5 and abs(near.quad_pitch_deg) < 3.0
    proposed = run_landing(CONFIG, SENSED_TRUTH, Scenario(1.0, (-5.0, 0.0, 5.0),
                                                          CameraMode.FAST))
    assert proposed.landing_time_s < near.landing_time_s - 0.5
    far = run_landing(CONFIG, SENSED_TRUTH, Scenario(2.0, (-16.0, 0.0, 3.0), CameraMode.FAST,
                                                     method="falanga"))
    assert far.detections == 0
    assert far.outcome in (Outcome.LANDED, Outcome.TARGET_LOST), far.reason


def test_slow_baselines_land_and_a_short_lane_ends_ibvs():
    """hover_descend and ibvs land at 1.0 m/s, many seconds after the cooperative method;
    on a 25 m lane the platform reaches the no-landing zone before IBVS touches down."""
    proposed = run_landing(CONFIG, SENSED_TRUTH, Scenario(1.0, (-5.0, 0.0, 5.0),
                                                          CameraMode.FAST))
    hover = run_landing(CONFIG, SENSED_TRUTH, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                                       time_limit_s=60.0,
                                                       method="hover_descend"))
    assert hover.outcome is Outcome.LANDED, hover.reason
    assert hover.landing_time_s > proposed.landing_time_s + 5.0
    assert abs(hover.deck_pitch_deg) < 0.5
    short = dataclasses.replace(SENSED_TRUTH,
                                sim=dataclasses.replace(SIM.sim, flat_length_m=25.0))
    ibvs = run_landing(CONFIG, short, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                               time_limit_s=60.0, method="ibvs"))
    assert ibvs.outcome is Outcome.WINDOW_MISSED, ibvs.reason
    assert ibvs.touchdown_normal_speed_mps is None          # never touched the deck
    quick = run_landing(CONFIG, short, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST))
    assert quick.outcome is Outcome.LANDED, quick.reason


def test_a_run_is_deterministic_for_its_seed():
    scenario = Scenario(1.3, (-5.0, 0.0, 5.0), CameraMode.FAST, seed=3)
    a, b = run_landing(CONFIG, SIM, scenario), run_landing(CONFIG, SIM, scenario)
    assert a.outcome is b.outcome is Outcome.LANDED
    assert (a.landing_time_s, a.pitch_error_deg, a.touchdown_offset_m, a.detections) == \
        (b.landing_time_s, b.pitch_error_deg, b.touchdown_offset_m, b.detections)


def test_deck_delay_goes_around_and_lands_on_the_matched_deck():
    """Paper Experiment 3: the deck's actuation is held back 1.5 s; the drone sees at the
    commit point that the deck cannot be at its target, goes around, replans and lands
    on the deck once it matches."""
    nominal = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST))
    delayed = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                                faults=("deck_delay=1.5",)))
    assert delayed.outcome is Outcome.LANDED, delayed.reason
    assert delayed.pitch_error_deg < 2.0
    assert abs(delayed.deck_pitch_deg) > 5.0            # a tilted, matched deck
    assert delayed.landing_time_s > nominal.landing_time_s + 1.0


def test_radio_dead_aborts_climbing_and_the_deck_levels():
    result = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                               faults=("radio_dead=1.0",)))
    assert result.outcome is Outcome.ABORTED and "radio link stale" in result.reason
    assert result.touchdown_normal_speed_mps is None                 # no contact
    heights = [p[2] - d[2] for p, d in zip(result.trace["p"], result.trace["deck_p"],
                                           strict=True)]
    assert heights[-1] > heights[-50] + 0.2                            # climbing at the end
    assert abs(result.trace["deck_pitch"][-1]) < math.radians(0.5)     # levelled itself


def test_mavlink_stall_hands_over_to_the_fc_failsafe():
    result = run_landing(CONFIG, SIM, Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST,
                                               faults=("mavlink_stall=1.0",)))
    assert result.outcome is Outcome.ABORTED and "FC offboard failsafe" in result.reason
    assert result.touchdown_normal_speed_mps is None
