"""The deck's visual servo in landings (Eq. 24, platform/servo_aid.py, platform/deck_side.py):
the drone's aid in the AGV's yaw frame against its closed form, its radio frame and the
uplink budget, the platform's servo turning the tag to face a camera (the facing attitude
in closed form), its limits, its hold on a stale aid, the switch to TRACK counting the
servo's excursion in both joints, and what the platform reports as its target meanwhile."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.deck import DeckMode, DeckTiltController
from coop_landing.estimation.estimate import PlatformReport
from coop_landing.estimation.front import EstimatorFront
from coop_landing.link.frames import rot_zyx
from coop_landing.link.mavlink import VehicleOdometry
from coop_landing.link.radio import (
    CRC_SIZE,
    HEADER_SIZE,
    STRUCTS,
    FrameDecoder,
    MessageType,
    encode,
)
from coop_landing.perception.extrinsics import T_BODY_DRONE_CAMERA
from coop_landing.platform.deck_side import DeckSide, PlanSummary
from coop_landing.platform.reports import reported_target
from coop_landing.platform.servo_aid import AidSchedule, ServoAid, servo_aid

CONFIG = load_config()
P = CONFIG.platform
# Most tests turn the tag to face the camera (z_d at 0 deg); the default turns it only until
# it is seen within deck_control/servo_view_max_rad (test_..._only_as_far_as_...).
FACING = dataclasses.replace(CONFIG, deck_control=dataclasses.replace(
    CONFIG.deck_control, servo_view_max_rad=0.0))


def looking_at(p_cam, target=(0.0, 0.0, 0.0)):
    """R (optical axes: z along the line of sight) of a camera at p_cam aimed at target."""
    z = np.asarray(target, float) - p_cam
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def aid_at(t, p_cam, v_rel=(0.0, 0.0, 0.0)):
    p_cam = np.asarray(p_cam, float)
    return ServoAid(t, p_cam, np.asarray(v_rel, float), looking_at(p_cam), np.zeros(3))


def facing(p_cam):
    """(pitch, roll) whose deck normal, R = Ry(pitch) Rx(roll), points at p_cam: the normal
    is (sin p cos r, -sin r, cos p cos r)."""
    n = np.asarray(p_cam, float) / np.linalg.norm(p_cam)
    roll = -math.asin(n[1])
    return math.atan2(n[0], n[2]), roll


def run_servo(side, p_cam, seconds=4.0, dt=0.01, t0=0.0):
    """The platform stepping at dt with a fresh aid from a camera held at p_cam; the deck at
    each command's attitude (no world: the servo's own loop)."""
    pitch = roll = 0.0
    t = t0
    for _ in range(int(seconds / dt)):
        side.on_servo_aid(aid_at(t, p_cam))
        command = side.step(t, pitch, roll)
        if command is not None:
            pitch, roll = command.pitch, command.roll
        t += dt
    return pitch, roll


def normal(pitch, roll):
    return rot_zyx(roll, pitch, 0.0)[:, 2]


def angle_deg(a, b):
    return math.degrees(math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b),
                                          -1, 1)))


def test_the_drones_aid_is_its_camera_relative_to_the_deck_in_the_agvs_yaw_frame():
    """Deck centre 4 m ahead and 3 m below a level drone, the AGV heading 90 deg (north):
    in the yaw frame the camera is 4 m behind (-x), 3 m up (plus the mount's offset turned
    into it), the relative velocity turned the same way."""
    R_body_optical = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    heading = math.pi / 2
    rel = np.array([0.0, 4.0, -3.0])                     # deck minus drone, world (north)
    aid = servo_aid(2.0, rel, np.array([0.0, -1.5, 0.0]), rot_zyx(0.0, 0.0, heading),
                    np.array([0.0, 0.1, 0.0]), heading, R_body_optical, T_BODY_DRONE_CAMERA)
    np.testing.assert_allclose(aid.p_cam, np.array([-4.0, 0.0, 3.0]) + T_BODY_DRONE_CAMERA,
                               atol=1e-12)
    np.testing.assert_allclose(aid.v_rel, [1.5, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(aid.R_cam, R_body_optical, atol=1e-12)   # body = yaw frame
    np.testing.assert_allclose(aid.omega_cam, R_body_optical.T @ [0.0, 0.1, 0.0], atol=1e-12)
    # Carried to a later instant at the relative velocity.
    g = aid.geometry(2.4, 0.0, 0.0, np.eye(3), P.tag_size_m)
    np.testing.assert_allclose(g.p_world_cam, aid.p_cam + 0.4 * aid.v_rel, atol=1e-12)


def test_the_front_gives_an_aid_once_the_ekf_runs_and_a_report_came():
    c = CONFIG
    f = EstimatorFront(c.estimator, c.supervisor, c.camera.drone_camera_tilt_rad,
                       c.camera.drone.fx_px)
    od = VehicleOdometry(1.06, np.array([-3.94, 0.0, 5.0]), np.array([1.0, 0.0, 0.0]),
                         np.eye(3), np.zeros(3))
    f.on_odometry(od)
    assert f.servo_aid(1.06) is None                           # no EKF yet
    f.start(1.0)
    f.on_platform_report(PlatformReport(1.05, np.array([1.05, 0.0, 0.6]),
                                        np.array([1.0, 0.0, 0.0]), 0.0, 0.0, 0.0, 0.0, 12.0,
                                        0.3, 0.05))
    f.on_odometry(od)
    aid = f.servo_aid(f.ekf.t)
    rel, _ = f.ekf.relative()
    np.testing.assert_allclose(aid.p_cam, -rel + T_BODY_DRONE_CAMERA, atol=1e-9)
    assert aid.p_cam[0] < 0.0 and aid.p_cam[2] > 0.0           # behind and above the deck


def test_the_aid_survives_its_radio_frame_within_the_packing():
    aid = ServoAid(3.25, np.array([-12.3, 0.4, 4.1]), np.array([1.234, -0.05, -0.6]),
                   looking_at(np.array([-12.3, 0.4, 4.1])), np.array([0.02, -0.3, 0.1]))
    frame = encode(MessageType.SERVO_AID, 7, aid.t, aid.fields())
    (message,) = FrameDecoder().feed(frame, 3.3)
    back = ServoAid.from_fields(message.stamp_s, message.fields)
    assert back.t == pytest.approx(3.25)
    np.testing.assert_allclose(back.p_cam, aid.p_cam, atol=0.01)      # float16 at 12 m
    np.testing.assert_allclose(back.v_rel, aid.v_rel, atol=0.5e-3)    # mm/s
    np.testing.assert_allclose(back.R_cam, aid.R_cam, atol=2e-4)
    np.testing.assert_allclose(back.omega_cam, aid.omega_cam, atol=1e-3)
    bad = dict(message.fields, q_cam=np.array([0.5, 0.5, 0.0, 0.0]))
    with pytest.raises(ValueError, match="q_cam"):
        ServoAid.from_fields(3.25, bad)


def test_the_uplink_budget_stays_under_80_percent_of_the_air_rate():
    """Every replan's PLAN_SUMMARY (at most one per replan period) and SERVO_AID at
    radio/servo_aid_rate_hz, each with its header and CRC."""
    radio = CONFIG.radio
    size = {k: HEADER_SIZE + STRUCTS[k].size + CRC_SIZE
            for k in (MessageType.PLAN_SUMMARY, MessageType.SERVO_AID)}
    load = 8 * (size[MessageType.PLAN_SUMMARY] / CONFIG.planner.replan_period_s
                + size[MessageType.SERVO_AID] * radio.servo_aid_rate_hz)
    assert load < 0.8 * radio.bandwidth_bps, (size, load)


def test_the_aid_schedule_falls_on_the_clocks_multiples():
    s = AidSchedule(10.0)
    due = [t for t in np.arange(0.013, 0.5, 0.01) if s.due(float(t))]
    np.testing.assert_allclose(due, [0.013, 0.103, 0.203, 0.303, 0.403], atol=1e-9)


@pytest.mark.parametrize("p_cam", [(-2.0, 0.0, 6.0), (-2.0, 1.0, 6.0), (1.5, -1.0, 5.0)])
def test_the_servo_turns_the_tag_to_face_the_camera(p_cam):
    """Before any plan, a fresh aid: the deck's normal ends within a few degrees of the
    line of sight (facing is a flat optimum of the corner error, test_deck_servo)."""
    side = DeckSide(FACING)
    pitch, roll = run_servo(side, p_cam)
    assert side.mode is DeckMode.SERVO
    level_off = angle_deg(normal(0.0, 0.0), np.asarray(p_cam))
    off = angle_deg(normal(pitch, roll), np.asarray(p_cam))
    assert off < 0.25 * level_off, (pitch, roll, facing(p_cam))
    assert (pitch, roll) == pytest.approx(facing(p_cam), abs=math.radians(4.0))


def test_the_servo_stops_at_its_attitude_limit():
    """A camera 80 deg off the deck normal: the deck goes to the servo's limit and stays."""
    limit = math.radians(20.0)
    cfg = dataclasses.replace(FACING, deck_control=dataclasses.replace(
        FACING.deck_control, servo_tilt_max_rad=limit))
    pitch, roll = run_servo(DeckSide(cfg), (-11.3, 0.0, 2.0))
    assert pitch == pytest.approx(-limit) and abs(roll) < 1e-6


