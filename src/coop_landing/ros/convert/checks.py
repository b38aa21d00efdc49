"""The checks every `*_from_msg` makes (ros/convert/): a malformed field raises
`MessageError` naming the message type and the field."""
from __future__ import annotations

import math

import numpy as np

from coop_landing.link import frames

QUATERNION_TOLERANCE = 1e-3   # |q| must be within this of 1 (then it is renormalised)
PITCH_LIMIT_RAD = math.pi / 2


class MessageError(ValueError):
    """A malformed message; the text names the type and the field."""


def vector(kind: str, name: str, values, size: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise MessageError(f"{kind}.{name}: not numeric") from None
    if size is not None and a.size != size:
        raise MessageError(f"{kind}.{name}: {a.size} values, expected {size}")
    if not np.all(np.isfinite(a)):
        raise MessageError(f"{kind}.{name}: not finite")
    return a


def number(kind: str, name: str, value) -> float:
    return float(vector(kind, name, [value], 1)[0])


def xyz(kind: str, name: str, v) -> np.ndarray:
    return vector(kind, name, [v.x, v.y, v.z], 3)


def stamp(kind: str, name: str, stamp) -> float:
    t = stamp.to_sec()
    if not math.isfinite(t) or t < 0.0:
        raise MessageError(f"{kind}.{name}: bad time {t}")
    return t


def quaternion_matrix(kind: str, q, name: str = "orientation") -> np.ndarray:
    """R from a geometry_msgs quaternion (x, y, z, w) in field `name`; near-unit ones are
    renormalised."""
    xyzw = vector(kind, name, [q.x, q.y, q.z, q.w], 4)
    n = math.hypot(*xyzw)
    if abs(n - 1.0) > QUATERNION_TOLERANCE:
        raise MessageError(f"{kind}.{name}: quaternion norm {n:.4g} is not 1")
    return frames.quat_to_rot(xyzw)


def covariance(kind: str, name: str, values, n: int) -> np.ndarray:
    """An n x n covariance: symmetric, eigenvalues in (0, 1e4] [unit^2]."""
    C = vector(kind, name, values, n * n).reshape(n, n)
    if not np.allclose(C, C.T, atol=1e-9 + 1e-6 * float(np.max(np.abs(C)))):
        raise MessageError(f"{kind}.{name}: not symmetric")
    eig = np.linalg.eigvalsh(0.5 * (C + C.T))
    if eig[0] <= 0.0 or eig[-1] > 1e4:
        raise MessageError(f"{kind}.{name}: eigenvalues {eig[0]:.3g}..{eig[-1]:.3g} "
                           f"not in (0, 1e4]")
    return C
