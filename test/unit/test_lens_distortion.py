"""The tag pose with the lens distortion of CameraInfo: corners projected through a
distorted lens give the true pose back only when the distortion is used."""
import cv2
import numpy as np

from coop_landing.config import load_config
from coop_landing.perception.tags import TagDetector, square_object_points

CONFIG = load_config()
K = np.array([[615.0, 0.0, 320.0], [0.0, 615.0, 240.0], [0.0, 0.0, 1.0]])
D = np.array([-0.25, 0.08, 0.001, -0.001, 0.0])       # a wide-angle lens (plumb_bob)
SIZE = 0.40


def detection(p, rvec):
    """What the AprilTag detector reports for the tag at p, rotated by rvec, seen through K, D."""
    corners, _ = cv2.projectPoints(square_object_points(SIZE), rvec, p, K, D)
    lt, rt, rb, lb = corners.reshape(4, 2)
    centre, _ = cv2.projectPoints(np.zeros((1, 3)), rvec, p, K, D)
    return {"id": CONFIG.platform.tag_id, "hamming": 0, "margin": 100.0,
            "lb-rb-rt-lt": np.array([lb, rb, rt, lt]), "center": centre.reshape(2)}


def test_pose_with_the_distortion_is_the_true_pose_and_without_it_is_not():
    det = TagDetector(CONFIG.perception, CONFIG.estimator, {CONFIG.platform.tag_id: SIZE})
    # Near the image corner, facing the camera (tag z towards it), tilted a little.
    R = cv2.Rodrigues(np.array([np.pi, 0.0, 0.0]))[0] @ cv2.Rodrigues(
        np.array([0.2, -0.1, 0.3]))[0]
    p, rvec = np.array([1.1, -0.7, 3.0]), cv2.Rodrigues(R)[0].ravel()
    d = detection(p, rvec)
    with_d, reason = det._pose(d, K, D)
    assert with_d is not None, reason
    np.testing.assert_allclose(with_d.p_cam_tag, p, atol=2e-3)
    # The centre handed on is the pinhole pixel of the tag's centre.
    pinhole = K @ p
    np.testing.assert_allclose(with_d.center_px, pinhole[:2] / pinhole[2], atol=0.05)
    without, reason = det._pose(d, K, None)
    assert without is None or np.linalg.norm(without.p_cam_tag - p) > 0.03, (
        without, reason)
