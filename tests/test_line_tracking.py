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
    # Tolerance: 0.5° on the vanishing point's direction and 1° on θ_m against the full detection, and 0.6° on
    # θ_m against the ground truth. Measured on these 36 frames: tracked vs detected at most 0.33° on atan x_f and
    # 0.55° on θ_m (at t = 0.667 s, where the detection is 0.42° off the truth and the tracked frame 0.13°);
    # tracked vs the truth at most 0.47° on θ_m. Over 120 frames of the same drive the detection was once 3.0°
    # off the ground truth on one boundary and 1.4° on θ_m, the tracked one 0.05° and 0.04°.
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
        assert math.degrees(abs(r.features.theta_m - d.features.theta_m)) < 1.0, f.t
        # and against the ground truth
        assert math.degrees(abs(math.atan(r.features.x_f) - math.atan(f.truth.x_f))) < 1.0, f.t
        assert math.degrees(abs(r.features.theta_m - f.truth.theta_m)) < 0.6, f.t
    assert n >= 0.75 * len(frames)


def test_tracked_flag_and_timing_stages_are_exposed(sequence):
    cam, frames = sequence
    results = _run(cam, frames[:8])
    # The first detection has nothing to continue (confirm_detection): the second is detected too, then tracked.
    assert [r.tracked for r in results][:4] == [False, False, True, True]
    assert results[1].track_loss == "unconfirmed" and "track" not in results[1].timings_ms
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


def test_tracking_is_on_by_default_everywhere_the_chair_is_built_and_can_be_switched_off():
    """One default (line_tracker.hpp): the core's, a chair YAML's camera.tracking, the simulator's Scenario, the
    batches' (evaluate, evaluate --faults) and the ROS node without a chair YAML (the core's) agree."""
    from wheelchair_vs.commands.evaluate import _default_tracking
    from wheelchair_vs.config import ChairConfig
    from wheelchair_vs.sim import Scenario
    from wheelchair_vs.sim.closed_loop import make_perception_params

    assert PerceptionParams().tracking is True
    assert ChairConfig().camera.tracking is True and ChairConfig().perception_params().tracking is True
    assert Scenario().tracking is True and make_perception_params().tracking is True and _default_tracking() is True
    p = PerceptionParams(tracking=False, tracking_revalidate_frames=5)
    assert p.tracking is False and p.tracking_revalidate_frames == 5
    assert make_perception_params(tracking=False).tracking is False


def test_a_cut_is_a_declared_loss_then_a_full_detection(sequence):
    cam, frames = render_sequence(n_frames=10, blank_frames=(5,))
    results = _run(cam, frames)
    assert results[4].tracked
    assert not results[5].tracked and results[5].track_loss == "vp_support"
    assert results[5].status == "no_vanishing_point"
    assert not results[6].tracked and results[6].features.valid and results[6].track_loss == "not_ready"
    # It follows a frame without features: confirmed by the next detection, tracked from there.
    assert not results[7].tracked and results[7].track_loss == "unconfirmed"
    assert results[8].tracked


def test_real_photographs_turned_into_rotation_sequences_are_tracked_as_accurately_as_detected():
    """yud-indoor's 14 photographs, each a 30-frame rotation sequence (still_sequence.py, real textures,
    exact truth): tracking holds on a good share of the frames left ok, and its frames are about as accurate
    as the full detection's on the same sequences (no tracked frame more than 5 deg off). Before the piece
    rule of the boundary re-measure (line_tracker.hpp) it held on 5 of the 14 photographs not at all."""
    from wheelchair_vs import perception_eval as ev
    from corridor_scene import shared_data

    root = shared_data("yud-indoor")
    off = [f for f in ev.evaluate_sequences(root, False) if f.status == "ok"]
    on = [f for f in ev.evaluate_sequences(root, True) if f.status == "ok"]
    tracked = [f for f in on if f.tracked]
    assert len(off) > 380 and len(on) > 380
    # Measured: 245 of 416 on 13 photographs (before the detection-frame offset, the boundary rate and the kept
    # line identities of line_tracker.hpp: 187 on 11).
    assert len(tracked) >= 0.5 * len(on), f"{len(tracked)} of {len(on)} tracked"
    assert len({f.image for f in tracked}) >= 13
    e_off = np.array([f.error_deg for f in off])
    e_trk = np.array([f.error_deg for f in tracked])
    assert e_trk.max() < 5.0
    assert np.median(e_trk) <= np.median(e_off) + 0.2, (np.median(e_trk), np.median(e_off))
    assert np.percentile(e_trk, 90) <= np.percentile(e_off, 90) + 0.5


