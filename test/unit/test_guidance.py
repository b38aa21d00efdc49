"""Baseline guidance laws against closed-form truths (no world): IBVS drives the image
error down at its gain, hover_descend goes through its phases on thresholds."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.guidance.common import GuidanceInput, TagSighting, UnilateralWatch
from coop_landing.guidance.hover_descend import HoverDescend, Phase
from coop_landing.guidance.ibvs import Ibvs
from coop_landing.sim.cameras import drone_camera_rotation

CONFIG = load_config()
B = CONFIG.baselines
TILT = CONFIG.baselines.drone_camera_tilt_rad       # the baselines fly the downward mount
GEAR = CONFIG.quadrotor.gear_height_m
K = np.array([[615.0, 0, 320.0], [0, 615.0, 240.0], [0, 0, 1]])


ZERO = (0.0, 0.0, 0.0)


def state(t, p, deck_p=ZERO, v=ZERO, deck_v=ZERO, tag=None, sigma=0.05):
    return GuidanceInput(t, np.asarray(p, float), np.asarray(v, float),
                         np.asarray(deck_p, float), np.asarray(deck_v, float), 0.0, sigma,
                         sigma, tag)


def sighting(t, p_drone, deck_p=ZERO):
    R_wc = drone_camera_rotation(TILT)            # level drone, yaw 0
    p_cam = R_wc.T @ (np.asarray(deck_p, float) - np.asarray(p_drone, float))
    return TagSighting(t, K @ p_cam, p_cam, K, R_wc)


def test_ibvs_velocity_reduces_the_image_error_at_the_gain():
    law = Ibvs(B, TILT, GEAR, drone_camera_rotation(TILT))
    p = np.array([-2.0, 0.3, 3.0])
    cmd = law.step(state(0.0, p, tag=sighting(0.0, p)))
    v = cmd.reference.v
    # One small step along v: the normalised tag centre moves towards the optical axis.
    R_wc = drone_camera_rotation(TILT)

    def centre(q):
        c = R_wc.T @ -q
        return np.hypot(c[0] / c[2], c[1] / c[2])

    dt = 0.01
    before, after = centre(p), centre(p + v * dt)
    assert after < before
    assert (before - after) / dt == pytest.approx(B.ibvs_gain_1_s * before, rel=0.1)
    # Platform velocity is fed forward.
    cmd2 = Ibvs(B, TILT, GEAR, R_wc).step(state(0.0, p, deck_v=[1.0, 0, 0],
                                                tag=sighting(0.0, p)))
    assert cmd2.reference.v - v == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)


def test_ibvs_loses_the_target_without_detections():
    law = Ibvs(B, TILT, GEAR, drone_camera_rotation(TILT))
    p = np.array([-2.0, 0.0, 3.0])
    law.step(state(0.0, p, tag=sighting(0.0, p)))
    cmd = law.step(state(B.ibvs_lost_timeout_s + 0.1, p, tag=sighting(0.0, p)))
    assert cmd.abort is not None and cmd.lost and "out of view" in cmd.abort


def test_hover_descend_aligns_holds_then_descends_and_realigns():
    law = HoverDescend(B, TILT, GEAR)
    goal = law.line_of_sight(0.0, B.hover_height_m)
    assert goal[0] == pytest.approx(-B.hover_height_m * math.tan(TILT))
    # The tag is on the optical axis from the hover point.
    R_wc = drone_camera_rotation(TILT)
    c = R_wc.T @ (np.array([0.0, 0.0, GEAR]) - goal)
    assert c[0] == pytest.approx(0.0, abs=1e-9) and c[1] == pytest.approx(0.0, abs=1e-9)
    t, dt = 0.0, 0.01
    p = goal.copy()
    law.step(state(t, p))
    law.mover.rel = goal.copy()                 # already there
    while law.phase is not Phase.DESCEND and t < 10.0:
        t += dt
        law.step(state(t, p))
    assert law.phase is Phase.DESCEND
    assert t == pytest.approx(B.align_hold_s, abs=0.05)
    for _ in range(50):                          # the drone flies the reference exactly
        t += dt
        cmd = law.step(state(t, p))
        p = cmd.reference.p
    assert cmd.reference.p[2] < goal[2]          # going down along the line of sight
    off = p + np.array([B.realign_position_m + 0.05, 0.0, 0.0])
    law.step(state(t + dt, off))
    assert law.phase is Phase.ALIGN and law.realignments == 1


def test_unilateral_watch_waits_then_loses():
    watch = UnilateralWatch(B)
    wait = state(0.0, [0, 0, 5], sigma=1.0)
    assert watch.check(wait) == "wait"
    assert watch.check(state(0.1, [0, 0, 5], sigma=0.05)) is None
    lost = watch.check(state(0.2, [0, 0, 5], sigma=B.lost_position_sigma_m + 0.1))
    assert lost is not None and "out of view" in lost
