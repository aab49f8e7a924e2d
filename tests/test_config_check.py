"""``wheelchair-vs config --check``: the checks that mean something (issue 11).

A file that passes must run: the calibration loads with run's reader and is plausible, the source gives a
frame of the calibration's size, the ROS master answers when the file uses ROS, a ROS device has messages, and
the derived intervals printed are the core's. Each failure names what is wrong and what to do, exit 2, one line
per step; a failing step does not hide the others.

Files are small: a 640x480 corridor drawn with cv2 (written as PNG), a ROS camera_info YAML as
camera_calibration writes it. The ROS cases run the CLI in a subprocess with ROS_MASTER_URI on an unused
loopback port (nothing answers there), and one test starts a rosmaster on a free port, stopped by PID.
"""
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from wheelchair_vs import AssistanceController, ControlParams
from wheelchair_vs.cli import main

from shared_data import DATA, require

NO_MASTER = "http://127.0.0.1:1"  # nothing listens on port 1: refused at once

CAMERA_INFO = """\
image_width: {w}
image_height: {h}
camera_name: chair_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [{fx}, 0.0, {cx}, 0.0, {fx}, {cy}, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.05, 0.01, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [{fx}, 0.0, {cx}, 0.0, 0.0, {fx}, {cy}, 0.0, 0.0, 0.0, 1.0, 0.0]
"""


def corridor_image(w=640, h=480) -> np.ndarray:
    """A drawn corridor: grey floor wedge, two walls, a vanishing point near the centre."""
    img = np.full((h, w, 3), 170, np.uint8)
    vp = (w // 2 + 10, h // 2 - 20)
    floor = np.array([[0, h - 1], [w - 1, h - 1], vp], np.int32)
    cv2.fillPoly(img, [floor], (90, 90, 90))
    cv2.line(img, (0, h - 1), vp, (20, 20, 20), 3)
    cv2.line(img, (w - 1, h - 1), vp, (20, 20, 20), 3)
    return img


def write_calibration(path: Path, w=640, h=480, fx=500.0) -> Path:
    path.write_text(CAMERA_INFO.format(w=w, h=h, fx=fx, cx=w / 2 - 0.5, cy=h / 2 - 0.5))
    return path


def write_frames(folder: Path, w=640, h=480, n=2) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(n):
        assert cv2.imwrite(str(folder / f"{i:03d}.png"), corridor_image(w, h))
    return folder


def chair(tmp_path: Path, name="chair.yaml", **sections) -> Path:
    """A chair YAML: folder source, ROS calibration, constant device, ROS off; ``sections`` override fields."""
    data = {
        "camera": {"source": str(tmp_path / "frames"), "calibration": "camera.yaml", "fps": 30},
        "mount": {"h": 0.8, "w": 0.32, "l": 0.4, "chair_width": 0.65},
        "control": {"corridor_width": 1.8},
        "device": {"backend": "constant"},
        "output": {"ros": False},
    }
    for section, fields in sections.items():
        data.setdefault(section, {}).update(fields)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture
def good(tmp_path):
    write_calibration(tmp_path / "camera.yaml")
    write_frames(tmp_path / "frames")
    return tmp_path


def check(capsys, *argv):
    rc = main(["config", "--check", *map(str, argv)])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def step(out: str, name: str) -> str:
    """The line of one step (its first line)."""
    lines = [ln for ln in out.splitlines() if ln.startswith(f"{name:<12} ")]
    assert len(lines) == 1, f"no single {name!r} line in:\n{out}"
    return lines[0]


def status(out: str, name: str) -> str:
    return step(out, name)[13:17].strip()


def run_cli(*argv, env=None, timeout=60):
    e = dict(os.environ)
    e.update(env or {})
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", *map(str, argv)], capture_output=True,
                       text=True, env=e, timeout=timeout)
    return p, time.monotonic() - t0


