"""A field bag's touchdown scored without ground truth (`coop-landing evaluate` on a bag
with no /sim topics): the drone from its own odometry (the FC's estimator), the deck from
the drone's platform estimate (the EKF's position and velocity, the radio's deck pitch and
heading), both as recorded. The contact is found as in bag_evaluation.py (the gear near the
deck and the normal velocity jumping, the impact), else the supervisor's motor cut; the
figures are those of the step before it. They are the drone's own account: an estimate
off by a few centimetres moves the offset and the height by as much."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coop_landing.config import QuadrotorConfig
from coop_landing.msg import SupervisorStatus
from coop_landing.ros.bag_evaluation import (
    BagError,
    contact_signals,
    deck_attitudes,
    figures_at,
    first_impact,
    messages,
)
from coop_landing.ros.convert import MessageError, estimate_from_msg, odometry_from_msg

SOURCE = ("the drone's odometry and its platform estimate (no ground truth in this bag: "
          "the figures are the drone's own account)")
# [m] where the estimate puts the gear this close to the deck at the motor cut, and no
# impact was seen in the odometry: the cut is taken as the contact.
CUT_NEAR_M = 0.1


def field_touchdown_figures(path: str, quad: QuadrotorConfig,
                            deck_size_m: float) -> dict | None:
    """The touchdown figures from the drone's own estimates, or None (no contact seen)."""
    od, est, commands, cuts = [], [], [], []
    valid = 0
    for topic, msg in messages(Path(path), [
            "/drone/mavros/odometry", "/drone/platform_estimate", "/drone/landing_command",
            "/drone/supervisor/status"]):
        try:
            if topic == "/drone/mavros/odometry":
                od.append(odometry_from_msg(msg))
            elif topic == "/drone/platform_estimate":
                e = estimate_from_msg(msg)
                if e is not None:
                    est.append(e)
                valid += e is not None
            elif topic == "/drone/landing_command":
                commands.append(msg.stamp.to_sec())
            elif topic == "/drone/supervisor/status" and \
                    msg.phase == SupervisorStatus.TOUCHDOWN:
                cuts.append(msg.header.stamp.to_sec())
        except MessageError:
            continue
    if not commands:
        raise BagError(f"{path}: no /drone/landing_command: not a recorded landing")
    command = commands[-1]                # the bag's last landing, as bag_evaluation
    cut = next((c for c in cuts if c >= command), None)
    if len(od) < 10:
        raise BagError(f"{path}: {len(od)} /drone/mavros/odometry messages: record with "
                       "field.launch record:=true")
    if len(est) < 10:
        raise BagError(f"{path}: {len(est)} valid /drone/platform_estimate messages: "
                       + ("the estimator never started" if od and not valid else
                          "record with field.launch record:=true"))
    est.sort(key=lambda e: e.t)
    t = np.array([o.t for o in od])
    keep = t >= command
    t, od = t[keep], [o for o, k in zip(od, keep, strict=True) if k]
    et = np.array([e.t for e in est])
    j = np.searchsorted(et, t, side="right") - 1
    if np.all(j < 0):
        return None
    valid = j >= 0
    t, od, j = t[valid], [o for o, v in zip(od, valid, strict=True) if v], j[valid]
    pick = [est[i] for i in j]
    p = np.array([o.p for o in od])
    v = np.array([o.v for o in od])
    deck_p = np.array([e.p + e.v * (ti - e.t) for e, ti in zip(pick, t, strict=True)])
    deck_v = np.array([e.v for e in pick])
    deck_R = deck_attitudes([e.deck_pitch for e in pick], [e.heading for e in pick])
    height, jump = contact_signals(p, v, deck_p, deck_v, deck_R[:, :, 2], quad.gear_height_m)
    k = first_impact(height, jump, np.ones(len(t), bool))
    how = "the gear's impact in the odometry"
    if k is None:
        if cut is None or not np.any(t >= cut):
            return None
        k = int(np.argmax(t >= cut))
        if height[k] > CUT_NEAR_M:
            return None
        how = "the supervisor's motor cut (no impact seen in the odometry)"
    figures = figures_at(k, command, t, p, v, [o.R for o in od], deck_p, deck_v, deck_R,
                         [e.heading for e in pick], quad, deck_size_m)
    # How far the drone's own account can be trusted: the estimate's worst-axis relative
    # sigma then (its offset and height are the estimate's, off the truth by its error).
    return {**figures, "contact_from": how,
            "estimate_sigma_m": float(pick[max(k - 1, 0)].sigma_relative)}
