"""The two cameras of a landing: the drone's downward camera and the platform's upward
camera, each as a pinhole model with one set of intrinsics (what CameraInfo publishes) and
two ways of making its image:

- `render`: PyBullet's TinyRenderer draws the scene (slow: tens to hundreds of ms).
- `fast`:   the target tag's exact projection through the same intrinsics, warped into a
            background with the deck outline, motion blur over the exposure and pixel
            noise (about a millisecond or two).

Both give mono8 images that the real AprilTag detector reads. Optical frames follow ROS:
z along the optical axis, x right, y down in the image.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from coop_landing.config import CameraConfig, CamerasConfig
from coop_landing.control.deck import camera_matrix
from coop_landing.perception.extrinsics import (  # noqa: F401 (re-exported)
    R_LINK_OPTICAL,
    T_BODY_DRONE_CAMERA,
    drone_camera_rotation,
)
from coop_landing.perception.tag_family import CELLS_BLACK_SQUARE, CELLS_WITH_BORDER, tag_texture
from coop_landing.sim.bullet import p
from coop_landing.sim.camera_mode import CameraMode  # noqa: F401 (the rig's modes)
from coop_landing.sim.world import World

DECK_TAG_OUTER_M = 0.50      # urdf/agv.urdf deck_tag mesh scale
DRONE_TAG_OUTER_M = 0.20     # urdf/quadrotor_*.urdf tag mesh scale
TEXTURE_CELL_PX = 32


@dataclass(frozen=True)
class Frame:
    """One image: mono8 pixels (None in truth mode), capture time [s], camera pose
    (R_world_optical, position [m]), and the camera's intrinsics."""

    image: np.ndarray | None
    stamp: float
    R_world_cam: np.ndarray
    p_world_cam: np.ndarray
    camera: PinholeCamera


class PinholeCamera:
    """Intrinsics of one camera (no distortion)."""

    def __init__(self, cfg: CameraConfig, name: str) -> None:
        self.cfg = cfg
        self.name = name
        self.K = camera_matrix(cfg)
        self.size = (cfg.width_px, cfg.height_px)
        n, f = cfg.near_m, cfg.far_m
        self.gl_projection = p.computeProjectionMatrix(
            -cfg.cx_px * n / cfg.fx_px, (cfg.width_px - cfg.cx_px) * n / cfg.fx_px,
            -(cfg.height_px - cfg.cy_px) * n / cfg.fy_px, cfg.cy_px * n / cfg.fy_px, n, f)

    def camera_info(self) -> dict:
        """The fields of sensor_msgs/CameraInfo (plumb_bob, zero distortion)."""
        K = self.K
        P = np.hstack([K, np.zeros((3, 1))])
        return {"width": self.cfg.width_px, "height": self.cfg.height_px,
                "distortion_model": "plumb_bob", "D": [0.0] * 5,
                "K": K.ravel().tolist(), "R": np.eye(3).ravel().tolist(),
                "P": P.ravel().tolist()}

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """Camera-frame points (N, 3) [m] -> pixels (N, 2); z must be positive."""
        pts = np.asarray(points_cam, dtype=float)
        uv = (self.K @ pts.T).T
        return uv[:, :2] / uv[:, 2:3]


def tag_outer_corners(outer_size_m: float) -> np.ndarray:
    """Outer corners of a tag quad in its own frame, in texture order: top-left,
    top-right, bottom-right, bottom-left of the texture image (urdf/meshes/tag_quad.obj:
    image top along +x, image left along +y)."""
    h = outer_size_m / 2.0
    return np.array([[h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0], [-h, h, 0.0]])


def tag_black_corners(outer_size_m: float) -> np.ndarray:
    """Corners of the black square (what the tag size measures), same order."""
    return tag_outer_corners(outer_size_m * CELLS_BLACK_SQUARE / CELLS_WITH_BORDER)


