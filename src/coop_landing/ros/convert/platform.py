"""Platform-side messages: deck state and commands, the radio's platform report, the
relative observation z^p, the drone's servo aid."""
from __future__ import annotations

import math

import numpy as np
from genpy import Time

from coop_landing.control.deck import DeckMode
from coop_landing.estimation.estimate import PlatformReport
from coop_landing.link.frames import rot_to_quat
from coop_landing.link.radio import LANE_UNKNOWN_M, POSITION_UNKNOWN_SIGMA_M, unpack_covariance
from coop_landing.msg import DeckCommand, DeckState, RelativeObservation, ServoAid
from coop_landing.platform.servo_aid import ServoAid as ServoAidData
from coop_landing.ros.convert.checks import (
    PITCH_LIMIT_RAD,
    MessageError,
    covariance,
    number,
    quaternion_matrix,
    stamp,
    xyz,
)


# -- DeckState / DeckCommand -----------------------------------------------------------------
def deck_state_from_msg(msg) -> dict:
    kind = "DeckState"
    out = {name: number(kind, name, getattr(msg, name)) for name in
           ("pitch", "roll", "pitch_rate", "roll_rate", "pitch_target", "heading")}
    for name in ("pitch", "roll", "pitch_target"):
        if abs(out[name]) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{name}: {out[name]} rad is beyond +-pi/2")
    if msg.mode not in tuple(int(m) for m in DeckMode):
        raise MessageError(f"{kind}.mode: {msg.mode} is not a DeckCommand mode")
    lane = number(kind, "lane_remaining", msg.lane_remaining) if msg.lane_known else None
    accel = number(kind, "accel_norm", msg.accel_norm)
    if accel < 0.0 or accel > 1e3:
        raise MessageError(f"{kind}.accel_norm: {accel} m/s^2 not in [0, 1000]")
    sigma_v = number(kind, "velocity_sigma", msg.velocity_sigma)
    if not 0.0 < sigma_v <= 100.0:
        raise MessageError(f"{kind}.velocity_sigma: {sigma_v} m/s not in (0, 100]")
    sigma_psi = number(kind, "heading_sigma", msg.heading_sigma)
    if not 0.0 <= sigma_psi <= math.pi:
        raise MessageError(f"{kind}.heading_sigma: {sigma_psi} rad not in [0, pi]")
    sigma_p = None
    if msg.position_known:
        sigma_p = number(kind, "position_sigma", msg.position_sigma)
        if not 0.0 < sigma_p < POSITION_UNKNOWN_SIGMA_M:
            raise MessageError(f"{kind}.position_sigma: {sigma_p} m not in (0, "
                               f"{POSITION_UNKNOWN_SIGMA_M:g})")
    out.update(t=stamp(kind, "header.stamp", msg.header.stamp),
               p=xyz(kind, "position", msg.position), v=xyz(kind, "velocity", msg.velocity),
               mode=DeckMode(msg.mode), lane_remaining_m=lane, accel_norm=accel,
               position_sigma_m=sigma_p, velocity_sigma_m_s=sigma_v,
               heading_sigma_rad=sigma_psi)
    return out


def platform_report_from_msg(msg) -> PlatformReport:
    """The radio's PLATFORM_STATE as the drone got it (radio/platform_state, checked)."""
    d = deck_state_from_msg(msg)
    return PlatformReport(d["t"], d["p"], d["v"], d["heading"], d["pitch"], d["pitch_rate"],
                          d["pitch_target"], d["lane_remaining_m"], d["position_sigma_m"],
                          d["velocity_sigma_m_s"])


def deck_command_from_msg(msg) -> dict:
    kind = "DeckCommand"
    if msg.mode not in tuple(int(m) for m in DeckMode):
        raise MessageError(f"{kind}.mode: {msg.mode} is not a DeckCommand mode")
    out = {name: number(kind, name, getattr(msg, name)) for name in ("pitch_target",
                                                                   "roll_target")}
    for name, value in out.items():
        if abs(value) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{name}: {value} rad is beyond +-pi/2")
    out.update(t=stamp(kind, "header.stamp", msg.header.stamp), mode=DeckMode(msg.mode),
               needed_by=stamp(kind, "needed_by", msg.needed_by),
               plan_sequence=int(msg.plan_sequence), touchdown=bool(msg.touchdown))
    return out


def deck_command_to_msg(t: float, mode: DeckMode, pitch: float, needed_by: float,
                        sequence: int, touchdown: bool = True, roll: float = 0.0) -> DeckCommand:
    msg = DeckCommand()
    msg.header.stamp = Time.from_sec(t)
    msg.mode, msg.pitch_target, msg.roll_target = int(mode), float(pitch), float(roll)
    msg.needed_by = Time.from_sec(max(needed_by, 0.0))
    msg.plan_sequence = int(sequence) & 0xFFFFFFFF
    msg.touchdown = bool(touchdown)
    return msg


def deck_state_to_msg(t: float, deck, target: float, mode: DeckMode,
                      lane_remaining_m: float | None = None, accel_norm: float = 0.0,
                      position_sigma_m: float | None = None,
                      velocity_sigma_m_s: float = 1e-3,
                      heading_sigma_rad: float = 0.0) -> DeckState:
    """position_sigma_m None: no absolute fix (deck.centre in the AGV's own frame); the
    defaults fit the truth (the simulator's own /sim/deck_state)."""
    msg = DeckState()
    msg.header.stamp = Time.from_sec(t)
    msg.pitch, msg.roll = float(deck.pitch), float(deck.roll)
    msg.pitch_rate, msg.roll_rate = float(deck.pitch_rate), float(deck.roll_rate)
    msg.pitch_target = float(target)
    msg.position.x, msg.position.y, msg.position.z = (float(c) for c in deck.centre)
    msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(c) for c in
                                                      deck.platform_velocity)
    msg.heading, msg.mode = float(deck.heading), int(mode)
    msg.lane_known = lane_remaining_m is not None
    msg.lane_remaining = float(lane_remaining_m) if lane_remaining_m is not None else 0.0
    msg.accel_norm = float(accel_norm)
    msg.position_known = position_sigma_m is not None
    msg.position_sigma = float(position_sigma_m) if position_sigma_m is not None else 0.0
    msg.velocity_sigma = float(velocity_sigma_m_s)
    msg.heading_sigma = float(heading_sigma_rad)
    return msg


