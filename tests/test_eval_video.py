"""``wheelchair-vs eval-video``: the perception's stability on a sequence (issue 13), on short rendered sequences
written with cv2.VideoWriter (and as PNG folders) and on the two real CMU corridor frames."""
import csv
import json
import math
import shutil
import subprocess
import sys
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from corridor_scene import shared_data
from wheelchair_vs.commands import eval_video

STATIC_FRAMES, PAN_FRAMES = 30, 40


def _eval_video(*args):
    return subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "eval-video", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def _json(p):
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def static(tmp_path_factory):
    """A camera standing still: rendered, written to an .avi (MJPG) and, lossless, to a PNG folder."""
    d = tmp_path_factory.mktemp("static")
    p = _eval_video("--simulate", "--tracking", "on", "--motion", "static", "--frames", STATIC_FRAMES,
                    "--out-video", d / "static.avi",
                    "--out-frames", d / "png", "--json", "--csv", d / "static.csv")
    return SimpleNamespace(dir=d, report=_json(p), video=d / "static.avi", png=d / "png",
                           camera=d / "static.avi.camera.yaml", truth=d / "static.avi.truth.csv")


@pytest.fixture(scope="module")
def pan(tmp_path_factory):
    """A camera turning at 0.1 rad/s: the vanishing point moves sideways by a known amount per frame."""
    d = tmp_path_factory.mktemp("pan")
    p = _eval_video("--simulate", "--motion", "pan", "--frames", PAN_FRAMES, "--out-video", d / "pan.mp4", "--json")
    return SimpleNamespace(report=_json(p), truth=d / "pan.mp4.truth.csv")


def _counts_match(report, frames):
    assert report["frames"] == frames
    assert report["source"]["frames_read"] == frames
    assert sum(report["status"].values()) == frames
    for key in ("vp", "left", "right", "both", "features"):
        assert 0 <= report["validity"][key]["frames"] <= frames
    assert report["timing_ms"]["total"]["frames"] == frames


def test_simulate_writes_video_camera_and_truth_and_its_counts_match_the_frames(static):
    r = static.report
    _counts_match(r, STATIC_FRAMES)
    assert r["source"]["kind"] == "video" and r["source"]["frames_announced"] == STATIC_FRAMES
    cap = cv2.VideoCapture(str(static.video))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == STATIC_FRAMES
    cap.release()
    assert len(list(static.png.glob("frame_*.png"))) == STATIC_FRAMES
    assert len(_read_csv(static.truth)) == STATIC_FRAMES
    assert r["validity"]["vp"]["share"] >= 0.9
    assert list(r["timing_ms"])[-1] == "total" and "lsd" in r["timing_ms"]
    # With --tracking on the pipeline tracks its lines between full detections: both kinds are counted.
    assert r["tracking"]["indicator"] == "result.tracked"
    assert r["tracking"]["tracked"] + r["tracking"]["detected"] == STATIC_FRAMES
    assert r["tracking"]["tracked"] >= 0.5 * STATIC_FRAMES and r["tracking"]["detected"] >= 1


def test_the_speed_is_the_whole_step_against_opencvs_lsd_alone_on_the_same_frames(static):
    sp = static.report["speed"]
    assert sp["threads"] == 1 and sp["tracking"] is True
    assert sp["lsd_frames"] == STATIC_FRAMES  # LSD alone timed on every evaluated frame
    rows = _read_csv(static.dir / "static.csv")
    lsd = np.array([float(row["lsd_alone_ms"]) for row in rows])
    total = np.array([float(row["ms_total"]) for row in rows])
    assert (lsd > 0).all()
    # the figures are the per-frame columns' medians (written to 6 significant digits) and their ratio
    assert sp["opencv_lsd_alone_ms"]["median"] == pytest.approx(float(np.median(lsd)), rel=1e-4)
    assert sp["total_ms"]["median"] == pytest.approx(float(np.median(total)), rel=1e-4)
    assert sp["total_over_lsd_alone"] == pytest.approx(np.median(total) / np.median(lsd), rel=1e-3)
    # LSD on the whole 640x480 frame costs more than a step that mostly tracks
    assert sp["total_over_lsd_alone"] < 1.0
    assert sp["targets"] == {"total_median_ms": 3.0, "total_over_lsd_alone": 0.15}


