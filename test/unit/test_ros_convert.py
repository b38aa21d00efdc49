"""Message conversions: round trips against the library's types, and fuzzing of every
subscriber's conversion (100 000 random messages each): a result is finite or a
MessageError names the field; no other exception escapes."""
import dataclasses
import math
import random
import types
import zlib

import numpy as np
import pytest
from genpy import Time
from geometry_msgs.msg import PoseStamped, Quaternion
from nav_msgs.msg import Odometry

from coop_landing.config import load_config
from coop_landing.link.frames import rot_to_quat, rot_zyx
from coop_landing.msg import DeckCommand, DeckState, LandingPlan, RelativeObservation, ServoAid
from coop_landing.perception.roi import TagPrediction
from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState
from coop_landing.ros.convert import (
    MessageError,
    deck_command_from_msg,
    deck_state_from_msg,
    odometry_from_msg,
    plan_from_msg,
    plan_to_msg,
    pose_from_msg,
    quaternion_matrix,
    relative_observation_from_msg,
    servo_aid_from_msg,
    servo_aid_to_msg,
    tag_prediction_from_msg,
    tag_prediction_to_msg,
)

FUZZ = 100_000


def test_plan_round_trip_samples_the_same_trajectory():
    planner = CooperativePlanner(load_config(), contact_offset_m=0.12)
    plan = planner.plan(12.5, DroneState(np.array([-5.0, 0.0, 5.0]), np.zeros(3)),
                        PlatformState(np.zeros(3), np.array([1.0, 0.0, 0.0]),
                                      np.array([-0.3, 0.05, 0.0])))
    back = plan_from_msg(plan_to_msg(plan))
    # The platform it was made for: at touchdown, v + a T.
    np.testing.assert_allclose(back.platform_velocity,
                               [1.0 - 0.3 * plan.t_f, 0.05 * plan.t_f, 0.0], atol=1e-12)
    # A plan without it (a hold) says so, and comes back without it.
    hold = plan_from_msg(plan_to_msg(dataclasses.replace(plan, platform_velocity=None)))
    assert hold.platform_velocity is None
    # A message recorded before the fields existed (a bag of session 19) has none of them.
    msg = plan_to_msg(plan)
    old = types.SimpleNamespace(**{name: getattr(msg, name) for name in msg.__slots__
                                   if not name.startswith("platform_")
                                   or name == "platform_heading"})
    old.STATUS_OK, old.STATUS_HOLD = LandingPlan.STATUS_OK, LandingPlan.STATUS_HOLD
    before = plan_from_msg(old)
    assert before.platform_velocity is None
    for a, b in zip(plan.sample(plan.t0 + 0.5), before.sample(plan.t0 + 0.5), strict=True):
        assert np.allclose(a, b, atol=1e-9)
    t = np.linspace(plan.t0, plan.touchdown_time, 57)
    for a, b in zip(plan.sample(t), back.sample(t), strict=True):
        assert np.allclose(a, b, atol=1e-9)
    assert back.deck_target_rad == pytest.approx(plan.deck_target_rad)
    assert back.sequence == plan.sequence and back.t_f == pytest.approx(plan.t_f)


def test_quaternion_round_trip_and_rejection():
    rng = np.random.default_rng(0)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = quaternion_matrix("T", Quaternion(*q))
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
        q2 = np.array(rot_to_quat(R))
        assert np.allclose(q2, q) or np.allclose(q2, -q)
    with pytest.raises(MessageError, match="quaternion norm"):
        quaternion_matrix("Odometry", Quaternion(0.0, 0.0, 0.0, 2.0))


def test_pose_of_the_platform_camera_is_checked():
    msg = PoseStamped()
    msg.header.stamp = Time.from_sec(2.5)
    msg.pose.position.x, msg.pose.orientation.w = 1.5, 1.0
    t, p, R = pose_from_msg(msg)
    assert t == 2.5 and np.allclose(p, [1.5, 0.0, 0.0]) and np.allclose(R, np.eye(3))
    msg.pose.position.z = float("nan")
    with pytest.raises(MessageError, match="PoseStamped.pose.position: not finite"):
        pose_from_msg(msg)


