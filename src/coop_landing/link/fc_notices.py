"""What the flight controller says besides telemetry, for the operator: its STATUSTEXT
lines ("Arming denied: ..."), the result of every command (COMMAND_ACK), estimator resets
and odometry in frames the client does not read. Each becomes a `Notice` with a MAVLink
severity; the ROS bridge logs them to rosout (STATUSTEXT as mavros does, `FCU: ...`)."""
from __future__ import annotations

import os
from dataclasses import dataclass

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402  (MAVLINK20 must be set first)

mav = mavutil.mavlink

# ODOMETRY as the client reads it: the pose in the local NED frame (PX4's default), the
# twist either in the body (FRD, PX4's default) or in that local frame.
POSE_FRAMES = (mav.MAV_FRAME_LOCAL_NED,)
TWIST_FRAMES = (mav.MAV_FRAME_BODY_FRD, mav.MAV_FRAME_LOCAL_NED)


REPEAT_S = 5.0       # [s] the same text again within this is not said again


@dataclass(frozen=True)
class Notice:
    t: float          # [s] caller's clock, when it arrived
    severity: int     # MAV_SEVERITY_*: 0 emergency ... 7 debug
    text: str


def enum_name(enum: str, value: int) -> str:
    entry = mav.enums[enum].get(value)
    return entry.name if entry is not None else f"{enum} {value}"


def log_level(severity: int) -> str:
    """rosout level of a MAV_SEVERITY as mavros maps it: error (emergency..error), warn
    (warning, notice), info, debug."""
    if severity <= mav.MAV_SEVERITY_ERROR:
        return "error"
    if severity <= mav.MAV_SEVERITY_NOTICE:
        return "warn"
    return "debug" if severity >= mav.MAV_SEVERITY_DEBUG else "info"


def ack_notice(t: float, command: int, result: int) -> Notice:
    accepted = result == mav.MAV_RESULT_ACCEPTED
    return Notice(t, mav.MAV_SEVERITY_INFO if accepted else mav.MAV_SEVERITY_WARNING,
                  f"{enum_name('MAV_CMD', command)}: {enum_name('MAV_RESULT', result)}")


def odometry_frame_problem(frame_id: int, child_frame_id: int) -> str | None:
    """Why an ODOMETRY message cannot be read, or None."""
    if frame_id not in POSE_FRAMES:
        return (f"ODOMETRY pose in {enum_name('MAV_FRAME', frame_id)}, not "
                f"MAV_FRAME_LOCAL_NED")
    if child_frame_id not in TWIST_FRAMES:
        return (f"ODOMETRY twist in {enum_name('MAV_FRAME', child_frame_id)}, not "
                f"MAV_FRAME_BODY_FRD or MAV_FRAME_LOCAL_NED")
    return None