# --------------------------------------------------------------------------------------------------------------
def test_a_good_config_passes_every_step_and_prints_the_core_intervals(good, capsys):
    rc, out, err = check(capsys, chair(good))
    assert rc == 0, out + err
    for name in ("config", "calibration", "source", "frame", "device", "output", "control"):
        assert status(out, name) == "OK", out
    assert status(out, "ros master") == "SKIP"
    assert "all 8 steps passed" in out and "FAIL" not in out
    assert "640x480" in step(out, "calibration") and "fx 500.0" in step(out, "calibration")
    assert "first frame 640x480" in step(out, "source")
    assert "640x480 = calibration" in step(out, "frame")

    # The intervals printed are the core's for this chair, computed here from the numbers of the YAML:
    # footprint margins (config.py: margin_l = max(0, width/2 - w) + clearance, margin_r = width/2 + w + clearance).
    h, w, l, W, cw, cl, ma = 0.8, 0.32, 0.4, 1.8, 0.65, 0.05, 0.30
    ml, mr = max(0.0, cw / 2 - w) + cl, cw / 2 + w + cl
    ctl = AssistanceController(ControlParams(h=h, w=w, l=l, corridor_width=W, margin_l=ml, margin_r=mr,
                                             margin_act=ma, xf_min=-0.9, xf_safe_min=-0.3, xf_safe_max=0.3,
                                             xf_max=0.9))
    th = re.search(r"theta_m \[min, safe_min, safe_max, max\] = \[([^\]]+)\] rad, theta_m\* = (\S+) rad", out)
    xf = re.search(r"x_f \[min, safe_min, safe_max, max\] = \[([^\]]+)\]", out)
    assert th and xf, out
    printed = [float(v) for v in th.group(1).split(",")]
    core = ctl.theta_interval
    assert printed == pytest.approx([core.min, core.safe_min, core.safe_max, core.max], abs=6e-5)
    assert float(th.group(2)) == pytest.approx(ctl.theta_star, abs=6e-5)
    # ... and those of eq (17)-(18) corrected (theta_intervals.hpp), at a width where the band fits.
    closed = [math.atan((2 * ml - W) / (2 * h)), math.atan((2 * (ml + ma) - W) / (2 * h)),
              math.atan((W - 2 * mr - 2 * ma) / (2 * h)), math.atan((W - 2 * mr) / (2 * h))]
    assert printed == pytest.approx(closed, abs=6e-5)
    assert float(th.group(2)) == pytest.approx(math.atan(-w / h), abs=6e-5)
    xi = ctl.xf_interval
    assert [float(v) for v in xf.group(1).split(",")] == pytest.approx([xi.min, xi.safe_min, xi.safe_max, xi.max])
    assert f"margin_l {ml:.4f} m, margin_r {mr:.4f} m" in out
    assert "activation band 0.3000 m" in out and "Narrow corridor" not in out
    # the caps in force: 3 frame periods at 30 fps (< camera.timeout 0.25 s), device.timeout 0.2 s
    assert "no frame for 0.100 s -> stop" in out and "no device message for 0.200 s -> stop" in out
    assert "lambda 0.3 1/s" in out and "alpha 0.9" in out and "law reach" in out
    free = W / 2 - (mr + ma - w)  # how far the chair's centre may leave the centre line before the band
    assert f"between {free:.3f} m right and {free:.3f} m left of the centre line" in out


def test_a_real_photograph_and_its_calibration_pass(tmp_path, capsys):
    data = require(DATA / "yud-indoor" / "ground_truth.json").parent
    frames = tmp_path / "frames"
    frames.mkdir()
    shutil.copy(sorted(data.glob("*.jpg"))[0], frames)
    path = chair(tmp_path, camera={"calibration": str(data / "ground_truth.json")})
    rc, out, err = check(capsys, path)
    assert rc == 0, out + err
    assert "corridor seen" in step(out, "frame")


def test_a_garbage_calibration_fails_naming_the_file_and_the_other_steps_still_run(good, capsys):
    (good / "camera.yaml").write_text("camera: [this is not, a calibration\n\x00\x01")
    rc, out, err = check(capsys, chair(good))
    assert rc == 2
    line = step(out, "calibration")
    assert "FAIL" in line and str(good / "camera.yaml") in line and "camera_info YAML" in line
    assert status(out, "source") == "OK" and status(out, "control") == "OK"  # not hidden
    assert status(out, "frame") == "SKIP"
    assert "1 of 8 steps FAILED (calibration)" in err
    (good / "camera.yaml").write_text("hello: world\n")
    rc, out, _ = check(capsys, chair(good))
    assert rc == 2 and "missing image_width" in step(out, "calibration")


def test_an_implausible_focal_length_fails(good, capsys):
    # 640 px at fx 2430 px is a 15 deg field of view: a lens, but not one that sees a corridor's floor
    write_calibration(good / "camera.yaml", fx=2430.0)
    rc, out, _ = check(capsys, chair(good))
    assert rc == 2
    assert "field of view" in step(out, "calibration") and "outside the plausible 20-160 deg" in step(out, "calibration")


def test_a_missing_source_folder_fails_naming_it(good, capsys):
    missing = good / "no_such_frames"
    rc, out, err = check(capsys, chair(good, camera={"source": str(missing)}))
    assert rc == 2
    line = step(out, "source")
    assert "FAIL" in line and str(missing) in line and "camera.source" in line
    assert status(out, "calibration") == "OK" and status(out, "device") == "OK"
    assert "source" in err