def test_odometry_body_twist_goes_to_the_world():
    msg = Odometry()
    msg.header.stamp = Time.from_sec(3.0)
    yaw = math.pi / 2
    msg.pose.pose.orientation = Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    msg.twist.twist.linear.x = 2.0           # forward in the body = +y in ENU
    od = odometry_from_msg(msg)
    assert od.t == 3.0 and np.allclose(od.v, [0.0, 2.0, 0.0], atol=1e-12)


def test_named_errors():
    msg = LandingPlan()
    msg.status = LandingPlan.STATUS_OK
    msg.t_f, msg.knots = 1.0, [0.0, 0.5, 0.4]
    with pytest.raises(MessageError, match="LandingPlan.knots"):
        plan_from_msg(msg)
    obs = RelativeObservation()
    obs.covariance = [1.0, 0.5, 0, 0, 1.0, 0, 0, 0, 1.0]
    with pytest.raises(MessageError, match="covariance: not symmetric"):
        relative_observation_from_msg(obs)
    state = DeckState()
    state.pitch = float("nan")
    with pytest.raises(MessageError, match="DeckState.pitch: not finite"):
        deck_state_from_msg(state)


POOL = (0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf, 0.3, 3.0,
        1e4)


class _Rng:
    """The few calls of numpy's Generator used here, on Python's random: the fuzz loop's
    cost was the generator's per-call overhead (80 % of it), not the conversions."""

    def __init__(self, seed: int) -> None:
        self.r = random.Random(seed)

    def random(self) -> float:
        return self.r.random()

    def integers(self, lo: int, hi: int | None = None) -> int:
        lo, hi = (0, lo) if hi is None else (lo, hi)
        return lo + int(self.r.random() * (hi - lo))

    def normal(self, scale: float = 1.0, size=None):
        if size is None:
            return self.r.gauss(0.0, scale)
        shape = (size,) if isinstance(size, int) else size
        return np.array([self.r.gauss(0.0, scale) for _ in range(math.prod(shape))]
                        ).reshape(shape)


def _wild(rng, n=None):
    """Floats as a hostile sender would pick them."""
    values = [POOL[rng.integers(len(POOL))] if rng.random() < 0.4 else
              rng.normal(scale=10.0 ** rng.integers(-3, 5))
              for _ in range(1 if n is None else n)]
    return values[0] if n is None else values


def _stamp(rng):
    """Any time a message can carry on the wire (secs and nsecs are unsigned integers)."""
    return Time(int(rng.integers(0, 2**32)), int(rng.integers(0, 10**9)))


