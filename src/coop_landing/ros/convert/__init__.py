"""Messages <-> the library's types, for every topic a node subscribes to: the one place
(`from coop_landing.ros.convert import ...`), by side in `drone.py`, `platform.py` and
`camera.py`.

Every `*_from_msg` checks what it reads: non-finite numbers, wrong array lengths,
non-increasing knots, a quaternion far from unit length, a covariance that is not
symmetric positive semi-definite, out-of-range enums. It raises `MessageError` naming the
message type and the field; the node drops the message, counts it by reason and reports
the counts on its status topic. Nothing malformed reaches the core.
"""
from coop_landing.ros.convert.camera import (
    camera_info_from_msg,
    image_from_msg,
    pose_from_msg,
    tag_prediction_from_msg,
    tag_prediction_to_msg,
)
from coop_landing.ros.convert.checks import MessageError, quaternion_matrix
from coop_landing.ros.convert.drone import (
    estimate_from_msg,
    estimate_to_msg,
    odometry_from_msg,
    plan_from_msg,
    plan_to_msg,
    tag_detections_from_msg,
)
from coop_landing.ros.convert.platform import (
    deck_command_from_msg,
    deck_command_to_msg,
    deck_state_from_msg,
    deck_state_to_msg,
    platform_report_from_msg,
    radio_relative_to_msg,
    radio_state_to_msg,
    relative_observation_from_msg,
    servo_aid_from_msg,
    servo_aid_to_msg,
)

__all__ = [
    "MessageError", "camera_info_from_msg", "deck_command_from_msg", "deck_command_to_msg",
    "deck_state_from_msg", "deck_state_to_msg", "estimate_from_msg", "estimate_to_msg",
    "image_from_msg", "odometry_from_msg", "plan_from_msg", "plan_to_msg",
    "platform_report_from_msg", "pose_from_msg", "quaternion_matrix",
    "radio_relative_to_msg", "radio_state_to_msg",
    "relative_observation_from_msg", "servo_aid_from_msg", "servo_aid_to_msg",
    "tag_detections_from_msg", "tag_prediction_from_msg",
    "tag_prediction_to_msg",
]