def test_a_relative_source_is_looked_up_as_run_does_and_the_fix_is_named(good, capsys, monkeypatch):
    monkeypatch.chdir(good.parent)  # not the YAML's folder
    rc, out, _ = check(capsys, chair(good, camera={"source": "frames"}))
    assert rc == 2 and f"{good / 'frames'} exists beside the YAML" in step(out, "source")


def test_a_missing_camera_device_says_what_was_found(good, capsys):
    rc, out, _ = check(capsys, chair(good, camera={"source": "/dev/video99"}))
    assert rc == 2
    assert "FAIL" in step(out, "source") and "found:" in step(out, "source")


def test_frames_of_another_size_than_the_calibration_are_named(good, capsys):
    write_frames(good / "small", 320, 240)
    rc, out, err = check(capsys, chair(good, camera={"source": str(good / "small")}))
    assert rc == 2
    assert status(out, "source") == "OK"
    line = step(out, "frame")
    assert "FAIL" in line and "320x240" in line and "640x480" in line and str(good / "camera.yaml") in line
    assert "(frame)" in err


def test_skipping_the_source_and_the_device(good, capsys):
    rc, out, _ = check(capsys, chair(good, camera={"source": "/dev/video99"}), "--no-source", "--no-device")
    assert rc == 0, out
    assert status(out, "source") == "SKIP" and status(out, "device") == "SKIP" and status(out, "frame") == "SKIP"
    # without a frame, a device source's requested size is still compared with the calibration
    rc, out, _ = check(capsys, chair(good, camera={"source": "/dev/video99", "width": 1280, "height": 720}),
                       "--no-source")
    assert rc == 2 and "1280x720 requested" in step(out, "frame")


