"""Offline replay on an image folder and a video of the real photographs: log columns and values, overlay MP4,
plots; and the offline tools never import ROS."""
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from wheelchair_vs import Camera, ControlParams, Pipeline
from wheelchair_vs.frame_log import read_log

from shared_data import DATA, require
REQUIRED = ["t", "vp_u", "vp_v", "x_f", "theta_m", "valid_vp", "valid_left", "valid_right", "h_xf", "h_thetam",
            "u_op", "omega_op", "u", "omega", "f_x", "f_y", "u_c", "omega_c"]


def yud() -> Path:
    path = DATA / "yud-indoor"
    require(path / "ground_truth.json")
    return path


def replay(*args):
    return subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", *map(str, args)],
                          capture_output=True, text=True)


@pytest.fixture(scope="module")
def folder_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay_folder")
    res = replay(yud(), "--camera", yud() / "ground_truth.json", "--out", out, "--fps", 5, "--u-op", 0.25,
                 "--omega-op", 0.05)
    assert res.returncode == 0, res.stderr
    return out, res


def test_replay_of_an_image_folder_writes_log_overlay_and_plots(folder_run):
    out, res = folder_run
    log = read_log(out / "log.csv")
    for col in REQUIRED:
        assert col in log, col
    assert any(c.startswith("ms_") for c in log)  # stage timings
    assert len(log["t"]) == 14
    assert np.allclose(log["t"], np.arange(14) / 5.0)
    assert set(np.unique(log["valid_vp"])) <= {0.0, 1.0} and set(np.unique(log["valid_left"])) <= {0.0, 1.0}
    ok = log["valid_vp"] == 1
    assert ok.sum() >= 10
    assert np.all((log["vp_u"][ok] > -2000) & (log["vp_u"][ok] < 2640))  # pixels, not normalized
    assert np.all(log["u_op"] == 0.25) and np.all(log["omega_op"] == 0.05)  # the constant command option
    reader = cv2.VideoCapture(str(out / "overlay.mp4"))
    n = 0
    while True:
        ok_read, frame = reader.read()
        if not ok_read:
            break
        assert frame.shape == (480, 640, 3)
        n += 1
    assert n == 14
    for name in ("features.png", "force.png", "velocities.png", "correction.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert "14/14" in res.stderr  # the progress bar ran to the end
    assert "14 frames" in res.stdout


def test_replay_log_holds_exactly_what_the_pipeline_computed(folder_run):
    out, _ = folder_run
    log = read_log(out / "log.csv")
    # without --config the replay uses the documented default chair (config.default_control_params)
    from wheelchair_vs.config import default_control_params

    pipe = Pipeline(Camera.from_file(str(yud() / "ground_truth.json")), default_control_params())
    for i, path in enumerate(sorted(yud().glob("*.jpg"))):
        res = pipe.step(cv2.imread(str(path)), t=i / 5.0, u_op=0.25, omega_op=0.05)
        f = res.features
        assert log["valid_vp"][i] == float(f.valid_vp)
        if f.valid_vp:
            assert (log["vp_u"][i], log["vp_v"][i]) == pytest.approx(tuple(f.vp_px), abs=1e-9)
            assert log["x_f"][i] == pytest.approx(f.x_f, abs=1e-12)
        assert (log["h_xf"][i], log["h_thetam"][i]) == pytest.approx(tuple(res.h), abs=1e-12)
        assert (log["f_x"][i], log["f_y"][i]) == pytest.approx(tuple(res.force), abs=1e-12)
        assert (log["u_c"][i], log["omega_c"][i]) == pytest.approx(tuple(res.control.u_c), abs=1e-12)
        assert (log["u"][i], log["omega"][i]) == pytest.approx((res.u, res.omega), abs=1e-12)


def test_replay_of_a_video(tmp_path):
    photos = sorted(yud().glob("*.jpg"))[:6]
    video = tmp_path / "photos.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (640, 480))
    for p in photos:
        writer.write(cv2.imread(str(p)))
    writer.release()
    out = tmp_path / "out"
    res = replay(video, "--camera", yud() / "ground_truth.json", "--out", out, "--no-plots")
    assert res.returncode == 0, res.stderr
    log = read_log(out / "log.csv")
    assert len(log["t"]) == 6 and np.allclose(log["t"], np.arange(6) / 10.0)
    assert (out / "overlay.mp4").stat().st_size > 1000
    assert not (out / "features.png").exists()


def test_plot_command_draws_the_paper_figures_from_a_log(folder_run, tmp_path):
    out, _ = folder_run
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "plot", str(out / "log.csv"), "--out",
                          str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    names = sorted(Path(line).name for line in res.stdout.split())
    assert names == ["correction.png", "features.png", "force.png", "velocities.png"]
    for n in names:
        assert (tmp_path / n).stat().st_size > 5000


def test_replay_where_every_frame_fails_says_why(tmp_path):
    video = tmp_path / "small.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 240))
    for p in sorted(yud().glob("*.jpg"))[:3]:
        writer.write(cv2.resize(cv2.imread(str(p)), (320, 240)))  # not the calibrated 640x480
    writer.release()
    res = replay(video, "--camera", yud() / "ground_truth.json", "--out", tmp_path / "out", "--no-video")
    assert res.returncode == 2 and "every frame failed" in res.stderr
    log = read_log(tmp_path / "out" / "log.csv")
    assert len(log["t"]) == 3 and np.all(log["u"] == 0.0) and set(log["gate"]) == {"error"}


def test_replay_without_calibration_is_a_clear_error(tmp_path):
    res = replay(yud(), "--out", tmp_path)
    assert res.returncode == 2 and "no calibration" in res.stderr


def test_offline_tools_run_without_importing_ros(tmp_path):
    code = ("import sys\nfrom wheelchair_vs.cli import main\n"
            f"assert main(['replay', {str(yud())!r}, '--camera', {str(yud() / 'ground_truth.json')!r}, "
            f"'--out', {str(tmp_path)!r}, '--max-frames', '2', '--no-video'])==0\n"
            f"assert main(['plot', {str(tmp_path / 'log.csv')!r}]) == 0\n"
            "import wheelchair_vs.sources, wheelchair_vs.devices, wheelchair_vs.config, wheelchair_vs.chair\n"
            "import wheelchair_vs.sim, wheelchair_vs.frame_log, wheelchair_vs.plots\n"
            "bad = [m for m in ('rospy', 'rosbag', 'genpy', 'roslib') if m in sys.modules]\n"
            "assert not bad, bad\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_run_with_a_config_drives_a_file_source_and_logs_every_frame(tmp_path):
    (tmp_path / "chair.yaml").write_text(
        "camera:\n"
        f"  source: {yud()}\n"
        f"  calibration: {yud() / 'ground_truth.json'}\n"
        "  fps: 10\n"
        "device:\n  backend: constant\n  constant_u: 0.2\n  constant_omega: -0.1\n"
        "output:\n  log_csv: out/log.csv\n")
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "run", "--config", str(tmp_path / "chair.yaml"),
                          "--max-frames", "5"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    log = read_log(tmp_path / "out" / "log.csv")  # relative to the YAML's folder
    # t is the loop's clock (the file is read as fast as it goes); the stick deflected from the start never
    # arms the chair (the start-up interlock)
    assert len(log["t"]) == 5 and np.all(np.diff(log["t"]) >= 0)
    assert np.all(log["u_op"] == 0.2) and np.all(log["omega_op"] == -0.1)
    assert np.all(log["u"] == 0.0) and set(log["safety_state"]) == {"waiting_for_neutral"}
    assert "ros off" in res.stderr
    # and it says why, live and at the end (status.py): not armed, waiting for a neutral stick
    assert "run: not armed: waiting for a neutral stick" in res.stderr
    assert "100 % not armed: waiting for a neutral stick" in res.stderr


def test_run_rejects_a_bad_config_naming_the_field(tmp_path):
    (tmp_path / "chair.yaml").write_text("camera:\n  source: x\n  fps: 0\n")
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "run", "--config", str(tmp_path / "chair.yaml")],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "camera.fps: must be > 0" in res.stderr


def test_a_camera_that_cannot_be_opened_is_one_line_and_exit_2_and_debug_shows_the_traceback(tmp_path):
    (tmp_path / "chair.yaml").write_text(
        f"camera:\n  source: /dev/video97\n  calibration: {yud() / 'ground_truth.json'}\n"
        "device:\n  backend: constant\noutput:\n  ros: false\n")
    cmd = [sys.executable, "-m", "wheelchair_vs.cli"]
    res = subprocess.run(cmd + ["run", "--config", str(tmp_path / "chair.yaml")], capture_output=True, text=True)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "wheelchair-vs run: error: camera '/dev/video97': could not be opened" in res.stderr
    res = subprocess.run(cmd + ["--debug", "run", "--config", str(tmp_path / "chair.yaml")], capture_output=True,
                         text=True)
    assert res.returncode != 0 and "Traceback" in res.stderr


def test_an_existing_file_as_out_is_one_line_naming_the_option_and_exit_2(tmp_path):
    existing = tmp_path / "taken.txt"
    existing.write_text("x")
    for cmd in (["replay", str(yud()), "--camera", str(yud() / "ground_truth.json"), "--out", str(existing)],
                ["evaluate", "--runs", "1", "--out", str(existing / "sub")]):
        res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", *cmd], capture_output=True, text=True)
        assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
        assert f"--out {existing}" in res.stderr and "is a file, expected a folder" in res.stderr, res.stderr
