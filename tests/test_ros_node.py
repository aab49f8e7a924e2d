"""The ROS 1 node against a real master on loopback: a test publisher sends real photographs and joystick
messages, and what arrives on cmd_vel, the force topic, ~features, ~overlay and /diagnostics is checked
against the pipeline run offline on the same image. Also: camera_info as the calibration, the watchdogs,
the rosbag written by a run, and the roslaunch file.

The master is started on a free port and stopped by PID; each node runs in its own namespace."""
import math
import os
import signal
import socket
import stat
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from wheelchair_vs import Camera, ControlParams, Pipeline

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
RATE = 10.0  # camera rate of the test publisher, in [Hz]: 3 periods = the 0.3 s cap of the camera timeout
MAX_U, MAX_OMEGA = 0.5, 0.8  # the node's default full-stick speeds


def yud() -> Path:
    path = DATA / "yud-indoor"
    if not (path / "ground_truth.json").is_file():
        pytest.fail(f"shared data missing: {path} (real photographs and their camera)")
    return path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop_process(proc: subprocess.Popen, sig=signal.SIGINT, timeout: float = 10.0) -> None:
    """Stop one process we started, by its PID."""
    if proc.poll() is None:
        os.kill(proc.pid, sig)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=5)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    """A rosmaster on a free loopback port, and this process as a ROS node talking to it."""
    home = tmp_path_factory.mktemp("ros_home")
    port = free_port()
    env = {"ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1", "ROS_HOME": str(home)}
    saved = {k: os.environ.get(k) for k in list(env) + ["ROS_NAMESPACE"]}
    os.environ.update(env)
    os.environ.pop("ROS_NAMESPACE", None)
    log = open(home / "rosmaster.log", "w")
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT)
    deadline = time.time() + 15
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            break
        except OSError:
            if time.time() > deadline or master.poll() is not None:
                stop_process(master, signal.SIGTERM)
                pytest.fail(f"rosmaster did not start on port {port}: {(home / 'rosmaster.log').read_text()}")
            time.sleep(0.1)
    import rospy

    rospy.init_node("wvs_test", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("tests done")
    stop_process(master, signal.SIGTERM)
    log.close()
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


class Collector:
    def __init__(self, rospy, topic, cls):
        self.msgs = []
        self.sub = rospy.Subscriber(topic, cls, self._cb, queue_size=500)

    def _cb(self, msg):
        self.msgs.append((time.time(), msg))

    def between(self, t0, t1=math.inf):
        return [m for t, m in self.msgs if t0 <= t < t1]

    def wait(self, n=1, timeout=30.0):
        deadline = time.time() + timeout
        while len(self.msgs) < n and time.time() < deadline:
            time.sleep(0.05)
        return len(self.msgs) >= n


class NodeUnderTest:
    """``wheelchair-vs ros`` in a subprocess, in namespace ``ns``, with a test publisher for its inputs."""

    def __init__(self, rospy, ns, args, log_dir):
        from geometry_msgs.msg import PoseStamped, Twist
        from sensor_msgs.msg import CameraInfo, Image, Joy

        self.rospy, self.ns = rospy, ns
        env = dict(os.environ, ROS_NAMESPACE=ns)
        self.log_path = Path(log_dir) / f"{ns.strip('/')}.log"
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen([sys.executable, "-m", "wheelchair_vs.cli", "ros", *args], env=env,
                                     stdout=self._log, stderr=subprocess.STDOUT)
        self.cmd = Collector(rospy, f"{ns}/cmd_vel", Twist)
        self.image_pub = rospy.Publisher(f"{ns}/camera/image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher(f"{ns}/camera/camera_info", CameraInfo, queue_size=2)
        self.joy_pub = rospy.Publisher(f"{ns}/joy", Joy, queue_size=2)
        self.pose_pub = rospy.Publisher(f"{ns}/phantom/pose", PoseStamped, queue_size=2)
        # The watchdog publishes zero cmd_vel while waiting for the camera: that is the node being up.
        if not self.cmd.wait(1, timeout=40):
            self.stop()
            pytest.fail(f"node {ns} published nothing on cmd_vel; log:\n{self.log_path.read_text()}")
        deadline = time.time() + 10
        while self.image_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)

    def drive(self, seconds, image=None, axes=None, pose=None, info=None, rate=RATE):
        """Publish the given inputs at ``rate`` for ``seconds``; returns (start, end) wall times."""
        from geometry_msgs.msg import PoseStamped
        from sensor_msgs.msg import Joy

        from wheelchair_vs.sources import image_to_msg

        rospy = self.rospy
        t0 = time.time()
        i = 0
        while time.time() - t0 < seconds:
            now = rospy.Time.now()
            if axes is not None:
                j = Joy()
                j.header.stamp = now
                j.axes = list(axes)
                self.joy_pub.publish(j)
            if pose is not None:
                p = PoseStamped()
                p.header.stamp = now
                p.pose.position.x, p.pose.position.y, p.pose.position.z = pose
                p.pose.orientation.w = 1.0
                self.pose_pub.publish(p)
            if info is not None:
                self.info_pub.publish(info)
            if image is not None:
                self.image_pub.publish(image_to_msg(image, now.to_sec()))
            i += 1
            time.sleep(max(0.0, t0 + i / rate - time.time()))
        return t0, time.time()

    def arm(self, image, omni=False):
        """Fresh inputs with the stick at neutral: the safety layer's start-up interlock releases."""
        if omni:
            return self.drive(0.6, image=image, pose=(0.0, 0.0, 0.0))
        return self.drive(0.6, image=image, axes=[0.0, 0.0])

    def alive(self):
        return self.proc.poll() is None

    def stop(self):
        stop_process(self.proc)
        self._log.close()


@pytest.fixture(scope="module")
def camera_file():
    return yud() / "ground_truth.json"


@pytest.fixture(scope="module")
def photo():
    return cv2.imread(str(yud() / "P1080062.jpg"))


def offline(photo, camera_file, u_op, omega_op, frames=5):
    """What the pipeline computes for this photo, run here without ROS."""
    pipe = Pipeline(Camera.from_file(str(camera_file)), ControlParams.paper_defaults())
    for i in range(frames):
        res = pipe.step(photo, t=1000.0 + i / RATE, u_op=u_op, omega_op=omega_op)
    return res


@pytest.fixture(scope="module")
def joy_node(ros, tmp_path_factory, camera_file):
    out = tmp_path_factory.mktemp("joy_node")
    node = NodeUnderTest(ros, "/joytest", ["--camera", str(camera_file), f"_rosbag:={out / 'run.bag'}",
                                           "_rosbag_images:=true", f"_log_csv:={out / 'run.csv'}"], out)
    node.out = out
    yield node
    node.stop()


def test_cmd_vel_is_the_pipeline_command_for_the_stick_at_the_camera_rate(joy_node, photo, camera_file):
    from diagnostic_msgs.msg import DiagnosticArray

    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    joy_node.arm(photo)
    t0, t1 = joy_node.drive(3.0, image=photo, axes=[0.0, 1.0])        # full forward
    expected = offline(photo, camera_file, u_op=MAX_U, omega_op=0.0)
    assert expected.status == "ok" and abs(expected.u) > 0
    window = joy_node.cmd.between(t0 + 1.2, t1)                          # after the acceleration ramp
    assert RATE * 1.8 * 0.6 <= len(window) <= RATE * 1.8 * 1.4          # one cmd_vel per camera frame
    for m in window:
        assert m.linear.x == pytest.approx(expected.u, abs=1e-6)
        assert m.angular.z == pytest.approx(expected.omega, abs=1e-6)
    assert diag.wait(1, timeout=3)
    values = {kv.key: kv.value for kv in diag.msgs[-1][1].status[0].values}
    assert {"camera_rate_hz", "cmd_vel_rate_hz", "latency_ms_mean", "confidence", "watchdog"} <= set(values)
    assert RATE * 0.6 <= float(values["camera_rate_hz"]) <= RATE * 1.4
    assert RATE * 0.6 <= float(values["device_rate_hz"]) <= RATE * 1.4  # Joy published with each frame
    assert float(values["latency_ms_mean"]) > 0
    assert float(values["camera_timeout_s"]) == pytest.approx(3 / RATE, abs=0.05)  # 3 frame periods
    assert values["watchdog"] == "ok" and values["safety_state"] == "active"
    diag.sub.unregister()


def test_turning_the_stick_left_gives_the_pipeline_command_for_a_left_turn(joy_node, photo, camera_file):
    t0, t1 = joy_node.drive(2.0, image=photo, axes=[0.5, 0.5])
    su = (0.5 - 0.05) / 0.95  # the default dead zone rescales the deflection
    expected = offline(photo, camera_file, u_op=su * MAX_U, omega_op=su * MAX_OMEGA)
    window = joy_node.cmd.between(t0 + 1.2, t1)
    assert window
    for m in window:
        assert (m.linear.x, m.angular.z) == pytest.approx((expected.u, expected.omega), abs=1e-6)


def test_neutral_stick_gives_zero_cmd_vel_although_the_assistance_would_move(joy_node, photo, camera_file):
    from std_msgs.msg import Float64MultiArray

    feats = Collector(joy_node.rospy, "/joytest/wheelchair_vs/features", Float64MultiArray)
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 0.0])
    would = offline(photo, camera_file, u_op=0.0, omega_op=0.0)
    assert abs(would.u) + abs(would.omega) > 1e-3      # eq (13) alone would move the chair here
    window = joy_node.cmd.between(t0 + 0.7, t1)
    assert len(window) >= RATE * 0.5
    assert all(m.linear.x == 0.0 and m.angular.z == 0.0 for m in window)
    assert feats.wait(3)
    last = feats.msgs[-1][1]
    names = last.layout.dim[0].label.split(",")
    row = dict(zip(names, last.data))
    assert row["valid_vp"] == 1.0 and row["u_op"] == 0.0
    assert row["x_f"] == pytest.approx(would.features.x_f, abs=1e-9)
    assert max(row["h_xf"], row["h_thetam"]) > 0
    feats.sub.unregister()