def test_an_unchanged_frame_is_tracked_to_its_full_detections_own_point():
    """yud-indoor's photographs each shown twice (a still camera): the second frame is tracked, and to the very
    point the full detection of the first found (LineTracker::calibrate: the strips' offset from the detection
    is measured on the detection's own frame). Before, the strips' own point was taken: on 4 of the 14
    photographs the second frame was not tracked at all (vp_jump, boundary_support on an identical frame), and
    on the others it differed from the detection by up to 0.3 deg."""
    from wheelchair_vs import perception_eval as ev
    from corridor_scene import shared_data

    # Tracked from the first detection (confirm_detection off), whose filtered point is its measurement.
    frames = ev.evaluate_sequences(shared_data("yud-indoor"), True, PerceptionParams(tracking_confirm_detection=False),
                                   n_frames=2, pan_deg=0.0, tilt_deg=0.0)
    pairs = {}
    for f in frames:
        pairs.setdefault(f.image, []).append(f)
    assert len(pairs) == 14
    tracked = 0
    for image, (first, second) in pairs.items():
        assert first.status == "ok" and not first.tracked, image
        if not second.tracked:
            # not trackable: the strips along the detection's lines do not meet at its point, said by name
            assert second.track_loss in ("vp_jump", "vp_support", "boundary_lost", "boundary_support"), image
            continue
        tracked += 1
        assert second.status == "ok", image
        assert abs(second.error_deg - first.error_deg) < 1e-6, (image, first.error_deg, second.error_deg)
    assert tracked >= 13


def test_a_floor_edge_a_few_pixels_off_the_ray_is_tracked_through_camera_artifacts():
    """P1040863 of yud-indoor as a rotation sequence with camera artifacts (blur, exposure drift, noise, JPEG:
    still_sequence.CameraArtifacts): the strips' pieces of its left floor edge lie 2.1-2.5 px from the ray through
    the detection's point, so with a 2 px piece tolerance calibrate() lost that boundary on most detection frames:
    a chain of full detections followed (10 of 30 frames tracked), and since a lost boundary of two stays a line of
    the vanishing point (line_tracker.hpp), frames tracked with the other boundary alone, re-detected every third
    frame (10 tracked with both boundaries, 11 with one). With 3 px, the default, 22 are tracked with both. The
    tracked frames stay on the truth."""
    import json

    from corridor_scene import shared_data
    from wheelchair_vs import Camera
    from wheelchair_vs.perception_eval import photo_sequence, sequence_error_deg, yud_perception
    from wheelchair_vs.still_sequence import CameraArtifacts

    root = shared_data("yud-indoor")
    doc = json.loads((root / "ground_truth.json").read_text())
    item = next(i for i in doc["images"] if i["image"] == "P1040863.jpg")
    seq, vcam = photo_sequence(root, item, Camera.from_dict(doc), n_frames=30, artifacts=CameraArtifacts())

    def run(**kw):
        p = yud_perception(PerceptionParams(tracking=True, **kw))
        pipe = Pipeline(vcam, ControlParams.paper_defaults(), p)
        out = []  # (error, both boundaries tracked) of the tracked frames
        for k, frame in enumerate(seq.frames):
            r = pipe.perceive(frame, k / seq.fps)
            if r.tracked and r.status == "ok":
                f = r.features
                out.append((sequence_error_deg(seq, vcam, k, item, f.measured_vp_px), f.valid_left and f.valid_right))
        return out

    assert PerceptionParams().tracking_piece_fit_px == 3.0
    tracked = run()
    both = sum(b for _, b in tracked)
    assert both >= 18, f"{both} of 30 tracked with both boundaries"
    assert max(e for e, _ in tracked) < 2.0
    # the old tolerance: the left boundary lost on the detection frames
    assert sum(b for _, b in run(tracking_piece_fit_px=2.0)) <= 12


