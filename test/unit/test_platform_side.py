"""The platform's side with no world and no ROS (platform/): the deck's decisions against
Eq. 2i's closed-form switch time (delay 0.2 s + travel at 0.6 rad/s + margin 0.8 s), the
radio state schedule, and z^p in a frame where it is obvious."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.deck import DeckMode
from coop_landing.faults.actuation import ActuationHold
from coop_landing.platform.deck_side import RETARGET_RAD, DeckSide, PlanSummary
from coop_landing.platform.reports import (
    VELOCITY_CHANGE_M_S,
    StateSchedule,
    platform_state_fields,
    relative_observation,
)

CONFIG = load_config()
P = CONFIG.platform
TARGET = math.radians(-15.0)
# From level to TARGET: delay + travel + margin before the touchdown.
SWITCH_S = P.actuation_delay_s + abs(TARGET) / P.tilt_rate_max_rad_s + \
    CONFIG.deck_control.track_margin_s


def test_level_without_a_plan_servo_while_there_is_time_then_track():
    side = DeckSide(CONFIG)
    assert side.step(0.0, 0.0) is None and side.mode is DeckMode.LEVEL
    t = 5.0 - SWITCH_S - 0.02
    side.on_plan(t, PlanSummary(TARGET, 5.0, 3))           # the drone replans all along
    assert side.step(t, 0.0) is None and side.mode is DeckMode.SERVO
    command = side.step(t + 0.04, 0.0)
    assert command.mode is DeckMode.TRACK and command.pitch == TARGET
    assert command.needed_by == 5.0 and command.sequence == 3


def test_a_new_target_only_beyond_the_retarget_threshold():
    side = DeckSide(CONFIG)
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    assert side.step(0.1, 0.0) is not None
    side.on_plan(0.2, PlanSummary(TARGET + 0.5 * RETARGET_RAD, 1.0, 2))
    assert side.step(0.3, -0.1) is None
    side.on_plan(0.4, PlanSummary(TARGET + 2 * RETARGET_RAD, 1.0, 3))
    assert side.step(0.5, -0.2).pitch == pytest.approx(TARGET + 2 * RETARGET_RAD)


def test_a_silent_drone_before_the_touchdown_levels_the_deck():
    side = DeckSide(CONFIG)
    timeout = CONFIG.radio.link_timeout_s
    assert timeout < SWITCH_S
    side.on_plan(0.0, PlanSummary(TARGET, SWITCH_S, 1))
    assert side.step(0.01, 0.0).mode is DeckMode.TRACK
    level = side.step(timeout + 0.05, TARGET)       # silent for the timeout, touchdown ahead
    assert level is not None and level.mode is DeckMode.LEVEL and level.pitch == 0.0


def test_the_deck_levels_from_the_planned_touchdown_on():
    """The command goes the actuation delay before the planned touchdown, so that the deck
    starts back to level at it; a later plan tilts it again; off in config: it holds."""
    delay = P.actuation_delay_s
    side = DeckSide(CONFIG)
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    assert side.step(0.01, 0.0).mode is DeckMode.TRACK
    assert side.step(1.0 - delay - 0.01, TARGET) is None and side.mode is DeckMode.TRACK
    level = side.step(1.0 - delay + 0.005, TARGET)
    assert level.mode is DeckMode.LEVEL and level.pitch == 0.0 and level.sequence == 1
    assert side.step(2.0, TARGET / 2) is None and side.mode is DeckMode.LEVEL
    side.on_plan(2.1, PlanSummary(TARGET, 3.0, 2))        # after a go-around, say
    assert side.step(2.2, 0.0).pitch == TARGET
    late = dataclasses.replace(CONFIG, deck_control=dataclasses.replace(
        CONFIG.deck_control, level_after_touchdown_s=0.5))
    side = DeckSide(late)
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    side.step(0.01, 0.0)
    assert side.step(1.0 + 0.5 - delay - 0.01, TARGET) is None
    assert side.step(1.0 + 0.5 - delay + 0.005, TARGET).mode is DeckMode.LEVEL
    off = dataclasses.replace(CONFIG, deck_control=dataclasses.replace(
        CONFIG.deck_control, level_after_touchdown=False))
    side = DeckSide(off)
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    side.step(0.01, 0.0)
    assert side.step(1.5, TARGET) is None and side.mode is DeckMode.TRACK


def test_a_go_around_hold_keeps_the_target_past_its_end():
    """A hold's touchdown_time is only where it ends: no levelling at it."""
    delay = P.actuation_delay_s
    side = DeckSide(CONFIG)
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1, landing=False))
    assert side.step(0.01, 0.0).mode is DeckMode.TRACK
    assert side.step(1.0 - delay + 0.005, TARGET) is None and side.mode is DeckMode.TRACK
    assert side.step(1.5, TARGET) is None and side.target == TARGET


