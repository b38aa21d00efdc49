"""sim_world's side of the lockstep (sim/lockstep.py) in the ROS graph.

Who answers what:
- `controller`: each ODOMETRY the simulated FC streams, with a SET_ATTITUDE_TARGET stamped
  (time_boot_ms) with that odometry's time; the FC applies it exactly a latency later;
- `supervisor`, `planner`: each odometry (the planner through the EKF's estimate of it),
  on `/lockstep/answers` (ros/node.py LockstepAnswer);
- `drone_detector`, `platform_detector`: each camera frame, with its `tag_detections`
  (stamped with the frame's capture time, detections or none);
- `platform_observer`: each platform camera frame, once its z^p (if any) is out;
- `tilt_servo`: each `/platform/deck/state`, with its deck command (stamped with the
  state's time; the world applies it the latency after that) or, sending none, on
  `/lockstep/answers`;
- `drone_radio`, `platform_radio`: each /clock, once what the radio brought by then is out.
`platform_observer` and the radios on `/lockstep/answers`.
"""
from __future__ import annotations

import rospy
from std_msgs.msg import Header

from coop_landing.config import WorldConfig
from coop_landing.msg import TagDetectionArray
from coop_landing.ros.convert import MessageError
from coop_landing.ros.node import InputGuard, LockstepAnswer
from coop_landing.sim.flight_controller import SimFlightController
from coop_landing.sim.lockstep import Lockstep

ODOMETRY_PARTICIPANTS = ("controller", "supervisor", "planner")
CLOCK_PARTICIPANTS = ("drone_radio", "platform_radio")
TOPIC_PARTICIPANTS = ("supervisor", "planner", "platform_observer", "tilt_servo",
                      *CLOCK_PARTICIPANTS)
DETECTORS = {"drone": "/drone/tag_detections", "platform": "/platform/tag_detections"}


def latency_in_steps(latency_s: float, dt: float) -> float:
    """[s] the latency as whole physics steps less half a step: the FC (stamps to the
    millisecond) and the world (exact stamps) then agree on the step an answer is due."""
    return (max(1, round(latency_s / dt)) - 0.5) * dt


class LockstepLink:
    def __init__(self, fc: SimFlightController, cfg: WorldConfig, dt: float,
                 guard: InputGuard) -> None:
        latency = latency_in_steps(cfg.lockstep_latency_s, dt)
        # A radio's deliveries by a /clock (every other step) must be out before the next
        # step, which streams the odometry of that instant: the EKF then has them for it.
        self.lockstep = Lockstep((*ODOMETRY_PARTICIPANTS, *(f"{c}_detector" for c in DETECTORS),
                                  "platform_observer", "tilt_servo", *CLOCK_PARTICIPANTS),
                                 latency, cfg.lockstep_grace_s,
                                 latencies=dict.fromkeys(CLOCK_PARTICIPANTS, 0.0))
        self.fc = fc
        fc.setpoint_latency_s = latency
        fc.setpoint_listeners.append(lambda stamp: self.lockstep.answered("controller", stamp))
        self._odometry_given: float | None = None
        rospy.Subscriber(LockstepAnswer.TOPIC, Header,
                         guard.wrap(LockstepAnswer.TOPIC, self.on_answer), queue_size=50,
                         tcp_nodelay=True)
        for camera, topic in DETECTORS.items():
            rospy.Subscriber(topic, TagDetectionArray,
                             guard.wrap(topic, lambda msg, name=f"{camera}_detector":
                                        self.lockstep.answered(name, msg.header.stamp.to_sec())),
                             queue_size=10, tcp_nodelay=True)

    def on_answer(self, msg) -> None:
        if msg.frame_id not in TOPIC_PARTICIPANTS:
            raise MessageError(f"Header.frame_id: {msg.frame_id!r} is not a lockstep "
                               f"participant ({', '.join(TOPIC_PARTICIPANTS)})")
        self.lockstep.answered(msg.frame_id, msg.stamp.to_sec())

    def before_step(self, t: float) -> None:
        """Wait for the answers due by the step that begins at t [s]."""
        for name in self.lockstep.wait(t, self.fc.service, (self.fc.conn.port,)):
            rospy.logwarn(f"sim_world: lockstep: {name} owed an answer for "
                          f"{self.lockstep.grace_s} s (wall): the world goes on without it "
                          "until it answers again")

    def after_step(self) -> None:
        """The odometry the FC streamed in the step is owed an answer."""
        t = self.fc.odometry_sent_t
        if t is not None and t != self._odometry_given:
            self._odometry_given = t
            for name in ODOMETRY_PARTICIPANTS:
                self.lockstep.gave(name, t)

    def frame_sent(self, camera: str, stamp: float) -> None:
        self.lockstep.gave(f"{camera}_detector", stamp)
        if camera == "platform":
            self.lockstep.gave("platform_observer", stamp)

    def deck_state_sent(self, stamp: float) -> None:
        self.lockstep.gave("tilt_servo", stamp)

    def clock_sent(self, stamp: float) -> None:
        for name in CLOCK_PARTICIPANTS:
            self.lockstep.gave(name, stamp)

    def deck_command(self, stamp: float) -> None:
        """The tilt servo's command for the deck state at `stamp` [s]: its answer."""
        self.lockstep.answered("tilt_servo", stamp)

    def due(self, stamp: float, t: float) -> bool:
        """An input the world got stamped `stamp` [s] takes effect in the step at t [s]."""
        return stamp + self.lockstep.latency_s <= t + 1e-9
