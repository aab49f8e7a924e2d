"""still_sequence.py: a rotation sequence made from one photograph maps every direction where a turned camera
sees it (checked on a drawn dot, independently of the homography), and refuses a zoom that shows the border."""
import json

import numpy as np
import pytest

from wheelchair_vs import WheelchairVsError
from wheelchair_vs.still_sequence import CameraArtifacts, rotation_sequence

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


def test_artifacts_that_add_nothing_give_the_exact_sequence():
    img = _dot_image([0.12, -0.05, 1.0])
    exact = rotation_sequence(img, K, n_frames=4)
    none = rotation_sequence(img, K, n_frames=4, artifacts=CameraArtifacts(sub_poses=1, noise_dn=0.0,
                                                                         exposure_drift=0.0, jpeg_quality=0))
    for a, b in zip(exact.frames, none.frames):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(exact.rotations, none.rotations):
        np.testing.assert_allclose(a, b)


def test_motion_blur_is_the_mean_of_the_poses_over_the_exposure_and_the_truth_the_middle_one():
    d = np.array([0.12, -0.05, 1.0])
    img = _dot_image(d)
    a = CameraArtifacts(exposure_s=0.1, sub_poses=3, noise_dn=0.0, exposure_drift=0.0, jpeg_quality=0)
    blurred = rotation_sequence(img, K, n_frames=6, fps=15.0, artifacts=a)
    # the same motion sampled at 30 fps: frame 2k is t = k/15, frame 2k - 1 is 1/30 s earlier, and 3 poses over
    # 0.1 s ending at t are at t - 0.1, t - 0.05, t (independent of the implementation: 60 fps frames)
    fine = rotation_sequence(img, K, n_frames=6 * 4 + 1, fps=60.0)
    for k in range(1, 6):
        poses = [fine.frames[4 * k + j].astype(np.float32) for j in (-6, -3, 0)] if 4 * k >= 6 else None
        if poses is None:
            continue
        expected = np.clip(np.rint(np.mean(poses, axis=0)), 0, 255)
        assert np.abs(blurred.frames[k].astype(float) - expected).max() <= 1.0
        np.testing.assert_allclose(blurred.rotations[k], fine.rotations[4 * k - 3])
    # the blurred dot is longer than the sharp one along the pan (it moved 30 px in 2.5 deg)
    assert (blurred.frames[3] > 20).sum() > (fine.frames[12] > 20).sum()


def test_noise_exposure_and_codec_are_what_they_say():
    flat = np.full((480, 640), 100, np.uint8)
    a = CameraArtifacts(sub_poses=1, noise_dn=2.0, exposure_drift=0.15, exposure_period_s=9.0, jpeg_quality=0)
    seq = rotation_sequence(flat, K, n_frames=20, fps=15.0, artifacts=a)
    k = 17  # t = 17/15 s: gain 1 + 0.15 sin(2 pi t / 9)
    gain = 1.0 + 0.15 * np.sin(2 * np.pi * (k / 15.0) / 9.0)
    f = seq.frames[k].astype(float)
    assert f.mean() == pytest.approx(100.0 * gain, abs=0.05)
    assert f.std() == pytest.approx(2.0, rel=0.05)
    assert not np.array_equal(seq.frames[3], seq.frames[4])  # independent noise per frame
    # the codec: JPEG at quality 75 changes a sharp edge by a few grey levels (ringing), not more
    edge = np.zeros((480, 640), np.uint8)
    edge[:, 300:] = 200
    c = CameraArtifacts(sub_poses=1, noise_dn=0.0, exposure_drift=0.0, jpeg_quality=75)
    coded = rotation_sequence(edge, K, n_frames=2, artifacts=c).frames[0].astype(float)
    sharp = rotation_sequence(edge, K, n_frames=2).frames[0].astype(float)
    err = np.abs(coded - sharp)
    assert 0 < err.mean() < 3.0 and err.max() >= 2


@pytest.mark.parametrize("field,value", [("sub_poses", 0), ("noise_dn", -1.0), ("exposure_drift", 1.5),
                                         ("jpeg_quality", 101), ("exposure_s", float("nan"))])
