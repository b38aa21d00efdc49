"""rviz markers (visualization_msgs) for a plan: the trajectory, the predicted touchdown
point, the deck as the drone estimates it, and the end of the landing window; and the
message that clears them all (an abort: no plan is flown any more)."""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from coop_landing.link.frames import rot_to_quat, rot_zyx

SAMPLES = 60


def _marker(ident: int, kind: int, ns: str, rgba, scale) -> Marker:
    m = Marker(header=Header(frame_id="world"), ns=ns, id=ident, type=kind,
               action=Marker.ADD, color=ColorRGBA(*rgba))
    m.scale.x, m.scale.y, m.scale.z = scale
    m.pose.orientation.w = 1.0
    return m


def _point(p) -> Point:
    return Point(*(float(c) for c in p))


def plan_markers(plan, estimate, deck_size_m: float) -> MarkerArray:
    out = MarkerArray()
    path = _marker(0, Marker.LINE_STRIP, "plan", (0.1, 0.6, 1.0, 1.0), (0.03, 0.0, 0.0))
    ts = np.linspace(plan.t0, plan.touchdown_time, SAMPLES)
    path.points = [_point(plan.sample(t)[0]) for t in ts]
    out.markers.append(path)
    touchdown = _marker(1, Marker.SPHERE, "touchdown", (1.0, 0.5, 0.0, 0.9), (0.12,) * 3)
    touchdown.pose.position = _point(plan.touchdown_point)
    out.markers.append(touchdown)
    if estimate is not None:
        deck = _marker(2, Marker.CUBE, "deck_estimate", (0.2, 0.9, 0.2, 0.5),
                       (deck_size_m, deck_size_m, 0.02))
        deck.pose.position = _point(estimate.p)
        q = rot_to_quat(rot_zyx(0.0, estimate.deck_pitch, estimate.heading))
        (deck.pose.orientation.x, deck.pose.orientation.y, deck.pose.orientation.z,
         deck.pose.orientation.w) = (float(c) for c in q)
        out.markers.append(deck)
        if estimate.lane_remaining_m is not None:
            h = estimate.heading
            fwd = np.array([math.cos(h), math.sin(h), 0.0])
            left = np.array([-math.sin(h), math.cos(h), 0.0])
            end = np.asarray(estimate.p, float) + fwd * estimate.lane_remaining_m
            end[2] = 0.05
            window = _marker(3, Marker.LINE_LIST, "landing_window", (1.0, 0.1, 0.1, 1.0),
                             (0.08, 0.0, 0.0))
            window.points = [_point(end - 2.5 * left), _point(end + 2.5 * left)]
            out.markers.append(window)
    return out


def clear_markers() -> MarkerArray:
    """Every marker of the topic deleted (rviz's DELETEALL)."""
    return MarkerArray(markers=[Marker(header=Header(frame_id="world"),
                                       action=Marker.DELETEALL)])
