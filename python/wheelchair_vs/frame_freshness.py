"""Frozen-camera detection: a real sensor never delivers two bit-identical frames (noise), so a frame whose
content equals the previous one is not a new observation, whatever its timestamp says. Used wherever frames
enter the loop (simulator, run, ROS node) to decide whether the frame refreshes the camera watchdog."""
from __future__ import annotations

import zlib

import numpy as np

__all__ = ["FrameFreshness"]


class FrameFreshness:
    """``is_new(image)`` is False when the image equals the previous one (CRC-32 of every 7th row)."""

    def __init__(self, row_step: int = 7):
        self.row_step = int(row_step)
        self._last: int | None = None
        self.repeats = 0  # consecutive identical frames seen

    def is_new(self, image: np.ndarray) -> bool:
        a = np.ascontiguousarray(np.asarray(image)[:: self.row_step])
        crc = zlib.crc32(a.tobytes())
        new = crc != self._last
        self._last = crc
        self.repeats = 0 if new else self.repeats + 1
        return new