def test_out_of_range_artifacts_are_refused_by_name(field, value):
    with pytest.raises(WheelchairVsError, match=f"{field} = {value}"):
        rotation_sequence(np.zeros((480, 640), np.uint8), K, n_frames=2, artifacts=CameraArtifacts(**{field: value}))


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


def test_sequences_with_camera_artifacts_are_other_frames_and_still_perceived():
    """eval-perception --sequences --artifacts: evaluate_sequences hands the artifacts to every frame (the errors
    differ from the exact frames'), and blur, noise, exposure and JPEG at the simulator's settings still leave
    the corridor of most yud-indoor photographs found within its accuracy."""
    import numpy as np

    from corridor_scene import shared_data
    from wheelchair_vs import perception_eval as ev
    from wheelchair_vs.still_sequence import CameraArtifacts

    root = shared_data("yud-indoor")
    exact = ev.evaluate_sequences(root, False, n_frames=2)
    art = ev.evaluate_sequences(root, False, n_frames=2, artifacts=CameraArtifacts())
    assert [(f.image, f.frame) for f in exact] == [(f.image, f.frame) for f in art]
    assert sum(abs(a.error_deg - b.error_deg) > 1e-6 for a, b in zip(exact, art)) >= 20  # other frames
    ok = [f.error_deg for f in art if f.status == "ok"]
    assert len(ok) >= 24, len(ok)  # of 28
    assert np.median(ok) < 1.0


def test_frame_to_frame_counts_jumps_between_consecutive_frames_of_one_photograph_only():
    import math

    from wheelchair_vs.perception_eval import SequenceFrame, frame_to_frame

    def fr(image, k, th_m, th_l=float("nan"), th_r=float("nan")):
        return SequenceFrame(image, k, False, False, True, 0.5, 1.0, theta_m=math.radians(th_m),
                             theta_l=math.radians(th_l), theta_r=math.radians(th_r))

    nan = float("nan")
    frames = [fr("a", 0, 10.0, 30.0), fr("a", 1, 11.0, 30.5), fr("a", 2, 15.0, 36.0),  # jumps 1, 4; 0.5, 5.5
              fr("b", 0, 40.0, 31.0),                                                    # another photograph
              fr("b", 2, 41.0, 31.0),                                                    # not consecutive
              fr("b", 3, nan, 31.2)]                                                     # no theta_m
    s = frame_to_frame(frames)
    assert s["theta_m_both_pairs"] == 0 and s["theta_m_both_jump_deg"] is None  # no frame has both boundaries
    # both boundaries in both frames: only those pairs count for theta_m_both (a lost boundary's jump is not one)
    two = [fr("c", 0, -30.0, 20.0, -50.0), fr("c", 1, -30.5, 20.2, -50.3), fr("c", 2, -10.0, 20.2),
           fr("c", 3, -31.0, 20.0, -50.5), fr("c", 4, -33.5, 20.0, -56.0)]
    t = frame_to_frame(two)
    assert t["theta_m_pairs"] == 4 and t["theta_m_both_pairs"] == 2
    assert t["theta_m_both_jump_deg"]["median"] == pytest.approx(1.5)  # 0.5 and 2.5
    assert t["theta_m_both_jumps_over"] == 0 and t["theta_m_jumps_over"] == 2  # the two jumps via frame 2
    assert s["theta_m_pairs"] == 2
    assert s["theta_m_jump_deg"]["median"] == pytest.approx(2.5)
    assert s["theta_m_jump_deg"]["max"] == pytest.approx(4.0)
    assert s["theta_m_jumps_over"] == 1
    assert (s["boundary_pairs"], s["boundary_changes_over"]) == (3, 1)
    assert frame_to_frame([])["theta_m_jump_deg"] is None


