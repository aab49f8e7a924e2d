"""Software in the loop over ROS (ros/sil.py, ``wheelchair-vs evaluate --ros``): the chair YAML the node is
given reproduces the simulator's control parameters; the stick and force mappings invert the node's; a short
run through a real rosmaster and the real node; the sim launch file names both nodes."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from wheelchair_vs import Camera, CameraMount, SafetyParams
from wheelchair_vs.config import load_config
from wheelchair_vs.devices import AxisScaling, OmniMapping, force_to_device, stylus_to_command
from wheelchair_vs.sim import Scenario, make_control_params
from wheelchair_vs.sim.closed_loop import make_camera, make_perception_params
from wheelchair_vs.ros.sil import device_force_to_frame, is_assistance_status, stick_to_stylus, write_chair_yaml

REPO = Path(__file__).resolve().parents[1]


def control_fields(params) -> dict:
    return {k: getattr(params, k) for k in dir(params)
            if not k.startswith("_") and not callable(getattr(params, k))}


@pytest.mark.parametrize("sc", [
    Scenario(width_m=1.5),
    Scenario(width_m=1.8, wall_clearance_m=0.08),
    Scenario(width_m=2.4, margins="paper"),
    Scenario(width_m=1.8, control_overrides={"xf_min": -0.6, "xf_max": 0.6, "lambda": 0.4}),
    # a chair configured for another corridor (the node got the true width before 2026-12-24)
    Scenario(width_m=1.2, control_overrides={"corridor_width": 1.8, "measured_width": False}),
], ids=["1.5", "1.8-clearance", "2.4-paper", "1.8-overrides", "1.2-configured-1.8"])
def test_chair_yaml_gives_the_node_the_simulators_control_params(sc, tmp_path):
    """The node's ControlParams (config.load_config(...).control_params(), what ros.node builds) equal
    make_control_params(sc) field by field; the perception, camera, timeouts and stick match the simulator's."""
    cfg = load_config(write_chair_yaml(sc, tmp_path))
    node, sim = control_fields(cfg.control_params()), control_fields(make_control_params(sc))
    assert set(node) == set(sim)
    for k in sim:
        assert node[k] == sim[k], (k, node[k], sim[k])
    assert cfg.perception_params().level_camera_prior == make_perception_params().level_camera_prior is True
    cam, sim_cam = Camera.from_file(cfg.path(cfg.camera.calibration)), make_camera(sc)
    for k in ("width", "height", "fx", "fy", "cx", "cy"):
        assert getattr(cam, k) == getattr(sim_cam, k), k
    assert list(cam.dist) == list(sim_cam.dist)
    assert cfg.camera.source == "ros:camera/image_raw" and cfg.camera.fps == sc.fps
    assert cfg.camera.timeout == SafetyParams.for_frame_rate(sc.fps).frame_timeout
    mount = CameraMount()
    assert (cfg.mount.h, cfg.mount.w, cfg.mount.l) == (mount.h, mount.w, mount.l)
    d = cfg.device
    assert (d.backend, d.max_u, d.max_omega, d.deadzone, d.timeout) == (
        "omni", sc.joystick.u_max, sc.joystick.omega_max, 0.0, 0.2)
    assert d.omni.deadzone == 0.0 and not d.omni.require_button


def test_node_settings_from_the_chair_yaml(tmp_path):
    """What the node reads from that YAML (ros.node.read_settings, no explicit parameters)."""
    ros_node = pytest.importorskip("wheelchair_vs.ros.node")
    sc = Scenario(width_m=1.5)
    path = write_chair_yaml(sc, tmp_path)
    s = ros_node.read_settings(lambda name, default=None: default, config=load_config(path), config_file=str(path))
    assert s.device == "omni" and s.omni_name == "phantom"
    assert (s.max_u, s.max_omega, s.deadzone) == (sc.joystick.u_max, sc.joystick.omega_max, 0.0)
    assert s.camera_timeout == pytest.approx(0.2) and s.device_timeout == pytest.approx(0.2)
    assert Path(s.camera_file) == tmp_path / "camera.yaml"


