"""The ROS 1 node against a real master on loopback: a test publisher sends real photographs and joystick
messages, and what arrives on cmd_vel, the force topic, ~features, ~overlay and /diagnostics is checked against
the core run offline on the same image. The node is an adapter around the one frame loop (loop.ChairLoop): it
publishes the SafetySupervisor's output on every control tick (30 Hz), so a silent camera, a stalled
perception thread and camera stamps that jump or run backwards all reach cmd_vel as the supervisor's stop.
Going blind: the crawl, the blind turn limit and the blind stop. Also: parameters that would loosen safety are
refused, camera_info as the calibration, the Omni's dead-man button, the rosbag and CSV written by a run, and
the roslaunch file.

A real sensor never delivers two bit-identical frames (the supervisor takes that for a frozen driver), so the
publisher flips one bit of the top image row per frame (``frame``); the features do not change.

The master is started on a free port and stopped by PID; each node runs in its own namespace."""
import json
import math
import os
import signal
import socket
import stat
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from wheelchair_vs import AssistanceController, Camera, ControlInput, ControlParams, Features, Pipeline

REPO = Path(__file__).resolve().parents[1]
from shared_data import DATA, require  # noqa: E402
RATE = 15.0          # camera (and joystick) rate of the test publisher, in [Hz]
CONTROL_RATE = 30.0  # the node's default control rate: one cmd_vel per tick, in [Hz]
MAX_U, MAX_OMEGA = 0.5, 0.8  # the node's default full-stick speeds
U_CAP, OMEGA_CAP, FORCE_CAP = 0.8, 1.0, 2.31  # SafetyCaps
DEGRADED_U = 0.15    # SafetyParams.degraded_u_max, in [m/s]
STOP_WITHIN = 0.5    # every stop below must reach cmd_vel within this, in [s]
CONFIRM_S = 1.0      # SafetyParams.feature_confirm_time: a new corridor is trusted after this, in [s]
ARM_S = 1.1          # neutral stick with frames: the interlock releases and the corridor is trusted, in [s]
HALF = [0.0, 0.5]    # Joy axes, half stick forward: u about 0.35 m/s on the photo, braked to zero in 0.09 s


def yud() -> Path:
    path = DATA / "yud-indoor"
    require(path / "ground_truth.json")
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


def frame(image: np.ndarray, i: int) -> np.ndarray:
    """The image with one bit of its top row flipped at column i: never equal to the frame before."""
    out = image.copy()
    out[0, i % out.shape[1], 0] ^= 1
    return out


def is_zero(m) -> bool:
    return m.linear.x == 0.0 and m.angular.z == 0.0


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
        return [m for t, m in list(self.msgs) if t0 <= t < t1]

    def timed(self, t0, t1=math.inf):
        return [(t, m) for t, m in list(self.msgs) if t0 <= t < t1]

    def wait(self, n=1, timeout=30.0):
        deadline = time.time() + timeout
        while len(self.msgs) < n and time.time() < deadline:
            time.sleep(0.05)
        return len(self.msgs) >= n


def diag_values(msg) -> dict:
    return {kv.key: kv.value for kv in msg.status[0].values}


# A node with a fake perception (the make_process hook of ros.node.main): constant features from the JSON spec in
# WVS_FAKE; with "block_after" N it blocks forever in the N+1-th call, after writing the wall time to "marker";
# with "blind_file" it reports no corridor (no vanishing point) while that file exists.
FAKE_NODE = r'''
import json, os, sys, threading, time
from types import SimpleNamespace

spec = json.loads(os.environ["WVS_FAKE"])


def make_process(camera_file, camera_info, control_params):
    calls = [0]

    def perceive(image, t):
        calls[0] += 1
        if spec.get("block_after") and calls[0] > spec["block_after"]:
            with open(spec["marker"], "w") as f:
                f.write(repr(time.time()))
            threading.Event().wait()          # a stalled perception: never returns
        feats = dict(spec["features"])
        if calls[0] <= spec.get("wrong_first", 0):   # a wrong corridor for the first frames (x_f +0.9, θ_m -0.5)
            feats["x_f"] += 0.9
            feats["theta_m"] -= 0.5
        elif spec.get("wrong_first") and calls[0] == spec["wrong_first"] + 1:
            with open(spec["marker"], "w") as f:
                f.write(repr(time.time()))
        if spec.get("blind_file") and os.path.exists(spec["blind_file"]):   # the camera sees no corridor
            f = SimpleNamespace(valid=False, valid_vp=False, valid_left=False, valid_right=False, **feats)
            return SimpleNamespace(features=f, status="no_vanishing_point", timings_ms={"fake": 0.0})
        f = SimpleNamespace(valid=True, valid_vp=True, valid_left=True, valid_right=True, **feats)
        return SimpleNamespace(features=f, status="ok", timings_ms={"fake": 0.0})
    return perceive


from wheelchair_vs.ros import node as ros_node

sys.exit(ros_node.main(camera_file=spec.get("camera"), device=spec.get("device"), config_file=spec.get("config"),
                       argv=["wheelchair_vs"] + sys.argv[1:], make_process=make_process))
'''


class NodeUnderTest:
    """The node in a subprocess, in namespace ``ns``, with a test publisher for its inputs: ``wheelchair-vs ros``
    (``args``), or with ``fake`` (a spec for FAKE_NODE) the same node with a fake perception."""

    def __init__(self, rospy, ns, args, log_dir, fake=None):
        from geometry_msgs.msg import PoseStamped, Twist
        from sensor_msgs.msg import CameraInfo, Image, Joy
        from std_msgs.msg import Float64MultiArray

        from wheelchair_vs.ros.devices import omni_msg_classes

        self.rospy, self.ns = rospy, ns
        env = dict(os.environ, ROS_NAMESPACE=ns)
        self.log_path = Path(log_dir) / f"{ns.strip('/')}.log"
        self._log = open(self.log_path, "w")
        if fake is None:
            cmd = [sys.executable, "-m", "wheelchair_vs.cli", "ros", *args]
        else:
            script = Path(log_dir) / "fake_node.py"
            script.write_text(FAKE_NODE)
            env["WVS_FAKE"] = json.dumps(fake)
            cmd = [sys.executable, str(script), *args]
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT)
        self.cmd = Collector(rospy, f"{ns}/cmd_vel", Twist)
        self.feats = Collector(rospy, f"{ns}/wheelchair_vs/features", Float64MultiArray)
        self.image_pub = rospy.Publisher(f"{ns}/camera/image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher(f"{ns}/camera/camera_info", CameraInfo, queue_size=2)
        self.joy_pub = rospy.Publisher(f"{ns}/joy", Joy, queue_size=2)
        self.pose_pub = rospy.Publisher(f"{ns}/phantom/pose", PoseStamped, queue_size=2)
        self.button_pub = rospy.Publisher(f"{ns}/phantom/button", omni_msg_classes()["OmniButtonEvent"],
                                          queue_size=2)
        self.frames = 0              # frames published so far (the bit flipped in each)
        self.stamp_offset = 0.0      # added to the image header stamps, in [s] (a camera clock that jumped)
        self.last_publish = None     # wall time of the last publish, in [s]
        # The control timer publishes zero cmd_vel until there are inputs: that is the node being up.
        if not self.cmd.wait(1, timeout=40):
            self.stop()
            pytest.fail(f"node {ns} published nothing on cmd_vel; log:\n{self.log_path.read_text()}")
        deadline = time.time() + 10
        while self.image_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)

    def drive(self, seconds, image=None, axes=None, pose=None, button=None, info=None, rate=RATE,
              stamp=None, until=None):
        """Publish the given inputs at ``rate`` for ``seconds`` (or until ``until()``); image header stamps are
        ROS time + ``stamp_offset``, or ``stamp(now)``. Returns (start, end) wall times."""
        from geometry_msgs.msg import PoseStamped
        from sensor_msgs.msg import Joy

        from wheelchair_vs.ros.messages import image_to_msg

        rospy = self.rospy
        t0 = time.time()
        i = 0
        while time.time() - t0 < seconds and not (until is not None and until()):
            now = rospy.Time.now()
            if button is not None:
                b = self.button_pub.data_class()
                b.grey_button, b.white_button = int(button), 0
                self.button_pub.publish(b)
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
                s = stamp(now.to_sec()) if stamp is not None else now.to_sec() + self.stamp_offset
                self.image_pub.publish(image_to_msg(frame(image, self.frames), s))
                self.frames += 1
            self.last_publish = time.time()
            i += 1
            time.sleep(max(0.0, t0 + i / rate - time.time()))
        return t0, time.time()

    def arm(self, image, omni=False, button=None):
        """Fresh inputs with the stick at neutral: the supervisor's start-up interlock releases."""
        # 1.1 s: a fresh node trusts a corridor only after its readings agree for feature_confirm_time (1 s)
        if omni:
            return self.drive(ARM_S, image=image, pose=(0.0, 0.0, 0.0), button=button)
        return self.drive(ARM_S, image=image, axes=[0.0, 0.0])

    def moving(self) -> bool:
        return bool(self.cmd.msgs) and self.cmd.msgs[-1][1].linear.x > 0.0

    def alive(self):
        return self.proc.poll() is None

    def stop(self):
        stop_process(self.proc)
        self._log.close()