def test_tracking_holds_the_boundaries_that_a_detection_every_frame_swaps():
    """On real textures a full detection on every frame often picks another of the scene's floor-parallel
    lines for a boundary (a skirting's top or foot, a carpet border), and theta_m jumps with it; tracking keeps
    each boundary's identity. Measured on yud-indoor's 14 photographs x 30 frames: a boundary changed by more
    than 3 deg between consecutive frames in 231 of 614 pairs with detection on every frame, in 80 of 616 with
    tracking; |d theta_m| median 4.75 deg against 0.62 deg (before the boundary hysteresis and the tracker's
    confirm_detection). Here, 12 frames, with both (2026-12-22): swaps 48 of 240 pairs detected, 25 of 249 tracked
    (19 of 235 without confirm_detection, which tracks from the first detection), median 1.32 against 0.66 deg."""
    from corridor_scene import shared_data
    from wheelchair_vs import perception_eval as ev

    root = shared_data("yud-indoor")
    off = ev.frame_to_frame(ev.evaluate_sequences(root, False, n_frames=12))
    on = ev.frame_to_frame(ev.evaluate_sequences(root, True, n_frames=12))
    assert off["boundary_pairs"] > 200 and on["boundary_pairs"] > 200
    assert on["boundary_changes_over"] < 0.6 * off["boundary_changes_over"], (on, off)
    assert on["theta_m_jump_deg"]["median"] < 0.6 * off["theta_m_jump_deg"]["median"], (on, off)


def test_the_boundary_hysteresis_halves_the_swaps_of_a_detection_every_frame():
    """BoundaryParams.hold_gain (PerceptionParams.boundary_hold_gain, a chair YAML's camera.boundary_hold): a full
    detection prefers the floor-parallel line nearest the last frame's boundary. Measured on the tuning
    photographs' sequences (yud-indoor and yud-more's tuning half, 30 frames): swaps 363 / 249 / 203 of 909 pairs
    with gain 0 / 1 / 3, the vanishing point unchanged; here yud-indoor, 12 frames. On by default (gain 3)."""
    from corridor_scene import shared_data
    from wheelchair_vs import PerceptionParams
    from wheelchair_vs import perception_eval as ev

    root = shared_data("yud-indoor")
    off = ev.evaluate_sequences(root, False, PerceptionParams(boundary_hold_gain=0.0), n_frames=12)
    held = ev.evaluate_sequences(root, False, n_frames=12)  # the default: gain 3
    a, b = ev.frame_to_frame(off), ev.frame_to_frame(held)
    assert b["boundary_changes_over"] < 0.7 * a["boundary_changes_over"], (a, b)
    assert [f.error_deg for f in off] == [f.error_deg for f in held]  # the point does not depend on it


