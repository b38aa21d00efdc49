"""How the cameras make images (no PyBullet import: scenarios name it in light processes)."""
from __future__ import annotations

import enum


class CameraMode(enum.Enum):
    RENDER = "render"    # PyBullet's TinyRenderer
    FAST = "fast"        # the tag warped into a noisy, blurred image
    TRUTH = "truth"      # no image at all: the consumer uses the tag's true pose