def assert_stops_and_stays_stopped(collector, t_onset, hold=2.0, within=STOP_WITHIN):
    """cmd_vel reaches zero within ``within`` of ``t_onset`` and stays zero, published on every control tick,
    for ``hold`` seconds after that. Returns the stop latency, in [s]."""
    after = collector.timed(t_onset)
    zeros = [t for t, m in after if is_zero(m)]
    assert zeros, "cmd_vel never reached zero"
    latency = zeros[0] - t_onset
    assert latency <= within, f"cmd_vel reached zero {latency:.3f} s after the onset (allowed {within} s)"
    held = [(t, m) for t, m in after if zeros[0] <= t <= zeros[0] + hold]
    moving = [(round(t - t_onset, 3), m.linear.x, m.angular.z) for t, m in held if not is_zero(m)]
    assert not moving, f"cmd_vel moved again after the stop: {moving[:5]}"
    assert held[-1][0] >= zeros[0] + hold - 0.1, "the measurement does not cover the hold time"
    assert len(held) >= CONTROL_RATE * hold * 0.7, f"only {len(held)} cmd_vel in {hold} s: not every tick"
    print(f"stop latency {latency:.3f} s, then {len(held)} zero cmd_vel in {hold} s")
    return latency


@pytest.fixture(scope="module")
def camera_file():
    return yud() / "ground_truth.json"


@pytest.fixture(scope="module")
def photo():
    return cv2.imread(str(yud() / "P1080062.jpg"))


def offline_features(photo, camera_file):
    """The full detection of the photo: what the node's first frame gives. Its later frames are tracked (line
    tracking is on by default) and come within PERCEPTION_TOLERANCE of it."""
    pipe = Pipeline(Camera.from_file(str(camera_file)), ControlParams.paper_defaults())
    res = pipe.perceive(photo, 0.0)
    assert res.status == "ok"
    return res.features


# How far the node's tracked frames of the still photo may lie from its full detection (x_f, θ_m [rad]). The
# photo's left boundary is a metal kick plate with two parallel edges 3-4° apart at the image border; the full
# detection takes the top one, the tracked frames move to the bottom one within ten frames (θ_m 0.623 -> 0.550,
# x_f within 0.002; offline, Pipeline(tracking=True) on 24 frames of the photo, docs/line-tracking.md).
PERCEPTION_TOLERANCE = (0.005, 0.08)


def row_law(row, u_op, omega_op):
    """law() on the features one ~features row (or log row) says the node perceived on that frame."""
    return law(SimpleNamespace(**{k: row[k] for k in ("x_f", "y_f", "theta_m", "rho_m")}), u_op, omega_op)


def assert_perceived_the_photo(rows, features):
    """Every row's features are the photo's corridor: within PERCEPTION_TOLERANCE of its full detection."""
    dx, dth = PERCEPTION_TOLERANCE
    assert rows and all(r["valid_vp"] == 1.0 for r in rows)
    assert all(abs(r["x_f"] - features.x_f) <= dx and abs(r["theta_m"] - features.theta_m) <= dth for r in rows), (
        [(r["x_f"], r["theta_m"]) for r in rows], features.x_f, features.theta_m)


def law(features, u_op, omega_op):
    """The law on these features (offline) with the parameters of a node started without a chair YAML (the
    documented default chair, config.default_control_params), as the supervisor runs it on a fresh frame, and
    what the limits leave of it: (u, ω, force capped)."""
    from wheelchair_vs.config import default_control_params

    f = features
    s = Features(x_f=f.x_f, y_f=f.y_f, theta_m=f.theta_m, rho_m=f.rho_m)
    out = AssistanceController(default_control_params()).step(ControlInput(s, u_op=u_op, omega_op=omega_op))
    force = np.asarray(out.force, float)
    norm = np.linalg.norm(force)
    return (min(max(out.u, -0.3), U_CAP), min(max(out.omega, -OMEGA_CAP), OMEGA_CAP),
            force * (FORCE_CAP / norm) if norm > FORCE_CAP else force, out)


def feature_rows(collector, t0, t1=math.inf):
    """The ~features messages received in [t0, t1) as dicts (one per control tick with a new frame)."""
    return [dict(zip(m.layout.dim[0].label.split(","), m.data)) for m in collector.between(t0, t1)]


def assert_commands_are_the_supervised_law(window, rows, features, u_op, omega_op=0.0):
    """A tick with a new frame runs the law on that frame's features (its ~features row); the ticks between run it on features
    predicted from the commanded motion (eq 7-8). The test's camera does not move with the chair, so each new
    frame puts the features back where the prediction had moved them: cmd_vel saw-tooths around the law's
    command (0.03-0.134 m/s on this photo while turning at 0.8-0.95 rad/s: the bound 0.15 is that measured
    spread, which grew from 0.1 when the vanishing point's refinement moved this photo's features by 0.5 deg),
    the acceleration limit (0.033 m/s per tick) bounding each step of u. The turn rate of a tick with a new frame (~features) is the law's exactly
    (its rate limit, 0.13 rad/s per tick, does not bind); the law's own u on each new frame is in the log
    (u_law, test_rosbag_and_csv...). The frames' features are the photo's (assert_perceived_the_photo); the
    commands between lie within those spreads of the range of the frames' laws."""
    assert window and rows
    assert_perceived_the_photo(rows, features)
    laws = [row_law(r, u_op, omega_op) for r in rows]
    us, ws = np.array([m.linear.x for m in window]), np.array([m.angular.z for m in window])
    assert np.all(np.abs(us) <= U_CAP + 1e-9) and np.all(np.abs(ws) <= OMEGA_CAP + 1e-9)
    lu, lw = [lw[0] for lw in laws], [lw[1] for lw in laws]
    assert min(lu) - 0.15 <= us.min() and us.max() <= max(lu) + 0.15, (us, lu)
    assert min(lw) - 0.1 <= ws.min() and ws.max() <= max(lw) + 0.1, (ws, lw)
    assert all(r["u_op"] == pytest.approx(u_op, abs=1e-12) for r in rows)
    assert_turn_rates_are_the_law(rows, lw)
    assert all(abs(r["u"] - u) <= 0.15 for r, u in zip(rows, lu))


OMEGA_STEP = 4.0 / CONTROL_RATE  # SafetyParams.omega_accel_max over one control tick, in [rad/s]


def assert_turn_rates_are_the_law(rows, omegas):
    """The turn rate of a tick with a new frame is the law's on that frame's features, exactly, unless the
    supervisor's acceleration limit held it: the tracked frames of the still photo move θ_m by up to 0.03 rad
    from one frame to the next, the law's ω by up to 0.08 rad/s, and the tick before ran on a prediction. So most
    rows are exact and every one lies within one tick's limit of its law."""
    got = np.array([r["omega"] for r in rows])
    exact = np.abs(got - np.asarray(omegas)) <= 1e-6
    assert exact.mean() >= 0.75 and np.all(np.abs(got - omegas) <= OMEGA_STEP + 1e-6), (list(got), list(omegas))


@pytest.fixture(scope="module")
def features(photo, camera_file):
    return offline_features(photo, camera_file)


@pytest.fixture(scope="module")
def joy_node(ros, tmp_path_factory, camera_file):
    out = tmp_path_factory.mktemp("joy_node")
    node = NodeUnderTest(ros, "/joytest", ["--camera", str(camera_file), f"_rosbag:={out / 'run.bag'}",
                                           "_rosbag_images:=true", f"_log_csv:={out / 'run.csv'}"], out)
    node.out = out
    yield node
    node.stop()


