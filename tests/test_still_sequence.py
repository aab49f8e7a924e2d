"""still_sequence.py: a rotation sequence made from one photograph maps every direction where a turned camera
sees it (checked on a drawn dot, independently of the homography), and refuses a zoom that shows the border."""
import numpy as np
import pytest

from wheelchair_vs import WheelchairVsError
from wheelchair_vs.still_sequence import rotation_sequence

K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])


def _dot_image(d):
    """A dark 640x480 photograph with a bright Gaussian dot where direction d projects."""
    p = K @ (np.asarray(d, float) / d[2])
    v, u = np.mgrid[0:480, 0:640]
    img = 255.0 * np.exp(-((u - p[0]) ** 2 + (v - p[1]) ** 2) / (2 * 2.0 ** 2))
    return img.astype(np.uint8)


def test_a_direction_is_seen_where_the_turned_camera_projects_it():
    d = np.array([0.12, -0.05, 1.0])
    seq = rotation_sequence(_dot_image(d), K, n_frames=12, pan_deg=2.5, tilt_deg=0.7)
    assert len(seq.frames) == 12 and seq.K[0, 0] == pytest.approx(1.15 * 600.0)
    moved = 0.0
    for k, frame in enumerate(seq.frames):
        # the dot's intensity-weighted centre in frame k
        v, u = np.mgrid[0:480, 0:640]
        w = frame.astype(float) ** 2
        found = np.array([(u * w).sum() / w.sum(), (v * w).sum() / w.sum()])
        # where a camera of intrinsics K' turned by R_k sees d: K' (R_k^T d), built from the rotation alone
        dk = seq.rotations[k].T @ d
        expected = (seq.K @ (dk / dk[2]))[:2]
        assert np.linalg.norm(found - expected) < 0.3, (k, found, expected)
        np.testing.assert_allclose(seq.direction(k, d), dk)
        moved = max(moved, np.linalg.norm(expected - (seq.K @ (d / d[2]))[:2]))
    assert moved > 20.0  # the camera did turn (2.5 deg at f' = 690 px is 30 px)


def test_a_zoom_that_shows_the_border_is_refused_by_name():
    with pytest.raises(WheelchairVsError, match="leaves the photograph"):
        rotation_sequence(np.zeros((480, 640), np.uint8), K, n_frames=5, pan_deg=6.0, zoom=1.0)
    with pytest.raises(WheelchairVsError, match="zoom = 0.5"):
        rotation_sequence(np.zeros((480, 640), np.uint8), K, zoom=0.5)


def test_sequences_of_the_out_of_frame_photographs_only_and_a_still_camera():
    """evaluate_sequences' selection (what eval-perception --sequences reports apart) and its motion arguments."""
    import json

    from corridor_scene import shared_data
    from wheelchair_vs import perception_eval as ev

    root = shared_data("yud-more")
    out = {i["image"] for i in json.loads((root / "ground_truth.json").read_text())["images"]
           if not i.get("forward_in_frame", True)}
    frames = ev.evaluate_sequences(root, False, n_frames=2, in_frame_only=False, out_of_frame_only=True,
                                   pan_deg=0.0, tilt_deg=0.0)
    assert {f.image for f in frames} == out and len(frames) == 2 * len(out) == 80
    # a still camera: both frames of a photograph are the same image, so the same answer
    by = {}
    for f in frames:
        by.setdefault(f.image, []).append(f)
    assert all(a.status == b.status and abs(a.error_deg - b.error_deg) < 0.5 for a, b in by.values())


def test_sequences_time_opencvs_lsd_alone_on_the_same_frames_and_summarise_the_speed():
    """eval-perception --sequences' speed line (issue 13's "<= 0.15 of OpenCV's LSD alone on the same frames in
    the same run"): with lsd_baseline every frame carries the LSD time, without it none does; sequence_speed
    gives per set and over all the median step, the median LSD time and their ratio."""
    import math

    import numpy as np

    from corridor_scene import shared_data
    from wheelchair_vs import perception_eval as ev
    from wheelchair_vs.commands.eval_perception import sequence_speed

    root = shared_data("yud-indoor")
    with_lsd = ev.evaluate_sequences(root, True, n_frames=3, lsd_baseline=True)
    without = ev.evaluate_sequences(root, True, n_frames=3)
    assert len(with_lsd) == len(without) == 42
    assert all(math.isfinite(f.lsd_ms) and f.lsd_ms > 0 for f in with_lsd)
    assert all(math.isnan(f.lsd_ms) for f in without)
    s = sequence_speed({"yud-indoor": with_lsd})
    assert set(s) == {"yud-indoor", "all"} and s["all"]["frames"] == 42
    m = s["yud-indoor"]
    assert m["median_ms_every_frame"] == np.median([f.ms for f in with_lsd])
    assert m["lsd_alone_median_ms"] == np.median([f.lsd_ms for f in with_lsd])
    assert m["ratio"] == m["median_ms_every_frame"] / m["lsd_alone_median_ms"]
    assert m["tracked"] == sum(f.tracked for f in with_lsd) > 0
    assert sequence_speed({"yud-indoor": without})["yud-indoor"]["ratio"] is None
