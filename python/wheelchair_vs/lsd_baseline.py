"""OpenCV's LSD alone: the speed baseline of issue 13, timed the same way by every command that reports it
(`bench`, `eval-perception --sequences`, `eval-video`).

The baseline is OpenCV's LSD with its default parameters (LSD_REFINE_STD, its own scale 0.8) on the full-size
gray frame, timed right after the pipeline's step on the same frame, in the same process and on the same
thread count; the gray conversion is not timed. The figure the targets are stated in is the ratio of the
medians, median(whole step) / median(LSD alone), over the same frames.
"""
from __future__ import annotations

import time
from typing import Iterable, Optional

import cv2
import numpy as np

from . import LineSegmentDetector

__all__ = ["SPEED_TARGETS", "LsdBaseline", "speed_ratio"]

# Issue 13, tracking on, 640x480, one thread: the whole step's median and its ratio to LSD alone's.
SPEED_TARGETS = {"total_median_ms": 3.0, "total_over_lsd_alone": 0.15}


class LsdBaseline:
    """OpenCV's LSD alone (default parameters, full size): ``time_ms(image)`` detects on the image's gray
    version and returns the detection's wall time in [ms]."""

    def __init__(self) -> None:
        self._lsd = LineSegmentDetector(processing_scale=1.0)

    def time_ms(self, image: np.ndarray) -> float:
        gray = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        t0 = time.perf_counter()
        self._lsd.detect(gray)
        return (time.perf_counter() - t0) * 1e3


def speed_ratio(step_ms: Iterable[float], lsd_ms: Iterable[float]) -> Optional[float]:
    """median(step_ms) / median(lsd_ms) over the finite values; None when either is empty or LSD's is 0."""
    step = [v for v in step_ms if np.isfinite(v)]
    lsd = [v for v in lsd_ms if np.isfinite(v)]
    if not step or not lsd:
        return None
    den = float(np.median(lsd))
    return float(np.median(step)) / den if den > 0 else None