def test_cmd_vel_is_the_supervised_law_on_every_control_tick_not_every_frame(joy_node, photo, features):
    from diagnostic_msgs.msg import DiagnosticArray

    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    joy_node.arm(photo)
    t0, t1 = joy_node.drive(3.0, image=photo, axes=[0.0, 1.0])        # full forward
    u, omega, _, raw = law(features, MAX_U, 0.0)
    assert 0.0 < u < U_CAP and raw.u == pytest.approx(u)   # the law on this photo is within the caps
    window = joy_node.cmd.between(t0 + 1.2, t1)                        # after the acceleration ramp
    span = t1 - (t0 + 1.2)
    assert CONTROL_RATE * span * 0.7 <= len(window) <= CONTROL_RATE * span * 1.3  # one per tick, at 30 Hz
    assert len(window) >= 1.5 * RATE * span                           # twice the camera rate
    rows = feature_rows(joy_node.feats, t0 + 1.2, t1)
    assert RATE * span * 0.7 <= len(rows) <= RATE * span * 1.3           # ~features: one per new frame
    assert_commands_are_the_supervised_law(window, rows, features, MAX_U)
    assert diag.wait(2, timeout=3)
    values = diag_values(diag.msgs[-1][1])
    assert RATE * 0.7 <= float(values["camera_rate_hz"]) <= RATE * 1.3
    assert CONTROL_RATE * 0.7 <= float(values["cmd_vel_rate_hz"]) <= CONTROL_RATE * 1.3
    assert RATE * 0.7 <= float(values["device_rate_hz"]) <= RATE * 1.3  # Joy published with each frame
    assert RATE * 0.7 <= float(values["perception_rate_hz"]) <= RATE * 1.3
    assert 0 < float(values["perception_ms_mean"]) < 1000 / RATE
    # line tracking is on by default; the still photo's frames are tracked between its full detections
    assert values["tracking"] == "on" and 0.5 <= float(values["tracked_share"]) < 1.0, values["tracked_share"]
    assert float(values["camera_timeout_s"]) == pytest.approx(0.3)     # the supervisor's frame timeout
    assert float(values["device_timeout_s"]) == pytest.approx(0.2)     # its joystick timeout
    assert values["safety_state"] == "active"
    assert values["frame_freshness"] == "fresh" and values["joystick_freshness"] == "fresh"
    assert float(values["confidence"]) == pytest.approx(features.confidence, abs=1e-3)
    assert diag.msgs[-1][1].status[0].level == 0                       # OK
    diag.sub.unregister()


def test_turning_the_stick_left_gives_the_supervised_law_for_a_left_turn(joy_node, photo, features):
    joy_node.drive(0.5, image=photo, axes=[0.0, 0.0])  # arm through a neutral stick (the start-up interlock)
    t0, t1 = joy_node.drive(2.0, image=photo, axes=[0.5, 0.5])
    su = (0.5 - 0.05) / 0.95  # the default dead zone rescales the deflection
    assert_commands_are_the_supervised_law(joy_node.cmd.between(t0 + 1.2, t1),
                                           feature_rows(joy_node.feats, t0 + 1.2, t1), features, su * MAX_U,
                                           su * MAX_OMEGA)


def test_neutral_stick_gives_zero_cmd_vel_although_the_assistance_would_move(joy_node, photo, features):
    feats = joy_node.feats
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 0.0])
    _, _, _, would = law(features, 0.0, 0.0)
    assert abs(would.u) + abs(would.omega) > 1e-3      # eq (13) alone would move the chair here
    window = joy_node.cmd.between(t0 + 0.7, t1)
    assert len(window) >= CONTROL_RATE * 0.5
    assert all(is_zero(m) for m in window)
    assert feats.wait(3)
    rows = feature_rows(feats, t0 + 0.7, t1)
    assert len(rows) >= RATE * 0.5                      # one ~features per new frame
    row = rows[-1]
    assert row["valid_vp"] == 1.0 and row["u_op"] == 0.0 and row["u"] == 0.0
    assert_perceived_the_photo(rows, features)                 # the corridor is seen, the chair still does not move
    _, _, _, would_here = row_law(row, 0.0, 0.0)
    assert abs(would_here.u) + abs(would_here.omega) > 1e-3


def test_law_commands_beyond_the_limits_never_reach_cmd_vel(ros, tmp_path, camera_file):
    """Features at which the law asks for 4.3 m/s and -2.7 rad/s (x_f 0.5, θ_m 1.2 rad: J_s nearly singular,
    a plausible but extreme reading; the perception's integrity checks refuse the photograph that used to give
    it, so a fake perception gives it here): cmd_vel stays within the caps, 0.8 m/s and 1 rad/s."""
    x_f, y_f, theta_m = 0.5, -0.05, 1.2
    extreme = SimpleNamespace(x_f=x_f, y_f=y_f, theta_m=theta_m,
                              rho_m=x_f * math.cos(theta_m) + y_f * math.sin(theta_m), confidence=1.0)
    from wheelchair_vs.config import default_control_params

    s = Features(x_f=extreme.x_f, y_f=extreme.y_f, theta_m=extreme.theta_m, rho_m=extreme.rho_m)
    raw = AssistanceController(default_control_params()).step(ControlInput(s, u_op=MAX_U, omega_op=0.0))
    assert abs(raw.u) > 2 * U_CAP and abs(raw.omega) > 2 * OMEGA_CAP   # the law alone is beyond the caps
    node = NodeUnderTest(ros, "/limitstest", [], tmp_path, fake=fake_spec(extreme, camera_file))
    try:
        photo = np.full((480, 640, 3), 128, np.uint8)   # the fake perception ignores the pixels
        node.arm(photo)
        t0, t1 = node.drive(2.0, image=photo, axes=[0.0, 1.0])
        window = node.cmd.between(t0, t1)
        assert len(window) >= CONTROL_RATE * 1.5
        assert max(abs(m.linear.x) for m in window) <= U_CAP + 1e-9
        assert max(abs(m.angular.z) for m in window) <= OMEGA_CAP + 1e-9
        assert max(abs(m.angular.z) for m in window) >= 0.9 * OMEGA_CAP, "the turn-rate cap binds"
        assert node.alive()
    finally:
        node.stop()