def test_law_commands_beyond_the_limits_never_reach_cmd_vel(joy_node, camera_file):
    """This photo gives the law a far-off θ_m with a low confidence: the law asks for tens of m/s; the safety
    layer treats the features as lost and limits the speed."""
    wild = cv2.imread(str(yud() / "P1040795.jpg"))
    assert abs(offline(wild, camera_file, u_op=MAX_U, omega_op=0.0).u) > 5.0
    joy_node.arm(wild)
    t0, t1 = joy_node.drive(2.0, image=wild, axes=[0.0, 1.0])
    window = joy_node.cmd.between(t0, t1)
    assert window and max(abs(m.linear.x) for m in window) <= 0.8 + 1e-9
    assert max(abs(m.linear.x) for m in window) > 0.0                 # slowed, not stopped by this rule


def test_camera_watchdog_stops_the_chair_within_half_a_second(joy_node, photo):
    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    moving = joy_node.cmd.msgs[-1][1]
    assert moving.linear.x != 0.0
    t_last, t_end = joy_node.drive(1.5, axes=[0.0, 1.0])                # stick held, camera gone
    after = [(t, m) for t, m in joy_node.cmd.msgs if t >= t_last]
    zeros = [t for t, m in after if m.linear.x == 0.0 and m.angular.z == 0.0]
    assert zeros and zeros[0] - t_last <= 0.5
    assert all(m.linear.x == 0.0 and m.angular.z == 0.0 for t, m in after if t >= zeros[0])
    assert len(zeros) >= 10                                              # it keeps commanding the stop
    assert joy_node.alive()