def radio_state_to_msg(t: float, f: dict) -> DeckState:
    """The DeckState a PLATFORM_STATE frame's fields (measured at t [s]) stand for."""
    lane = float(f["lane_remaining_m"])
    msg = DeckState(pitch=float(f["deck_pitch"]), roll=float(f["deck_roll"]),
                    pitch_rate=float(f["deck_pitch_rate"]), roll_rate=float(f["deck_roll_rate"]),
                    pitch_target=float(f["deck_pitch_target"]), heading=float(f["heading"]),
                    mode=int(DeckMode.LEVEL), lane_known=lane < LANE_UNKNOWN_M,
                    lane_remaining=lane if lane < LANE_UNKNOWN_M else 0.0,
                    accel_norm=float(f["accel_norm"]),
                    position_known=float(f["position_sigma_m"]) < POSITION_UNKNOWN_SIGMA_M,
                    velocity_sigma=float(f["velocity_sigma_m_s"]))
    if msg.position_known:
        msg.position_sigma = float(f["position_sigma_m"])
    msg.header.stamp, msg.header.frame_id = Time.from_sec(t), "world"
    msg.position.x, msg.position.y, msg.position.z = (float(c) for c in f["p"])
    msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(c) for c in f["v"])
    return msg


def radio_relative_to_msg(t: float, f: dict) -> RelativeObservation:
    """The RelativeObservation a RELATIVE_OBSERVATION frame's fields (at t [s]) stand for."""
    msg = RelativeObservation(source=int(round(float(f["source"]))))
    msg.header.stamp, msg.header.frame_id = Time.from_sec(t), "world"
    msg.p_rel.x, msg.p_rel.y, msg.p_rel.z = (float(c) for c in f["p_rel"])
    msg.covariance = [float(c) for c in np.ravel(unpack_covariance(f["covariance"]))]
    return msg


# -- RelativeObservation ---------------------------------------------------------------------
def relative_observation_from_msg(msg) -> tuple[float, int, np.ndarray, np.ndarray]:
    """(stamp, source, p_rel, covariance 3x3)."""
    kind = "RelativeObservation"
    if msg.source not in (RelativeObservation.SOURCE_DRONE_CAMERA,
                          RelativeObservation.SOURCE_PLATFORM_CAMERA):
        raise MessageError(f"{kind}.source: {msg.source} is not a camera")
    p = xyz(kind, "p_rel", msg.p_rel)
    if float(np.linalg.norm(p)) > 500.0:
        raise MessageError(f"{kind}.p_rel: {np.linalg.norm(p):.1f} m is implausibly far")
    C = covariance(kind, "covariance", msg.covariance, 3)
    return stamp(kind, "header.stamp", msg.header.stamp), int(msg.source), p, C



# -- ServoAid --------------------------------------------------------------------------------
SERVO_AID_RANGE_M = 1e4       # [m] a camera farther from the deck than this is not believed
SERVO_AID_SPEED_M_S = 100.0   # [m/s] nor a relative speed above this
SERVO_AID_RATE_RAD_S = 50.0   # [rad/s] nor an angular rate above this


def servo_aid_to_msg(t: float, aid: ServoAidData) -> ServoAid:
    """header.stamp t [s] (made or arrived), measured: the aid's own time."""
    msg = ServoAid()
    msg.header.stamp = Time.from_sec(t)
    msg.measured = Time.from_sec(max(aid.t, 0.0))
    p, v, w = aid.p_cam, aid.v_rel, aid.omega_cam
    msg.camera_position.x, msg.camera_position.y, msg.camera_position.z = (float(x) for x in p)
    msg.relative_velocity.x, msg.relative_velocity.y, msg.relative_velocity.z = \
        (float(x) for x in v)
    q = rot_to_quat(aid.R_cam)
    o = msg.camera_orientation
    o.x, o.y, o.z, o.w = (float(x) for x in q)
    a = msg.camera_angular_velocity
    a.x, a.y, a.z = (float(x) for x in w)
    return msg


def servo_aid_from_msg(msg) -> tuple[float, ServoAidData]:
    """(header stamp [s], the aid), checked: finite, a unit quaternion, values a landing can
    have."""
    kind = "ServoAid"
    p = xyz(kind, "camera_position", msg.camera_position)
    v = xyz(kind, "relative_velocity", msg.relative_velocity)
    w = xyz(kind, "camera_angular_velocity", msg.camera_angular_velocity)
    for name, value, limit in (("camera_position", p, SERVO_AID_RANGE_M),
                               ("relative_velocity", v, SERVO_AID_SPEED_M_S),
                               ("camera_angular_velocity", w, SERVO_AID_RATE_RAD_S)):
        if float(np.max(np.abs(value))) > limit:
            raise MessageError(f"{kind}.{name}: {value.tolist()} beyond +-{limit:g}")
    R = quaternion_matrix(kind, msg.camera_orientation, "camera_orientation")
    return (stamp(kind, "header.stamp", msg.header.stamp),
            ServoAidData(stamp(kind, "measured", msg.measured), p, v, R, w))
