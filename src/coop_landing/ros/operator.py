"""The operator at the ground station, as sim_world plays it: the landing command
(`/drone/land`) once the drone reports OFFBOARD (`/drone/mavros/state`) and its supervisor
reports ready (`/drone/supervisor/status`); refused (the reason is logged), asked again
every LAND_RETRY_S of sim time. In lockstep only on a drone-camera frame's step, so that
the command meets cameras, odometry and radio in the same phase in every run (the readiness
it waits for arrives over ROS topics whenever the machine delivers them: one to three steps
apart between runs, 1-3 % on the landing time)."""
from __future__ import annotations

import rospy

from coop_landing.msg import FlightStatus, SupervisorStatus
from coop_landing.srv import Land

LAND_RETRY_S = 0.5           # [s] sim time between two landing commands the drone refused


class LandingOperator:
    def __init__(self, frame_every_steps: int | None) -> None:
        """frame_every_steps: physics steps per drone-camera frame in lockstep (None:
        real time, any step)."""
        self.frame_every_steps = frame_every_steps
        self.offboard = False
        self.ready = False
        self.next_try = 0.0
        self.land = rospy.ServiceProxy("/drone/land", Land)
        rospy.Subscriber("/drone/mavros/state", FlightStatus, self.on_flight, queue_size=1)
        rospy.Subscriber("/drone/supervisor/status", SupervisorStatus, self.on_supervisor,
                         queue_size=1)

    def on_flight(self, msg) -> None:
        self.offboard = bool(msg.offboard)

    def on_supervisor(self, msg) -> None:
        self.ready = self.ready or bool(msg.ready)

    def command(self, t: float, step: int, fc_offboard: bool) -> bool:
        """Ask for the landing at sim time t [s] (physics step `step`) when it is time;
        True once the drone accepted."""
        if not (self.offboard and self.ready and fc_offboard and t >= self.next_try):
            return False
        if self.frame_every_steps is not None and step % self.frame_every_steps:
            return False
        self.next_try = t + LAND_RETRY_S
        try:
            answer = self.land(stamp=rospy.Time.from_sec(t))
            accepted, reason = answer.accepted, answer.reason
        except rospy.ServiceException as exc:
            accepted, reason = False, f"no answer from /drone/land: {exc}"
        if not accepted:
            rospy.loginfo(f"sim_world: landing command refused: {reason}")
        return accepted