def test_after_a_watchdog_stop_the_chair_resumes_only_through_a_neutral_stick(joy_node, photo):
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 1.0])         # camera back, stick still pushed
    assert all(m.linear.x == 0.0 for m in joy_node.cmd.between(t0, t1))
    joy_node.arm(photo)
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 1.0])
    assert joy_node.cmd.between(t1 - 0.3, t1)[-1].linear.x > 0.0


def test_joystick_watchdog_stops_the_chair_after_its_timeout(joy_node, photo):
    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert joy_node.cmd.msgs[-1][1].linear.x != 0.0
    t_last, _ = joy_node.drive(2.0, image=photo)                         # camera on, joystick silent
    after = [(t, m) for t, m in joy_node.cmd.msgs if t >= t_last]
    zeros = [t for t, m in after if m.linear.x == 0.0 and m.angular.z == 0.0]
    assert zeros and zeros[0] - t_last <= 0.5 + 0.5                      # device timeout 0.5 s + 0.5 s
    assert all(m.linear.x == 0.0 for t, m in after if t >= zeros[0])


def test_non_finite_joystick_is_a_fault_neutral_and_the_node_survives(joy_node, photo):
    from diagnostic_msgs.msg import DiagnosticArray

    t0, t1 = joy_node.drive(1.5, image=photo, axes=[float("nan"), 1.0])
    window = joy_node.cmd.between(t0 + 0.3, t1)
    assert window and all(m.linear.x == 0.0 and m.angular.z == 0.0 for m in window)
    assert joy_node.alive()
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    joy_node.drive(1.2, image=photo, axes=[float("nan"), 1.0])
    assert diag.wait(1, timeout=3)
    values = {kv.key: kv.value for kv in diag.msgs[-1][1].status[0].values}
    assert int(values["device_faults"]) >= 1 and values["device_state"] == "fault"
    diag.sub.unregister()


