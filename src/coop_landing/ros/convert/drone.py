"""Drone-side messages: odometry, plans, tag detections, the platform estimate."""
from __future__ import annotations

import numpy as np
from genpy import Time
from std_msgs.msg import Header

from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.link.mavlink import VehicleOdometry
from coop_landing.msg import LandingPlan, PlatformEstimate
from coop_landing.planning.plan import Feasibility, Plan, PlanKind, PlanStatus
from coop_landing.ros.convert.checks import (
    PITCH_LIMIT_RAD,
    MessageError,
    number,
    quaternion_matrix,
    stamp,
    vector,
    xyz,
)

MAX_SEGMENTS = 64             # LandingPlan: more segments than any plan has


# -- nav_msgs/Odometry (the MAVLink bridge's output, ENU / FLU) ---------------------------
def odometry_from_msg(msg) -> VehicleOdometry:
    kind = "Odometry"
    p = xyz(kind, "pose.pose.position", msg.pose.pose.position)
    R = quaternion_matrix(kind, msg.pose.pose.orientation)
    # twist is in the child (body) frame, as REP-105 and mavros have it.
    v_body = xyz(kind, "twist.twist.linear", msg.twist.twist.linear)
    omega = xyz(kind, "twist.twist.angular", msg.twist.twist.angular)
    return VehicleOdometry(stamp(kind, "header.stamp", msg.header.stamp), p, R @ v_body, R,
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
    msg.platform_known = plan.platform_velocity is not None
    if msg.platform_known:
        v = msg.platform_velocity
        v.x, v.y, v.z = (float(c) for c in plan.platform_velocity)
    msg.platform_heading = plan.heading_rad
    msg.knots = [float(k) for k in plan.knots]
    c = np.asarray(plan.coeffs)          # (K, 6, 3)
    msg.coeffs_x, msg.coeffs_y, msg.coeffs_z = (c[:, :, i].ravel().tolist() for i in range(3))
    return msg


def plan_from_msg(msg) -> Plan:
    kind = "LandingPlan"
    if msg.status not in (LandingPlan.STATUS_OK, LandingPlan.STATUS_HOLD):
        raise MessageError(f"{kind}.status: {msg.status} is not a plan to fly")
    t0 = stamp(kind, "header.stamp", msg.header.stamp)
    t_f = number(kind, "t_f", msg.t_f)
    knots = vector(kind, "knots", msg.knots)
    segments = knots.size - 1
    if not 1 <= segments <= MAX_SEGMENTS:
        raise MessageError(f"{kind}.knots: {knots.size} values, expected 2..{MAX_SEGMENTS + 1}")
    if knots[0] != 0.0 or np.any(np.diff(knots) <= 0.0):
        raise MessageError(f"{kind}.knots: must start at 0 and increase strictly")
    if not (0.0 < t_f <= 120.0) or abs(knots[-1] - t_f) > 1e-6:
        raise MessageError(f"{kind}.t_f: {t_f} must be in (0, 120] s and equal the last knot")
    axes = [vector(kind, name, getattr(msg, name), 6 * segments)
            for name in ("coeffs_x", "coeffs_y", "coeffs_z")]
    coeffs = np.stack([a.reshape(segments, 6) for a in axes], axis=-1)
    phi = number(kind, "phi_opt", msg.phi_opt)
    if abs(phi) > PITCH_LIMIT_RAD:
        raise MessageError(f"{kind}.phi_opt: {phi} rad is beyond +-pi/2")
    heading = number(kind, "platform_heading", msg.platform_heading)
    # A bag recorded before the field existed (session 20) has none: not known.
    platform_v = xyz(kind, "platform_velocity", msg.platform_velocity) \
        if getattr(msg, "platform_known", False) else None
    return Plan(
        kind=PlanKind.COOPERATIVE if msg.status == LandingPlan.STATUS_OK else PlanKind.HOLD,
        reason=msg.reason, sequence=int(msg.sequence), t0=t0, t_f=t_f, phi_opt=phi,
        heading_rad=heading, knots=knots, coeffs=coeffs,
        touchdown_point=xyz(kind, "touchdown_point", msg.touchdown_point),
        terminal_velocity=xyz(kind, "terminal_velocity", msg.terminal_velocity),
        terminal_acceleration=xyz(kind, "terminal_acceleration", msg.terminal_acceleration),
        feasibility=Feasibility.FEASIBLE, deck_target_rad=phi,
        platform_velocity=platform_v,
        # The cause of a hold travels in `reason` only (the message has no field for it).
        status=PlanStatus.OK if msg.status == LandingPlan.STATUS_OK else PlanStatus.HOLD)


# -- TagDetectionArray ---------------------------------------------------------------------
def tag_detections_from_msg(msg) -> tuple[float, list[tuple[int, np.ndarray, np.ndarray]]]:
    """(stamp, [(id, p_cam_tag [m], centre [px])]) of a TagDetectionArray."""
    kind = "TagDetectionArray"
    out = []
    for d in msg.detections:
        p = xyz(kind, "detections.pose.pose.position", d.pose.pose.position)
        if not 0.0 < p[2] < 500.0:
            raise MessageError(f"{kind}.detections.pose: depth {p[2]:.3g} m not in (0, 500)")
        corners = vector(kind, "detections.corners", d.corners, 8).reshape(4, 2)
        out.append((int(d.id), p, corners.mean(axis=0)))
    return stamp(kind, "header.stamp", msg.header.stamp), out


# -- PlatformEstimate ------------------------------------------------------------------------
def estimate_to_msg(t: float, estimate: Estimate | None, report: PlatformReport | None,
                    frame_id: str = "world") -> PlatformEstimate:
    """Stamped t [s]; valid only with an estimate; the deck figures from the last report."""
    msg = PlatformEstimate(header=Header(stamp=Time.from_sec(t), frame_id=frame_id))
    if estimate is not None and report is not None:
        msg.valid = True
        msg.position.x, msg.position.y, msg.position.z = (float(c) for c in estimate.p)
        msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(c) for c in estimate.v)
        msg.acceleration.x, msg.acceleration.y, msg.acceleration.z = \
            (float(c) for c in estimate.a)
        msg.sigma_relative = estimate.sigma_relative
        msg.sigma_velocity = estimate.sigma_velocity
        msg.odometry_offset = estimate.odometry_offset_m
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
    sig = [number(kind, n, getattr(msg, n)) for n in ("sigma_relative", "sigma_velocity")]
    if min(sig) < 0.0:
        raise MessageError(f"{kind}.sigma_*: negative standard deviation {min(sig)}")
    # A bag recorded before the field existed (session 17) carries none: nothing measured.
    offset = number(kind, "odometry_offset", getattr(msg, "odometry_offset", 0.0))
    if offset < 0.0:
        raise MessageError(f"{kind}.odometry_offset: {offset} m is negative")
    angles = {n: number(kind, n, getattr(msg, n)) for n in
              ("heading", "deck_pitch", "deck_pitch_rate", "deck_pitch_target")}
    for n in ("deck_pitch", "deck_pitch_target"):
        if abs(angles[n]) > PITCH_LIMIT_RAD:
            raise MessageError(f"{kind}.{n}: {angles[n]} rad is beyond +-pi/2")
    lane = number(kind, "lane_remaining", msg.lane_remaining) if msg.lane_known else None
    # A bag recorded before the field existed (session 20) carries none: the platform was
    # predicted at a constant velocity then.
    accel = xyz(kind, "acceleration", msg.acceleration) if hasattr(msg, "acceleration") \
        else np.zeros(3)
    return Estimate(stamp(kind, "header.stamp", msg.header.stamp),
                    xyz(kind, "position", msg.position), xyz(kind, "velocity", msg.velocity),
                    angles["heading"], sig[0], sig[1],
                    stamp(kind, "report_stamp", msg.report_stamp), angles["deck_pitch"],
                    angles["deck_pitch_rate"], angles["deck_pitch_target"], lane,
                    odometry_offset_m=offset, a=accel)