def _random(rng, kind):
    if kind == "odometry":
        m = Odometry()
        m.header.stamp = _stamp(rng)
        for v in (m.pose.pose.position, m.twist.twist.linear, m.twist.twist.angular):
            v.x, v.y, v.z = _wild(rng, 3)
        o = m.pose.pose.orientation
        if rng.random() < 0.5:
            q = rng.normal(size=4)
            o.x, o.y, o.z, o.w = (q / np.linalg.norm(q)).tolist()
        else:
            o.x, o.y, o.z, o.w = _wild(rng, 4)
        return m, odometry_from_msg
    if kind == "plan":
        m = LandingPlan()
        m.header.stamp = _stamp(rng)
        m.status = int(rng.integers(0, 6))
        k = int(rng.integers(0, 5))
        m.knots = sorted(_wild(rng, k + 1)) if rng.random() < 0.7 else _wild(rng, k + 1)
        if rng.random() < 0.5 and k:
            m.knots = np.linspace(0.0, abs(_wild(rng)) % 10 + 0.1, k + 1).tolist()
        m.t_f = m.knots[-1] if rng.random() < 0.6 else _wild(rng)
        n = 6 * k if rng.random() < 0.8 else int(rng.integers(0, 40))
        m.coeffs_x, m.coeffs_y, m.coeffs_z = _wild(rng, n), _wild(rng, n), _wild(rng, n)
        m.phi_opt, m.platform_heading = _wild(rng), _wild(rng)
        for v in (m.touchdown_point, m.terminal_velocity, m.terminal_acceleration):
            v.x, v.y, v.z = _wild(rng, 3)
        return m, plan_from_msg
    if kind == "deck_state":
        m = DeckState()
        m.header.stamp = _stamp(rng)
        (m.pitch, m.roll, m.pitch_rate, m.roll_rate, m.pitch_target,
         m.heading) = _wild(rng, 6)
        for v in (m.position, m.velocity):
            v.x, v.y, v.z = _wild(rng, 3)
        m.mode = int(rng.integers(0, 256))
        m.position_known = bool(rng.random() < 0.5)
        m.position_sigma, m.velocity_sigma, m.heading_sigma = _wild(rng, 3)
        return m, deck_state_from_msg
    if kind == "deck_command":
        m = DeckCommand()
        m.header.stamp, m.needed_by = _stamp(rng), _stamp(rng)
        m.mode = int(rng.integers(0, 256))
        m.pitch_target, m.roll_target = _wild(rng, 2)
        m.plan_sequence = int(rng.integers(0, 2**32))
        return m, deck_command_from_msg
    if kind == "tag_prediction":
        m = Odometry()
        m.header.stamp = _stamp(rng)
        for v in (m.pose.pose.position, m.twist.twist.linear):
            v.x, v.y, v.z = _wild(rng, 3)
        o = m.pose.pose.orientation
        o.x, o.y, o.z, o.w = _wild(rng, 4) if rng.random() < 0.5 else (0.0, 0.0, 0.0, 1.0)
        A = rng.normal(size=(6, 6))
        m.pose.covariance = ((A @ A.T * 10.0 ** rng.integers(-6, 3)).ravel().tolist()
                             if rng.random() < 0.5 else _wild(rng, 36))
        m.twist.covariance[0] = _wild(rng)
        return m, lambda msg: tag_prediction_from_msg(msg, 3)[2]
    if kind == "servo_aid":
        m = ServoAid()
        m.header.stamp, m.measured = _stamp(rng), _stamp(rng)
        for v in (m.camera_position, m.relative_velocity, m.camera_angular_velocity):
            v.x, v.y, v.z = _wild(rng, 3)
        o = m.camera_orientation
        o.x, o.y, o.z, o.w = _wild(rng, 4) if rng.random() < 0.5 else (0.0, 0.0, 0.0, 1.0)
        return m, lambda msg: servo_aid_from_msg(msg)[1]
    m = RelativeObservation()
    m.header.stamp = _stamp(rng)
    m.source = int(rng.integers(0, 4))
    m.p_rel.x, m.p_rel.y, m.p_rel.z = _wild(rng, 3)
    if rng.random() < 0.5:
        A = rng.normal(size=(3, 3))
        m.covariance = (A @ A.T * 10.0 ** rng.integers(-6, 3)).ravel().tolist()
    else:
        m.covariance = _wild(rng, 9)
    return m, relative_observation_from_msg


def _finite(out) -> bool:
    values = vars(out).values() if hasattr(out, "__dataclass_fields__") else (
        out.values() if isinstance(out, dict) else out)
    for v in values:
        if isinstance(v, np.ndarray | float) and not np.all(np.isfinite(v)):
            return False
    return True


@pytest.mark.parametrize("kind", ["odometry", "plan", "deck_state", "deck_command",
                                  "relative_observation", "tag_prediction", "servo_aid"])
def test_fuzz_subscriber_conversions(kind):
    rng = _Rng(zlib.crc32(kind.encode()))
    accepted = rejected = 0
    for _ in range(FUZZ):
        msg, convert = _random(rng, kind)
        try:
            out = convert(msg)
        except MessageError:
            rejected += 1
            continue
        assert _finite(out), (kind, msg)
        accepted += 1
    assert accepted + rejected == FUZZ
    assert rejected > 0 and accepted > 0        # both paths exercised


