"""The speed baseline every command reports against (lsd_baseline.py): OpenCV's LSD alone on the same frame,
and the ratio of the medians."""
import math

import cv2
import numpy as np
import pytest

from wheelchair_vs.lsd_baseline import SPEED_TARGETS, LsdBaseline, speed_ratio


def test_the_ratio_is_of_the_medians_over_the_finite_values():
    assert speed_ratio([1.0, 2.0, 30.0], [10.0, 20.0, 40.0]) == pytest.approx(2.0 / 20.0)
    assert speed_ratio([2.0, math.nan], [math.nan, 8.0]) == pytest.approx(0.25)
    assert speed_ratio([], [1.0]) is None and speed_ratio([1.0], []) is None
    assert speed_ratio([1.0], [0.0]) is None  # no division by a zero baseline
    assert SPEED_TARGETS == {"total_median_ms": 3.0, "total_over_lsd_alone": 0.15}


def test_the_baseline_times_a_colour_or_a_gray_frame():
    img = np.full((480, 640, 3), 40, np.uint8)
    cv2.rectangle(img, (100, 100), (540, 380), (220, 220, 220), -1)
    base = LsdBaseline()
    t_bgr, t_gray = base.time_ms(img), base.time_ms(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))
    assert 0.0 < t_bgr < 5000.0 and 0.0 < t_gray < 5000.0