def test_a_yaml_that_does_not_load_stops_at_the_first_step(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("camera:\n  fps: fast\n")
    rc, out, err = check(capsys, path)
    assert rc == 2
    assert "camera.fps" in step(out, "config") and "FAIL" in step(out, "config")
    assert "calibration" not in out and "nothing else was checked" in err


def test_a_narrow_corridor_reports_the_narrowed_band(good, capsys):
    rc, out, _ = check(capsys, chair(good, control={"corridor_width": 1.0}))
    assert rc == 0, out
    F = 1.0 - (0.65 / 2 - 0.32 + 0.05) - (0.65 / 2 + 0.32 + 0.05)  # free travel between the hard margins
    band = min(0.30, 0.4 * F)
    assert f"activation band {band:.4f} m" in out
    assert "the activation band is narrowed from margin_act 0.3 m to 0.100 m" in out
    assert "about 2.5 cm" in out


def test_a_joy_device_with_ros_off_fails(good, capsys):
    rc, out, _ = check(capsys, chair(good, device={"backend": "joy"}))
    assert rc == 2
    line = step(out, "device")
    assert "FAIL" in line and "output.ros is false" in line and "set output.ros: auto" in line
    assert status(out, "ros master") == "SKIP"


@pytest.mark.parametrize("sections", [
    {"camera": {"source": "ros:camera/image_raw", "calibration": ""}, "output": {"ros": "auto"}},
    {"device": {"backend": "joy"}, "output": {"ros": "auto"}},
], ids=["ros-source", "joy-device"])
def test_without_a_ros_master_it_fails_fast_naming_roscore(good, sections):
    path = chair(good, **sections)
    p, took = run_cli("config", "--check", path, env={"ROS_MASTER_URI": NO_MASTER})
    assert p.returncode == 2, p.stdout + p.stderr
    assert took < 10.0  # one second of asking the master, plus the imports
    assert "Traceback" not in p.stderr
    master = step(p.stdout, "ros master")
    assert "FAIL" in master and NO_MASTER in master and "roscore" in master and "ROS_MASTER_URI" in master
    ros_step = "source" if "camera" in sections else "device"
    line = step(p.stdout, ros_step)
    assert "FAIL" in line and "roscore" in line and "ROS_MASTER_URI" in line
    assert status(p.stdout, "control") == "OK"


# --------------------------------------------------------------------------------------------------------------
PUBLISHER = textwrap.dedent("""\
    import sys, time
    import cv2, rospy
    from sensor_msgs.msg import CameraInfo, Joy
    from wheelchair_vs.ros.messages import image_to_msg
    rospy.init_node("wvs_check_publisher", anonymous=True, disable_signals=True)
    image = cv2.imread(sys.argv[1])
    images = rospy.Publisher("camera/image_raw", type(image_to_msg(image)), queue_size=1)
    infos = rospy.Publisher("camera/camera_info", CameraInfo, queue_size=1, latch=True)
    joys = rospy.Publisher("joy", Joy, queue_size=1)
    info = CameraInfo()
    info.width, info.height, info.distortion_model = 640, 480, "plumb_bob"
    fx = float(sys.argv[3]) if len(sys.argv) > 3 else 500.0  # 0: a driver's broken calibration
    info.K = [fx, 0.0, 319.5, 0.0, 500.0, 239.5, 0.0, 0.0, 1.0]
    info.D = [0.0] * 5
    infos.publish(info)
    rate = rospy.Rate(float(sys.argv[2]))
    print("publishing", flush=True)
    while not rospy.is_shutdown():
        images.publish(image_to_msg(image))
        joy = Joy()
        joy.axes, joy.buttons = [0.0, 0.0], [0]
        joys.publish(joy)
        rate.sleep()
""")


def test_with_a_master_a_ros_camera_and_joystick_pass_and_a_slow_joystick_fails(good):
    if shutil.which("rosmaster") is None:
        pytest.skip("rosmaster not installed (ROS 1)")
    from wheelchair_vs.ros.sil import RosMaster, stop_process

    (good / "ros").mkdir(exist_ok=True)
    master = RosMaster(home=str(good / "ros")).start()  # loopback, a free port, stopped by its PID
    env = dict(master.env)
    full_env = dict(os.environ)  # RosMaster put ROS_MASTER_URI, ROS_IP and ROS_HOME in it
    procs = []
    try:
        path = chair(good, camera={"source": "ros:camera/image_raw", "calibration": ""},
                     device={"backend": "joy"}, output={"ros": "auto"})
        # a master, but nobody publishing: the camera and the stick are named
        p, _ = run_cli("config", "--check", path, env=env)
        assert p.returncode == 2, p.stdout + p.stderr
        assert status(p.stdout, "ros master") == "OK"
        assert "no image within" in step(p.stdout, "source") and "no sensor_msgs/Joy on /joy" in step(p.stdout, "device")

        script = good / "publisher.py"
        script.write_text(PUBLISHER)
        for hz, expect in ((20, 0), (2, 2)):
            pub = subprocess.Popen([sys.executable, str(script), str(good / "frames" / "000.png"), str(hz)],
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=full_env)
            procs.append(pub)
            assert pub.stdout.readline().strip() == "publishing"
            time.sleep(1.0)  # let its publishers register
            p, _ = run_cli("config", "--check", path, env=env)
            stop_process(pub, signal.SIGTERM, 10.0)
            assert p.returncode == expect, p.stdout + p.stderr
            assert status(p.stdout, "source") == "OK" and "camera_info 640x480" in step(p.stdout, "source")
            assert "640x480 = calibration camera_info" in step(p.stdout, "frame")
            if expect == 0:
                assert status(p.stdout, "device") == "OK" and "messages on /joy" in step(p.stdout, "device")
            else:  # held still, a 2 Hz stick reads as stale after 0.2 s
                assert "FAIL" in step(p.stdout, "device") and "above 5 Hz" in step(p.stdout, "device")
    finally:
        for proc in reversed(procs):
            stop_process(proc, signal.SIGTERM, 10.0)
        master.stop()


def test_a_ros_camera_info_with_a_zero_fx_fails_the_frame_step_naming_the_value(good):
    if shutil.which("rosmaster") is None:
        pytest.skip("rosmaster not installed (ROS 1)")
    from wheelchair_vs.ros.sil import RosMaster, stop_process

    (good / "ros").mkdir(exist_ok=True)
    master = RosMaster(home=str(good / "ros")).start()
    env, full_env = dict(master.env), dict(os.environ)
    pub = None
    try:
        path = chair(good, camera={"source": "ros:camera/image_raw", "calibration": ""},
                     device={"backend": "constant"}, output={"ros": "auto"})
        script = good / "publisher.py"
        script.write_text(PUBLISHER)
        pub = subprocess.Popen([sys.executable, str(script), str(good / "frames" / "000.png"), "20", "0"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=full_env)
        assert pub.stdout.readline().strip() == "publishing"
        time.sleep(1.0)  # let its publishers register
        p, _ = run_cli("config", "--check", path, env=env)
        assert p.returncode == 2, p.stdout + p.stderr
        assert status(p.stdout, "source") == "OK" and "camera_info received (refused" in step(p.stdout, "source")
        line = step(p.stdout, "frame")
        assert "FAIL" in line and "camera_info on 'camera/camera_info' is not usable" in line
        assert "fx = 0.0 px is implausible" in line and "fix the driver's calibration" in line
    finally:
        if pub is not None:
            stop_process(pub, signal.SIGTERM, 10.0)
        master.stop()
