"""Entering OFFBOARD safely: where the drone holds before a landing, and when the
controller's integral may run.

Until the flight controller is armed and in OFFBOARD (a pilot flying in Position mode, the
FC holding in AUTO.LOITER), the setpoint stream PX4 needs before the switch follows the
drone: hold where it is now, at the yaw it has now, with the integral frozen, so that the
switch itself changes nothing. On entry the drone holds the point and yaw of that moment
and the integral starts from zero; leaving OFFBOARD (or disarming) freezes it again.
Positions [m] ENU, yaw [rad] from east, counter-clockwise.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.control.offboard import Reference


def yaw_of(R_world_body: np.ndarray) -> float:
    """[rad] heading of the body x axis in the world (ENU)."""
    return math.atan2(float(R_world_body[1, 0]), float(R_world_body[0, 0]))


class OffboardEntry:
    def __init__(self) -> None:
        self.active = False              # armed and in OFFBOARD, as last reported
        self.hold_p: np.ndarray | None = None
        self.hold_yaw = 0.0
        self.entries = 0

    def update(self, offboard_and_armed: bool, p_world: np.ndarray, R_world_body: np.ndarray
               ) -> bool:
        """The FC's latest state with the drone's pose now; True on entering OFFBOARD (the
        caller resets its integral then)."""
        entered = offboard_and_armed and not self.active
        self.active = offboard_and_armed
        if entered:
            self.hold_p = np.asarray(p_world, float).copy()
            self.hold_yaw = yaw_of(R_world_body)
            self.entries += 1
        return entered

    @property
    def integrating(self) -> bool:
        return self.active

    def reference(self, p_world: np.ndarray, R_world_body: np.ndarray) -> Reference:
        """The hold before a landing: the entry point in OFFBOARD, the drone itself before."""
        if self.active and self.hold_p is not None:
            return Reference.hold(self.hold_p, self.hold_yaw)
        return Reference.hold(p_world, yaw_of(R_world_body))