def test_tag_prediction_round_trip_and_rejection():
    C = np.array([[0.01, 0.002, 0.0], [0.002, 0.02, 0.0], [0.0, 0.0, 0.04]])
    normal = np.array([0.3, -0.5, -0.8]) / np.linalg.norm([0.3, -0.5, -0.8])
    sent = TagPrediction(3, np.array([0.1, -0.2, 4.0]), C, normal, np.array([0.0, 0.5, -2.0]))
    msg = tag_prediction_to_msg(12.5, sent, "drone/camera_optical")
    t, frame, back = tag_prediction_from_msg(msg, 3)
    assert t == pytest.approx(12.5) and frame == "drone/camera_optical" and back.tag_id == 3
    np.testing.assert_allclose(back.p_cam, sent.p_cam)
    np.testing.assert_allclose(back.covariance_cam, C)
    np.testing.assert_allclose(back.normal_cam, normal, atol=1e-9)
    np.testing.assert_allclose(back.v_cam, sent.v_cam)
    # Without a normal or a velocity: none comes back.
    _, _, bare = tag_prediction_from_msg(
        tag_prediction_to_msg(1.0, TagPrediction(3, sent.p_cam, C), "f"), 3)
    assert bare.normal_cam is None and bare.v_cam is None
    msg.pose.covariance[0] = float("nan")
    with pytest.raises(MessageError, match="Odometry.pose.covariance"):
        tag_prediction_from_msg(msg, 3)
    far = tag_prediction_to_msg(1.0, TagPrediction(3, np.array([0.0, 0.0, 1e6]), C), "f")
    with pytest.raises(MessageError, match="implausibly far"):
        tag_prediction_from_msg(far, 3)


def test_deck_message_round_trips():
    from types import SimpleNamespace

    from coop_landing.control.deck import DeckMode
    from coop_landing.ros.convert import deck_command_to_msg, deck_state_to_msg

    cmd = deck_command_from_msg(deck_command_to_msg(4.0, DeckMode.TRACK, -0.3, 5.5, 17))
    assert cmd["mode"] is DeckMode.TRACK and cmd["pitch_target"] == pytest.approx(-0.3)
    assert cmd["needed_by"] == pytest.approx(5.5) and cmd["plan_sequence"] == 17
    assert cmd["touchdown"] is True
    hold = deck_command_from_msg(deck_command_to_msg(4.0, DeckMode.TRACK, -0.3, 5.5, 18,
                                                     touchdown=False))
    assert hold["touchdown"] is False
    deck = SimpleNamespace(pitch=-0.2, roll=0.01, pitch_rate=-0.5, roll_rate=0.0,
                           centre=np.array([3.0, 0.1, 0.61]),
                           platform_velocity=np.array([1.0, 0.0, 0.0]), heading=0.05)
    state = deck_state_from_msg(deck_state_to_msg(4.0, deck, -0.3, DeckMode.SERVO))
    assert state["pitch"] == pytest.approx(-0.2) and state["pitch_target"] == pytest.approx(-0.3)
    assert np.allclose(state["p"], deck.centre) and state["mode"] is DeckMode.SERVO