def test_the_servo_off_keeps_the_deck_level_until_track():
    cfg = dataclasses.replace(FACING, deck_control=dataclasses.replace(
        FACING.deck_control, servo=False))
    side = DeckSide(cfg)
    assert run_servo(side, (-2.0, 1.0, 6.0), seconds=1.0) == (0.0, 0.0)
    assert side.mode is DeckMode.LEVEL
    side.on_plan(1.0, PlanSummary(-0.2, 10.0, 1))
    assert side.step(1.01, 0.0) is None and side.mode is DeckMode.SERVO     # no motion
    side.on_plan(8.9, PlanSummary(-0.2, 10.0, 2))           # the drone replans all along
    command = side.step(10.0 - 1.0, 0.0)
    assert command.mode is DeckMode.TRACK and command.pitch == -0.2


def test_a_stale_aid_holds_the_servo_then_without_a_plan_the_deck_levels():
    side = DeckSide(FACING)
    pitch, roll = run_servo(side, (-2.0, 1.0, 6.0), seconds=2.0)
    t = 2.0 + 0.5 * CONFIG.deck_control.servo_aid_max_age_s
    assert side.step(t, pitch, roll) is None and side.mode is DeckMode.SERVO    # held
    level = side.step(2.0 + 1.1 * CONFIG.deck_control.servo_aid_max_age_s, pitch, roll)
    assert level.mode is DeckMode.LEVEL and (level.pitch, level.roll) == (0.0, 0.0)