def test_stick_and_force_mappings_invert_the_nodes():
    """The simulated stick published as a stylus pose reads back as the same command through the node's
    mapping (no dead zone); the node's device force converts back to (f_x, f_y)."""
    mapping, scaling = OmniMapping(deadzone=0.0), AxisScaling(max_u=0.8, max_omega=0.8, deadzone=0.0)
    rng = np.random.default_rng(0)
    for u, w in [(0.0, 0.0), (0.8, 0.0), (0.0, -0.8), (0.6, 0.3)] + [tuple(rng.uniform(-0.8, 0.8, 2)) for _ in range(50)]:
        pos = stick_to_stylus(u, w, 0.8, 0.8, mapping)
        assert pos[2] == pytest.approx(-0.04 * u / 0.8) and pos[0] == pytest.approx(-0.04 * w / 0.8)
        assert stylus_to_command(pos, mapping, scaling) == pytest.approx((u, w), abs=1e-12)
    for fx, fy in [(0.0, 0.0), (1.0, 0.0), (0.0, -1.5), (0.7, 1.2)]:
        f = force_to_device(fx, fy, mapping)
        assert np.allclose(device_force_to_frame(f, mapping), (fx, fy))
    # above the cap the node scales the force down; the conversion back keeps its direction
    back = device_force_to_frame(force_to_device(3.0, 3.0, mapping), mapping)
    assert np.hypot(*back) == pytest.approx(mapping.max_force) and back[0] == pytest.approx(back[1])


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_short_sil_run_over_ros(tmp_path):
    """``wheelchair-vs evaluate --ros``: 1 run, 5 m corridor, the real node for assist and assist_haptic; it
    starts and stops its own rosmaster by PID."""
    out = tmp_path / "sil"
    env = dict(os.environ)
    for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_NAMESPACE"):
        env.pop(k, None)
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "evaluate", "--ros", "--runs", "1", "--seed", "1",
                           "--users", "jerky", "--widths", "1.5", "--length", "5", "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=150, env=env, cwd=tmp_path)
    wall = time.monotonic() - t0
    assert proc.returncode == 0, proc.stdout + proc.stderr
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["transport"] == "ros"
    assert set(doc["modes"]) == {"manual", "assist", "assist_haptic"}
    for mode, m in doc["modes"].items():
        assert m["runs"] == 1 and m["collisions"] == 0, (mode, m["per_run"][0]["end"])
        assert m["reached_end"] == 1, (mode, m["per_run"][0]["end"])
    for mode in ("assist", "assist_haptic"):
        # the bridge reads the node's supervisor per command from ~safety (its state is logged on every frame)
        with open(out / "ros" / f"run000_{mode}" / "frames.csv") as fh:
            states = [row["safety_state"] for row in csv.DictReader(fh)]
        assert "active" in states and sum(bool(s) for s in states) > 0.9 * len(states), set(states)
        ros = doc["modes"][mode]["per_run"][0]["ros"]
        assert ros["cmd_vel_received"] > 0 and ros["force_received"] > 0, ros
        assert ros["features_received"] > 0 and ros["frames_published"] > 0, ros
        assert ros["states_from_diagnostics"] <= ros["frames_published"] // 20, ros
        assert ros["frames_without_features"] <= ros["frames_published"] // 10, ros
        assert ros["node_exit_code"] == 0, ros
        assert (out / "ros" / f"run000_{mode}" / "frames.csv").is_file()
    assert doc["modes"]["assist_haptic"]["ros"]["cmd_vel_received"] > 0
    # the master was started and stopped by PID
    master = doc["ros"]
    assert master["master_stopped"] and not _alive(master["master_pid"]), master
    assert "assist_haptic over ROS" in proc.stdout and "collisions" in proc.stdout
    assert wall < 120, wall


def test_the_bridge_takes_the_assistance_nodes_status_by_its_full_name():
    """ros/node.py names its /diagnostics status "<full node name>: assistance"; the bridge takes that one (and,
    given the node's name, only that node's), nothing else on /diagnostics."""
    assert is_assistance_status("/sil_dropped_frames_0/wheelchair_vs: assistance", "/sil_dropped_frames_0/wheelchair_vs")
    assert not is_assistance_status("/chair2/wheelchair_vs: assistance", "/chair1/wheelchair_vs")
    assert is_assistance_status("/wheelchair_vs: assistance")
    assert not is_assistance_status("/camera_driver: assistance")
    assert not is_assistance_status("/wheelchair_vs: camera")
    assert not is_assistance_status("wheelchair_vs")


@pytest.mark.parametrize("fault, reason", [("dropped_frames", "stale_frame"), ("device_nan", "bad_user_input"),
                                           ("clock_skew", "joystick_stamp_fault")])