def image_msg(encoding, pixels, bigendian=False):
    from sensor_msgs.msg import Image
    a = np.ascontiguousarray(pixels)
    if a.dtype == np.uint16:
        a = a.astype(">u2" if bigendian else "<u2")
    h, w = a.shape[:2]
    return Image(height=h, width=w, encoding=encoding, is_bigendian=bigendian,
                 step=a.nbytes // h, data=a.tobytes())


def test_images_in_the_common_encodings_become_the_same_grey_image():
    from coop_landing.ros.convert import image_from_msg
    rng = np.random.default_rng(3)
    grey = rng.integers(0, 256, (12, 16)).astype(np.uint8)
    rgb = np.repeat(grey[..., None], 3, axis=2)
    rgba = np.concatenate([rgb, np.full((12, 16, 1), 255, np.uint8)], axis=2)
    wide = grey.astype(np.uint16) << 8 | 0x7F
    for msg in (image_msg("mono8", grey), image_msg("rgb8", rgb), image_msg("bgr8", rgb),
                image_msg("rgba8", rgba), image_msg("bgra8", rgba),
                image_msg("mono16", wide), image_msg("16UC1", wide, bigendian=True)):
        out = image_from_msg(msg)
        assert out.dtype == np.uint8 and out.shape == grey.shape, msg.encoding
        np.testing.assert_array_equal(out, grey, err_msg=msg.encoding)
    red = np.zeros((8, 8, 3), np.uint8)
    red[..., 0] = 200                                   # rgb8 red is bgr8 blue
    assert image_from_msg(image_msg("rgb8", red))[0, 0] == round(0.299 * 200)
    assert image_from_msg(image_msg("bgr8", red))[0, 0] == round(0.114 * 200)
    with pytest.raises(MessageError, match="Image.encoding: 'yuv422'"):
        image_from_msg(image_msg("yuv422", grey))
    short = image_msg("rgb8", rgb)
    short.data = short.data[:-1]
    with pytest.raises(MessageError, match="do not agree"):
        image_from_msg(short)


def test_camera_info_gives_k_and_the_distortion_it_names():
    from sensor_msgs.msg import CameraInfo

    from coop_landing.ros.convert import camera_info_from_msg
    K = [615.0, 0.0, 320.0, 0.0, 615.0, 240.0, 0.0, 0.0, 1.0]
    k, d = camera_info_from_msg(CameraInfo(K=K, D=[0.0] * 5, distortion_model="plumb_bob"))
    assert d is None and k[0, 0] == 615.0
    _, d = camera_info_from_msg(CameraInfo(K=K, D=[-0.2, 0.05, 0, 0, 0],
                                           distortion_model="plumb_bob"))
    np.testing.assert_allclose(d, [-0.2, 0.05, 0, 0, 0])
    with pytest.raises(MessageError, match="fisheye is not supported"):
        camera_info_from_msg(CameraInfo(K=K, D=[0.1, 0, 0, 0], distortion_model="equidistant"))
    with pytest.raises(MessageError, match="3 coefficients for plumb_bob"):
        camera_info_from_msg(CameraInfo(K=K, D=[0.1, 0, 0], distortion_model="plumb_bob"))
    with pytest.raises(MessageError, match="CameraInfo.K"):
        camera_info_from_msg(CameraInfo(K=[0.0] * 9, D=[], distortion_model=""))


def test_platform_estimate_round_trips_with_its_odometry_offset_and_acceleration():
    import dataclasses

    from coop_landing.estimation.estimate import Estimate, PlatformReport
    from coop_landing.ros.convert import estimate_from_msg, estimate_to_msg

    est = Estimate(4.0, np.array([3.0, 0.1, 0.6]), np.array([1.0, 0.0, 0.0]), 0.05, 0.02,
                   0.03, 3.9, -0.2, 0.0, -0.3, 12.0, odometry_offset_m=0.07,
                   a=np.array([-0.6, 0.1, 0.0]))
    report = PlatformReport(3.9, est.p, est.v, 0.05, -0.2, 0.0, -0.3, 12.0, 0.03, 0.05)
    back = estimate_from_msg(estimate_to_msg(4.0, est, report))
    assert back.odometry_offset_m == pytest.approx(0.07)
    np.testing.assert_allclose(back.a, est.a)
    nan = estimate_to_msg(4.0, est, report)
    nan.acceleration.x = float("nan")
    with pytest.raises(MessageError, match="acceleration"):
        estimate_from_msg(nan)
    msg = estimate_to_msg(4.0, dataclasses.replace(est, odometry_offset_m=0.0), report)
    msg.odometry_offset = -0.1
    with pytest.raises(MessageError, match="odometry_offset"):
        estimate_from_msg(msg)
    msg.odometry_offset = float("nan")
    with pytest.raises(MessageError, match="odometry_offset"):
        estimate_from_msg(msg)


def test_servo_aid_round_trips_and_refuses_what_no_landing_has():
    from coop_landing.platform.servo_aid import ServoAid as Aid
    R = rot_zyx(0.1, -1.2, 0.3)
    aid = Aid(4.25, np.array([-6.0, 0.5, 3.0]), np.array([1.5, 0.0, -0.4]), R,
              np.array([0.0, 0.2, -0.1]))
    t, back = servo_aid_from_msg(servo_aid_to_msg(4.3, aid))
    assert t == pytest.approx(4.3) and back.t == pytest.approx(4.25)
    for name in ("p_cam", "v_rel", "R_cam", "omega_cam"):
        np.testing.assert_allclose(getattr(back, name), getattr(aid, name), atol=1e-9)
    far = servo_aid_to_msg(4.3, dataclasses.replace(aid, p_cam=np.array([2e4, 0.0, 0.0])))
    with pytest.raises(MessageError, match="ServoAid.camera_position"):
        servo_aid_from_msg(far)
    bent = servo_aid_to_msg(4.3, aid)
    bent.camera_orientation.w += 0.1
    with pytest.raises(MessageError, match="ServoAid.camera_orientation"):
        servo_aid_from_msg(bent)