def test_every_timing_stage_has_a_frame_log_column_whichever_frame_comes_first(sequence, tmp_path):
    """frame_log.STAGES names every stage the pipeline times (perceive and step, tracked and detected frames),
    so a chair log whose first row is a full detection still has the tracked frames' ms_track, and a log
    whose first row had no frame still has the stage columns."""
    from wheelchair_vs.frame_log import STAGES, FrameLogger, read_log

    cam, frames = sequence
    results = _run(cam, frames[:8])
    pipe = Pipeline(cam, ControlParams.paper_defaults(), PerceptionParams(tracking=True))
    stepped = [pipe.step(f.image, t=f.t, u_op=0.3, omega_op=0.0) for f in frames[:4]]
    seen = {k for r in results + stepped for k in r.timings_ms}
    assert {"track", "lsd", "control", "total"} <= seen and seen <= set(STAGES)
    with FrameLogger(tmp_path / "log.csv") as log:
        log.write({"t": 0.0, "status": "no_frame"})  # a tick before the first frame: no timings
        for r in results:
            log.write({"t": 1.0, "status": r.status, **{f"ms_{k}": v for k, v in r.timings_ms.items()}})
    back = read_log(tmp_path / "log.csv")
    assert all(f"ms_{s}" in back for s in STAGES)
    tracked = np.array([False] + [r.tracked for r in results])
    assert tracked.any() and np.isfinite(back["ms_track"][tracked]).all()
    assert np.isnan(back["ms_lsd"][tracked]).all() and np.isfinite(back["ms_lsd"][1:][~tracked[1:]]).all()


def test_a_high_resolution_camera_is_perceived_at_the_working_width_and_tracks_as_at_640():
    """A 1280x960 camera (the simulator's lens, the same field of view) on the same drive: frames wider than
    PerceptionParams.working_width (640) are perceived through the camera resized to it, so the pixel
    thresholds tuned at 640 px hold: every frame valid, tracked about as often as at 640x480, the features as
    accurate, and the pixel outputs in the 1280 image's own pixels (the truth's vanishing point there)."""
    from wheelchair_vs.corridor_sequence import sequence_camera

    big = sequence_camera(1280, 960)
    cam, frames = render_sequence(n_frames=16, camera=big)
    pipe = Pipeline(cam, ControlParams.paper_defaults(), PerceptionParams(tracking=True))
    assert (pipe.camera.width, pipe.working_camera.width, pipe.working_camera.height) == (1280, 640, 480)
    assert pipe.working_camera.dist == pytest.approx(list(cam.dist))
    results = [pipe.perceive(f.image, f.t) for f in frames]
    small_cam, small_frames = render_sequence(n_frames=16)
    small = _run(small_cam, small_frames)
    assert all(r.features.valid for r in results)
    assert sum(r.tracked for r in results) >= sum(r.tracked for r in small) - 2
    for r, f in zip(results, frames):
        assert math.degrees(abs(math.atan(r.features.x_f) - math.atan(f.truth.x_f))) < 1.0, f.t
        assert math.degrees(abs(r.features.theta_m - f.truth.theta_m)) < 1.0, f.t
    # the vanishing point in the input (distorted) 1280 image: its own direction (x_f, y_f) projected by OpenCV
    # through the 1280 camera (the truth's lies within the 1 degree above: 12 px at this focal length)
    import cv2

    K = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1.0]])
    for r in results:
        px, _ = cv2.projectPoints(np.array([[r.features.x_f, r.features.y_f, 1.0]]), np.zeros(3), np.zeros(3), K,
                                  np.array(cam.dist, float))
        assert np.hypot(*(np.array(r.features.vp_px) - px.ravel())) < 0.5, (r.features.vp_px, px.ravel())
    with pytest.raises(Exception, match="working_width = 100"):
        Pipeline(cam, ControlParams.paper_defaults(), PerceptionParams(working_width=100))
    own = Pipeline(cam, ControlParams.paper_defaults(), PerceptionParams(working_width=0))
    assert own.working_camera.width == 1280