def test_without_the_baseline_no_lsd_is_timed_and_the_text_says_so(static):
    p = _eval_video(static.video, "--camera", static.camera, "--max-frames", 5, "--no-lsd-baseline")
    assert p.returncode == 0, p.stderr
    assert "LSD alone not timed: --no-lsd-baseline" in p.stdout
    r = _json(_eval_video(static.video, "--camera", static.camera, "--max-frames", 5, "--no-lsd-baseline",
                          "--json"))
    assert r["speed"]["lsd_frames"] == 0 and r["speed"]["total_over_lsd_alone"] is None
    assert r["speed"]["tracking"] is True  # the default chair: tracking on


def test_a_static_camera_has_small_jitter(static):
    j = static.report["jitter"]
    assert j["x_f"]["pairs"] >= STATIC_FRAMES - 3
    assert j["x_f"]["median"] < 0.003 and j["x_f"]["p90"] < 0.01       # 0.003 normalized ≈ 1 px at f = 349 px
    assert j["vp_px"]["median"] < 1.5 and j["vp_px"]["p90"] < 4.0
    assert static.report["truth"]["jitter"]["x_f"]["median"] == pytest.approx(0.0, abs=1e-9)


def test_a_turning_camera_moves_the_vp_by_the_ground_truth_change_and_detrending_removes_it(pan):
    rows = _read_csv(pan.truth)
    yaw = np.array([float(r["yaw"]) for r in rows])
    gt = np.array([float(r["x_f"]) for r in rows])
    assert gt == pytest.approx(np.tan(yaw), abs=1e-6)  # the truth is the level camera's tan(yaw)
    true_step = float(np.median(np.abs(np.diff(gt))))
    assert true_step == pytest.approx(0.1 / 15.0, rel=0.1)  # 0.1 rad/s at 15 fps
    j = pan.report["jitter"]["x_f"]
    assert j["pairs"] >= PAN_FRAMES - 3
    assert j["median"] == pytest.approx(true_step, rel=0.15)
    assert j["detrended_median"] < 0.25 * true_step
    assert pan.report["truth"]["jitter"]["x_f"]["median"] == pytest.approx(true_step, rel=1e-6)


def test_a_video_written_with_videowriter_and_the_png_folder_give_one_csv_row_per_frame(static, tmp_path):
    mp4 = tmp_path / "static.mp4"
    files = sorted(static.png.glob("frame_*.png"))
    writer = cv2.VideoWriter(str(mp4), cv2.VideoWriter_fourcc(*"mp4v"), 15.0, (640, 480))
    for f in files:
        writer.write(cv2.cvtColor(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR))
    writer.release()
    r = _json(_eval_video(mp4, "--camera", static.camera, "--json", "--csv", tmp_path / "mp4.csv"))
    _counts_match(r, STATIC_FRAMES)
    rows = _read_csv(tmp_path / "mp4.csv")
    assert [int(row["frame"]) for row in rows] == list(range(STATIC_FRAMES))
    assert {"status", "x_f", "vp_u", "vp_v", "valid_left", "valid_right", "ms_total"} <= set(rows[0])
    assert r["jitter"]["x_f"]["median"] < 0.003
    assert len(_read_csv(static.dir / "static.csv")) == STATIC_FRAMES  # the --simulate run's own CSV


def test_an_unreadable_image_of_a_folder_is_counted_and_skipped_and_overlays_every_nth(static, tmp_path):
    folder = tmp_path / "frames"
    shutil.copytree(static.png, folder)
    cut = folder / "frame_000005.png"
    cut.write_bytes(cut.read_bytes()[:2000])  # a PNG without its IEND chunk
    p = _eval_video(folder, "--camera", static.camera, "--overlay", tmp_path / "ov", "--overlay-every", 10,
                    "--csv", tmp_path / "f.csv")
    assert p.returncode == 0, p.stderr
    assert f"frames: {STATIC_FRAMES - 1} evaluated, 1 unreadable skipped" in p.stdout
    assert "frame_000005.png" in p.stdout
    assert "tracking (result.tracked): " in p.stdout
    assert len(_read_csv(tmp_path / "f.csv")) == STATIC_FRAMES - 1
    overlays = sorted(x.name for x in (tmp_path / "ov").iterdir())
    assert overlays == ["frame_000000.png", "frame_000010.png", "frame_000020.png"]
    img = cv2.imread(str(tmp_path / "ov" / overlays[1]))
    assert img.shape == (480, 640, 3)