def test_track_starts_early_enough_for_the_servos_pitch_and_roll():
    """From the servo's attitude to phi_opt with the roll back at 0: delay plus the larger
    joint travel at the rate limit, plus the margin."""
    ctrl = DeckTiltController(CONFIG.deck_control, P)
    assert ctrl.time_to_reach(-0.1, -0.2, roll_now=0.4) == pytest.approx(
        P.actuation_delay_s + 0.4 / P.tilt_rate_max_rad_s)
    side = DeckSide(FACING)
    pitch, roll = run_servo(side, (-2.0, 2.0, 4.0), seconds=3.0)
    assert abs(roll) > 0.2
    phi, touchdown = -0.3, 10.0
    travel = max(abs(phi - pitch), abs(roll))
    switch = touchdown - P.actuation_delay_s - travel / P.tilt_rate_max_rad_s - \
        CONFIG.deck_control.track_margin_s
    side.on_plan(switch - 0.1, PlanSummary(phi, touchdown, 2))
    side.on_servo_aid(aid_at(switch - 0.02, (-2.0, 2.0, 4.0)))
    side.step(switch - 0.02, pitch, roll)
    assert side.mode is DeckMode.SERVO
    # The servo holds still at its optimum; the step after the switch time tracks.
    command = side.step(switch + 0.02, pitch, roll)
    assert command.mode is DeckMode.TRACK and (command.pitch, command.roll) == (phi, 0.0)


def test_the_platform_reports_no_target_while_servoing():
    side = DeckSide(FACING)
    run_servo(side, (-2.0, 0.0, 6.0), seconds=1.0)
    assert side.commanded_mode is DeckMode.SERVO
    assert reported_target(side.commanded_mode, side.target) == 0.0
    assert reported_target(DeckMode.TRACK, -0.3) == -0.3
    assert reported_target(DeckMode.LEVEL, -0.3) == 0.0


