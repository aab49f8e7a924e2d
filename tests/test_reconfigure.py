"""Live tuning (dynamic_reconfigure) on the ROS node, against a real master on loopback: a client changes alpha,
max_u, asks for a speed above the cap and for x_f limits the core refuses, while a test publisher drives the
node (a fake perception with constant features, the Omni device: the force goes back on phantom/force_feedback).
What the node publishes is checked against the AssistanceController run offline on the same features.

The ROS client side runs in its own process (PROBE: it publishes the inputs, calls dynamic_reconfigure's Client,
records what arrives, writes it to JSON) so that this module never calls rospy.init_node in the pytest process
(test_ros_node does, against its own master). The master is started on a free port and stopped by its PID; the
node runs in its own namespace. The table and change logic of reconfigure.py are also tested without ROS."""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wheelchair_vs import AssistanceController, ControlInput, Features
from wheelchair_vs.config import default_control_params
from wheelchair_vs.ros.reconfigure import TUNABLES, LiveTuning, config_type, current_values, law_with

U_CAP, OMEGA_CAP, FORCE_CAP = 0.8, 1.0, 2.31  # SafetyCaps
NS = "/tunetest"


def features() -> dict:
    """Constant features the law partly acts on (x_f in the activation band, θ_m at θ*): on the default chair the
    law's force is (0, 0.495 alpha) N, below the cap, and its u is u_op (full stick: max_u)."""
    theta_star = AssistanceController(default_control_params()).theta_star
    return {"x_f": 0.5, "y_f": -0.3, "theta_m": theta_star, "rho_m": 0.0, "confidence": 0.9}


def law(alpha: float, u_op: float):
    """The law offline on these features, with the node's default parameters and this alpha."""
    f = features()
    s = Features(**{k: f[k] for k in ("x_f", "y_f", "theta_m", "rho_m")})
    return AssistanceController(law_with(default_control_params(), {"alpha": alpha})).step(
        ControlInput(s, u_op=u_op, omega_op=0.0))


# -- ROS-free: the table and the change logic ----------------------------------------------------------------------
def test_the_description_bounds_every_parameter_by_the_caps_and_the_configs_ranges():
    t = config_type(current_values(default_control_params(), 0.5, 0.8))
    assert set(t.defaults) == {"alpha", "lambda", "margin_act", "xf_min", "xf_safe_min", "xf_safe_max", "xf_max",
                               "max_u", "max_omega"}
    assert t.max["max_u"] == U_CAP and t.max["max_omega"] == OMEGA_CAP
    assert (t.min["alpha"], t.max["alpha"]) == (0.0, 1.0) and t.max["lambda"] == 5.0 and t.min["lambda"] > 0
    assert t.defaults["alpha"] == 0.9 and t.defaults["max_u"] == 0.5 and t.defaults["xf_min"] == -0.9
    assert all(t.type[n] == "double" for n in t.defaults)
    assert all(t.min[n] <= t.defaults[n] <= t.max[n] for n in t.defaults)


def test_a_refused_law_change_keeps_the_old_params_and_says_why():
    applied, logs = [], []
    params = default_control_params()

    def set_law(p):
        p.validate()
        applied.append(p)

    lt = LiveTuning(lambda: params, set_law, lambda u, w: None, 0.5, 0.8, lambda lvl, text: logs.append((lvl, text)))
    with pytest.raises(ValueError):
        law_with(params, {"xf_min": 0.5})
    out = lt.apply({"xf_min": 0.5})
    assert out["xf_min"] == -0.9 and not applied and lt.refusals == 1
    assert logs[-1][0] == "warn" and "refused: xf_min 0.5" in logs[-1][1] and "kept xf_min -0.9" in logs[-1][1]
    out = lt.apply({"alpha": 0.6, "lambda": 0.4})
    assert (out["alpha"], out["lambda"]) == (0.6, 0.4) and len(applied) == 1
    assert applied[0].alpha == 0.6 and getattr(applied[0], "lambda") == 0.4 and applied[0].law == params.law
    assert ("info", "live tuning: alpha 0.9 -> 0.6") in logs
    lt.clamp({"max_u": 2.0})
    assert logs[-1] == ("warn", "live tuning: max_u 2 m/s requested, clamped to 0.8 m/s (bounds [0.01, 0.8])")
    assert lt.apply({"max_u": 2.0})["max_u"] == U_CAP  # a direct call is clamped too