def test_every_cmd_vel_has_its_ticks_safety_state_on_the_safety_topic_and_a_stop_is_counted_with_its_reason(
        joy_node, photo):
    """~safety (diagnostic_msgs/DiagnosticStatus): one per control tick, carrying the command that tick sent on
    cmd_vel in full and the supervisor's state, reasons and must_stop; a silent camera is counted as one stop,
    for stale_frame, and /diagnostics says so too (stops, last_stop_reasons) after the state has become
    waiting_for_neutral."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    from wheelchair_vs.ros.messages import read_safety_status

    safety = Collector(joy_node.rospy, "/joytest/wheelchair_vs/safety", DiagnosticStatus)
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    time.sleep(0.5)
    joy_node.arm(photo)
    t0, _ = joy_node.drive(1.0, image=photo, axes=HALF)
    assert joy_node.moving()
    joy_node.drive(1.5, axes=HALF)                                    # camera gone: a stop
    t1, t2 = joy_node.drive(1.0, image=photo, axes=HALF)             # camera back, stick held: interlock
    cmds = joy_node.cmd.between(t0, t2 - 0.2)
    rows = [read_safety_status(m) for m in safety.between(t0 - 0.2, t2)]  # a margin: two topics, two links
    assert len(rows) >= 0.9 * len(cmds) and len(cmds) >= CONTROL_RATE * 2.5
    sent = {(r["u"], r["omega"]) for r in rows}
    assert all((m.linear.x, m.angular.z) in sent for m in cmds)     # each command, exactly, beside its state
    states = [r["state"] for r in rows]
    assert "active" in states and "stopping" in states and states[-1] == "waiting_for_neutral", set(states)
    stopping = [r for r in rows if r["state"] == "stopping"]
    assert all(r["must_stop"] == 1 and "stale_frame" in r["reasons"] for r in stopping)
    driving = [r for r in rows if r["state"] == "active" and r["u"] > 0.0]  # (a neutral stick is a must_stop)
    assert driving and all(r["must_stop"] == 0 for r in driving)
    # The supervisor's user input that tick: the test publishes the stick at 15 Hz, under the 0.2 s timeout.
    assert all(r["device_state"] == "ok" and 0.0 <= r["joystick_age_s"] < 0.2 for r in driving)
    assert rows[-1]["stops"] == rows[0]["stops"] + 1 and "stale_frame" in rows[-1]["last_stop_reasons"]
    assert "stale_frame" not in rows[-1]["reasons"]                  # the cause is gone, the count keeps it
    joy_node.drive(1.2, image=photo, axes=HALF)                      # a /diagnostics (1 Hz) since then
    mine = [m for t, m in diag.timed(t2) if m.status and m.status[0].name.startswith("/joytest/")]
    assert mine, "no /diagnostics from the node"
    values = diag_values(mine[-1])
    assert values["safety_state"] == "waiting_for_neutral" and "stale_frame" in values["last_stop_reasons"]
    assert int(values["stops"]) == rows[-1]["stops"]
    safety.sub.unregister()
    diag.sub.unregister()


def test_silent_camera_stops_the_chair_within_half_a_second(joy_node, photo):
    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=HALF)
    assert joy_node.moving()
    t_due = joy_node.last_publish + 1.0 / RATE                        # the first frame that did not come
    joy_node.drive(2.8, axes=HALF)                                    # stick held, camera gone
    assert_stops_and_stays_stopped(joy_node.cmd, t_due)              # 0.3 s frame timeout + braking at 4 m/s²
    assert joy_node.alive()


def test_after_a_stop_the_chair_resumes_only_through_a_neutral_stick(joy_node, photo):
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 1.0])         # camera back, stick still pushed
    assert len(joy_node.cmd.between(t0, t1)) >= CONTROL_RATE
    assert all(is_zero(m) for m in joy_node.cmd.between(t0, t1))
    joy_node.arm(photo)
    t0, t1 = joy_node.drive(1.5, image=photo, axes=[0.0, 1.0])
    assert joy_node.cmd.between(t1 - 0.3, t1)[-1].linear.x > 0.0


def test_silent_joystick_stops_the_chair_within_its_timeout_and_braking(joy_node, photo):
    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert joy_node.moving()
    t_last = joy_node.last_publish                                    # the last Joy message
    joy_node.drive(2.5, image=photo)                                  # camera on, joystick silent
    assert_stops_and_stays_stopped(joy_node.cmd, t_last)              # 0.2 s timeout + braking at 4 m/s²


def test_non_finite_joystick_is_a_fault_neutral_and_the_node_survives(joy_node, photo):
    from diagnostic_msgs.msg import DiagnosticArray

    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert joy_node.moving()
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    t0, t1 = joy_node.drive(2.5, image=photo, axes=[float("nan"), 1.0])
    assert_stops_and_stays_stopped(joy_node.cmd, t0, hold=1.8)
    assert joy_node.alive()
    assert diag.wait(1, timeout=3)
    values = diag_values(diag.msgs[-1][1])
    assert int(float(values["device_faults"])) >= 1 and values["device_state"] == "fault"
    assert values["safety_state"] == "stopping" and "bad_user_input" in values["safety_reasons"]
    diag.sub.unregister()


def test_undecodable_image_messages_are_not_frames_the_chair_stops_and_the_node_survives(joy_node, photo):
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import Joy

    from wheelchair_vs.ros.messages import image_to_msg

    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=HALF)
    assert joy_node.moving()
    bad = image_to_msg(photo)
    bad.data = bad.data[: len(bad.data) // 2]         # truncated buffer: does not convert
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    t0 = time.time()
    while time.time() - t0 < 2.6:
        joy_node.joy_pub.publish(Joy(axes=HALF))
        joy_node.image_pub.publish(bad)
        time.sleep(1.0 / RATE)
    assert_stops_and_stays_stopped(joy_node.cmd, t0)
    assert joy_node.alive()
    assert diag.wait(1, timeout=3)
    values = diag_values(diag.msgs[-1][1])
    assert int(float(values["bad_images"])) >= 10 and int(float(values["errors"])) >= 10
    assert values["frame_freshness"] == "old"
    diag.sub.unregister()


def test_frames_the_perception_rejects_slow_the_chair_to_the_degraded_crawl(joy_node, photo):
    from diagnostic_msgs.msg import DiagnosticArray

    joy_node.arm(photo)
    joy_node.drive(1.0, image=photo, axes=[0.0, 1.0])
    assert joy_node.moving()
    small = np.random.default_rng(3).integers(0, 255, (240, 320, 3), dtype=np.uint8)  # not the calibrated size
    diag = Collector(joy_node.rospy, "/diagnostics", DiagnosticArray)
    t0, t1 = joy_node.drive(2.0, image=small, axes=[0.0, 1.0])
    late = joy_node.cmd.between(t0 + 0.4 + 0.3, t1)                   # the 0.4 s hold, then the ramp down
    assert len(late) >= CONTROL_RATE
    assert all(abs(m.linear.x) <= DEGRADED_U + 1e-9 for m in late)
    assert joy_node.alive()
    assert diag.wait(1, timeout=3)
    values = diag_values(diag.msgs[-1][1])
    assert int(float(values["perception_errors"])) >= 10
    assert values["safety_state"] == "degraded" and "features_lost" in values["safety_reasons"]
    diag.sub.unregister()


def test_overlay_image_is_published(joy_node, photo):
    from sensor_msgs.msg import Image

    from wheelchair_vs.ros.messages import image_from_msg

    ov = Collector(joy_node.rospy, "/joytest/wheelchair_vs/overlay", Image)
    time.sleep(0.5)
    joy_node.drive(1.0, image=photo, axes=[0.0, 0.0])
    assert ov.wait(1, timeout=3)
    img = image_from_msg(ov.msgs[-1][1])
    assert img.shape == photo.shape
    assert np.abs(img.astype(int) - photo.astype(int)).max() > 50       # something is drawn
    ov.sub.unregister()


def test_rosbag_and_csv_written_by_the_run_read_back(joy_node, photo, features):
    """Last test of the joy node: stop it and read what it recorded (one row per tick with a new frame)."""
    import rosbag

    from wheelchair_vs.frame_log import FEATURE_FIELDS, read_log
    from wheelchair_vs.ros.messages import read_safety_status

    joy_node.arm(photo)
    joy_node.drive(2.5, image=photo, axes=[0.0, 1.0])
    joy_node.stop()
    time.sleep(0.5)  # the node's last ticks before it stopped reach the collector too (a race under load)
    received = [m for _, m in joy_node.cmd.msgs]
    log = read_log(joy_node.out / "run.csv")
    with rosbag.Bag(str(joy_node.out / "run.bag")) as bag:
        cmd = [(m.linear.x, m.angular.z) for _, m, _ in bag.read_messages(topics=["cmd_vel"])]
        feats = [m for _, m, _ in bag.read_messages(topics=["features"])]
        forces = [m for _, m, _ in bag.read_messages(topics=["force"])]
        images = bag.get_message_count(topic_filters=["camera/image_raw"])
        safety = [read_safety_status(m) for _, m, _ in bag.read_messages(topics=["safety"])]
    assert len(cmd) == len(feats) == len(forces) == len(safety) == len(log["t"]) > 20  # one per new frame
    # and an image for each, plus one for each frame perceived and replaced before a tick acted on it (under load
    # two frames can arrive between two ticks; the tracker moved on both: BagRecorder.write_perceived)
    perceived_only = images - len(safety)
    assert perceived_only >= 0
    # Each frame's supervisor state is in the bag beside its command, exactly as the CSV has it.
    assert [s["state"] for s in safety] == list(log["safety_state"])
    assert [s["u"] for s in safety] == [c[0] for c in cmd] and [s["t"] for s in safety] == list(log["t"])
    assert np.all(log["new_frame"] == 1)
    assert np.allclose([c[0] for c in cmd], log["u"]) and np.allclose([c[1] for c in cmd], log["omega"])
    assert feats[0].layout.dim[0].label.split(",") == FEATURE_FIELDS
    assert np.allclose([f.vector.x for f in forces], log["f_x"])
    moving = {round(c[0], 9) for c in cmd if c[0] != 0.0}
    assert moving and moving <= {round(m.linear.x, 9) for m in received}  # what the chair got is what was logged
    # On a tick with a new frame the supervisor ran the paper's law on that frame's features: exactly.
    fwd = np.flatnonzero((log["u_op"] == MAX_U) & (log["safety_state"] == "active") & (log["valid_vp"] == 1))
    assert len(fwd) >= 10
    raws = [row_law({k: log[k][i] for k in ("x_f", "y_f", "theta_m", "rho_m")}, MAX_U, 0.0)[3] for i in fwd]
    assert np.allclose(log["u_law"][fwd], [r.u for r in raws], atol=1e-9)
    assert np.allclose(log["omega_law"][fwd], [r.omega for r in raws], atol=1e-9)
    # The recorded ride replays offline: same frames, same features.
    # The recorded ride replays offline through the chair's loop: same frames, same features, the user command
    # the chair's loop had (the bag's joy_command), and the chair's state on each frame logged beside the replay's.
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(joy_node.out / "run.bag"),
                          "--camera", str(yud() / "ground_truth.json"), "--out", str(joy_node.out / "replay"),
                          "--no-video", "--no-plots", "--safety"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "the chair-recorded joy_command" in res.stderr
    again = read_log(joy_node.out / "replay" / "log.csv")
    assert len(again["t"]) == len(log["t"])
    ok = log["valid_vp"] == 1
    assert np.allclose(again["x_f"][ok], log["x_f"][ok], atol=1e-9)
    assert np.allclose(again["u_op"], log["u_op"], atol=1e-12)
    assert list(again["chair_safety_state"]) == list(log["safety_state"])
    assert np.array_equal(again["chair_u"], log["u"])
    print(res.stdout)  # how many frames' states agree (docs/real-chair.md)
    assert "is the replay's on" in res.stdout and f"of {len(log['t'])} frames" in res.stdout
    assert (f"{perceived_only} frame(s) the chair perceived" in res.stdout) == (perceived_only > 0), res.stdout
    # (The replay's own states differ from the chair's where the chair ticked without a new frame, as on this
    # node's camera-stall tests: those ticks are not in the bag. test_ros_bag.py replays a chair that ticked once
    # per frame, state for state.)


# -- camera stamps, perception stalls: a node with a fake perception ------------------------------------------------
def fake_spec(features, camera_file, **extra):
    spec = {"camera": str(camera_file), "features": {k: float(getattr(features, k)) for k in
                                                     ("x_f", "y_f", "theta_m", "rho_m", "confidence")}}
    spec.update(extra)
    return spec


@pytest.fixture(scope="module")
def stamp_node(ros, tmp_path_factory, features, camera_file):
    out = tmp_path_factory.mktemp("stamp_node")
    node = NodeUnderTest(ros, "/stamptest", [], out, fake=fake_spec(features, camera_file))
    yield node
    node.stop()


def _drive_then_jump(node, photo, jump):
    """Arm, drive forward, then shift the camera's stamps by ``jump`` seconds for good; returns the jump time."""
    from diagnostic_msgs.msg import DiagnosticArray

    node.arm(photo)
    node.drive(1.2, image=photo, axes=[0.0, 1.0])
    assert node.moving()
    diag = Collector(node.rospy, "/diagnostics", DiagnosticArray)
    node.stamp_offset += jump
    t_jump = time.time()
    node.drive(2.7, image=photo, axes=[0.0, 1.0])                    # stick held at full forward
    return t_jump, diag


