"""The deck-tag detector node's choice of the EKF's prediction for an image
(ros/tag_detector.py): only predictions in the image's frame, the newest older one,
carried to the image's stamp; another frame is counted and said."""
import collections
import threading

import numpy as np
import rospy

from coop_landing.perception.roi import TagPrediction
from coop_landing.ros.tag_detector import TagDetectorNode


def node_with(predictions):
    n = TagDetectorNode.__new__(TagDetectorNode)
    n.predictions = collections.deque(predictions, maxlen=32)
    n.predictions_lock = threading.Lock()
    n.max_age_s, n.frame_mismatch = 0.05, 0
    return n


def at(z, v=None):
    return TagPrediction(0, np.array([0.0, 0.0, z]), np.eye(3) * 1e-4, None,
                         None if v is None else np.asarray(v, float))


def test_the_prediction_in_the_image_frame_older_than_the_image_is_used(monkeypatch):
    said = []
    monkeypatch.setattr(rospy, "logwarn_throttle", lambda period, text: said.append(text))
    n = node_with([(1.00, "cam", at(5.0)), (1.01, "/cam", at(4.0, [0, 0, -1.0])),
                   (1.02, "cam", at(3.0))])
    got = n.prediction_for(1.02, "cam")           # 1.02 is the image's own step
    assert got.p_cam[2] == 4.0 - 0.01 and n.frame_mismatch == 0 and not said
    other = node_with([(1.00, "elsewhere", at(5.0)), (1.01, "cam", at(4.0))])
    assert other.prediction_for(1.02, "cam").p_cam[2] == 4.0
    assert other.frame_mismatch == 1 and "'elsewhere'" in said[0]
    assert node_with([(1.00, "elsewhere", at(5.0))]).prediction_for(1.02, "cam") is None
    assert node_with([(0.90, "cam", at(5.0))]).prediction_for(1.02, "cam") is None  # too old
