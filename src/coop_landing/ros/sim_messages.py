"""The simulated hardware's outgoing messages (sim_world): camera images and their info,
the platform camera's pose, ground truth (odometry, TF) and the touchdown report. Only the
simulator sends these; the library's own types go through ros/convert/."""
from __future__ import annotations

import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

from coop_landing.link.frames import rot_to_quat
from coop_landing.msg import TouchdownReport
from coop_landing.sim.touchdown import Outcome

OUTCOME_CODES = {o: getattr(TouchdownReport, o.name) for o in Outcome if o is not Outcome.PENDING}


def stamp(t: float) -> rospy.Time:
    return rospy.Time.from_sec(t)


def image_msg(frame, frame_id: str) -> Image:
    img = frame.image
    msg = Image(height=img.shape[0], width=img.shape[1], encoding="mono8", is_bigendian=0,
                step=img.shape[1], data=img.tobytes())
    msg.header = Header(stamp=stamp(frame.stamp), frame_id=frame_id)
    return msg


def info_msg(frame, frame_id: str) -> CameraInfo:
    msg = CameraInfo(**frame.camera.camera_info())
    msg.header = Header(stamp=stamp(frame.stamp), frame_id=frame_id)
    return msg


def set_pose(pose, p, R) -> None:
    pose.position.x, pose.position.y, pose.position.z = (float(c) for c in p)
    q = rot_to_quat(R)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
        float(c) for c in q)


def transform(t: float, parent: str, child: str, p, R) -> TransformStamped:
    tf = TransformStamped()
    tf.header = Header(stamp=stamp(t), frame_id=parent)
    tf.child_frame_id = child
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = (
        float(c) for c in p)
    q = rot_to_quat(R)
    (tf.transform.rotation.x, tf.transform.rotation.y, tf.transform.rotation.z,
     tf.transform.rotation.w) = (float(c) for c in q)
    return tf


def truth_odometry_msg(t: float, q) -> Odometry:
    """The quadrotor's true state (sim/world.py QuadState), twist in the body frame."""
    od = Odometry(header=Header(stamp=stamp(t), frame_id="world"),
                  child_frame_id="drone/base_link")
    set_pose(od.pose.pose, q.p, q.R)
    v_body = q.R.T @ q.v
    od.twist.twist.linear.x, od.twist.twist.linear.y, od.twist.twist.linear.z = (
        float(c) for c in v_body)
    (od.twist.twist.angular.x, od.twist.twist.angular.y,
     od.twist.twist.angular.z) = (float(c) for c in q.omega_body)
    return od


def tf_msg(t: float, world, rig) -> TFMessage:
    """World -> drone body, both cameras, the deck and its tag."""
    q, deck = world.quad_state(), world.deck_truth()
    R_dc, p_dc = rig.pose("drone")
    R_pc, p_pc = rig.pose("platform")
    p_tag, R_tag = world.link_pose(world.agv, "deck_tag")
    return TFMessage(transforms=[
        transform(t, "world", "drone/base_link", q.p, q.R),
        transform(t, "world", "drone/camera_optical", p_dc, R_dc),
        transform(t, "world", "platform/deck", deck.centre, deck.R),
        transform(t, "world", "platform/camera_optical", p_pc, R_pc),
        transform(t, "world", "platform/deck_tag", p_tag, R_tag),
    ])


def touchdown_report_msg(t: float, outcome: Outcome, reason: str, figures, t_command: float,
                         desired_pitch: float) -> TouchdownReport:
    """The monitor's verdict (sim/touchdown.py), times from the landing command."""
    msg = TouchdownReport(outcome=OUTCOME_CODES[outcome], outcome_name=outcome.value,
                          success=outcome is Outcome.LANDED, reason=reason)
    msg.header = Header(stamp=stamp(t), frame_id="world")
    f = figures
    if f is not None:
        msg.landing_time = f.time_s - t_command
        msg.quad_pitch, msg.deck_pitch, msg.pitch_error = (f.quad_pitch, f.deck_pitch,
                                                           f.pitch_error)
        msg.normal_speed, msg.tangential_speed, msg.offset = (f.normal_speed,
                                                              f.tangential_speed, f.offset)
        msg.footprint_margin = f.footprint_margin
    msg.desired_pitch = desired_pitch
    return msg