def test_camera_stamps_jumping_back_10_s_stop_the_chair_within_half_a_second_for_2_s(stamp_node, photo):
    t_jump, diag = _drive_then_jump(stamp_node, photo, -10.0)
    assert_stops_and_stays_stopped(stamp_node.cmd, t_jump, hold=2.0)
    reasons = [diag_values(m)["safety_reasons"] for m in diag.between(t_jump)]
    assert any("frame_stamp_fault" in r for r in reasons), reasons
    diag.sub.unregister()


def test_camera_stamps_jumping_1e6_s_ahead_stop_the_chair_within_half_a_second_for_2_s(stamp_node, photo):
    t_jump, diag = _drive_then_jump(stamp_node, photo, 1e6)
    assert_stops_and_stays_stopped(stamp_node.cmd, t_jump, hold=2.0)
    values = [diag_values(m) for m in diag.between(t_jump)]
    assert any(v["frame_freshness"] == "stamp_ahead" for v in values), values
    diag.sub.unregister()


def test_camera_stamps_going_backwards_frame_to_frame_stop_the_chair(stamp_node, photo):
    """Last test of this node: a garbage clock that runs backwards never becomes fresh again."""
    from diagnostic_msgs.msg import DiagnosticArray

    stamp_node.arm(photo)                                              # on the re-anchored camera clock
    stamp_node.drive(1.2, image=photo, axes=[0.0, 1.0])
    assert stamp_node.moving()
    diag = Collector(stamp_node.rospy, "/diagnostics", DiagnosticArray)
    base = stamp_node.rospy.Time.now().to_sec() + stamp_node.stamp_offset
    sent = []

    def backwards(now):
        sent.append(base - 0.05 * len(sent))
        return sent[-1]

    t_onset = time.time()
    stamp_node.drive(2.7, image=photo, axes=[0.0, 1.0], stamp=backwards)
    assert np.all(np.diff(sent) < 0)
    assert_stops_and_stays_stopped(stamp_node.cmd, t_onset, hold=2.0)
    values = [diag_values(m) for m in diag.between(t_onset)]
    assert any(v["frame_freshness"] == "stamp_backwards" for v in values), values
    diag.sub.unregister()


def test_stalled_perception_thread_stops_the_chair_within_half_a_second(ros, tmp_path, photo, features,
                                                                        camera_file):
    marker = tmp_path / "stalled_at"
    node = NodeUnderTest(ros, "/stalltest", [], tmp_path,
                         fake=fake_spec(features, camera_file, block_after=25, marker=str(marker)))
    try:
        node.arm(photo)
        node.drive(8.0, image=photo, axes=HALF, until=marker.exists)
        assert marker.exists(), "the fake perception did not reach its stall"
        time.sleep(0.05)
        t_stall = float(marker.read_text())
        assert node.cmd.between(t_stall - 0.5, t_stall)[-1].linear.x > 0.0   # moving when it stalled
        node.drive(2.6, image=photo, axes=HALF)                       # images keep arriving, the stick held
        assert_stops_and_stays_stopped(node.cmd, t_stall, hold=2.0)
        assert node.alive()
    finally:
        node.stop()


def test_a_wrong_corridor_at_start_up_is_never_driven_on_and_the_right_one_takes_over(ros, tmp_path, photo,
                                                                                     features, camera_file):
    """The perception's first 8 frames (0.53 s, the mean wrong burst of the real-error model) report a wrong
    corridor (x_f +0.9, θ_m -0.5), then the right one. With the stick pushed from the start, cmd_vel stays zero
    until the right corridor has agreed with itself for feature_confirm_time, and the turn the chair then makes
    is the law's on the right features, not on the wrong ones."""
    from diagnostic_msgs.msg import DiagnosticArray

    marker = tmp_path / "right_from"
    node = NodeUnderTest(ros, "/startuptest", ["_diagnostics_rate:=5"], tmp_path,
                         fake=fake_spec(features, camera_file, wrong_first=8, marker=str(marker)))
    try:
        diag = Collector(ros, "/diagnostics", DiagnosticArray)
        t0, _ = node.drive(0.2, image=photo, axes=[0.0, 0.0])          # neutral: the interlock releases
        _, t1 = node.drive(3.5, image=photo, axes=HALF)                 # then half stick forward
        assert marker.exists(), "the fake perception never gave the right corridor"
        t_right = float(marker.read_text())
        assert t_right - t0 >= 0.4, "the wrong burst must come first"
        early = node.cmd.timed(t0, t_right + CONFIRM_S - 0.1)
        moving = [(round(t - t_right, 3), m.linear.x, m.angular.z) for t, m in early if not is_zero(m)]
        assert len(early) >= CONTROL_RATE * (t_right - t0 + CONFIRM_S - 0.1) * 0.7
        assert not moving, f"the chair moved before a corridor was trusted: {moving[:5]}"
        late = node.cmd.between(t_right + CONFIRM_S + 0.6, t1)
        assert late and all(m.linear.x > 0.0 for m in late), "the right corridor was never driven on"
        wrong = SimpleNamespace(**{k: getattr(features, k) for k in ("x_f", "y_f", "rho_m")})
        wrong.x_f, wrong.theta_m = features.x_f + 0.9, features.theta_m - 0.5
        u_op = MAX_U * HALF[1]
        _, omega_right, _, _ = law(features, u_op, 0.0)
        _, omega_wrong, _, _ = law(wrong, u_op, 0.0)
        assert abs(omega_right - omega_wrong) > 0.1, "the test cannot tell the two corridors apart"
        rows = feature_rows(node.feats, t_right + CONFIRM_S + 0.6, t1)
        assert rows and all(r["omega"] == pytest.approx(omega_right, abs=0.02) for r in rows), (
            [r["omega"] for r in rows], omega_right, omega_wrong)
        waiting = [m for m in diag.between(t0 + 0.3, t_right + CONFIRM_S - 0.2)   # this node's, not others'
                   if m.status and m.status[0].name.startswith("/startuptest/")]
        assert waiting and all("features_unconfirmed" in diag_values(m)["safety_reasons"] for m in waiting)
        assert all("confirming the corridor" in m.status[0].message for m in waiting), waiting[0].status[0].message
        diag.sub.unregister()
    finally:
        node.stop()


PREDICT_S = 3.0      # SafetyParams.feature_predict_time: lost features are predicted from the motion, in [s]
BLIND_OMEGA = 0.3    # SafetyParams.degraded_omega_max: blind turn-rate limit, times (1 - h), in [rad/s]
BLIND_CRAWL_S = 1.0  # SafetyParams.blind_crawl_time: blind this long, then a stop, in [s]