def test_deck_delay_holds_the_deck_level_before_and_for_s_after_its_first_track():
    """Paper Experiment 3: the deck "initially maintained a horizontal attitude": no servo
    motion, then tracking S s after it first wanted to track."""
    from coop_landing.faults.actuation import ActuationHold
    side = DeckSide(FACING, ActuationHold(1.5))
    assert run_servo(side, (-2.0, 0.0, 6.0), seconds=1.0) == (0.0, 0.0)
    side.on_plan(1.0, PlanSummary(-0.2, 2.2, 1))
    assert side.step(1.0, 0.0) is None and side.mode is DeckMode.TRACK     # held
    side.on_plan(2.4, PlanSummary(-0.2, 3.5, 2))
    assert side.step(2.45, 0.0) is None
    command = side.step(2.51, 0.0)
    assert command.mode is DeckMode.TRACK and command.pitch == -0.2


def test_the_camera_log_scores_a_frame_against_truth():
    """A camera 3 m behind and 3 m above a level deck, looking at it: 45 deg from the
    normal, range 3 sqrt 2, in view; a detection 2 cm off along the line of sight."""
    import types

    from coop_landing.control.deck import camera_matrix
    from coop_landing.experiments.camera_log import camera_sample
    p_cam = np.array([-3.0, 0.0, 3.6])
    deck = types.SimpleNamespace(centre=np.array([0.0, 0.0, 0.6]), normal=np.array([0, 0, 1.0]))
    frame = types.SimpleNamespace(p_world_cam=p_cam, R_world_cam=looking_at(p_cam, deck.centre),
                                  camera=types.SimpleNamespace(
                                      K=camera_matrix(CONFIG.camera.drone), size=(640, 480)))
    truth = np.array([0.0, 0.0, 3.0 * math.sqrt(2.0)])
    s = camera_sample(1.5, frame, deck, truth + [0.0, 0.0, 0.02])
    assert s.view_angle_deg == pytest.approx(45.0) and s.range_m == pytest.approx(truth[2])
    assert s.in_view and s.detected and s.error_m == pytest.approx(0.02)
    behind = types.SimpleNamespace(**{**vars(frame), "R_world_cam": -frame.R_world_cam})
    assert not camera_sample(1.5, behind, deck, None).in_view


def test_the_ablation_summary_counts_what_the_frames_say():
    from coop_landing.experiments.camera_log import CameraSample
    from coop_landing.experiments.scenario import Result
    from coop_landing.experiments.servo_ablation import binned, summarise
    from coop_landing.sim.touchdown import Outcome
    log = [CameraSample(0.1 * k, 80.0 if k < 5 else 50.0, 12.0 - k, True, k >= 3,
                        0.05 if k >= 3 else None) for k in range(10)]
    r = Result(Outcome.LANDED, "", 3.0, None, None, None, None, None, None, None, 0)
    r.camera_log = log
    s = summarise([r])
    assert (s.landed, s.in_view, s.detected, s.grazing_in_view, s.grazing_detected) == \
        (1, 10, 7, 5, 2)
    assert (s.first_range_m, s.first_t_s) == pytest.approx((9.0, 0.3))
    b = binned([r])
    k = int(np.digitize(9.0, [0.5, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 17.0])) - 1
    assert b["rate"][k] == pytest.approx(1.0)       # 8 and 9 m: both detected


def test_a_silent_drone_levels_the_deck_even_while_its_aids_still_come():
    """Plans stop (the planner died; an abort sends none) while the EKF's aids go on: once
    the radio has been silent for its timeout before the planned touchdown the deck levels,
    the servo does not take it again."""
    side = DeckSide(FACING)
    side.on_plan(0.0, PlanSummary(-0.2, 8.0, 1))
    t, pitch, roll = 0.0, 0.0, 0.0
    modes = []
    while t < 3.0:
        side.on_servo_aid(aid_at(t, (-2.0, 1.0, 6.0)))
        command = side.step(t, pitch, roll)
        if command is not None:
            pitch, roll = command.pitch, command.roll
        modes.append(side.mode)
        t += 0.01
    assert DeckMode.SERVO in modes[:50]
    assert modes[-1] is DeckMode.LEVEL and (pitch, roll) == (0.0, 0.0)


