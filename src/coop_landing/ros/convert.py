"""Messages <-> the library's types, for every topic a node subscribes to.

Every `*_from_msg` checks what it reads: non-finite numbers, wrong array lengths,
non-increasing knots, a quaternion far from unit length, a covariance that is not
symmetric positive semi-definite, out-of-range enums. It raises `MessageError` naming the
message type and the field; the node drops the message, counts it by reason and reports
the counts on its status topic. Nothing malformed reaches the core.
"""
from __future__ import annotations

import math

import numpy as np
from genpy import Time
from std_msgs.msg import Header

from coop_landing.control.deck import DeckMode
from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.link import frames
from coop_landing.link.mavlink import VehicleOdometry
from coop_landing.msg import (
    DeckCommand,
    DeckState,
    LandingPlan,
    PlatformEstimate,
    RelativeObservation,
)
from coop_landing.planning.plan import Feasibility, Plan, PlanKind

QUATERNION_TOLERANCE = 1e-3   # |q| must be within this of 1 (then it is renormalised)
MAX_SEGMENTS = 64             # LandingPlan: more segments than any plan has
PITCH_LIMIT_RAD = math.pi / 2


class MessageError(ValueError):
    """A malformed message; the text names the type and the field."""


def _vec(kind: str, name: str, values, size: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise MessageError(f"{kind}.{name}: not numeric") from None
    if size is not None and a.size != size:
        raise MessageError(f"{kind}.{name}: {a.size} values, expected {size}")
    if not np.all(np.isfinite(a)):
        raise MessageError(f"{kind}.{name}: not finite")
    return a


def _num(kind: str, name: str, value) -> float:
    return float(_vec(kind, name, [value], 1)[0])


def _xyz(kind: str, name: str, v) -> np.ndarray:
    return _vec(kind, name, [v.x, v.y, v.z], 3)


def _stamp(kind: str, name: str, stamp) -> float:
    t = stamp.to_sec()
    if not math.isfinite(t) or t < 0.0:
        raise MessageError(f"{kind}.{name}: bad time {t}")
    return t


def quaternion_matrix(kind: str, q) -> np.ndarray:
    """R from a geometry_msgs quaternion (x, y, z, w); near-unit ones are renormalised."""
    xyzw = _vec(kind, "orientation", [q.x, q.y, q.z, q.w], 4)
    n = math.hypot(*xyzw)
    if abs(n - 1.0) > QUATERNION_TOLERANCE:
        raise MessageError(f"{kind}.orientation: quaternion norm {n:.4g} is not 1")
    return frames.quat_to_rot(xyzw)


# -- nav_msgs/Odometry (the MAVLink bridge's output, ENU / FLU) ---------------------------
def odometry_from_msg(msg) -> VehicleOdometry:
    kind = "Odometry"
    p = _xyz(kind, "pose.pose.position", msg.pose.pose.position)
    R = quaternion_matrix(kind, msg.pose.pose.orientation)
    # twist is in the child (body) frame, as REP-105 and mavros have it.
    v_body = _xyz(kind, "twist.twist.linear", msg.twist.twist.linear)
    omega = _xyz(kind, "twist.twist.angular", msg.twist.twist.angular)
    return VehicleOdometry(_stamp(kind, "header.stamp", msg.header.stamp), p, R @ v_body, R,
                           omega)


# -- LandingPlan ----------------------------------------------------------------------------
STATUS_OF_KIND = {PlanKind.COOPERATIVE: LandingPlan.STATUS_OK,
                  PlanKind.PREVIOUS: LandingPlan.STATUS_OK,
                  PlanKind.HOLD: LandingPlan.STATUS_HOLD}


def plan_to_msg(plan: Plan, frame_id: str = "world") -> LandingPlan:
    msg = LandingPlan()
    msg.header.stamp = Time.from_sec(plan.t0)
    msg.header.frame_id = frame_id
    msg.status = STATUS_OF_KIND[plan.kind]
    msg.reason = plan.reason
    msg.sequence = plan.sequence
    msg.phi_opt = plan.deck_target_rad
    msg.t_f = plan.t_f
    msg.t_f_time_optimal = plan.t_f_time_optimal or 0.0
    msg.touchdown_stamp = Time.from_sec(plan.touchdown_time)
    (msg.touchdown_point.x, msg.touchdown_point.y,
     msg.touchdown_point.z) = (float(c) for c in plan.touchdown_point)
    for target, value in ((msg.terminal_velocity, plan.terminal_velocity),
                          (msg.terminal_acceleration, plan.terminal_acceleration)):
        target.x, target.y, target.z = (float(c) for c in value)
    msg.platform_heading = plan.heading_rad
    msg.knots = [float(k) for k in plan.knots]
    c = np.asarray(plan.coeffs)          # (K, 6, 3)
    msg.coeffs_x, msg.coeffs_y, msg.coeffs_z = (c[:, :, i].ravel().tolist() for i in range(3))
    return msg


def plan_from_msg(msg) -> Plan:
    kind = "LandingPlan"
    if msg.status not in (LandingPlan.STATUS_OK, LandingPlan.STATUS_HOLD):
        raise MessageError(f"{kind}.status: {msg.status} is not a plan to fly")
    t0 = _stamp(kind, "header.stamp", msg.header.stamp)
    t_f = _num(kind, "t_f", msg.t_f)
    knots = _vec(kind, "knots", msg.knots)
    segments = knots.size - 1
    if not 1 <= segments <= MAX_SEGMENTS:
        raise MessageError(f"{kind}.knots: {knots.size} values, expected 2..{MAX_SEGMENTS + 1}")
    if knots[0] != 0.0 or np.any(np.diff(knots) <= 0.0):
        raise MessageError(f"{kind}.knots: must start at 0 and increase strictly")
    if not (0.0 < t_f <= 120.0) or abs(knots[-1] - t_f) > 1e-6:
        raise MessageError(f"{kind}.t_f: {t_f} must be in (0, 120] s and equal the last knot")
    axes = [_vec(kind, name, getattr(msg, name), 6 * segments)
            for name in ("coeffs_x", "coeffs_y", "coeffs_z")]
    coeffs = np.stack([a.reshape(segments, 6) for a in axes], axis=-1)
    phi = _num(kind, "phi_opt", msg.phi_opt)
    if abs(phi) > PITCH_LIMIT_RAD:
        raise MessageError(f"{kind}.phi_opt: {phi} rad is beyond +-pi/2")
    heading = _num(kind, "platform_heading", msg.platform_heading)
    return Plan(
        kind=PlanKind.COOPERATIVE if msg.status == LandingPlan.STATUS_OK else PlanKind.HOLD,
        reason=msg.reason, sequence=int(msg.sequence), t0=t0, t_f=t_f, phi_opt=phi,
        heading_rad=heading, knots=knots, coeffs=coeffs,
        touchdown_point=_xyz(kind, "touchdown_point", msg.touchdown_point),
        terminal_velocity=_xyz(kind, "terminal_velocity", msg.terminal_velocity),
        terminal_acceleration=_xyz(kind, "terminal_acceleration", msg.terminal_acceleration),
        feasibility=Feasibility.FEASIBLE, deck_target_rad=phi)


# -- DeckState / DeckCommand -----------------------------------------------------------------
def deck_state_from_msg(msg) -> dict:
    kind = "DeckState"
    out = {name: _num(kind, name, getattr(msg, name)) for name in
           ("pitch", "roll", "pitch_rate", "roll_rate", "pitch_target", "heading")}
    for name in ("pitch", "roll", "pitch_target"):
        if abs(out[name]) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{name}: {out[name]} rad is beyond +-pi/2")
    if msg.mode not in tuple(int(m) for m in DeckMode):
        raise MessageError(f"{kind}.mode: {msg.mode} is not a DeckCommand mode")
    lane = _num(kind, "lane_remaining", msg.lane_remaining) if msg.lane_known else None
    accel = _num(kind, "accel_norm", msg.accel_norm)
    if accel < 0.0 or accel > 1e3:
        raise MessageError(f"{kind}.accel_norm: {accel} m/s^2 not in [0, 1000]")
    out.update(t=_stamp(kind, "header.stamp", msg.header.stamp),
               p=_xyz(kind, "position", msg.position), v=_xyz(kind, "velocity", msg.velocity),
               mode=DeckMode(msg.mode), lane_remaining_m=lane, accel_norm=accel)
    return out


def platform_report_from_msg(msg) -> PlatformReport:
    """The radio's PLATFORM_STATE as the drone got it (radio/platform_state, checked)."""
    d = deck_state_from_msg(msg)
    return PlatformReport(d["t"], d["p"], d["v"], d["heading"], d["pitch"], d["pitch_rate"],
                          d["pitch_target"], d["lane_remaining_m"])


def deck_command_from_msg(msg) -> dict:
    kind = "DeckCommand"
    if msg.mode not in tuple(int(m) for m in DeckMode):
        raise MessageError(f"{kind}.mode: {msg.mode} is not a DeckCommand mode")
    out = {name: _num(kind, name, getattr(msg, name)) for name in ("pitch_target",
                                                                   "roll_target")}
    for name, value in out.items():
        if abs(value) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{name}: {value} rad is beyond +-pi/2")
    out.update(t=_stamp(kind, "header.stamp", msg.header.stamp), mode=DeckMode(msg.mode),
               needed_by=_stamp(kind, "needed_by", msg.needed_by),
               plan_sequence=int(msg.plan_sequence))
    return out


def deck_command_to_msg(t: float, mode: DeckMode, pitch: float, needed_by: float,
                        sequence: int) -> DeckCommand:
    msg = DeckCommand()
    msg.header.stamp = Time.from_sec(t)
    msg.mode, msg.pitch_target, msg.roll_target = int(mode), float(pitch), 0.0
    msg.needed_by = Time.from_sec(max(needed_by, 0.0))
    msg.plan_sequence = int(sequence) & 0xFFFFFFFF
    return msg


def deck_state_to_msg(t: float, deck, target: float, mode: DeckMode,
                      lane_remaining_m: float | None = None, accel_norm: float = 0.0
                      ) -> DeckState:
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
    return msg


# -- RelativeObservation ---------------------------------------------------------------------
def relative_observation_from_msg(msg) -> tuple[float, int, np.ndarray, np.ndarray]:
    """(stamp, source, p_rel, covariance 3x3)."""
    kind = "RelativeObservation"
    if msg.source not in (RelativeObservation.SOURCE_DRONE_CAMERA,
                          RelativeObservation.SOURCE_PLATFORM_CAMERA):
        raise MessageError(f"{kind}.source: {msg.source} is not a camera")
    p = _xyz(kind, "p_rel", msg.p_rel)
    if float(np.linalg.norm(p)) > 500.0:
        raise MessageError(f"{kind}.p_rel: {np.linalg.norm(p):.1f} m is implausibly far")
    C = _vec(kind, "covariance", msg.covariance, 9).reshape(3, 3)
    if not np.allclose(C, C.T, atol=1e-9 + 1e-6 * float(np.max(np.abs(C)))):
        raise MessageError(f"{kind}.covariance: not symmetric")
    eig = np.linalg.eigvalsh(0.5 * (C + C.T))
    if eig[0] <= 0.0 or eig[-1] > 1e4:
        raise MessageError(f"{kind}.covariance: eigenvalues {eig[0]:.3g}..{eig[-1]:.3g} m^2 "
                           f"not in (0, 1e4]")
    return _stamp(kind, "header.stamp", msg.header.stamp), int(msg.source), p, C


# -- TagDetectionArray ---------------------------------------------------------------------
def tag_detections_from_msg(msg) -> tuple[float, list[tuple[int, np.ndarray, np.ndarray]]]:
    """(stamp, [(id, p_cam_tag [m], centre [px])]) of a TagDetectionArray."""
    kind = "TagDetectionArray"
    out = []
    for d in msg.detections:
        p = _xyz(kind, "detections.pose.pose.position", d.pose.pose.position)
        if not 0.0 < p[2] < 500.0:
            raise MessageError(f"{kind}.detections.pose: depth {p[2]:.3g} m not in (0, 500)")
        corners = _vec(kind, "detections.corners", d.corners, 8).reshape(4, 2)
        out.append((int(d.id), p, corners.mean(axis=0)))
    return _stamp(kind, "header.stamp", msg.header.stamp), out


# -- PlatformEstimate ------------------------------------------------------------------------
def estimate_to_msg(t: float, estimate: Estimate | None, report: PlatformReport | None,
                    frame_id: str = "world") -> PlatformEstimate:
    """Stamped t [s]; valid only with an estimate; the deck figures from the last report."""
    msg = PlatformEstimate(header=Header(stamp=Time.from_sec(t), frame_id=frame_id))
    if estimate is not None and report is not None:
        msg.valid = True
        msg.position.x, msg.position.y, msg.position.z = (float(c) for c in estimate.p)
        msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(c) for c in estimate.v)
        msg.sigma_relative = estimate.sigma_relative
        msg.sigma_velocity = estimate.sigma_velocity
    if report is not None:
        msg.heading = report.heading
        msg.report_stamp = Time.from_sec(report.t)
        msg.deck_pitch, msg.deck_pitch_rate = report.pitch, report.pitch_rate
        msg.deck_pitch_target = report.pitch_target
        lane = report.lane_remaining_m       # None: radio_link decoded "no lane known"
        msg.lane_known = lane is not None
        msg.lane_remaining = lane if lane is not None else 0.0
    return msg


def estimate_from_msg(msg) -> Estimate | None:
    """None while the estimator is not initialised (valid false)."""
    kind = "PlatformEstimate"
    if not msg.valid:
        return None
    sig = [_num(kind, n, getattr(msg, n)) for n in ("sigma_relative", "sigma_velocity")]
    if min(sig) < 0.0:
        raise MessageError(f"{kind}.sigma_*: negative standard deviation {min(sig)}")
    angles = {n: _num(kind, n, getattr(msg, n)) for n in
              ("heading", "deck_pitch", "deck_pitch_rate", "deck_pitch_target")}
    for n in ("deck_pitch", "deck_pitch_target"):
        if abs(angles[n]) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{n}: {angles[n]} rad is beyond +-pi/2")
    lane = _num(kind, "lane_remaining", msg.lane_remaining) if msg.lane_known else None
    return Estimate(_stamp(kind, "header.stamp", msg.header.stamp),
                    _xyz(kind, "position", msg.position), _xyz(kind, "velocity", msg.velocity),
                    angles["heading"], sig[0], sig[1],
                    _stamp(kind, "report_stamp", msg.report_stamp), angles["deck_pitch"],
                    angles["deck_pitch_rate"], angles["deck_pitch_target"], lane)