def test_blind_the_chair_crawls_turning_slowly_then_stops_until_a_corridor_is_trusted_again(ros, tmp_path,
                                                                                           photo, features,
                                                                                           camera_file):
    """Driving straight down the middle of a corridor (x_f = θ_m = 0: the law is silent), the camera stops
    seeing it (every frame: no vanishing point). The law runs on features predicted from the motion for
    feature_predict_time; then, blind, the user turns full left (0.8 rad/s asked): cmd_vel is the crawl
    (<= 0.15 m/s) turning at the blind limit (0.3 rad/s × (1 − h), h = 0 here) for blind_crawl_time; then it is
    zero on every tick, /diagnostics saying blind_stop, until the corridor is back and has agreed with itself for
    feature_confirm_time; then the chair drives again."""
    from diagnostic_msgs.msg import DiagnosticArray

    blind = tmp_path / "blind"
    centred = SimpleNamespace(x_f=0.0, y_f=features.y_f, theta_m=0.0, rho_m=0.0, confidence=features.confidence)
    node = NodeUnderTest(ros, "/blindtest", ["_diagnostics_rate:=5"], tmp_path,
                         fake=fake_spec(centred, camera_file, blind_file=str(blind)))
    try:
        diag = Collector(ros, "/diagnostics", DiagnosticArray)
        node.arm(photo)
        node.drive(1.2, image=photo, axes=[0.0, 1.0])                   # full forward
        assert node.moving()
        blind.touch()
        t_blind = time.time()
        node.drive(PREDICT_S + 0.2, image=photo, axes=[0.0, 1.0])
        predicted = node.cmd.between(t_blind + 0.6, t_blind + PREDICT_S - 0.1)   # after the hold and the ramp
        assert predicted and all(0.0 < m.linear.x <= DEGRADED_U + 1e-9 for m in predicted)
        node.drive(BLIND_CRAWL_S + 2.5, image=photo, axes=[1.0, 1.0])   # blind, full left
        crawl = node.cmd.between(t_blind + PREDICT_S + 0.5, t_blind + PREDICT_S + BLIND_CRAWL_S - 0.1)
        assert len(crawl) >= CONTROL_RATE * (BLIND_CRAWL_S - 0.6) * 0.7, len(crawl)
        assert all(0.0 < m.linear.x <= DEGRADED_U + 1e-9 for m in crawl), [m.linear.x for m in crawl]
        assert all(0.0 <= m.angular.z <= BLIND_OMEGA + 1e-9 for m in crawl), [m.angular.z for m in crawl]
        assert max(m.angular.z for m in crawl) >= BLIND_OMEGA - 0.02, "the turn limit is not what bound the turn"
        t_stop_rule = t_blind + PREDICT_S + BLIND_CRAWL_S
        assert_stops_and_stays_stopped(node.cmd, t_stop_rule, hold=2.0)
        stopped = [m for m in diag.between(t_stop_rule + STOP_WITHIN, time.time())
                   if m.status and m.status[0].name.startswith("/blindtest/")]
        assert stopped and all("blind_stop" in diag_values(m)["safety_reasons"] for m in stopped)
        assert all("corridor not seen for too long" in m.status[0].message for m in stopped), \
            stopped[0].status[0].message
        blind.unlink()                                                  # the corridor is back
        t_back = time.time()
        node.drive(CONFIRM_S + 1.5, image=photo, axes=[0.0, 1.0])
        waiting = node.cmd.between(t_back, t_back + CONFIRM_S - 0.1)
        assert waiting and all(is_zero(m) for m in waiting), "moved before the corridor was trusted again"
        late = node.cmd.between(t_back + CONFIRM_S + 0.5)
        assert late and all(m.linear.x > 0.0 for m in late), "the chair never drove on the trusted corridor"
        diag.sub.unregister()
    finally:
        node.stop()


# -- refused parameters ---------------------------------------------------------------------------------------------
def run_refused(ns, args, timeout=60):
    """``wheelchair-vs ros`` in its own namespace (private parameters stay on the master after a run)."""
    env = dict(os.environ, ROS_NAMESPACE=ns)
    return subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "ros", *args], env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_safety_false_is_refused_at_start_naming_the_parameter(ros, camera_file):
    res = run_refused("/refuse_safety", ["--camera", str(camera_file), "_safety:=false"])
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "~safety" in res.stderr and "refused" in res.stderr, res.stderr


def test_device_timeout_above_0_2_s_is_refused_naming_the_bound(ros, camera_file):
    res = run_refused("/refuse_timeout", ["--camera", str(camera_file), "_device_timeout:=1.0"])
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "~device_timeout" in res.stderr and "0.2] s" in res.stderr, res.stderr


@pytest.mark.parametrize("param, bound", [
    ("_allow_neutral_motion:=true", "~allow_neutral_motion"),
    ("_camera_timeout:=0.5", "(0, 0.3] s"),
    ("_max_u:=1.2", "(0, 0.8] m/s"),
    ("_max_omega:=1.5", "(0, 1] rad/s"),
    ("_safety:=maybe", "~safety"),                    # not a boolean: refused too, never read as "true"
])
def test_other_loosening_parameters_are_refused_at_start(ros, camera_file, param, bound):
    ns = "/refuse_" + "".join(c for c in param if c.isalnum())
    res = run_refused(ns, ["--camera", str(camera_file), param])
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert bound in res.stderr and param.split(":=")[0].lstrip("_") in res.stderr, res.stderr


def test_chair_yaml_that_loosens_safety_is_refused_naming_its_field(ros, tmp_path, camera_file):
    chair = tmp_path / "chair.yaml"
    chair.write_text(f"camera:\n  source: ros:camera/image_raw\n  calibration: {camera_file}\n"
                     "device:\n  backend: joy\n  timeout: 0.5\n")
    res = run_refused("/refuse_yaml", ["--config", str(chair)])
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "device.timeout" in res.stderr and "0.2" in res.stderr, res.stderr


# -- the Phantom Omni -----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def omni_node(ros, tmp_path_factory, camera_file):
    out = tmp_path_factory.mktemp("omni_node")
    node = NodeUnderTest(ros, "/omnitest", ["--camera", str(camera_file), "--device", "omni"], out)
    yield node
    node.stop()


def test_omni_stylus_drives_and_the_force_goes_back_capped_on_force_feedback(omni_node, photo, features):
    from wheelchair_vs.ros.devices import omni_msg_classes

    fb_cls = omni_msg_classes()["OmniFeedback"]
    forces = Collector(omni_node.rospy, "/omnitest/phantom/force_feedback", fb_cls)
    time.sleep(0.5)
    # Start-up interlock: a stylus already pushed when the node starts does not move the chair.
    t0, t1 = omni_node.drive(1.0, image=photo, pose=(0.0, 0.0, -0.04))
    assert omni_node.cmd.between(t0, t1) and all(is_zero(m) for m in omni_node.cmd.between(t0, t1))
    omni_node.arm(photo, omni=True)
    t0, t1 = omni_node.drive(2.5, image=photo, pose=(0.0, 0.0, -0.04))  # stylus pushed fully forward
    u, omega, force, raw = law(features, MAX_U, 0.0)
    assert_commands_are_the_supervised_law(omni_node.cmd.between(t0 + 1.2, t1),
                                           feature_rows(omni_node.feats, t0 + 1.2, t1), features, MAX_U)
    assert np.linalg.norm(raw.force) > FORCE_CAP                     # this photo asks for more than the cap
    fx, fy = force
    device = np.array([fy, 0.0, -fx])        # f_x forward (-z), f_y to the user's right (+x)
    got = forces.between(t0 + 1.2, t1)
    assert len(got) >= CONTROL_RATE                                 # one force per control tick
    vecs = np.array([(m.force.x, m.force.y, m.force.z) for m in got])
    assert np.all(np.linalg.norm(vecs, axis=1) <= FORCE_CAP + 1e-9)
    # The law's force, saw-toothing as cmd_vel: between frames the supervisor runs the law on features predicted
    # from the chair's commanded motion, which this static test camera does not follow (more ticks between two
    # frames under load, more drift). Every force points the law's way; most are within 0.3 N of it.
    dev = np.linalg.norm(vecs - device, axis=1)
    cos = vecs @ device / (np.linalg.norm(vecs, axis=1) * np.linalg.norm(device) + 1e-12)
    assert np.all(cos > 0.9) and np.median(dev) <= 0.3 and np.max(dev) <= 0.6
    forces.sub.unregister()


def test_omni_stale_stylus_stops_the_chair_and_zeroes_the_force(omni_node, photo):
    from wheelchair_vs.ros.devices import omni_msg_classes

    forces = Collector(omni_node.rospy, "/omnitest/phantom/force_feedback", omni_msg_classes()["OmniFeedback"])
    time.sleep(0.3)
    omni_node.arm(photo, omni=True)
    omni_node.drive(1.0, image=photo, pose=(0.0, 0.0, -0.04))
    assert omni_node.moving()
    t_last = omni_node.last_publish
    omni_node.drive(2.5, image=photo)                                # the driver stops publishing its pose
    assert_stops_and_stays_stopped(omni_node.cmd, t_last)
    late = forces.between(t_last + STOP_WITHIN)
    assert late and all(m.force.x == m.force.y == m.force.z == 0.0 for m in late)
    forces.sub.unregister()


def test_omni_with_require_button_released_gives_zero_cmd_vel_with_the_stylus_pushed(ros, tmp_path, photo,
                                                                                      features, camera_file):
    """device.omni.require_button in the chair YAML: the grey button is a dead-man switch."""
    chair = tmp_path / "chair.yaml"
    chair.write_text(f"camera:\n  source: ros:camera/image_raw\n  calibration: {camera_file}\n"
                     "device:\n  backend: omni\n  timeout: 0.2\n  omni:\n    require_button: true\n")
    spec = fake_spec(features, camera_file, config=str(chair))
    spec.pop("camera")
    node = NodeUnderTest(ros, "/buttontest", [], tmp_path, fake=spec)
    try:
        deadline = time.time() + 10
        while (node.button_pub.get_num_connections() == 0 or node.pose_pub.get_num_connections() == 0) \
                and time.time() < deadline:
            time.sleep(0.05)
        # Released from the start: neither a neutral stylus nor a pushed one moves the chair.
        t0, _ = node.drive(0.6, image=photo, pose=(0.0, 0.0, 0.0), button=0)
        _, t1 = node.drive(1.5, image=photo, pose=(0.0, 0.0, -0.04), button=0)
        window = node.cmd.between(t0, t1)
        assert len(window) >= CONTROL_RATE * 1.5 and all(is_zero(m) for m in window)
        # Held: arm at neutral, then the stylus drives.
        node.arm(photo, omni=True, button=1)
        node.drive(1.5, image=photo, pose=(0.0, 0.0, -0.04), button=1)
        assert node.moving()
        # Released while pushed: stop, and stay stopped.
        t_release = time.time()
        node.drive(2.6, image=photo, pose=(0.0, 0.0, -0.04), button=0)
        assert_stops_and_stays_stopped(node.cmd, t_release, hold=2.0)
    finally:
        node.stop()