def test_a_held_actuation_takes_its_first_target_late():
    side = DeckSide(CONFIG, ActuationHold(0.5))
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    assert side.step(0.1, 0.0) is None                # wanted from 0.1 s, held 0.5 s
    assert side.step(0.55, 0.0) is None and side.target is None
    assert side.step(0.65, 0.0).pitch == TARGET
    # Held past the planned touchdown: the target is never taken, the deck stays level.
    side = DeckSide(CONFIG, ActuationHold(1.5))
    side.on_plan(0.0, PlanSummary(TARGET, 1.0, 1))
    assert side.step(0.1, 0.0) is None
    assert side.step(1.65, 0.0) is None and side.target is None
    assert side.mode is DeckMode.LEVEL


def test_a_target_beyond_the_tilt_limit_is_refused():
    side = DeckSide(CONFIG)
    reason = side.on_plan(0.0, PlanSummary(P.tilt_max_rad + 0.1, 1.0, 1))
    assert "beyond the deck's" in reason and side.plan is None
    assert side.on_plan(0.0, PlanSummary(float("nan"), 1.0, 1)) is not None


def test_state_frames_at_the_rate_and_at_once_on_a_speed_change():
    rate = CONFIG.radio.platform_state_rate_hz
    s = StateSchedule(rate)
    v = np.array([1.0, 0.0, 0.0])
    sent = [t for t in np.arange(0.0, 1.0, 0.01) if s.due(float(t), v)]
    assert len(sent) == pytest.approx(rate, abs=1)
    t = sent[-1] + 0.01
    assert s.due(t, v + np.array([VELOCITY_CHANGE_M_S + 0.01, 0.0, 0.0]))
    # The regular frames fall on the clock's grid, whenever the schedule started: a radio
    # that starts later sends the same frames from then on.
    late = StateSchedule(rate)
    period = 1.0 / rate
    late_sent = [t for t in np.arange(0.37, 1.0, 0.01) if late.due(float(t), v)]
    assert late_sent[0] == pytest.approx(0.37)               # the first state heard
    assert late_sent[1:] == pytest.approx([t for t in sent if t > 0.37 + 1e-9])
    # Each is the first state (100 Hz here) at or after a multiple of the period.
    assert all(t - math.floor(t / period + 1e-6) * period < 0.01 - 1e-9 for t in late_sent[1:])
    fields = platform_state_fields(v, v, 0.0, 0.1, 0.0, 0.0, 0.0, 0.5, None, 0.2, None, 0.05)
    assert fields["lane_remaining_m"] >= 1e8 and fields["deck_pitch_target"] == 0.2
    assert fields["position_sigma_m"] >= 1e8 and fields["velocity_sigma_m_s"] == 0.05


def test_z_p_is_the_deck_centre_relative_to_the_tag_in_the_world():
    R_world_cam = np.eye(3)                           # optical axis straight up
    p_rel, R = relative_observation(CONFIG.estimator, np.array([1.0, 0.0, 0.5]),
                                    np.array([1.0, 0.0, 0.6]), R_world_cam,
                                    np.array([0.1, 0.0, 3.0]), 400.0, 0.0)
    np.testing.assert_allclose(p_rel, [-0.1, 0.0, -3.1])
    assert np.all(np.linalg.eigvalsh(R) > 0.0)
