"""The in-process runner's platform: what the platform's nodes do in the graph (radio_link's
platform end, tilt_servo, platform_observer), around the same library objects - plan
summaries and servo aids in, the deck's decision (platform/deck_side.py), its state on
schedule and z^p (platform/reports.py) out. A passive platform (the unilateral baselines)
sends nothing and keeps its deck level."""
from __future__ import annotations

from coop_landing.config import Config
from coop_landing.experiments.radio_pair import RadioPair
from coop_landing.faults.actuation import ActuationHold
from coop_landing.link.radio import MessageType, pack_covariance
from coop_landing.perception.tags import TagDetector
from coop_landing.platform.deck_side import DeckSide, PlanSummary
from coop_landing.platform.reports import (
    StateSchedule,
    platform_state_fields,
    relative_observation,
    reported_target,
)
from coop_landing.platform.servo_aid import ServoAid
from coop_landing.sim.harness import SimHarness


class PlatformHost:
    def __init__(self, config: Config, harness: SimHarness, radio: RadioPair,
                 active: bool, with_camera: bool) -> None:
        self.cfg, self.harness, self.radio = config, harness, radio
        self.active = active
        self.side = DeckSide(config, ActuationHold(harness.faults.get("deck_delay")))
        self.schedule = StateSchedule(config.radio.platform_state_rate_hz)
        self.camera_period_s = 1.0 / config.camera.platform.rate_hz
        self.next_frame = 0.0
        self.detector = TagDetector(config.perception, config.estimator,
                                    {config.camera.drone_tag_id: config.camera.drone_tag_size_m}
                                    ) if with_camera else None

    def step(self, t: float) -> None:
        for message in self.radio.at_platform(t):
            if message.kind is MessageType.PLAN_SUMMARY:
                self.side.on_plan(t, PlanSummary.from_fields(message.fields))
            elif message.kind is MessageType.SERVO_AID:
                try:
                    self.side.on_servo_aid(ServoAid.from_fields(message.stamp_s,
                                                                message.fields))
                except ValueError:    # the graph's InputGuard refuses it the same way
                    self.radio.refused["SERVO_AID received"] = \
                        self.radio.refused.get("SERVO_AID received", 0) + 1
        if not self.active:
            return
        deck, lane, accel, fix = self.harness.deck_state(t)
        if self.schedule.due(t, deck.platform_velocity):
            self.radio.to_drone(t, MessageType.PLATFORM_STATE, t, platform_state_fields(
                deck.centre, deck.platform_velocity, deck.heading, deck.pitch, deck.roll,
                deck.pitch_rate, deck.roll_rate, accel, lane,
                reported_target(self.side.commanded_mode, self.side.target),
                fix.position_sigma_m, fix.velocity_sigma_m_s))
        if self.detector is not None and t + 1e-9 >= self.next_frame:
            self.next_frame = max(self.next_frame + self.camera_period_s, t)
            self.camera(t, deck.centre, accel)
        command = self.side.step(t, deck.pitch, deck.roll)
        if command is not None:
            self.harness.command_deck(command.mode, command.pitch, command.roll)

    def camera(self, t: float, deck_centre, accel: float) -> None:
        frame = self.harness.capture("platform", t)
        found, _ = self.detector.detect(frame.image, frame.camera.K)
        if not found:
            return
        p_cam, R_cam = self.harness.platform_camera_pose(t, frame)
        p_rel, R = relative_observation(self.cfg.estimator, deck_centre, p_cam, R_cam,
                                        found[0].p_cam_tag,
                                        float(frame.camera.K[0, 0]), accel)
        self.radio.to_drone(t, MessageType.RELATIVE_OBSERVATION, frame.stamp,
                            {"source": 1, "p_rel": p_rel, "covariance": pack_covariance(R)})
