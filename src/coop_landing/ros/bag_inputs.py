"""A recorded landing's drone-side inputs, read back from its bag as the library's types
(the offline replay of `coop-landing replay`, replay/drone_replay.py): what the drone's
estimator front, planner and sequencer received, in the order the bag received it, and what
the flown graph answered (plans, phases, estimate), and the simulator's truth when the bag
has it (sim.launch record:=true; a field bag has none).

Needed: /drone/landing_command, /drone/mavros/odometry, /drone/radio/platform_state. Used
when there: /drone/tag_detections (else /drone/camera/image_raw + camera_info through the
detector), /drone/radio/relative_observation, /drone/mavros/setpoint_raw/rates_thrust (the
controller's feedback bias, a planner input); the flown answers /drone/landing_plan,
/drone/supervisor/status, /drone/platform_estimate; the truth /sim/deck/state.
A malformed message is dropped and counted (the nodes do the same), never replayed.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from coop_landing.ros.convert import (
    MessageError,
    camera_info_from_msg,
    deck_state_from_msg,
    estimate_from_msg,
    image_from_msg,
    odometry_from_msg,
    platform_report_from_msg,
    relative_observation_from_msg,
    tag_detections_from_msg,
)

COMMAND = "/drone/landing_command"
ODOMETRY = "/drone/mavros/odometry"
PLATFORM_STATE = "/drone/radio/platform_state"
DETECTIONS = "/drone/tag_detections"
IMAGES = "/drone/camera/image_raw"
CAMERA_INFO = "/drone/camera/camera_info"
RELATIVE = "/drone/radio/relative_observation"
SETPOINT = "/drone/mavros/setpoint_raw/rates_thrust"
PLANS = "/drone/landing_plan"
STATUS = "/drone/supervisor/status"
ESTIMATE = "/drone/platform_estimate"
TRUTH_DECK = "/sim/deck/state"

NEEDED = (COMMAND, ODOMETRY, PLATFORM_STATE)
TOPICS = NEEDED + (DETECTIONS, IMAGES, CAMERA_INFO, RELATIVE, SETPOINT, PLANS, STATUS,
                   ESTIMATE, TRUTH_DECK)
TYPES = {COMMAND: "std_msgs/Header", ODOMETRY: "nav_msgs/Odometry",
         PLATFORM_STATE: "coop_landing/DeckState", DETECTIONS: "coop_landing/TagDetectionArray",
         IMAGES: "sensor_msgs/Image", CAMERA_INFO: "sensor_msgs/CameraInfo",
         RELATIVE: "coop_landing/RelativeObservation", SETPOINT: "coop_landing/RatesThrust",
         PLANS: "coop_landing/LandingPlan", STATUS: "coop_landing/SupervisorStatus",
         ESTIMATE: "coop_landing/PlatformEstimate", TRUTH_DECK: "coop_landing/DeckState"}
# The LandingPlan status values (msg/LandingPlan.msg).
PLAN_STATUS_NAMES = {0: "ok", 1: "infeasible", 2: "window_missed", 3: "solver_failed",
                     4: "hold"}
MAX_PLAN_T_F_S = 120.0           # as ros/convert's plan_from_msg


class BagError(ValueError):
    """The bag cannot be replayed; the text names what is missing or wrong."""


@dataclass(frozen=True)
class Event:
    """One input as the drone received it: `t` the bag's receive time [s], `kind` one of
    command, odometry, platform_report, detection, image, relative, bias; `value` its
    library value (a stamp, VehicleOdometry, PlatformReport, (stamp, [(tag id,
    p_cam_tag)]), (stamp, decode: the grey image, or None when malformed - decoded when
    replayed, images are large), (stamp, p_rel, covariance), feedback bias vector)."""

    t: float
    kind: str
    value: object


@dataclass(frozen=True)
class FlownPlan:
    t0: float
    sequence: int
    status: str
    phi_opt: float                  # [rad] the deck target the plan carried
    t_f: float
    a_opt: np.ndarray               # [m/s^2] terminal acceleration (world)
    reason: str


@dataclass
class RecordedInputs:
    path: str
    command_t: float
    start_t: float                  # first and last receive time of the inputs [s]
    end_t: float
    events: list[Event]
    topics: frozenset[str]          # the needed/used topics the bag has
    flown_plans: list[FlownPlan]
    flown_phases: list[tuple[float, str, str]]          # (t, phase name, reason)
    flown_estimates: list[tuple[float, np.ndarray]]     # (t, platform position)
    truth_deck: tuple[np.ndarray, np.ndarray, np.ndarray] | None    # (t, p, v)
    camera: tuple[np.ndarray, np.ndarray | None] | None    # (K, distortion) from camera_info
    dropped: Counter = field(default_factory=Counter)       # topic -> malformed messages

    @property
    def has_truth(self) -> bool:
        return self.truth_deck is not None

    @property
    def detections_from(self) -> str:
        """Where z^b comes from: the recorded detections, the images (re-detected) or none."""
        if DETECTIONS in self.topics:
            return "recorded detections"
        if IMAGES in self.topics and self.camera is not None:
            return "images through the detector"
        return "none"


def read_inputs(path: Path | str) -> RecordedInputs:
    import rosbag

    path = Path(path)
    if not path.is_file():
        raise BagError(f"{path}: no such bag file")
    try:
        bag = rosbag.Bag(str(path))
    except Exception as exc:      # rosbag raises its own ROSBagException family
        raise BagError(f"{path}: not a readable bag ({exc})") from None
    with bag:
        info = bag.get_type_and_topic_info().topics
        present = frozenset(t for t in TOPICS if t in info and info[t].message_count > 0)
        missing = [t for t in NEEDED if t not in present]
        if missing:
            raise BagError(f"{path}: no {', '.join(missing)} (a replay needs "
                           f"{', '.join(NEEDED)}: record with sim.launch or field.launch "
                           "record:=true)")
        for t in present:
            if info[t].msg_type != TYPES[t]:
                raise BagError(f"{path}: {t} holds {info[t].msg_type}, not {TYPES[t]}")
        use_images = DETECTIONS not in present and IMAGES in present
        topics = [t for t in TOPICS if t in present and (t != IMAGES or use_images)]
        rec = _Reader(str(path), use_images)
        try:
            for topic, msg, stamp in bag.read_messages(topics=topics):
                try:
                    rec.take(topic, msg, stamp.to_sec())
                except MessageError:
                    rec.dropped[topic] += 1
        except Exception as exc:      # a corrupt chunk or message: rosbag's or genpy's own
            raise BagError(f"{path}: cannot be read to the end ({type(exc).__name__}: "
                           f"{exc})") from None
    return rec.inputs(present)


def _decoder(msg):
    def decode():
        try:
            return image_from_msg(msg)
        except MessageError:
            return None
    return decode


class _Reader:
    def __init__(self, path: str, use_images: bool) -> None:
        self.path, self.use_images = path, use_images
        self.events: list[Event] = []
        self.command: float | None = None
        self.plans: list[FlownPlan] = []
        self.phases: list[tuple[float, str, str]] = []
        self.estimates: list[tuple[float, np.ndarray]] = []
        self.deck: list[dict] = []
        self.camera = None
        self.dropped: Counter = Counter()

    def take(self, topic: str, msg, t: float) -> None:
        add = self.events.append
        if topic == COMMAND:
            self.command = msg.stamp.to_sec()   # the last one is replayed (inputs())
            add(Event(t, "command", self.command))
        elif topic == ODOMETRY:
            add(Event(t, "odometry", odometry_from_msg(msg)))
        elif topic == PLATFORM_STATE:
            add(Event(t, "platform_report", platform_report_from_msg(msg)))
        elif topic == DETECTIONS:
            stamp, found = tag_detections_from_msg(msg)
            if found:
                add(Event(t, "detection", (stamp, [(f[0], f[1]) for f in found])))
        elif topic == CAMERA_INFO:
            if self.camera is None:
                self.camera = camera_info_from_msg(msg)
        elif topic == IMAGES:
            add(Event(t, "image", (msg.header.stamp.to_sec(), _decoder(msg))))
        elif topic == RELATIVE:
            stamp, _, p_rel, C = relative_observation_from_msg(msg)
            add(Event(t, "relative", (stamp, p_rel, C)))
        elif topic == SETPOINT:
            b = np.array([msg.feedback_bias.x, msg.feedback_bias.y, msg.feedback_bias.z])
            if not np.all(np.isfinite(b)):
                raise MessageError("RatesThrust.feedback_bias: not finite")
            add(Event(t, "bias", b))
        elif topic == PLANS:
            self.plan(msg)
        elif topic == STATUS:
            if msg.landing_command.to_sec() > 0.0:
                entry = (msg.header.stamp.to_sec(), msg.phase_name, msg.reason)
                if not self.phases or self.phases[-1][1:] != entry[1:]:
                    self.phases.append(entry)
        elif topic == ESTIMATE:
            est = estimate_from_msg(msg)
            if est is not None:
                self.estimates.append((est.t, est.p))
        elif topic == TRUTH_DECK:
            self.deck.append(deck_state_from_msg(msg))

    def plan(self, msg) -> None:
        status = PLAN_STATUS_NAMES.get(msg.status)
        if status is None:
            raise MessageError(f"LandingPlan.status: {msg.status} unknown")
        a = np.array([msg.terminal_acceleration.x, msg.terminal_acceleration.y,
                      msg.terminal_acceleration.z])
        values = (msg.phi_opt, msg.t_f, *a)
        if not np.all(np.isfinite(values)):
            raise MessageError("LandingPlan: phi_opt, t_f or terminal_acceleration not finite")
        if status in ("ok", "hold") and not 0.0 < msg.t_f <= MAX_PLAN_T_F_S:
            raise MessageError(f"LandingPlan.t_f: {msg.t_f} not in (0, {MAX_PLAN_T_F_S}] s")
        self.plans.append(FlownPlan(msg.header.stamp.to_sec(), int(msg.sequence), status,
                                    float(msg.phi_opt), float(msg.t_f), a, msg.reason))

    def inputs(self, present: frozenset[str]) -> RecordedInputs:
        if self.command is None:
            raise BagError(f"{self.path}: {COMMAND} has no readable message: no landing "
                           "was commanded in this bag")
        # One landing per replay: the bag's last landing command, as `evaluate` scores it;
        # the flown phases and plans of an earlier attempt are left out too.
        last = max(i for i, e in enumerate(self.events) if e.kind == "command")
        self.events = [e for i, e in enumerate(self.events) if e.kind != "command" or i == last]
        self.plans = [p for p in self.plans if p.t0 >= self.command]
        self.phases = [p for p in self.phases if p[0] >= self.command]
        if not any(e.kind == "odometry" and e.value.t >= self.command for e in self.events):
            dropped = self.dropped[ODOMETRY]
            raise BagError(f"{self.path}: no {ODOMETRY} after the landing command"
                           + (f" ({dropped} malformed messages dropped)" if dropped else ""))
        if self.use_images and self.camera is None:
            # Images without a usable camera_info cannot be detected: not replayed.
            self.events = [e for e in self.events if e.kind != "image"]
        truth = None
        if len(self.deck) >= 2:
            truth = (np.array([d["t"] for d in self.deck]),
                     np.array([d["p"] for d in self.deck]),
                     np.array([d["v"] for d in self.deck]))
        times = [e.t for e in self.events]
        return RecordedInputs(self.path, self.command, min(times), max(times), self.events,
                              present, self.plans, self.phases, self.estimates, truth,
                              self.camera, self.dropped)