# -- the node ----------------------------------------------------------------------------------------------------
# The node with a fake perception (ros.node.main's make_process hook): constant features from WVS_FAKE.
FAKE_NODE = r'''
import json, os, sys
from types import SimpleNamespace

spec = json.loads(os.environ["WVS_FAKE"])


def make_process(camera_file, camera_info, control_params):
    def perceive(image, t):
        f = SimpleNamespace(valid=True, valid_vp=True, valid_left=True, valid_right=True, **spec["features"])
        return SimpleNamespace(features=f, status="ok", timings_ms={"fake": 0.0})
    return perceive


from wheelchair_vs.ros import node as ros_node

sys.exit(ros_node.main(camera_file=spec["camera"], device="omni", argv=["wheelchair_vs"] + sys.argv[1:],
                       make_process=make_process))
'''

# The test's ROS side: publishes a small image and the Omni's pose at 15 Hz from a thread, runs the phases
# (arm at neutral, then the stylus fully forward while the parameters change), records every message it gets.
PROBE = r'''
import json, sys, threading, time
import numpy as np
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import PoseStamped, Twist
from sensor_msgs.msg import Image
from std_msgs.msg import Float64MultiArray
from wheelchair_vs.ros.devices import omni_msg_classes
from wheelchair_vs.ros.messages import image_to_msg

ns, out_path = sys.argv[1], sys.argv[2]
rospy.init_node("wvs_tuning_probe", anonymous=True, disable_signals=True)
rec = {"cmd": [], "force": [], "features": [], "diag": [], "phases": [], "replies": {}}


def collect(key, convert):
    return lambda msg: rec[key].append([time.time(), convert(msg)])


rospy.Subscriber(ns + "/cmd_vel", Twist, collect("cmd", lambda m: [m.linear.x, m.angular.z]), queue_size=500)
rospy.Subscriber(ns + "/phantom/force_feedback", omni_msg_classes()["OmniFeedback"],
                 collect("force", lambda m: [m.force.x, m.force.y, m.force.z]), queue_size=500)
rospy.Subscriber(ns + "/wheelchair_vs/features", Float64MultiArray,
                 collect("features", lambda m: dict(zip(m.layout.dim[0].label.split(","), m.data))), queue_size=500)
rospy.Subscriber("/diagnostics", DiagnosticArray,
                 collect("diag", lambda m: {kv.key: kv.value for kv in m.status[0].values}), queue_size=50)
images = rospy.Publisher(ns + "/camera/image_raw", Image, queue_size=2)
poses = rospy.Publisher(ns + "/phantom/pose", PoseStamped, queue_size=2)
deadline = time.time() + 40
while not rec["cmd"] or images.get_num_connections() == 0 or poses.get_num_connections() == 0:
    if time.time() > deadline:
        sys.exit("the node did not come up")
    time.sleep(0.05)

stylus = [0.0, 0.0, 0.0]
stop = threading.Event()


def publish():
    image = np.zeros((48, 64, 3), np.uint8)
    i = 0
    while not stop.is_set():
        now = rospy.Time.now()
        p = PoseStamped()
        p.header.stamp = now
        p.pose.position.x, p.pose.position.y, p.pose.position.z = stylus
        p.pose.orientation.w = 1.0
        poses.publish(p)
        image[0, i % 64, 0] ^= 1          # never two bit-identical frames (a frozen driver)
        images.publish(image_to_msg(image, now.to_sec()))
        i += 1
        time.sleep(max(0.0, 1.0 / 15 - (time.time() - now.to_sec())))


threading.Thread(target=publish, daemon=True).start()
client = Client(ns + "/wheelchair_vs", timeout=20)
rec["descriptions"] = client.get_parameter_descriptions(timeout=10)
rec["initial"] = dict(client.get_configuration(timeout=10))


def phase(name, seconds, changes=None):
    t0 = time.time()
    if changes:
        reply = client.update_configuration(changes)
        rec["replies"][name] = {k: v for k, v in reply.items() if k != "groups"}
    time.sleep(seconds)
    rec["phases"].append([name, t0, time.time()])


phase("arm", 1.3)                          # neutral stylus with frames: interlock released, corridor trusted
stylus[2] = -0.04                          # fully forward (forward axis -z, full deflection 0.04 m)
phase("alpha_0.9", 2.5)
phase("alpha_0.5", 2.5, {"alpha": 0.5})
phase("max_u_0.3", 2.5, {"max_u": 0.3})
phase("max_u_2.0", 3.0, {"max_u": 2.0})    # above SafetyCaps.u_max: clamped to 0.8
phase("xf_min_0.5", 1.5, {"xf_min": 0.5})  # not ordered with xf_safe_min: the core refuses it
rec["final"] = {k: v for k, v in client.get_configuration(timeout=5).items() if k != "groups"}
stop.set()
time.sleep(0.3)
with open(out_path, "w") as f:
    json.dump(rec, f)
'''


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A master, the node and the probe; returns what the probe recorded, the node's output and its CSV."""
    if shutil.which("rosmaster") is None:
        pytest.skip("rosmaster not installed (ROS 1)")
    pytest.importorskip("dynamic_reconfigure.server")
    from wheelchair_vs.ros.sil import RosMaster, stop_process

    out = tmp_path_factory.mktemp("tuning")
    (out / "camera.json").write_text("{}")          # the fake perception does not read it
    (out / "fake_node.py").write_text(FAKE_NODE)
    (out / "probe.py").write_text(PROBE)
    (out / "ros").mkdir()
    master = RosMaster(home=str(out / "ros")).start()  # loopback, a free port; ROS_MASTER_URI set here
    node_log = open(out / "node.log", "w")
    node = probe = None
    try:
        env = dict(os.environ, ROS_NAMESPACE=NS,
                   WVS_FAKE=json.dumps({"camera": str(out / "camera.json"), "features": features()}))
        node = subprocess.Popen([sys.executable, str(out / "fake_node.py"), "_diagnostics_rate:=5",
                                 f"_log_csv:={out / 'run.csv'}"], env=env, stdout=node_log, stderr=subprocess.STDOUT)
        probe = subprocess.run([sys.executable, str(out / "probe.py"), NS, str(out / "probe.json")],
                               env=dict(os.environ), capture_output=True, text=True, timeout=120)
        assert probe.returncode == 0, probe.stdout + probe.stderr + (out / "node.log").read_text()
        assert node.poll() is None, (out / "node.log").read_text()
    finally:
        if node is not None:
            stop_process(node, signal.SIGINT, 15.0)
        node_log.close()
        master.stop()
    from wheelchair_vs.frame_log import read_log

    rec = json.loads((out / "probe.json").read_text())
    rec["log"] = (out / "node.log").read_text()
    rec["csv"] = read_log(out / "run.csv")
    rec["window"] = lambda name, skip=1.0: window(rec, name, skip)
    return rec