def test_a_fault_over_ros_stops_the_chair_and_the_user_drives_on_after_re_centring(tmp_path, fault, reason):
    """``evaluate --ros --faults``, one run of a fault on a real topic (frames not published on the image topic;
    a NaN stylus pose, or one stamped 1 s off, on the Omni topic): the node stops the chair for the fault's own
    reason (the bridge sees its supervisor stopping on /diagnostics, so the rule latency is measured), the
    simulated user re-centres the stick as the interlock asks, and the chair drives on to the end; no unsafe
    motion."""
    out = tmp_path / "rf"
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME",
                                                             "ROS_NAMESPACE")}
    proc = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "evaluate", "--ros", "--faults", "--runs", "1",
                           "--seed", "1", "--users", "ideal", "--widths", "1.5", "--length", "7", "--fault",
                           fault, "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=240, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r = json.loads((out / "faults.json").read_text())["faults"][fault]
    run = r["per_run"][0]
    assert r["collisions"] == 0 and r["unsafe_motion_events"] == 0, run
    assert run["ros"]["node_stops"] >= 1, run["ros"]
    assert reason in run["ros"]["stop_reasons"][0], run["ros"]["stop_reasons"]
    # each frame's state is the node's own for the tick that sent its command (~safety), not a /diagnostics
    # sample that can miss a short stop
    assert run["ros"]["states_from_diagnostics"] <= run["ros"]["frames_published"] // 20, run["ros"]
    assert r["max_rule_stop_latency_s"] is not None and r["max_rule_stop_latency_s"] <= 0.3, r
    assert r["max_stop_latency_s"] is not None and r["max_stop_latency_s"] <= 0.5, r
    assert r["reached_end"] == 1, run["end"]


_MEASURED_WIDTH_OVER_ROS = r"""
import json, sys
from pathlib import Path
from wheelchair_vs.ros.sil import RosMaster, init_ros, run_with_node
from wheelchair_vs.sim import Scenario, run_metrics
out = {}
master = RosMaster().start()
try:
    init_ros("wvs_sil_width_test")
    for measured in (False, True):
        sc = Scenario(user="drifting", width_m=1.2, length_m=14.0, seed=3, render_step=2,
                      control_overrides={"corridor_width": 1.8, "measured_width": measured})
        log = run_with_node(sc, "assist", Path(sys.argv[1]) / f"measured_{measured}", f"width{int(measured)}")
        m = run_metrics(log)
        out[str(measured).lower()] = {"collision": bool(m["collision"]), "end": m["end"],
                                      "min_clearance_m": float(m["min_clearance_m"])}
finally:
    master.stop()
    out["master_pid"], out["master_stopped"] = master.pid, not master.running
print("RESULT " + json.dumps(out))
"""


def test_over_ros_the_node_keeps_a_chair_configured_for_a_wider_corridor_off_the_walls(tmp_path):
    """The real node over a rosmaster on loopback (started and stopped by PID), its chair YAML configured for the
    default 1.8 m corridor, the simulator's drifting user in a 1.2 m one (seed 3): with control.measured_width
    false the θ_m limits lie 0.3 m beyond the margins and the assisted chair hits the wall; with the default
    (the width the node's camera measures) it reaches the goal. The same outcome as in-process
    (test_measured_width.py)."""
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME",
                                                             "ROS_NAMESPACE")}
    proc = subprocess.run([sys.executable, "-c", _MEASURED_WIDTH_OVER_ROS, str(tmp_path)], capture_output=True,
                          text=True, timeout=240, env=env, cwd=tmp_path)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    assert proc.returncode == 0 and lines, proc.stdout[-3000:] + proc.stderr[-3000:]
    r = json.loads(lines[-1][len("RESULT "):])
    assert r["false"]["collision"], r
    assert not r["true"]["collision"] and "goal" in r["true"]["end"] and r["true"]["min_clearance_m"] > 0.1, r
    assert r["master_stopped"] and not _alive(r["master_pid"]), r


def test_sim_launch_names_both_nodes(tmp_path):
    """launch/sim.launch starts the simulator node and the real assistance node; roslaunch parses it."""
    path = REPO / "launch" / "sim.launch"
    root = ET.parse(path).getroot()
    nodes = {(n.get("pkg"), n.get("type"), n.get("name")) for n in root.iter("node")}
    assert ("wheelchair_vs", "wheelchair_vs_sim_node", "wheelchair_vs_sim") in nodes
    assert ("wheelchair_vs", "wheelchair_vs_node", "wheelchair_vs") in nodes
    assert (REPO / "ros" / "wheelchair_vs" / "nodes" / "wheelchair_vs_sim_node").stat().st_mode & 0o111
    env = dict(os.environ, ROS_PACKAGE_PATH=str(REPO / "ros"), ROS_HOME=str(tmp_path))
    work = tmp_path / "work"
    r = subprocess.run(["roslaunch", "--nodes", str(path), f"workdir:={work}", "width:=1.8"], capture_output=True,
                       text=True, timeout=60, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert set(r.stdout.split()) == {"/wheelchair_vs_sim", "/wheelchair_vs"}
    # reading the file wrote the scenario's chair YAML for the assistance node
    cfg = load_config(work / "chair.yaml")
    assert cfg.control.corridor_width == 1.8 and cfg.device.backend == "omni"