def test_corrupt_images_stop_the_chair_and_the_node_survives(joy_node, photo):
    from diagnostic_msgs.msg import DiagnosticArray

    from wheelchair_vs.sources import image_to_msg

    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert joy_node.cmd.msgs[-1][1].linear.x > 0.0
    bad = image_to_msg(photo)
    bad.data = bad.data[: len(bad.data) // 2]         # truncated buffer
    black = np.zeros((240, 320, 3), np.uint8)          # wrong size for the calibration
    t0 = time.time()
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    from sensor_msgs.msg import Joy

    while time.time() - t0 < 1.5:
        joy_node.joy_pub.publish(Joy(axes=[0.0, 1.0]))
        joy_node.image_pub.publish(bad if int((time.time() - t0) * RATE) % 2 else image_to_msg(black))
        time.sleep(1.0 / RATE)
    late = joy_node.cmd.between(t0 + 0.5, time.time())
    assert late and all(m.linear.x == 0.0 and m.angular.z == 0.0 for m in late)
    assert joy_node.alive()
    assert diag.wait(1, timeout=3)
    values = {kv.key: kv.value for kv in diag.msgs[-1][1].status[0].values}
    assert int(values["errors"]) >= 1
    diag.sub.unregister()


def test_overlay_image_is_published(joy_node, photo):
    from sensor_msgs.msg import Image

    from wheelchair_vs.sources import image_from_msg

    ov = Collector(joy_node.rospy, "/joytest/wheelchair_vs/overlay", Image)
    time.sleep(0.5)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert ov.wait(1, timeout=3)
    img = image_from_msg(ov.msgs[-1][1])
    assert img.shape == photo.shape
    assert np.abs(img.astype(int) - photo.astype(int)).max() > 50       # something is drawn
    ov.sub.unregister()


def test_rosbag_and_csv_written_by_the_run_read_back(joy_node, photo):
    """Last test of the joy node: stop it and read what it recorded."""
    import rosbag

    from wheelchair_vs.frame_log import FEATURE_FIELDS, read_log

    joy_node.arm(photo)
    joy_node.drive(2.5, image=photo, axes=[0.0, 1.0])
    received = [m for _, m in joy_node.cmd.msgs]
    joy_node.stop()
    log = read_log(joy_node.out / "run.csv")
    with rosbag.Bag(str(joy_node.out / "run.bag")) as bag:
        cmd = [(m.linear.x, m.angular.z) for _, m, _ in bag.read_messages(topics=["cmd_vel"])]
        feats = [m for _, m, _ in bag.read_messages(topics=["features"])]
        forces = [m for _, m, _ in bag.read_messages(topics=["force"])]
        images = bag.get_message_count(topic_filters=["camera/image_raw"])
    assert len(cmd) == len(feats) == len(forces) == images == len(log["t"]) > 20  # one entry per processed frame
    assert np.allclose([c[0] for c in cmd], log["u"]) and np.allclose([c[1] for c in cmd], log["omega"])
    assert feats[0].layout.dim[0].label.split(",") == FEATURE_FIELDS
    assert np.allclose([f.vector.x for f in forces], log["f_x"])
    moving = {round(c[0], 6) for c in cmd if c[0] != 0.0}
    assert moving and moving <= {round(m.linear.x, 6) for m in received}  # what the chair got is what was logged
    # The recorded ride replays offline: same frames, same features.
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(joy_node.out / "run.bag"),
                          "--camera", str(yud() / "ground_truth.json"), "--out", str(joy_node.out / "replay"),
                          "--no-video", "--no-plots"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    again = read_log(joy_node.out / "replay" / "log.csv")
    assert len(again["t"]) == len(log["t"])
    ok = log["valid_vp"] == 1
    assert np.allclose(again["x_f"][ok], log["x_f"][ok], atol=1e-9)


@pytest.fixture(scope="module")
def omni_node(ros, tmp_path_factory, camera_file):
    out = tmp_path_factory.mktemp("omni_node")
    node = NodeUnderTest(ros, "/omnitest", ["--camera", str(camera_file), "--device", "omni"], out)
    yield node
    node.stop()


def test_omni_stylus_drives_and_the_force_goes_back_capped_on_force_feedback(omni_node, photo, camera_file):
    from wheelchair_vs.devices import omni_msg_classes

    fb_cls = omni_msg_classes()["OmniFeedback"]
    forces = Collector(omni_node.rospy, "/omnitest/phantom/force_feedback", fb_cls)
    time.sleep(0.5)
    # Start-up interlock: a stylus already pushed when the node starts does not move the chair.
    t0, t1 = omni_node.drive(1.0, image=photo, pose=(0.0, 0.0, -0.04))
    assert all(m.linear.x == 0.0 for m in omni_node.cmd.between(t0, t1))
    omni_node.arm(photo, omni=True)
    t0, t1 = omni_node.drive(2.5, image=photo, pose=(0.0, 0.0, -0.04), rate=RATE)  # stylus pushed fully forward
    expected = offline(photo, camera_file, u_op=MAX_U, omega_op=0.0)
    window = omni_node.cmd.between(t0 + 1.2, t1)
    assert window and all(m.linear.x == pytest.approx(expected.u, abs=1e-6) for m in window)
    fx, fy = expected.force
    device = np.array([fy, 0.0, -fx])       # f_x forward (-z), f_y to the user's right (+x)
    norm = np.linalg.norm(device)
    assert norm > 2.31                      # this photo asks for more than the cap
    device *= 2.31 / norm
    got = forces.between(t0 + 1.2, t1)
    assert got
    for m in got:
        assert (m.force.x, m.force.y, m.force.z) == pytest.approx(tuple(device), abs=1e-6)
    forces.sub.unregister()


def test_omni_stale_stylus_stops_the_chair_and_zeroes_the_force(omni_node, photo):
    from wheelchair_vs.devices import omni_msg_classes

    forces = Collector(omni_node.rospy, "/omnitest/phantom/force_feedback", omni_msg_classes()["OmniFeedback"])
    time.sleep(0.3)
    omni_node.arm(photo, omni=True)
    omni_node.drive(1.0, image=photo, pose=(0.0, 0.0, -0.04))
    t_last, _ = omni_node.drive(1.5, image=photo)               # the driver stops publishing its pose
    zeros = [t for t, m in omni_node.cmd.msgs if t >= t_last and m.linear.x == 0.0 and m.angular.z == 0.0]
    assert zeros and zeros[0] - t_last <= 0.2 + 0.5
    late = forces.between(t_last + 0.7)
    assert late and all(m.force.x == m.force.y == m.force.z == 0.0 for m in late)
    forces.sub.unregister()


def camera_info_msg(camera_file):
    import json

    from sensor_msgs.msg import CameraInfo

    c = json.loads(Path(camera_file).read_text())["camera"]
    m = CameraInfo()
    m.width, m.height = c["width"], c["height"]
    m.distortion_model = "plumb_bob"
    m.D = [0.0] * 5
    m.K = [c["fx"], 0.0, c["cx"], 0.0, c["fy"], c["cy"], 0.0, 0.0, 1.0]
    m.R = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    m.P = [c["fx"], 0.0, c["cx"], 0.0, 0.0, c["fy"], c["cy"], 0.0, 0.0, 0.0, 1.0, 0.0]
    return m


def test_camera_info_topic_gives_the_calibration_when_no_file_is_given(ros, tmp_path, photo, camera_file):
    node = NodeUnderTest(ros, "/infotest", [], tmp_path)
    try:
        t0, t1 = node.drive(1.0, image=photo, axes=[0.0, 1.0])         # no calibration yet: stopped
        assert all(m.linear.x == 0.0 for m in node.cmd.between(t0, t1))
        node.drive(0.6, image=photo, axes=[0.0, 0.0], info=camera_info_msg(camera_file))
        t0, t1 = node.drive(2.5, image=photo, axes=[0.0, 1.0], info=camera_info_msg(camera_file))
        expected = offline(photo, camera_file, u_op=MAX_U, omega_op=0.0)
        window = node.cmd.between(t0 + 1.2, t1)
        assert window and all(m.linear.x == pytest.approx(expected.u, abs=1e-6) for m in window)
    finally:
        node.stop()


def test_roslaunch_file_starts_the_node_from_a_chair_config_with_remapped_topics(ros, tmp_path, photo, camera_file):
    from geometry_msgs.msg import Twist

    chair = tmp_path / "chair.yaml"
    chair.write_text(f"camera:\n  source: ros:camera/image_raw\n  calibration: {camera_file}\n"
                     "device:\n  backend: joy\n  max_u: 0.4\n")
    exe = tmp_path / "wheelchair-vs"
    exe.write_text(f"#!/bin/sh\nexec {sys.executable} -m wheelchair_vs.cli \"$@\"\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    env = dict(os.environ, ROS_NAMESPACE="/launchtest", WHEELCHAIR_VS_EXE=str(exe),
               ROS_PACKAGE_PATH=f"{REPO / 'ros'}:{os.environ.get('ROS_PACKAGE_PATH', '/usr/share')}")
    cmd = Collector(ros, "/launchtest/chair/cmd_vel", Twist)
    log = open(tmp_path / "roslaunch.log", "w")
    launch = subprocess.Popen(["roslaunch", str(REPO / "launch" / "wheelchair_vs.launch"),
                               f"config:={chair}", "cmd_vel:=chair/cmd_vel", "image:=cam/image"],
                              env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        if not cmd.wait(1, timeout=40):
            pytest.fail(f"roslaunch: no cmd_vel on the remapped topic; log:\n{(tmp_path / 'roslaunch.log').read_text()}")
        from sensor_msgs.msg import Image, Joy

        from wheelchair_vs.sources import image_to_msg

        img_pub = ros.Publisher("/launchtest/cam/image", Image, queue_size=2)
        joy_pub = ros.Publisher("/launchtest/joy", Joy, queue_size=2)
        deadline = time.time() + 10
        while img_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        t_arm = time.time()
        while time.time() - t_arm < 3.0:
            joy_pub.publish(Joy(axes=[0.0, 0.0 if time.time() - t_arm < 0.6 else 1.0]))
            img_pub.publish(image_to_msg(photo))
            time.sleep(1.0 / RATE)
        expected = offline(photo, camera_file, u_op=0.4, omega_op=0.0)  # full stick = the config's max_u
        window = cmd.between(t_arm + 2.0, time.time())
        assert window and all(m.linear.x == pytest.approx(expected.u, abs=1e-6) for m in window)
    finally:
        stop_process(launch, signal.SIGINT, timeout=15)
        log.close()


def test_run_command_with_a_ros_camera_and_joystick_publishes_cmd_vel_and_stops_on_camera_loss(
        ros, tmp_path, photo, camera_file):
    from geometry_msgs.msg import Twist

    chair = tmp_path / "chair.yaml"
    chair.write_text("camera:\n  source: ros:camera/image_raw\n"
                     f"  calibration: {camera_file}\n  timeout: 0.25\n"
                     "device:\n  backend: joy\n  topic: joy\n  max_u: 0.5\n")
    env = dict(os.environ, ROS_NAMESPACE="/runtest")
    log = open(tmp_path / "run.log", "w")
    proc = subprocess.Popen([sys.executable, "-m", "wheelchair_vs.cli", "run", "--config", str(chair)], env=env,
                            stdout=log, stderr=subprocess.STDOUT)
    try:
        cmd = Collector(ros, "/runtest/cmd_vel", Twist)
        if not cmd.wait(1, timeout=40):  # camera timeouts publish stops while it waits for images
            pytest.fail(f"run: nothing on cmd_vel; log:\n{(tmp_path / 'run.log').read_text()}")
        node = NodeUnderTest.__new__(NodeUnderTest)  # only its publishers and drive()
        from sensor_msgs.msg import Image, Joy

        node.rospy = ros
        node.image_pub = ros.Publisher("/runtest/camera/image_raw", Image, queue_size=2)
        node.joy_pub = ros.Publisher("/runtest/joy", Joy, queue_size=2)
        deadline = time.time() + 10
        while node.image_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        node.drive(0.6, image=photo, axes=[0.0, 0.0])
        t0, t1 = node.drive(2.5, image=photo, axes=[0.0, 1.0])
        expected = offline(photo, camera_file, u_op=MAX_U, omega_op=0.0)
        window = cmd.between(t0 + 1.2, t1)
        assert window and all(m.linear.x == pytest.approx(expected.u, abs=1e-6) for m in window)
        t_last, _ = node.drive(1.0, axes=[0.0, 1.0])
        zeros = [t for t, m in cmd.msgs if t >= t_last and m.linear.x == 0.0 and m.angular.z == 0.0]
        assert zeros and zeros[0] - t_last <= 0.5
    finally:
        stop_process(proc)
        log.close()


def test_ros_image_source_delivers_stamped_frames_with_camera_info_and_times_out(ros, photo, camera_file):
    from sensor_msgs.msg import CameraInfo, Image

    from wheelchair_vs.sources import RosImageSource, SourceTimeout, image_to_msg

    img_pub = ros.Publisher("/srctest/camera/image_raw", Image, queue_size=2)
    info_pub = ros.Publisher("/srctest/camera/camera_info", CameraInfo, queue_size=2)
    src = RosImageSource("/srctest/camera/image_raw", "/srctest/camera/camera_info", timeout=0.3)
    try:
        deadline = time.time() + 10
        while (img_pub.get_num_connections() == 0 or info_pub.get_num_connections() == 0) and time.time() < deadline:
            time.sleep(0.05)
        info_pub.publish(camera_info_msg(camera_file))
        time.sleep(0.3)
        img_pub.publish(image_to_msg(photo, stamp=1234.5))
        frame = src.read(timeout=5.0)
        assert frame.stamp == pytest.approx(1234.5) and np.array_equal(frame.image, photo)
        assert frame.camera_info is not None and frame.camera_info.fx == pytest.approx(camera_info_msg(camera_file).K[0])
        t0 = time.monotonic()
        with pytest.raises(SourceTimeout, match="no image within"):
            src.read()                                    # nothing more published
        assert 0.25 <= time.monotonic() - t0 < 1.0
    finally:
        src.close()