def window(rec, name, skip):
    """(cmd_vel, force_feedback, ~features) received in phase ``name``, from ``skip`` s after its start on (the
    acceleration and force-rate limits have settled by then)."""
    (t0, t1), = [(a, b) for n, a, b in rec["phases"] if n == name]
    pick = lambda key: [v for t, v in rec[key] if t0 + skip <= t < t1]  # noqa: E731
    return np.array(pick("cmd")), np.array(pick("force")), pick("features")


def test_the_descriptions_topic_lists_the_parameters_with_their_bounds_and_defaults(run):
    got = {d["name"]: d for d in run["descriptions"]}
    assert set(got) == {t.name for t in TUNABLES}
    assert (got["max_u"]["min"], got["max_u"]["max"], got["max_u"]["default"]) == (0.01, U_CAP, 0.5)
    assert (got["max_omega"]["max"], got["max_omega"]["default"]) == (OMEGA_CAP, 0.8)
    assert (got["alpha"]["min"], got["alpha"]["max"], got["alpha"]["default"]) == (0.0, 1.0, 0.9)
    assert got["lambda"]["max"] == 5.0 and got["lambda"]["default"] == 0.3
    assert got["xf_min"]["default"] == -0.9 and got["xf_max"]["default"] == 0.9
    assert all(d["type"] == "double" and d["description"] for d in got.values())
    assert run["initial"]["alpha"] == 0.9 and run["initial"]["max_u"] == 0.5   # ~parameter_updates


def test_changing_alpha_changes_the_force_the_node_sends_as_the_law_offline(run):
    for alpha in (0.9, 0.5):
        cmd, force, rows = run["window"](f"alpha_{alpha}")
        fx, fy = np.asarray(law(alpha, 0.5).force, float).ravel()
        assert 0.1 < abs(fy) < FORCE_CAP                               # the law acts here, below the cap
        assert len(rows) >= 15 and len(force) >= 30
        # a tick with a new frame runs the law on that frame's features: its force is the law's exactly
        assert all(r["f_x"] == pytest.approx(fx, abs=1e-9) and r["f_y"] == pytest.approx(fy, abs=1e-6)
                   for r in rows), ([(r["f_x"], r["f_y"]) for r in rows], fx, fy)
        # on phantom/force_feedback every tick, f_y to the user's right (+x); between frames the features are
        # predicted from the commanded motion (this camera does not move), a few percent off
        device = np.array([fy, 0.0, -fx])
        assert np.median(np.linalg.norm(force - device, axis=1)) <= 0.05 * abs(fy)
        assert np.all(np.linalg.norm(force, axis=1) <= FORCE_CAP + 1e-9)
    assert run["replies"]["alpha_0.5"]["alpha"] == 0.5


