"""Where the cameras and tags sit on the two vehicles (urdf/quadrotor_*.urdf, urdf/agv.urdf):
the constants the estimator, the in-process runner and the ROS nodes share."""
from __future__ import annotations

import math

import numpy as np

# Drone camera: under the body, looking down, image top towards the nose; the mount tilts
# it forward by `drone_camera_tilt_rad` (config/camera.yaml: 72 deg for the proposed method;
# config/baselines.yaml: 40 deg for the baselines).
R_BODY_DRONE_OPTICAL_DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
T_BODY_DRONE_CAMERA = np.array([0.06, 0.0, -0.04])    # [m] camera in the body frame (FLU)
DRONE_TAG_IN_BODY = np.array([0.0, 0.0, -0.0355])     # [m] the drone's tag (under the body)
# Upward camera link: x along the optical axis (ROS camera_link) -> optical frame.
R_LINK_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def drone_camera_rotation(tilt_rad: float) -> np.ndarray:
    """R_body_optical of the drone camera tilted forward by tilt_rad from straight down."""
    c, s = math.cos(tilt_rad), math.sin(tilt_rad)
    forward_tilt = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])   # Ry(-tilt)
    return forward_tilt @ R_BODY_DRONE_OPTICAL_DOWN