# -- calibration from camera_info, roslaunch, the run command, the ROS image source -------------------------------
def camera_info_msg(camera_file):
    from sensor_msgs.msg import CameraInfo

    c = json.loads(Path(camera_file).read_text())["camera"]
    m = CameraInfo()
    m.width, m.height = c["width"], c["height"]
    m.D = [float(v) for v in (c.get("distortion") or [0.0] * 5)]
    m.distortion_model = c.get("distortion_model") or ("rational_polynomial" if len(m.D) == 8 else "plumb_bob")
    m.K = [c["fx"], 0.0, c["cx"], 0.0, c["fy"], c["cy"], 0.0, 0.0, 1.0]
    m.R = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    m.P = [c["fx"], 0.0, c["cx"], 0.0, 0.0, c["fy"], c["cy"], 0.0, 0.0, 0.0, 1.0, 0.0]
    return m


def zero_until_a_good_camera_info_then_the_law(node, photo, features, info=None, seconds=1.0):
    """Zero on every tick for ``seconds`` (no camera_info, or ``info``, a refused one), then the supervised law
    once the ground-truth camera's camera_info comes."""
    t0, t1 = node.drive(seconds, image=photo, axes=[0.0, 1.0], info=info)
    assert len(node.cmd.between(t0, t1)) >= CONTROL_RATE * 0.7 * seconds
    assert all(is_zero(m) for m in node.cmd.between(t0, t1))
    node.drive(0.6, image=photo, axes=[0.0, 0.0], info=camera_info_msg(yud() / "ground_truth.json"))
    t0, t1 = node.drive(2.5, image=photo, axes=[0.0, 1.0], info=camera_info_msg(yud() / "ground_truth.json"))
    assert_commands_are_the_supervised_law(node.cmd.between(t0 + 1.2, t1), feature_rows(node.feats, t0 + 1.2, t1),
                                           features, MAX_U)


def test_camera_info_topic_gives_the_calibration_when_no_file_is_given(ros, tmp_path, photo, features):
    node = NodeUnderTest(ros, "/infotest", [], tmp_path)
    try:
        zero_until_a_good_camera_info_then_the_law(node, photo, features)
    finally:
        node.stop()


def test_a_1280_pixel_camera_on_the_chair_gives_the_supervised_law_and_its_own_pixels(ros, tmp_path, photo,
                                                                                     camera_file):
    """A 1280x960 camera on the chair (camera_info of the YUD camera resized, the photo upscaled): a Pipeline
    of that camera perceives at the working width (PerceptionParams.working_width, 640); the node, calibrated
    from the camera_info, drives cmd_vel by the supervised law of the photo's features as that Pipeline gives
    them, and its ~features report the vanishing point in the 1280 image's pixels."""
    big = cv2.resize(photo, (1280, 960), interpolation=cv2.INTER_CUBIC)
    c = json.loads(Path(camera_file).read_text())["camera"]
    sx = 1280 / c["width"]
    resized = dict(width=1280, height=960, fx=c["fx"] * sx, fy=c["fy"] * sx, cx=(c["cx"] + 0.5) * sx - 0.5,
                   cy=(c["cy"] + 0.5) * sx - 0.5, distortion=None)
    big_file = tmp_path / "camera_1280.json"
    big_file.write_text(json.dumps({"camera": resized}))
    pipe = Pipeline(Camera.from_file(str(big_file)), ControlParams.paper_defaults())
    assert pipe.working_camera.width == 640
    features = offline_features(big, big_file)
    node = NodeUnderTest(ros, "/bigtest", [], tmp_path)
    try:
        node.drive(0.6, image=big, axes=[0.0, 0.0], info=camera_info_msg(big_file))
        t0, t1 = node.drive(2.5, image=big, axes=[0.0, 1.0], info=camera_info_msg(big_file))
        rows = feature_rows(node.feats, t0 + 1.2, t1)
        assert_commands_are_the_supervised_law(node.cmd.between(t0 + 1.2, t1), rows, features, MAX_U)
        vp = np.array([[r["vp_u"], r["vp_v"]] for r in rows])
        assert len(vp) > 10 and np.all(np.hypot(*(vp - np.array(features.vp_px)).T) < 15.0)  # 1280-pixel image
        assert np.all(vp[:, 0] > 700)  # u = 736 here, 368 in the photo's 640 pixels
    finally:
        node.stop()


# (ROS model, D, D read as the nearest 5-coefficient pinhole): OpenCV's rational model, its fisheye model
LENSES = {"rational_polynomial": ([0.8, -0.05, 0.0004, -0.0003, 0.0, 1.1, 0.1, 0.0],
                                  [0.8, -0.05, 0.0004, -0.0003, 0.0]),
          "equidistant": ([-0.3, 0.05, 0.0, 0.0], [0.0] * 5)}