def test_once_tracking_the_deck_stays_on_its_target():
    """The switch to TRACK from the measured attitude; the joints still run the servo's
    queued commands for the actuation delay; then a replan puts the touchdown 1.5 s later,
    which alone would mean SERVO again: the deck keeps tracking (no TRACK/SERVO chatter,
    the target the drone sees reported stays)."""
    side = DeckSide(FACING)
    run_servo(side, (-2.0, 0.0, 6.0), seconds=0.05)
    phi, touchdown = -0.3, 5.0
    measured = -0.15                                     # the servo on its way to phi
    need = P.actuation_delay_s + abs(phi - measured) / P.tilt_rate_max_rad_s + \
        CONFIG.deck_control.track_margin_s
    t = touchdown - need + 0.005
    side.on_plan(t - 0.1, PlanSummary(phi, touchdown, 1))
    side.on_servo_aid(aid_at(t, (-2.0, 0.0, 6.0)))
    command = side.step(t, measured, 0.0)
    assert command.mode is DeckMode.TRACK and command.pitch == phi
    for k in range(1, 20):                                # 0.2 s of lag, deck still moving
        side.on_servo_aid(aid_at(t + 0.01 * k, (-2.0, 0.0, 6.0)))
        assert side.step(t + 0.01 * k, measured - 0.006 * k, 0.0) is None
        assert side.mode is DeckMode.TRACK
    later = t + 0.2
    side.on_plan(later, PlanSummary(phi, touchdown + 1.5, 2))
    side.on_servo_aid(aid_at(later, (-2.0, 0.0, 6.0)))
    assert side.step(later + 0.01, phi, 0.0) is None and side.mode is DeckMode.TRACK
    assert reported_target(side.commanded_mode, side.target) == phi


def test_the_aids_yaw_frame_is_the_chassis_the_reported_heading_less_its_error():
    """The EKF's heading error psi_e: the chassis is at the reported heading minus psi_e, and
    the aid is turned into it (the deck's joints turn about the chassis axes)."""
    c = CONFIG
    f = EstimatorFront(c.estimator, c.supervisor, c.camera.drone_camera_tilt_rad,
                       c.camera.drone.fx_px)
    heading = 0.7
    R_body = rot_zyx(0.0, 0.2, heading)
    od = VehicleOdometry(1.06, np.array([-3.94, 0.0, 5.0]), np.array([1.0, 0.0, 0.0]),
                         R_body, np.zeros(3))
    f.start(1.0)
    f.on_platform_report(PlatformReport(1.05, np.array([1.05, 0.0, 0.6]),
                                        np.array([1.0, 0.0, 0.0]), heading, 0.0, 0.0, 0.0,
                                        12.0, 0.3, 0.05))
    f.on_odometry(od)
    f.ekf.x[12] = 0.03                                  # psi_e (estimation/ekf.py PSI)
    aid = f.servo_aid(f.ekf.t)
    chassis = rot_zyx(0.0, 0.0, heading - 0.03)
    rel, _ = f.ekf.relative()
    np.testing.assert_allclose(chassis @ aid.p_cam, -rel + R_body @ T_BODY_DRONE_CAMERA,
                               atol=1e-9)
    np.testing.assert_allclose(chassis @ aid.R_cam, R_body @ f.R_body_optical, atol=1e-12)


def test_the_servo_turns_the_tag_only_as_far_as_the_view_limit_asks():
    """Default z_d: a camera 80 deg off the level normal gets the tag turned until it is
    seen at servo_view_max_rad (60 deg), the pitch about 20 deg towards it; a camera 45 deg
    off (the tag seen well) leaves the deck level."""
    view_max = math.degrees(CONFIG.deck_control.servo_view_max_rad)
    far = np.array([-11.3, 0.0, 2.0])
    pitch, roll = run_servo(DeckSide(CONFIG), far)
    seen = angle_deg(normal(pitch, roll), far)
    assert angle_deg(normal(0.0, 0.0), far) > 79.0
    assert seen == pytest.approx(view_max, abs=4.0) and abs(roll) < 1e-6
    assert run_servo(DeckSide(CONFIG), (-5.0, 0.0, 5.0)) == (0.0, 0.0)
