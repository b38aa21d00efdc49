"""coop_landing: bi-directional cooperative landing of a quadrotor on a tilting deck.

The library is plain Python over numpy arrays and dataclasses. Only `coop_landing.ros`
imports rospy and message types; only `coop_landing.sim` imports pybullet.
"""

__version__ = "0.1.0"