@pytest.mark.parametrize("case", ["missing", "truncated", "not_a_video"])
def test_a_missing_or_truncated_video_is_one_line_naming_it_and_exit_2(static, tmp_path, case):
    bad = tmp_path / f"{case}.avi"
    data = static.video.read_bytes()
    if case == "truncated":
        bad.write_bytes(data[: len(data) // 2])
    elif case == "not_a_video":
        bad.write_bytes(data[:3000])
    p = _eval_video(bad, "--camera", static.camera)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    error = [line for line in p.stderr.splitlines() if line.startswith("wheelchair-vs eval-video: error:")]
    assert len(error) == 1 and str(bad) in error[0], p.stderr
    if case == "truncated":
        assert f"of the {STATIC_FRAMES} frames" in error[0] and "truncated" in error[0]


def test_a_calibration_of_another_size_is_refused_naming_it(static, tmp_path):
    cam = tmp_path / "small.json"
    cam.write_text(json.dumps({"width": 320, "height": 240, "fx": 175.0, "fy": 175.0, "cx": 160.0, "cy": 120.0}))
    p = _eval_video(static.video, "--camera", cam)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert str(cam) in p.stderr and "640x480" in p.stderr and "320x240" in p.stderr


def test_the_two_real_cmu_frames_as_a_folder(tmp_path):
    cmu = shared_data("cmu-corridor")
    folder = tmp_path / "cmu"
    folder.mkdir()
    for name in ("rgb_0115.png", "rgb_0185.png"):
        shutil.copy(cmu / name, folder / name)
    r = _json(_eval_video(folder, "--camera", cmu / "ground_truth.json", "--json"))
    _counts_match(r, 2)
    assert r["source"]["kind"] == "folder"
    # 0115 looks down the corridor (ok, both walls); 0185 faces a wall 62 deg to the side of its view, which the
    # integrity checks refuse (not_a_corridor: no valid vanishing point, docs/perception-integrity.md)
    assert r["validity"]["vp"]["frames"] == 1
    assert r["validity"]["both"]["frames"] >= 1
    assert r["status"].get("ok") == 1 and r["status"].get("not_a_corridor") == 1, r["status"]
    assert r["jitter"]["x_f"]["pairs"] == 0  # no two consecutive frames with a vanishing point


def _fake(index, x_f, status="ok", **extra):
    f = SimpleNamespace(valid_vp=True, valid_left=True, valid_right=status == "ok", valid=True, x_f=x_f, y_f=0.0,
                        vp_px=(320 + 349 * x_f, 240.0), theta_m=-0.4, confidence=0.8, width_m=None)
    timings = extra.pop("timings", {"lsd": 8.0, "total": 9.0})
    return eval_video.frame_row(index, index / 15.0, None,
                                SimpleNamespace(features=f, status=status, timings_ms=timings, **extra))


def test_status_strings_are_counted_as_the_pipeline_names_them_and_tracking_is_counted_apart():
    rows = [_fake(0, 0.0), _fake(1, 0.0, tracked=True, timings={"track": 1.0, "total": 1.5}),
            _fake(2, 0.0, status="lost_track", tracked=False)]
    r = eval_video.summarize(rows)
    assert r["status"] == {"ok": 2, "lost_track": 1}
    assert r["tracking"]["indicator"] == "result.tracked"
    assert (r["tracking"]["tracked"], r["tracking"]["detected"]) == (1, 2)
    assert r["tracking"]["total_ms_tracked"]["median"] == 1.5
    assert r["timing_ms"]["track"]["frames"] == 1 and r["timing_ms"]["lsd"]["frames"] == 2
    stage = eval_video.summarize([_fake(0, 0.0, timings={"track": 1.0, "total": 1.0})])["tracking"]
    assert stage["indicator"].startswith("timings_ms['track']") and stage["tracked"] == 1


def test_detrended_jitter_removes_a_steady_turn_and_keeps_the_noise():
    rng = np.random.default_rng(1)
    k = np.arange(60)
    noise = rng.normal(0.0, 0.001, k.size)
    j = eval_video.jitter(k, 0.01 * k + noise, window=9)
    assert j["median"] == pytest.approx(0.01, rel=0.15)
    assert j["detrended_median"] < 0.003
    still = eval_video.jitter(k, noise, window=9)
    assert j["detrended_median"] == pytest.approx(still["detrended_median"], rel=0.3)
    gap = eval_video.jitter(np.r_[0:10, 20:30], np.r_[np.zeros(10), np.ones(10)], window=9)
    assert gap["pairs"] == 18 and gap["median"] == 0.0  # the jump across the gap is no pair
    assert not math.isnan(gap["p90"])


def test_footage_without_a_calibration_runs_with_an_assumed_field_of_view(tmp_path):
    """--hfov DEG: a pinhole of that field of view at the frames' size, centred, no distortion. On YUD photographs
    (undistorted; the true principal point 12 px left of the centre) the assumed camera of the true field of view
    gives the calibrated statuses, and x_f within that offset, 12.4 / fx = 0.018."""
    yud = shared_data("yud-indoor")
    doc = json.loads((yud / "ground_truth.json").read_text())["camera"]
    folder = tmp_path / "yud"
    folder.mkdir()
    for name in ("P1020816.jpg", "P1040801.jpg", "P1080062.jpg"):
        (folder / name).symlink_to(yud / name)
    hfov = math.degrees(2.0 * math.atan(doc["width"] / (2.0 * doc["fx"])))
    calibrated = _json(_eval_video(folder, "--camera", yud / "ground_truth.json", "--tracking", "off", "--json",
                                   "--csv", tmp_path / "cal.csv", "--no-lsd-baseline"))
    assumed = _json(_eval_video(folder, "--hfov", f"{hfov:.4f}", "--tracking", "off", "--json",
                                "--csv", tmp_path / "fov.csv", "--no-lsd-baseline"))
    assert assumed["source"]["camera"].startswith("assumed (--hfov ") and "no distortion" in assumed["source"]["camera"]
    assert (assumed["source"]["width"], assumed["source"]["height"]) == (640, 480)
    assert assumed["status"] == calibrated["status"]
    for a, c in zip(_read_csv(tmp_path / "fov.csv"), _read_csv(tmp_path / "cal.csv")):
        if c["status"] == "ok":
            assert abs(float(a["x_f"]) - float(c["x_f"])) < 0.025, (a, c)
    # refused, naming the value: out of range, with --camera, and no calibration at all
    for extra, words in ((["--hfov", "200"], "--hfov = 200.0 deg"),
                         (["--hfov", "60", "--camera", str(yud / "ground_truth.json")], "not both"),
                         ([], "--hfov DEG to assume one")):
        p = _eval_video(folder, *extra)
        assert p.returncode == 2 and "Traceback" not in p.stderr and words in p.stderr, p.stderr


def test_the_width_check_follows_what_is_known_of_the_footage(tmp_path):
    """Footage of unknown camera height and corridor width (a hand-held YUD photograph turned into 20 frames of a
    panning camera, still_sequence): without --config the width check is off and the report says why; with
    --width-check on the default chair's numbers refuse its frames (inconsistent_width). A simulated sequence
    keeps it on: its chair and corridor are the default chair's."""
    from wheelchair_vs import Camera
    from wheelchair_vs.camera import camera_info_yaml
    from wheelchair_vs.perception_eval import photo_sequence

    yud = shared_data("yud-indoor")
    doc = json.loads((yud / "ground_truth.json").read_text())
    item = next(i for i in doc["images"] if i["image"] == "P1040843.jpg")
    seq, vcam = photo_sequence(yud, item, Camera.from_dict(doc), n_frames=20)
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, frame in enumerate(seq.frames):
        assert cv2.imwrite(str(folder / f"f_{k:03d}.png"), frame)
    cam = tmp_path / "camera.yaml"
    cam.write_text(camera_info_yaml(vcam))
    off = _json(_eval_video(folder, "--camera", cam, "--json", "--no-lsd-baseline"))
    assert off["width_check"]["on"] is False and "no --config" in off["width_check"]["why"]
    assert "inconsistent_width" not in off["status"] and off["status"].get("ok", 0) >= 15, off["status"]
    on = _json(_eval_video(folder, "--camera", cam, "--json", "--no-lsd-baseline", "--width-check", "on"))
    assert on["width_check"]["on"] is True
    assert on["status"].get("inconsistent_width", 0) >= 10, on["status"]
    text = _eval_video(folder, "--camera", cam, "--no-lsd-baseline")
    assert "width check: off: no --config" in text.stdout


def test_a_simulated_sequence_is_checked_against_its_own_chair(static):
    assert static.report["width_check"]["on"] is True and "simulated" in static.report["width_check"]["why"]