class CameraRig:
    """Both cameras on one world."""

    def __init__(self, world: World, cfg: CamerasConfig, mode: CameraMode,
                 deck_tag_id: int, seed: int = 0) -> None:
        self.world = world
        self.mode = mode
        self.R_body_drone_optical = drone_camera_rotation(cfg.drone_camera_tilt_rad)
        self.cameras = {"drone": PinholeCamera(cfg.drone, "drone"),
                        "platform": PinholeCamera(cfg.platform, "platform")}
        self.rng = np.random.default_rng(seed)
        self._textures = {"drone": tag_texture(deck_tag_id, TEXTURE_CELL_PX),
                          "platform": tag_texture(cfg.drone_tag_id, TEXTURE_CELL_PX)}
        self._noise = {}
        for name, cam in self.cameras.items():
            w, h = cam.size
            bank = np.clip(self.rng.normal(0.0, cam.cfg.noise_std, (4, h + 16, w + 16)),
                           -127, 127)
            # Positive and negative parts as uint8, added and subtracted with saturation.
            self._noise[name] = (np.maximum(bank, 0).round().astype(np.uint8),
                                 np.maximum(-bank, 0).round().astype(np.uint8))
        self._base = {name: self._make_background(cam) for name, cam in self.cameras.items()}

    def _make_background(self, cam: PinholeCamera) -> np.ndarray:
        """A textured grey background: AprilTag's quad detector needs no more."""
        w, h = cam.size
        coarse = self.rng.integers(70, 130, (h // 16 + 1, w // 16 + 1)).astype(np.uint8)
        return cv2.resize(coarse, (w, h), interpolation=cv2.INTER_LINEAR)

    # -- poses ----------------------------------------------------------------------------
    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(R_world_optical, p_world_optical [m]) of a camera now."""
        w = self.world
        if name == "drone":
            q = w.quad_state()
            return q.R @ self.R_body_drone_optical, q.p + q.R @ T_BODY_DRONE_CAMERA
        p_link, R_link = w.link_pose(w.agv, "upward_camera")
        return R_link @ R_LINK_OPTICAL, p_link

    def target_pose(self, name: str) -> tuple[np.ndarray, np.ndarray, float]:
        """(R_world_tag, p_world_tag, outer size [m]) of the tag this camera looks for."""
        w = self.world
        if name == "drone":
            p_tag, R_tag = w.link_pose(w.agv, "deck_tag")
            return R_tag, p_tag, DECK_TAG_OUTER_M
        p_tag, R_tag = w.link_pose(w.quad, "tag")
        return R_tag, p_tag, DRONE_TAG_OUTER_M

    # -- images ---------------------------------------------------------------------------
    def capture(self, name: str) -> Frame:
        R_cam, p_cam = self.pose(name)
        cam = self.cameras[name]
        if self.mode is CameraMode.RENDER:
            image = self._render(cam, R_cam, p_cam)
        elif self.mode is CameraMode.FAST:
            image = self._fast(name, cam, R_cam, p_cam)
        else:
            image = None
        return Frame(image, self.world.t, R_cam, p_cam, cam)

    def capture_occluded(self, name: str) -> Frame:
        """A frame with both tags hidden (something in front of the lens): the background
        and the sensor noise only (fault tag_occluded in the ROS graph)."""
        R_cam, p_cam = self.pose(name)
        cam = self.cameras[name]
        return Frame(self._add_noise(name, self._base[name].copy()), self.world.t, R_cam,
                     p_cam, cam)

    def _render(self, cam: PinholeCamera, R_cam: np.ndarray, p_cam: np.ndarray) -> np.ndarray:
        target = p_cam + R_cam[:, 2]
        view = p.computeViewMatrix(p_cam.tolist(), target.tolist(), (-R_cam[:, 1]).tolist())
        w, h = cam.size
        _, _, rgb, _, _ = p.getCameraImage(w, h, view, cam.gl_projection,
                                           renderer=p.ER_TINY_RENDERER, shadow=0,
                                           flags=p.ER_NO_SEGMENTATION_MASK,
                                           physicsClientId=self.world.cid)
        rgb = np.asarray(rgb, dtype=np.uint8).reshape(h, w, 4)
        return cv2.cvtColor(rgb[:, :, :3], cv2.COLOR_RGB2GRAY)

    def _to_cam(self, R_cam, p_cam, points_world):
        return (R_cam.T @ (points_world - p_cam).T).T

    def _fast(self, name: str, cam: PinholeCamera, R_cam: np.ndarray,
              p_cam: np.ndarray) -> np.ndarray:
        image = self._base[name].copy()
        R_tag, p_tag, outer = self.target_pose(name)
        near = cam.cfg.near_m
        if name == "drone":
            deck = self.world.deck_truth()
            half = self.world.platform_cfg.deck_size_m / 2
            outline = deck.centre + (deck.R @ (tag_outer_corners(2 * half).T)).T
            pts = self._to_cam(R_cam, p_cam, outline)
            if np.all(pts[:, 2] > near):
                cv2.fillConvexPoly(image, np.round(cam.project(pts) * 16).astype(np.int32),
                                   160, lineType=cv2.LINE_AA, shift=4)
        corners_world = p_tag + (R_tag @ tag_outer_corners(outer).T).T
        pts = self._to_cam(R_cam, p_cam, corners_world)
        if np.all(pts[:, 2] > near):
            texture = self._textures[name]
            th, tw = texture.shape
            src = np.array([[0, 0], [tw, 0], [tw, th], [0, th]], dtype=np.float32)
            dst = cam.project(pts)
            w, h = cam.size
            # Warp only into the tag's bounding box: the rest of the image is untouched.
            x0, y0 = (max(int(math.floor(v)) - 1, 0) for v in dst.min(axis=0))
            x1 = min(int(math.ceil(dst[:, 0].max())) + 2, w)
            y1 = min(int(math.ceil(dst[:, 1].max())) + 2, h)
            if x1 > x0 and y1 > y0:
                H = cv2.getPerspectiveTransform(src, (dst - [x0, y0]).astype(np.float32))
                roi = image[y0:y1, x0:x1]
                cv2.warpPerspective(texture, H, (x1 - x0, y1 - y0), dst=roi,
                                    flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT)
                image = self._motion_blur(name, cam, image, p_tag, R_cam, p_cam)
        return self._add_noise(name, image)

    def _motion_blur(self, name, cam, image, p_tag, R_cam, p_cam) -> np.ndarray:
        """Blur along the tag centre's image motion over the exposure."""
        exposure = cam.cfg.exposure_s
        if exposure <= 0.0:
            return image
        q = self.world.quad_state()
        deck = self.world.deck_truth()
        # Relative motion of the tag in the camera frame over the exposure.
        if name == "drone":
            v_rel = deck.velocity - q.v
            omega_cam = q.R @ q.omega_body
        else:
            v_rel = q.v - deck.platform_velocity
            omega_cam = np.zeros(3)
        rel_now = p_tag - p_cam
        rel_then = rel_now - v_rel * exposure
        angle = float(np.linalg.norm(omega_cam)) * exposure
        R_then = R_cam
        if angle > 1e-9:
            axis = omega_cam / np.linalg.norm(omega_cam)
            R_then = _axis_angle(axis, -angle) @ R_cam
        a = R_cam.T @ rel_now
        b = R_then.T @ rel_then
        if a[2] <= 0 or b[2] <= 0:
            return image
        uv = cam.project(np.vstack([a, b]))
        d = uv[1] - uv[0]
        length = float(np.hypot(*d))
        if length < 1.0:
            return image
        size = int(2 * math.ceil(length / 2) + 1)
        kernel = np.zeros((size, size), np.float32)
        c = size // 2
        cv2.line(kernel, (int(round(c - d[0] / 2)), int(round(c - d[1] / 2))),
                 (int(round(c + d[0] / 2)), int(round(c + d[1] / 2))), 1.0, 1)
        kernel /= kernel.sum()
        return cv2.filter2D(image, -1, kernel)

    def _add_noise(self, name: str, image: np.ndarray) -> np.ndarray:
        """Gaussian pixel noise: a random window of a pre-drawn bank (drawing 300k
        normals per frame would cost more than the rest of the image)."""
        plus, minus = self._noise[name]
        h, w = image.shape
        k = int(self.rng.integers(0, plus.shape[0]))
        dy, dx = (int(v) for v in self.rng.integers(0, 16, 2))
        cv2.add(image, plus[k, dy:dy + h, dx:dx + w], dst=image)
        cv2.subtract(image, minus[k, dy:dy + h, dx:dx + w], dst=image)
        return image


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
