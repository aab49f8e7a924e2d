"""Line tracking (issue 13) through Pipeline.perceive on a rendered corridor sequence (corridor_sequence: the
chair weaving down a corridor, barrel lens, noise, motion blur): tracked frames' features agree with a full
detection of the same frames, and every result says whether it was tracked, with the timing stage to match."""
import math

import numpy as np
import pytest

from wheelchair_vs import ControlParams, PerceptionParams, Pipeline
from wheelchair_vs.corridor_sequence import render_sequence


@pytest.fixture(scope="module")
def sequence():
    return render_sequence(n_frames=36)


def _run(camera, frames, **perception):
    pipe = Pipeline(camera, ControlParams.paper_defaults(), PerceptionParams(**{"tracking": True, **perception}))
    return [pipe.perceive(f.image, f.t) for f in frames]


def test_tracked_frames_match_full_detection_within_tolerance(sequence):
    # Tolerance: 0.5° on the vanishing point's direction and on θ_m. Measured on these 36 frames: at most 0.33°
    # on atan x_f and 0.30° on θ_m; over 120 frames of the same drive 0.33° and 1.45° (that frame's full
    # detection was itself 3.0° off the ground truth on one boundary and 1.4° on θ_m, the tracked one 0.05°
    # and 0.04°).
    cam, frames = sequence
    tracked = _run(cam, frames)
    detected = _run(cam, frames, tracking=False)
    n = 0
    for r, d, f in zip(tracked, detected, frames):
        assert r.features.valid and d.features.valid, f.t
        assert not d.tracked
        if not r.tracked:
            continue
        n += 1
        assert math.degrees(abs(math.atan(r.features.x_f) - math.atan(d.features.x_f))) < 0.5, f.t
        assert math.degrees(abs(r.features.theta_m - d.features.theta_m)) < 0.5, f.t
        # and against the ground truth
        assert math.degrees(abs(math.atan(r.features.x_f) - math.atan(f.truth.x_f))) < 1.0, f.t
    assert n >= 0.75 * len(frames)


def test_tracked_flag_and_timing_stages_are_exposed(sequence):
    cam, frames = sequence
    results = _run(cam, frames[:8])
    assert [r.tracked for r in results][:3] == [False, True, True]
    for r in results:
        stages = r.timings_ms
        assert isinstance(r.tracked, bool)
        if r.tracked:
            assert "track" in stages and "lsd" not in stages
            assert r.track_loss == "none"
        else:
            assert "lsd" in stages
        assert stages["total"] >= sum(v for k, v in stages.items() if k != "total") - 1e-6
    assert results[0].track_loss == "not_ready"


def test_tracking_is_off_by_default_and_can_be_switched_on():
    # off until the closed-loop batches are measured with it (line_tracker.hpp, docs/line-tracking.md)
    assert PerceptionParams().tracking is False
    p = PerceptionParams(tracking=True, tracking_revalidate_frames=5)
    assert p.tracking is True and p.tracking_revalidate_frames == 5


def test_a_cut_is_a_declared_loss_then_a_full_detection(sequence):
    cam, frames = render_sequence(n_frames=10, blank_frames=(5,))
    results = _run(cam, frames)
    assert results[4].tracked
    assert not results[5].tracked and results[5].track_loss == "vp_support"
    assert results[5].status == "no_vanishing_point"
    assert not results[6].tracked and results[6].features.valid
    assert results[7].tracked
