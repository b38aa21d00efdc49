"""The AprilTag library's quad-threshold options that Debian's python3-apriltag does not
take as arguments, set in the detector it wraps.

python3-apriltag 3.3 builds an `apriltag_detector_t` (apriltag.h) and exposes only its
threads, decimation, blur and edge refinement. The quad threshold's contrast floor,
`qtp.min_white_black_diff` (grey levels, the library's default 5), decides which of the
image's 4x4 threshold tiles are segmented at all: a tile whose brightest and darkest pixels
(over its 3x3 neighbourhood) differ by less is left out. On a noisy image with the default
floor the sensor noise itself is segmented, and the detector's cost grows with it; a floor
above the noise's reach but below the tag's own contrast skips that work (docs/RESULTS.md,
perception).

The wrapper's object is `{PyObject_HEAD; apriltag_family_t *tf; apriltag_detector_t *td;
...}`; the detector struct is read through its 3.3 layout. Before anything is written, every
field the wrapper set and every default the library set is read back and compared: a
library built with another layout is refused with a DetectorOptionsError naming the field,
never written blindly.
"""
from __future__ import annotations

import ctypes
import math
import sys

LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF = 5     # apriltag_detector_create()'s value


class DetectorOptionsError(RuntimeError):
    """The installed apriltag library's detector is not laid out as 3.3's."""


class _QuadThreshParams(ctypes.Structure):
    _fields_ = [("min_cluster_pixels", ctypes.c_int), ("max_nmaxima", ctypes.c_int),
                ("critical_rad", ctypes.c_float), ("cos_critical_rad", ctypes.c_float),
                ("max_line_fit_mse", ctypes.c_float), ("min_white_black_diff", ctypes.c_int),
                ("deglitch", ctypes.c_int)]


class _Detector(ctypes.Structure):
    """The head of apriltag.h's `struct apriltag_detector` (3.3)."""

    _fields_ = [("nthreads", ctypes.c_int), ("quad_decimate", ctypes.c_float),
                ("quad_sigma", ctypes.c_float), ("refine_edges", ctypes.c_bool),
                ("decode_sharpening", ctypes.c_double), ("debug", ctypes.c_bool),
                ("qtp", _QuadThreshParams)]


_HEAD = sys.getsizeof(object())          # PyObject_HEAD: reference count and type
_POINTERS = ctypes.sizeof(ctypes.c_void_p)


def _detector_struct(detector, threads: int, decimate: float, blur: float,
                     refine_edges: bool) -> _Detector:
    """The C struct behind a python3-apriltag detector built with these arguments, its
    layout checked field by field."""
    import apriltag  # Debian's python3-apriltag

    kind = type(detector)
    if kind is not apriltag.apriltag or kind.__basicsize__ < _HEAD + 2 * _POINTERS:
        raise DetectorOptionsError(f"not a python3-apriltag detector: {kind!r}")
    pointers = (ctypes.c_void_p * 2).from_address(id(detector) + _HEAD)
    if not pointers[0] or not pointers[1]:
        raise DetectorOptionsError("the python3-apriltag detector holds no C detector")
    td = _Detector.from_address(pointers[1])
    q = td.qtp
    expected = {
        "nthreads": (td.nthreads, threads),
        "quad_decimate": (td.quad_decimate, decimate),
        "quad_sigma": (td.quad_sigma, blur),
        "refine_edges": (td.refine_edges, bool(refine_edges)),
        "decode_sharpening": (td.decode_sharpening, 0.25),
        "debug": (td.debug, False),
        "qtp.min_cluster_pixels": (q.min_cluster_pixels, 5),
        "qtp.max_nmaxima": (q.max_nmaxima, 10),
        "qtp.cos_critical_rad": (q.cos_critical_rad, math.cos(math.radians(10.0))),
        "qtp.max_line_fit_mse": (q.max_line_fit_mse, 10.0),
        "qtp.deglitch": (q.deglitch, 0),
    }
    for name, (found, want) in expected.items():
        if not math.isclose(float(found), float(want), rel_tol=1e-6, abs_tol=1e-6):
            raise DetectorOptionsError(
                f"the apriltag library's detector is not laid out as 3.3's: {name} reads "
                f"{found!r}, expected {want!r}; set perception.min_white_black_diff to the "
                f"library's default {LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF} to go without it")
    if not 0 <= q.min_white_black_diff <= 255:
        raise DetectorOptionsError(
            f"qtp.min_white_black_diff reads {q.min_white_black_diff}, not a grey level")
    return td


def set_min_white_black_diff(detector, value: int, *, threads: int, decimate: float,
                             blur: float, refine_edges: bool) -> None:
    """Set the quad threshold's contrast floor [grey levels] of a fresh python3-apriltag
    detector built with the given arguments. The library's default needs no write."""
    if not 0 <= int(value) <= 255:
        raise DetectorOptionsError(f"min_white_black_diff {value} is not a grey level 0..255")
    if int(value) == LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF:
        return
    td = _detector_struct(detector, threads, decimate, blur, refine_edges)
    if td.qtp.min_white_black_diff != LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF:
        raise DetectorOptionsError(
            f"a fresh detector's qtp.min_white_black_diff reads {td.qtp.min_white_black_diff}, "
            f"not the library's default {LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF}")
    td.qtp.min_white_black_diff = int(value)


def min_white_black_diff(detector, *, threads: int, decimate: float, blur: float,
                         refine_edges: bool) -> int:
    """The contrast floor the detector holds (read through the checked layout)."""
    return int(_detector_struct(detector, threads, decimate, blur,
                                refine_edges).qtp.min_white_black_diff)