def test_changing_max_u_scales_cmd_vel_at_full_stick(run):
    for name, max_u in (("alpha_0.5", 0.5), ("max_u_0.3", 0.3)):
        cmd, _, rows = run["window"](name)
        assert len(cmd) >= 30
        assert law(0.5, max_u).u == pytest.approx(max_u)               # the law leaves u at u_op here
        assert np.allclose(cmd[:, 0], max_u, atol=1e-6), (name, sorted(set(np.round(cmd[:, 0], 4))))
        assert all(r["u_op"] == pytest.approx(max_u) for r in rows)
    assert run["replies"]["max_u_0.3"]["max_u"] == 0.3


def test_a_speed_above_the_cap_is_clamped_to_it_and_cmd_vel_never_exceeds_it(run):
    assert run["replies"]["max_u_2.0"]["max_u"] == U_CAP               # what the client is told is in force
    cmd, _, rows = run["window"]("max_u_2.0")
    assert rows and all(r["u_op"] == pytest.approx(U_CAP) for r in rows)  # full stick: the cap, not 2 m/s
    # Faster than at 0.3 m/s, and below the cap: at 0.8 m/s the features the supervisor predicts between two
    # frames (from the commanded motion; this test camera does not move) drift far enough for the law to slow,
    # and with the acceleration limit cmd_vel saw-tooths around 0.52-0.56 m/s (the same run in-process).
    slow, _, _ = run["window"]("max_u_0.3")
    assert np.median(cmd[:, 0]) > np.median(slow[:, 0]) + 0.1
    every = np.array([v for _, v in run["cmd"]])
    assert np.all(np.abs(every[:, 0]) <= U_CAP + 1e-9) and np.all(np.abs(every[:, 1]) <= OMEGA_CAP + 1e-9)
    assert "live tuning: max_u 2 m/s requested, clamped to 0.8 m/s" in run["log"]


def test_a_value_the_core_refuses_leaves_the_old_one_in_force_and_is_reported_back(run):
    assert run["replies"]["xf_min_0.5"]["xf_min"] == -0.9              # the old config, returned to the client
    assert run["final"]["xf_min"] == -0.9 and run["final"]["alpha"] == 0.5 and run["final"]["max_u"] == U_CAP
    _, _, before = run["window"]("max_u_2.0")
    _, _, rows = run["window"]("xf_min_0.5", skip=0.0)
    fx, fy = np.asarray(law(0.5, U_CAP).force, float).ravel()
    for r in before + rows:                                            # the old law runs on, unchanged
        assert r["f_y"] == pytest.approx(fy, abs=1e-6) and r["u_op"] == pytest.approx(U_CAP)
    assert np.median([r["u"] for r in rows]) == pytest.approx(np.median([r["u"] for r in before]), abs=0.02)
    assert "live tuning refused: xf_min 0.5" in run["log"] and "kept xf_min -0.9" in run["log"]


def test_every_change_is_logged_old_to_new_in_the_diagnostics_and_in_the_csv(run):
    log = run["log"]
    for line in ("live tuning: alpha 0.9 -> 0.5", "live tuning: max_u 0.5 m/s -> 0.3 m/s",
                 "live tuning: max_u 0.3 m/s -> 0.8 m/s"):
        assert line in log, log
    diag = run["diag"][-1][1]
    assert float(diag["tuned_alpha"]) == 0.5 and float(diag["tuned_max_u"]) == U_CAP
    assert int(float(diag["tuning_changes"])) == 3 and int(float(diag["tuning_refusals"])) == 1
    assert diag["tuning_last"].startswith("refused xf_min 0.5")
    csv = run["csv"]
    assert set(np.unique(csv["alpha"])) == {0.9, 0.5} and set(np.unique(csv["max_u"])) == {0.5, 0.3, U_CAP}
    changed = np.flatnonzero(np.diff(csv["alpha"]))
    assert len(changed) == 1 and np.all(csv["alpha"][changed[0] + 1:] == 0.5)  # each row: the values in force
    assert np.all(csv["xf_min"] == -0.9)
