"""The tag36h11 pattern of a given id, taken from the AprilTag C library Debian ships
(libapriltag3, the same library the python3-apriltag detector wraps), so that rendered and
detected tags cannot disagree.

`tag_image(id)` is the tag with its white border: 10 x 10 cells, values 0 (black) and
255 (white). The black square that the tag size refers to is the inner 8 x 8 cells.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import functools

import numpy as np

FAMILY = "tag36h11"
CELLS_WITH_BORDER = 10       # white border + black border + 6 x 6 data
CELLS_BLACK_SQUARE = 8       # the edge the tag size is measured on


class _ImageU8(ctypes.Structure):
    _fields_ = [("width", ctypes.c_int32), ("height", ctypes.c_int32),
                ("stride", ctypes.c_int32), ("buf", ctypes.POINTER(ctypes.c_uint8))]


class TagLibraryError(RuntimeError):
    """libapriltag is missing or does not know the tag id."""


def _load(name: str, fallback: str) -> ctypes.CDLL:
    path = ctypes.util.find_library(name) or fallback
    try:
        return ctypes.CDLL(path)
    except OSError as exc:
        raise TagLibraryError(f"cannot load {path}: {exc}; install libapriltag3 "
                              f"(setup/apt-debian12.txt)") from None


@functools.lru_cache(maxsize=1)
def _library():
    """(libapriltag, libapriltag-utils) with the few signatures used here."""
    lib = _load("apriltag", "libapriltag.so.3")
    utils = _load("apriltag-utils", "libapriltag-utils.so.3")
    lib.tag36h11_create.restype = ctypes.c_void_p
    lib.tag36h11_destroy.argtypes = [ctypes.c_void_p]
    lib.apriltag_to_image.restype = ctypes.POINTER(_ImageU8)
    lib.apriltag_to_image.argtypes = [ctypes.c_void_p, ctypes.c_int]
    utils.image_u8_destroy.argtypes = [ctypes.POINTER(_ImageU8)]
    return lib, utils


@functools.lru_cache(maxsize=64)
def tag_image(tag_id: int) -> np.ndarray:
    """(10, 10) uint8 image of tag36h11 `tag_id` including its white border."""
    if not 0 <= tag_id < 587:
        raise TagLibraryError(f"tag36h11 has ids 0..586, not {tag_id}")
    lib, utils = _library()
    family = lib.tag36h11_create()
    try:
        image = lib.apriltag_to_image(family, int(tag_id))
        try:
            im = image.contents
            rows = np.ctypeslib.as_array(im.buf, shape=(im.height, im.stride))
            out = rows[:, :im.width].copy()
        finally:
            utils.image_u8_destroy(image)
    finally:
        lib.tag36h11_destroy(family)
    if out.shape != (CELLS_WITH_BORDER, CELLS_WITH_BORDER):
        raise TagLibraryError(f"unexpected tag image shape {out.shape}")
    out.flags.writeable = False
    return out


def tag_texture(tag_id: int, pixels_per_cell: int = 32) -> np.ndarray:
    """Tag image scaled up (nearest neighbour) for textures: (10 k, 10 k) uint8."""
    return np.kron(tag_image(tag_id), np.ones((pixels_per_cell, pixels_per_cell),
                                              dtype=np.uint8))
