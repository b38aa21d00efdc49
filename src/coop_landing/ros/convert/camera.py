"""Camera messages from any driver: sensor_msgs/Image in the common encodings to the grey
image the detector reads, sensor_msgs/CameraInfo to K and the lens distortion, the
platform camera's PoseStamped; the EKF's tag prediction for the detector's region of
interest (nav_msgs/Odometry: the deck tag in the camera's optical frame, its position with
covariance, an orientation whose z axis is the tag's normal (orientation covariance -1: not
known), and the velocity of the tag's centre there (twist covariance[0] -1: not known). Unlike
Odometry's convention the twist is in the header's frame (the camera's), not the child's."""
from __future__ import annotations

import math

import numpy as np
from genpy import Time
from nav_msgs.msg import Odometry

from coop_landing.link.frames import rot_to_quat, rotation_with_z
from coop_landing.perception.roi import TagPrediction
from coop_landing.ros.convert.checks import (
    MessageError,
    covariance,
    number,
    quaternion_matrix,
    stamp,
    vector,
    xyz,
)

TAG_FRAME = "deck_tag"          # the prediction's child frame
MAX_RANGE_M = 500.0             # a tag predicted farther away than this: malformed
MAX_SPEED_M_S = 100.0           # and faster than this
ROLL_UNKNOWN_RAD2 = 1e6         # the variance said for the tag's roll about its normal


# -- sensor_msgs/Image and CameraInfo (the cameras, any driver) -------------------------------
GREY_WEIGHTS = np.array([0.299, 0.587, 0.114])          # ITU-R BT.601 luma from R, G, B
CHANNELS = {"mono8": 1, "8UC1": 1, "mono16": 1, "16UC1": 1, "rgb8": 3, "bgr8": 3,
            "rgba8": 4, "bgra8": 4}
DISTORTION_COEFFICIENTS = {"plumb_bob": (5,), "rational_polynomial": (8,)}


def image_from_msg(msg) -> np.ndarray:
    """A grey uint8 image from mono8/16 or rgb/bgr(a)8 (RealSense infra and colour streams)."""
    kind = "Image"
    if msg.encoding not in CHANNELS:
        raise MessageError(f"{kind}.encoding: {msg.encoding!r} is not one of "
                           f"{', '.join(CHANNELS)}")
    n = CHANNELS[msg.encoding]
    wide = msg.encoding in ("mono16", "16UC1")
    size = n * (2 if wide else 1)
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if not (8 <= h <= 4096 and 8 <= w <= 4096) or step < w * size or len(msg.data) != h * step:
        raise MessageError(f"{kind}: {w}x{h} {msg.encoding}, step {step}, {len(msg.data)} "
                           f"bytes do not agree")
    rows = np.frombuffer(msg.data, np.uint8).reshape(h, step)[:, :w * size]
    if wide:
        px = rows.reshape(h, w, 2).astype(np.uint16)
        hi, lo = (px[..., 0], px[..., 1]) if msg.is_bigendian else (px[..., 1], px[..., 0])
        return (((hi << 8) | lo) >> 8).astype(np.uint8)
    if n == 1:
        return rows
    rgb = rows.reshape(h, w, n)[..., :3].astype(float)
    if msg.encoding.startswith("bgr"):
        rgb = rgb[..., ::-1]
    return np.clip(rgb @ GREY_WEIGHTS + 0.5, 0, 255).astype(np.uint8)


def camera_info_from_msg(msg) -> tuple[np.ndarray, np.ndarray | None]:
    """(K, distortion coefficients or None when there is none) of a CameraInfo."""
    kind = "CameraInfo"
    K = vector(kind, "K", msg.K, 9).reshape(3, 3)
    if K[0, 0] <= 0 or K[1, 1] <= 0 or K[2, 2] != 1.0:
        raise MessageError(f"{kind}.K: not a camera matrix with positive focal lengths")
    D = vector(kind, "D", msg.D)
    if not D.size or not np.any(D):
        return K, None
    sizes = DISTORTION_COEFFICIENTS.get(msg.distortion_model)
    if sizes is None:
        raise MessageError(f"{kind}.distortion_model: {msg.distortion_model!r} is not "
                           f"{' or '.join(DISTORTION_COEFFICIENTS)} (fisheye is not supported)")
    if D.size not in sizes:
        raise MessageError(f"{kind}.D: {D.size} coefficients for {msg.distortion_model}, "
                           f"expected {sizes[0]}")
    return K, D


# -- geometry_msgs/PoseStamped (the platform camera's pose in the world) ----------------
def pose_from_msg(msg) -> tuple[float, np.ndarray, np.ndarray]:
    """(stamp, position [m], R)."""
    kind = "PoseStamped"
    return (stamp(kind, "header.stamp", msg.header.stamp), xyz(kind, "pose.position",
            msg.pose.position), quaternion_matrix(kind, msg.pose.orientation))


# -- nav_msgs/Odometry (the EKF's tag prediction: the deck tag in the camera frame) --------
def tag_prediction_to_msg(t: float, prediction: TagPrediction, frame_id: str) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id = Time.from_sec(t), frame_id
    msg.child_frame_id = TAG_FRAME
    p = msg.pose.pose.position
    p.x, p.y, p.z = (float(c) for c in prediction.p_cam)
    cov = np.zeros((6, 6))
    cov[:3, :3] = prediction.covariance_cam
    o = msg.pose.pose.orientation
    normal = prediction.normal_cam
    norm = float(np.linalg.norm(normal)) if normal is not None else 0.0
    if not (math.isfinite(norm) and norm > 1e-9):
        o.w, cov[3, 3] = 1.0, -1.0          # -1: orientation not known
    else:
        o.x, o.y, o.z, o.w = (float(c) for c in rot_to_quat(rotation_with_z(normal)))
        cov[5, 5] = ROLL_UNKNOWN_RAD2        # the roll about the normal is not predicted
    msg.pose.covariance = [float(c) for c in cov.ravel()]
    v = prediction.v_cam if prediction.v_cam is not None else np.zeros(3)
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (
        float(c) for c in v)
    msg.twist.covariance[0] = 0.0 if prediction.v_cam is not None else -1.0
    return msg


def tag_prediction_from_msg(msg, tag_id: int) -> tuple[float, str, TagPrediction]:
    """(stamp, frame id, the prediction for tag_id)."""
    kind = "Odometry"
    p = xyz(kind, "pose.pose.position", msg.pose.pose.position)
    if float(np.linalg.norm(p)) > MAX_RANGE_M:
        raise MessageError(f"{kind}.pose.pose.position: {np.linalg.norm(p):.1f} m is "
                           f"implausibly far")
    full = vector(kind, "pose.covariance", msg.pose.covariance, 36).reshape(6, 6)
    C = covariance(kind, "pose.covariance[position]", full[:3, :3], 3)
    normal = None if full[3, 3] < 0.0 else quaternion_matrix(kind, msg.pose.pose.orientation)[:, 2]
    v = xyz(kind, "twist.twist.linear", msg.twist.twist.linear)
    if float(np.linalg.norm(v)) > MAX_SPEED_M_S:
        raise MessageError(f"{kind}.twist.twist.linear: {np.linalg.norm(v):.1f} m/s is "
                           f"implausibly fast")
    known_v = number(kind, "twist.covariance[0]", msg.twist.covariance[0]) >= 0.0
    return (stamp(kind, "header.stamp", msg.header.stamp), msg.header.frame_id,
            TagPrediction(tag_id, p, C, normal, v if known_v else None))