@pytest.mark.parametrize("model", sorted(LENSES))
def test_a_wide_angle_camera_on_the_chair_is_rectified_with_its_own_lens_model(ros, tmp_path, photo, camera_file,
                                                                              features, model):
    """A camera calibrated with OpenCV's rational model (camera_info rational_polynomial, 8 coefficients) or
    its fisheye model (equidistant, k1-k4): what depth and wide-angle cameras' drivers publish. The photo seen
    through that lens (each pixel of the lens's image sampled from the photo where OpenCV's undistortPoints
    puts it). The node, calibrated from the camera_info, drives cmd_vel by the supervised law of the features a
    Pipeline of that camera gives, and those are the photo's own; read as the nearest 5-coefficient pinhole,
    the same frames give another corridor."""
    D, as_pinhole = LENSES[model]
    c = json.loads(Path(camera_file).read_text())["camera"]
    K = np.array([[c["fx"], 0.0, c["cx"]], [0.0, c["fy"], c["cy"]], [0.0, 0.0, 1.0]])
    h, w = photo.shape[:2]
    uv = np.stack(np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64)), -1).reshape(-1, 1, 2)
    if model == "equidistant":
        src = cv2.fisheye.undistortPoints(uv, K, np.array(D), P=K)
    else:
        src = cv2.undistortPoints(uv, K, np.array(D), P=K)
    src = src.reshape(h, w, 2).astype(np.float32)
    lens_image = cv2.remap(photo, src[..., 0], src[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    lens_file = tmp_path / "camera_lens.json"
    lens_file.write_text(json.dumps({"camera": dict(c, distortion=D, distortion_model=model)}))
    lens_features = offline_features(lens_image, lens_file)
    assert abs(lens_features.x_f - features.x_f) < 0.01 and abs(lens_features.theta_m - features.theta_m) < 0.05
    pinhole_file = tmp_path / "camera_pinhole.json"
    pinhole_file.write_text(json.dumps({"camera": dict(c, distortion=as_pinhole)}))
    pinhole = Pipeline(Camera.from_file(str(pinhole_file)), ControlParams.paper_defaults()).perceive(lens_image, 0.0)
    assert pinhole.status != "ok" or abs(pinhole.features.theta_m - features.theta_m) > PERCEPTION_TOLERANCE[1]
    node = NodeUnderTest(ros, "/lenstest", [], tmp_path)
    try:
        info = camera_info_msg(lens_file)
        assert info.distortion_model == model and len(info.D) == len(D)
        node.drive(0.6, image=lens_image, axes=[0.0, 0.0], info=info)
        t0, t1 = node.drive(2.5, image=lens_image, axes=[0.0, 1.0], info=info)
        assert_commands_are_the_supervised_law(node.cmd.between(t0 + 1.2, t1), feature_rows(node.feats, t0 + 1.2, t1),
                                               lens_features, MAX_U)
    finally:
        node.stop()


def test_a_bad_camera_info_is_refused_cmd_vel_stays_zero_and_a_good_one_then_calibrates(ros, tmp_path, photo,
                                                                                         features):
    """A camera_info with a NaN fx: the node's callback logs the refusal naming the value and lives, cmd_vel
    stays zero; the driver's corrected camera_info is then the calibration."""
    node = NodeUnderTest(ros, "/badinfotest", [], tmp_path)
    try:
        bad = camera_info_msg(yud() / "ground_truth.json")
        bad.K = [float("nan")] + list(bad.K[1:])
        zero_until_a_good_camera_info_then_the_law(node, photo, features, info=bad, seconds=1.5)
    finally:
        node.stop()
    refused = "bad camera_info: camera file camera_info: camera_matrix[0] = nan must be finite"
    assert refused in node.log_path.read_text()


def test_roslaunch_file_starts_the_node_from_a_chair_config_with_remapped_topics(ros, tmp_path, photo, camera_file,
                                                                                 features):
    from geometry_msgs.msg import Twist

    chair = tmp_path / "chair.yaml"
    chair.write_text(f"camera:\n  source: ros:camera/image_raw\n  calibration: {camera_file}\n"
                     "device:\n  backend: joy\n  max_u: 0.4\n")
    exe = tmp_path / "wheelchair-vs"
    exe.write_text(f"#!/bin/sh\nexec {sys.executable} -m wheelchair_vs.cli \"$@\"\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    env = dict(os.environ, ROS_NAMESPACE="/launchtest", WHEELCHAIR_VS_EXE=str(exe),
               ROS_PACKAGE_PATH=f"{REPO / 'ros'}:{os.environ.get('ROS_PACKAGE_PATH', '/usr/share')}")
    from std_msgs.msg import Float64MultiArray

    cmd = Collector(ros, "/launchtest/chair/cmd_vel", Twist)
    feats = Collector(ros, "/launchtest/wheelchair_vs/features", Float64MultiArray)
    log = open(tmp_path / "roslaunch.log", "w")
    launch = subprocess.Popen(["roslaunch", str(REPO / "launch" / "wheelchair_vs.launch"),
                               f"config:={chair}", "cmd_vel:=chair/cmd_vel", "image:=cam/image"],
                              env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        if not cmd.wait(1, timeout=40):
            pytest.fail("roslaunch: no cmd_vel on the remapped topic; log:\n"
                        + (tmp_path / "roslaunch.log").read_text())
        from sensor_msgs.msg import Image, Joy

        from wheelchair_vs.ros.messages import image_to_msg

        img_pub = ros.Publisher("/launchtest/cam/image", Image, queue_size=2)
        joy_pub = ros.Publisher("/launchtest/joy", Joy, queue_size=2)
        deadline = time.time() + 10
        while img_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        t_arm = time.time()
        i = 0
        while time.time() - t_arm < 2.0 + ARM_S:   # neutral for ARM_S: the interlock and the corridor confirmed
            joy_pub.publish(Joy(axes=[0.0, 0.0 if time.time() - t_arm < ARM_S else 1.0]))
            img_pub.publish(image_to_msg(frame(photo, i)))
            i += 1
            time.sleep(1.0 / RATE)
        t_end = time.time()
        t_law = t_arm + ARM_S + 1.4
        # The launch is what this test is about: the node runs the supervised law from the config's max_u. Each
        # tick with a new frame runs the law on that frame's features exactly; the ticks between run it on
        # features predicted from the motion, which the test's still camera then contradicts, so their
        # saw-tooth depends on where in the tick the frames land (0.11-0.15 m/s and up to 0.15 rad/s measured on
        # this config): it is bounded here by the caps, the exact law by the frame ticks.
        window, rows = cmd.between(t_law, t_end), feature_rows(feats, t_law, t_end)
        assert window and rows
        assert all(0.0 < m.linear.x <= U_CAP + 1e-9 and abs(m.angular.z) <= OMEGA_CAP + 1e-9 for m in window)
        assert all(r["u_op"] == pytest.approx(0.4, abs=1e-12) for r in rows)   # full stick = the config's max_u
        assert_perceived_the_photo(rows, features)
        laws = [row_law(r, 0.4, 0.0) for r in rows]
        assert_turn_rates_are_the_law(rows, [w[1] for w in laws])
        assert all(abs(r["u"] - w[0]) <= 0.15 for r, w in zip(rows, laws))
    finally:
        stop_process(launch, signal.SIGINT, timeout=15)
        log.close()


def test_run_command_with_a_ros_camera_and_joystick_publishes_cmd_vel_and_stops_on_camera_loss(
        ros, tmp_path, photo, camera_file):
    from geometry_msgs.msg import Twist

    chair = tmp_path / "chair.yaml"
    chair.write_text("camera:\n  source: ros:camera/image_raw\n"
                     f"  calibration: {camera_file}\n  timeout: 0.25\n"
                     "device:\n  backend: joy\n  topic: joy\n  max_u: 0.5\n  timeout: 0.2\n")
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
        node.frames, node.stamp_offset, node.last_publish = 0, 0.0, None
        deadline = time.time() + 10
        while node.image_pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        node.drive(ARM_S, image=photo, axes=[0.0, 0.0])   # the interlock, and the corridor confirmed
        t0, t1 = node.drive(2.5, image=photo, axes=[0.0, 1.0])
        window = cmd.between(t0 + 1.2, t1)
        assert window and all(0.0 < m.linear.x <= U_CAP for m in window)
        t_last = node.last_publish
        node.drive(1.0, axes=[0.0, 1.0])
        zeros = [t for t, m in cmd.msgs if t >= t_last and is_zero(m)]
        assert zeros and zeros[0] - t_last <= STOP_WITHIN
    finally:
        stop_process(proc)
        log.close()


def image_source_and_publishers(ros, ns):
    """A RosImageSource on ``ns``/camera/image_raw + camera_info, and the two publishers, connected to it."""
    from sensor_msgs.msg import CameraInfo, Image

    from wheelchair_vs.ros.image_source import RosImageSource

    img_pub = ros.Publisher(f"{ns}/camera/image_raw", Image, queue_size=2)
    info_pub = ros.Publisher(f"{ns}/camera/camera_info", CameraInfo, queue_size=2)
    src = RosImageSource(f"{ns}/camera/image_raw", f"{ns}/camera/camera_info", timeout=0.3)
    deadline = time.time() + 10
    while (img_pub.get_num_connections() == 0 or info_pub.get_num_connections() == 0) and time.time() < deadline:
        time.sleep(0.05)
    return src, img_pub, info_pub


def test_ros_image_source_delivers_stamped_frames_with_camera_info_and_times_out(ros, photo, camera_file):
    from wheelchair_vs.ros.messages import image_to_msg
    from wheelchair_vs.sources import SourceTimeout

    src, img_pub, info_pub = image_source_and_publishers(ros, "/srctest")
    try:
        info_pub.publish(camera_info_msg(camera_file))
        time.sleep(0.3)
        img_pub.publish(image_to_msg(photo, stamp=1234.5))
        frame_ = src.read(timeout=5.0)
        assert frame_.stamp == pytest.approx(1234.5) and np.array_equal(frame_.image, photo)
        assert frame_.camera_info is not None
        assert frame_.camera_info.fx == pytest.approx(camera_info_msg(camera_file).K[0])
        t0 = time.monotonic()
        with pytest.raises(SourceTimeout, match="no image within"):
            src.read()                                    # nothing more published
        assert 0.25 <= time.monotonic() - t0 < 1.0
    finally:
        src.close()


def test_ros_image_source_refuses_a_bad_camera_info_naming_the_value_and_keeps_delivering_frames(ros, photo,
                                                                                                    camera_file):
    """A camera_info with a zero K: no calibration (the error naming fx, for whoever needs it), the subscriber
    alive, the frames still coming; a good camera_info afterwards is the calibration again."""
    from wheelchair_vs.ros.messages import image_to_msg

    src, img_pub, info_pub = image_source_and_publishers(ros, "/badinfo")
    try:
        bad = camera_info_msg(camera_file)
        bad.K = [0.0] * 9
        info_pub.publish(bad)
        deadline = time.time() + 5
        while src.camera_info_error is None and time.time() < deadline:
            time.sleep(0.05)
        assert src.camera_info is None
        assert "camera_info: fx = 0.0 px is implausible" in str(src.camera_info_error)
        img_pub.publish(image_to_msg(photo, stamp=99.0))
        frame_ = src.read(timeout=5.0)
        assert np.array_equal(frame_.image, photo) and frame_.camera_info is None
        info_pub.publish(camera_info_msg(camera_file))
        deadline = time.time() + 5
        while src.camera_info is None and time.time() < deadline:
            time.sleep(0.05)
        assert src.camera_info_error is None
        assert src.camera_info.fx == pytest.approx(camera_info_msg(camera_file).K[0])
    finally:
        src.close()


def test_ros_and_run_without_a_master_fail_within_seconds_naming_roscore(tmp_path):
    """No master on the URI: one line naming roscore and ROS_MASTER_URI, exit code 2, no endless retry."""
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=str(tmp_path))
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "ros"], capture_output=True, text=True,
                         env=env, timeout=60)
    assert res.returncode == 2 and time.monotonic() - t0 < 15
    assert "roscore" in res.stderr and f"127.0.0.1:{port}" in res.stderr