def test_eval_perception_hands_the_boundary_hold_to_every_sequence_and_refuses_a_bad_gain(tmp_path, monkeypatch,
                                                                                          capsys):
    """eval-perception --boundary-hold G: the rotation sequences are perceived with that hysteresis (the chair
    YAML's camera.boundary_hold); a gain outside [0, 100] is one clear error naming it."""
    from wheelchair_vs import perception_eval as ev
    from wheelchair_vs.cli import main

    labelled = {"camera": {"width": 640, "height": 480, "fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0},
                "images": [{"image": "a.jpg", "forward_direction_camera": [0.0, 0.0, 1.0]}]}
    for name in ("yud-indoor", "yud-more"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "ground_truth.json").write_text(json.dumps(labelled))
    gains = []
    monkeypatch.setattr(ev, "evaluate_yud", lambda root, p=None, halves=False, label="tuning": [])
    monkeypatch.setattr(ev, "evaluate_sequences",
                        lambda root, tracking, p=None, **kw: gains.append(p.boundary_hold_gain) or [])
    args = ["eval-perception", "--data", str(tmp_path), "--no-peer", "--no-synthetic", "--sequences", "--json"]
    assert main(args + ["--boundary-hold", "3"]) == 0
    assert gains == [3.0] * 8  # (off, on) x (yud-indoor, yud-more), in frame and out of frame
    doc = json.loads(capsys.readouterr().out)
    assert doc["sequences"]["boundary_hold"] == 3.0
    for bad in ("-1", "nan", "101"):
        assert main(args + ["--boundary-hold", bad]) == 2
        err = capsys.readouterr().err
        assert "--boundary-hold" in err and len(err.strip().splitlines()) == 1


def test_a_photograph_seen_through_a_distorted_camera_cannot_be_turned_into_a_sequence(tmp_path):
    """photo_sequence (evaluate_sequences' per-photograph step) warps the photograph as a pinhole image: a camera
    with lens distortion is refused, with its coefficients named, before the image is read."""
    from wheelchair_vs import Camera
    from wheelchair_vs import perception_eval as ev

    cam = Camera(640, 480, 600.0, 600.0, 320.0, 240.0, [-0.25, 0.07, 0.0, 0.0, 0.0])
    with pytest.raises(WheelchairVsError, match=r"undistorted camera \(distortion .*-0\.25"):
        ev.photo_sequence(tmp_path, {"image": "missing.jpg"}, cam)


def test_the_sequence_summary_names_the_photographs_its_wrong_frames_come_from(capsys):
    """eval-perception --sequences: which photographs the confident wrong frames (ok, > 5 deg) come from, most
    first, in the JSON and the printed table; a wrong frame the checks refused and a right frame are not counted."""
    from wheelchair_vs.commands.eval_perception import print_sequences, sequence_summary
    from wheelchair_vs.perception_eval import SequenceFrame

    def fr(image, k, err, status="ok"):
        return SequenceFrame(image, k, True, False, True, err, 1.0, status)

    frames = [fr("A.jpg", 0, 7.0), fr("B.jpg", 0, 6.0), fr("B.jpg", 1, 12.0), fr("B.jpg", 2, 1.0),
              fr("B.jpg", 3, 30.0, "not_a_corridor"), fr("C.jpg", 0, 0.5)]
    s = sequence_summary(frames)
    assert s["wrong_by_image"] == {"B.jpg": 2, "A.jpg": 1}
    assert list(s["wrong_by_image"]) == ["B.jpg", "A.jpg"]
    assert s["ok_all"]["wrong_ok"] == sum(s["wrong_by_image"].values()) == 3
    print_sequences({"off": s, "on": s})
    assert "tracking on  ok but > 5 deg, by photograph: B.jpg 2, A.jpg 1" in capsys.readouterr().out


def test_an_upscaled_photograph_is_a_higher_resolution_camera_of_the_same_scene_perceived_alike():
    """photo_sequence(upscale=2): 1280x960 frames seen through the photograph's camera resized alike (the truth's
    direction projects where the frame shows it, the same place in the scene as at 640x480), and
    evaluate_sequences on them (the pipeline perceiving at its working width) answers as at the photograph's
    own size: same statuses on most frames, errors within half a degree. An upscale below 1 is refused."""
    import json

    from corridor_scene import shared_data
    from wheelchair_vs import perception_eval as ev
    from wheelchair_vs.camera import Camera

    root = shared_data("yud-indoor")
    doc = json.loads((root / "ground_truth.json").read_text())
    cam = Camera.from_dict(doc, source=root / "ground_truth.json")
    item = sorted(doc["images"], key=lambda i: i["image"])[0]
    small, vsmall = ev.photo_sequence(root, item, cam, n_frames=3)
    big, vbig = ev.photo_sequence(root, item, cam, n_frames=3, upscale=2.0)
    assert big.frames[0].shape[:2] == (960, 1280) and (vbig.width, vbig.height) == (1280, 960)
    assert vbig.fx == pytest.approx(2 * vsmall.fx) and vbig.cx + 0.5 == pytest.approx(2 * (vsmall.cx + 0.5))
    d = big.direction(1, item["forward_direction_camera"])
    u_big, u_small = vbig.cx + vbig.fx * d[0] / d[2], vsmall.cx + vsmall.fx * d[0] / d[2]
    assert u_big + 0.5 == pytest.approx(2 * (u_small + 0.5))
    a = ev.evaluate_sequences(root, True, n_frames=6)
    b = ev.evaluate_sequences(root, True, n_frames=6, upscale=2.0)
    assert len(a) == len(b) == 6 * len(doc["images"])
    same = [(x, y) for x, y in zip(a, b) if x.status == y.status == "ok"]
    assert len(same) >= 0.8 * sum(x.status == "ok" for x in a)
    assert np.median([abs(x.error_deg - y.error_deg) for x, y in same]) < 0.5
    with pytest.raises(WheelchairVsError, match="upscale = 0.5"):
        ev.photo_sequence(root, item, cam, n_frames=3, upscale=0.5)
