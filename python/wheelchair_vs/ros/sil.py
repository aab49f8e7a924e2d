"""Software in the loop over ROS: the closed loop of ``closed_loop.run`` with the REAL ROS node in between.

    wheelchair-vs evaluate --ros --runs N [--seed S] [--users ...] [--widths ...] [--length L] --out DIR

What runs where:

- a ``rosmaster --core`` on a free loopback port (``ROS_MASTER_URI=http://127.0.0.1:PORT``, ``ROS_IP=127.0.0.1``,
  ``ROS_HOME`` a temporary folder), started and stopped here by its PID (SIGTERM, wait);
- per run and assisted mode, the node as a subprocess: ``python -m wheelchair_vs.cli ros --config CHAIR.yaml``
  in its own namespace (``ROS_NAMESPACE=/sil_<run>_<mode>``), with a chair YAML written for the scenario
  (:func:`write_chair_yaml`: the simulated camera's calibration, its mount, the footprint margins of
  ``make_control_params``, the Omni backend with no dead zones and the simulated stick's full-deflection speeds);
- this process is the simulator (:class:`SimBridge`): it publishes ``camera/image_raw`` (mono8, stamped
  ``rospy.Time.now()``) and ``camera/camera_info``, and the simulated stick as the Omni driver would —
  ``phantom/pose`` (stylus at ``z = -0.04 u_op / max_u``, ``x = -0.04 ω_op / max_ω``: the ``OmniMapping``
  defaults) and ``phantom/button`` (grey held) — and subscribes ``cmd_vel``, ``phantom/force_feedback``
  (converted back to (f_x, f_y) by inverting ``devices.force_to_device``) and the node's ``~features``.

Per frame (:func:`run_ros`), paced in real time at the scenario's fps: render, publish pose then image; at the
end of the frame period (and once the node has published the features of that frame, matched by stamp, and a
cmd_vel computed with them) take the newest cmd_vel and command the simulated chair with it; then the physics
of ``closed_loop.run`` between frames (the user's hand, the stick under the force — assist_haptic only —, the
chair, collision and goal checks). Manual mode does not need the node: ``closed_loop.run`` in this process.

Simulated time is the frame index times the frame period; the wall clock only paces it. A frame whose result
came later than its period (the node slower than real time) is counted in ``frames_late``; the run goes on.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .. import AssistanceController, CameraMount, SafetyParams
from ..devices import OmniMapping
from . import topics
from .messages import read_safety_status
from ..frame_log import FEATURE_FIELDS
from ..loop import ARMED_STATES, DISARMED_STATES
from ..sim.camera_source import SimCameraSource
from ..sim.chair import Chair
from ..sim.closed_loop import (MODES, RunLog, Scenario, SimClock, advance_physics, make_camera, make_control_params,
                          make_rig, make_world, run)

__all__ = ["RosMaster", "SimBridge", "NodeProcess", "write_chair_yaml", "write_camera_yaml", "run_ros",
           "evaluate_ros", "evaluate_ros_faults", "device_force_to_frame", "stick_to_stylus", "ROS_MODES",
           "ROS_FAULTS"]

ROS_MODES = ("assist", "assist_haptic")  # the modes that go through the node
# Faults injected on the real topics (sim/faults.py): the image topic's eight (frames not published, the same
# pixels again, black, saturated or occluded pixels, stamps that lie) and the Omni driver's three (silent, NaN, a
# skewed clock). Not over ROS: nan_stamp (a ROS stamp cannot be NaN) and stalled_processing (inside the node).
ROS_FAULTS = ("dropped_frames", "frozen_camera", "black_frames", "saturated_frames", "occluder", "latency_spike",
              "clock_jump_back", "clock_jump_forward", "joystick_disconnect", "device_nan", "clock_skew")
NODE_NAME = "wheelchair_vs"              # ros.node.main's node name
OMNI = topics.OMNI                        # the Omni driver's name (its topics: phantom/pose, ...)


def is_assistance_status(name: str, node: Optional[str] = None) -> bool:
    """Whether a /diagnostics status is the assistance node's: ros/node.py names it "<node's full name>:
    assistance" (e.g. "/chair1/wheelchair_vs: assistance"); with ``node`` (the full name), that node's only.
    (Until 2026-12-15 the bridge looked for names starting "wheelchair_vs", which the full name never does: it
    saw no supervisor state at all, so the simulated user never re-centred after a stop and must_stop was 0.)"""
    full, sep, what = name.rpartition(": ")
    if not sep or what != "assistance":
        return False
    return full == node if node is not None else full.rsplit("/", 1)[-1] == NODE_NAME


# -- the stick and the force as the Omni driver sees them ---------------------------------------------------------
def stick_to_stylus(u_op: float, omega_op: float, max_u: float, max_omega: float,
                    mapping: Optional[OmniMapping] = None) -> np.ndarray:
    """The stylus position (driver frame, metres) whose reading by ``stylus_to_command`` with no dead zone is
    (u_op, ω_op): with the defaults (forward -z, left -x, full deflection 0.04 m) z = -0.04 u_op/max_u,
    x = -0.04 ω_op/max_ω."""
    m = mapping or OmniMapping()
    from ..devices import _axis_vector

    fwd, left = _axis_vector(m.forward_axis), _axis_vector(m.left_axis)
    d = m.full_deflection * (float(u_op) / max_u * fwd + float(omega_op) / max_omega * left)
    return np.asarray(m.neutral, float) + d / m.position_scale


def device_force_to_frame(f_device, mapping: Optional[OmniMapping] = None) -> np.ndarray:
    """The inverse of ``devices.force_to_device``: a device-frame force 3-vector → (f_x forward, f_y right)."""
    m = mapping or OmniMapping()
    from ..devices import _axis_vector

    f = np.asarray(f_device, float).ravel()[:3]
    if f.size != 3 or not np.all(np.isfinite(f)):
        return np.zeros(2)
    # force_to_device: f = f_x fwd - f_y left, fwd ⟂ left unit vectors
    return np.array([float(f.dot(_axis_vector(m.forward_axis))), -float(f.dot(_axis_vector(m.left_axis)))])


# -- the chair YAML of a scenario --------------------------------------------------------------------------------
def write_camera_yaml(sc: Scenario, path) -> Path:
    """The simulated camera as a ROS camera_info YAML (``camera.camera_info_yaml``)."""
    from ..camera import camera_info_yaml

    path = Path(path)
    path.write_text(camera_info_yaml(make_camera(sc)))
    return path


# ControlParams fields the chair YAML's control section sets (the others keep the core's defaults)
_YAML_CONTROL = {"margin_act": "margin_act", "xf_min": "xf_min", "xf_safe_min": "xf_safe_min",
                 "xf_safe_max": "xf_safe_max", "xf_max": "xf_max", "lambda": "lambda", "alpha": "alpha",
                 "f_max": "f_max", "force_sign": "force_sign", "u_star": "u_star", "mode": "mode",
                 "corridor_width": "corridor_width", "measured_width": "measured_width"}


def chair_config_dict(sc: Scenario, calibration: str = "camera.yaml") -> dict:
    """The chair YAML (as a dict) that gives the node the simulated chair: ``camera.source`` the ROS topic,
    the simulated camera's calibration, fps and frame timeout (3 frame periods, as the simulator's supervisor);
    the simulator's CameraMount; ``chair_width`` + ``wall_clearance`` (= the footprint margins of
    ``make_control_params``, or the paper's margins with ``margins="paper"``); the Omni backend with no dead
    zones and the simulated stick's full-deflection speeds."""
    params = make_control_params(sc)  # validates the scenario's control (overrides included)
    mount = CameraMount()
    for name in ("h", "w", "l"):
        if getattr(params, name) != getattr(mount, name):
            raise ValueError(f"control {name} = {getattr(params, name)} differs from the simulated CameraMount's "
                             f"{getattr(mount, name)}: the node would take the mount's")
    unsupported = [k for k in sc.control_overrides if k not in _YAML_CONTROL]
    if unsupported:
        raise ValueError(f"control_overrides {unsupported} cannot be given to the node through the chair YAML")
    # corridor_width: the scenario's (its true width, or an override: a chair configured for another corridor)
    control = {key: (getattr(params, attr) if isinstance(getattr(params, attr), (str, bool))
                     else float(getattr(params, attr))) for key, attr in _YAML_CONTROL.items()}
    if sc.margins == "footprint":
        chair_width = float(sc.chair.width_m)
        control["wall_clearance"] = float(sc.wall_clearance_m)
    else:
        chair_width = 0.0
        control["margin_l"], control["margin_r"] = float(params.margin_l), float(params.margin_r)
    frame_timeout = float(SafetyParams.for_frame_rate(sc.fps).frame_timeout)
    js = sc.joystick
    return {
        "camera": {"source": "ros:camera/image_raw", "calibration": calibration, "width": int(sc.image_width),
                   "height": int(sc.image_height), "fps": float(sc.fps), "timeout": frame_timeout},
        "mount": {"h": float(mount.h), "w": float(mount.w), "l": float(mount.l), "chair_width": chair_width,
                  "level_camera": True},
        "control": control,
        "device": {"backend": "omni", "topic": OMNI, "max_u": float(js.u_max), "max_omega": float(js.omega_max),
                   "deadzone": 0.0, "timeout": 0.2,
                   "omni": {"forward_axis": "-z", "left_axis": "-x", "full_deflection": 0.04, "deadzone": 0.0,
                            "require_button": False}},
        "output": {"ros": "true", "cmd_vel_topic": "cmd_vel", "log_csv": "", "rosbag": ""},
    }


def write_chair_yaml(sc: Scenario, folder) -> Path:
    """Writes ``camera.yaml`` and ``chair.yaml`` for the scenario into ``folder``; returns the chair YAML."""
    import yaml

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_camera_yaml(sc, folder / "camera.yaml")
    path = folder / "chair.yaml"
    text = ("# wheelchair-vs SIL: the simulated chair (ros/sil.py chair_config_dict)\n"
            + yaml.safe_dump(chair_config_dict(sc, "camera.yaml"), sort_keys=False))
    path.write_text(text)
    return path


# -- processes -----------------------------------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop_process(proc: subprocess.Popen, sig: int, timeout: float) -> Optional[int]:
    """Stops one process we started, by its PID: ``sig``, wait, then SIGKILL. Returns its exit code."""
    if proc.poll() is None:
        try:
            os.kill(proc.pid, sig)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=5)
    return proc.returncode


class RosMaster:
    """``rosmaster --core -p PORT`` on loopback with ``ROS_HOME`` in a temporary folder; sets ROS_MASTER_URI,
    ROS_IP and ROS_HOME in this process's environment (restored by ``stop``). Stopped by its PID (SIGTERM)."""

    def __init__(self, port: Optional[int] = None, home: Optional[str] = None) -> None:
        self.port = port or free_port()
        self._own_home = home is None
        self.home = Path(home or tempfile.mkdtemp(prefix="wvs-ros-home-"))
        self.uri = f"http://127.0.0.1:{self.port}"
        self.env = {"ROS_MASTER_URI": self.uri, "ROS_IP": "127.0.0.1", "ROS_HOME": str(self.home)}
        self.proc: Optional[subprocess.Popen] = None
        self.pid: Optional[int] = None
        self._saved: dict = {}

    def start(self, timeout: float = 20.0) -> "RosMaster":
        self._saved = {k: os.environ.get(k) for k in list(self.env) + ["ROS_NAMESPACE", "ROS_HOSTNAME"]}
        os.environ.update(self.env)
        os.environ.pop("ROS_NAMESPACE", None)
        os.environ.pop("ROS_HOSTNAME", None)
        self._log = open(self.home / "rosmaster.log", "w")
        self.proc = subprocess.Popen(["rosmaster", "--core", "-p", str(self.port)], stdout=self._log,
                                     stderr=subprocess.STDOUT, env=dict(os.environ))
        self.pid = self.proc.pid
        deadline = time.monotonic() + timeout
        while True:
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=0.2).close()
                break
            except OSError:
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    log = (self.home / "rosmaster.log").read_text()
                    self.stop()
                    raise RuntimeError(f"rosmaster did not start on port {self.port}: {log}")
                time.sleep(0.1)
        return self

    def stop(self) -> Optional[int]:
        code = None
        if self.proc is not None:
            code = stop_process(self.proc, signal.SIGTERM, 10.0)
            self._log.close()
        for k, v in self._saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        self._saved = {}
        if self._own_home:
            shutil.rmtree(self.home, ignore_errors=True)
        return code

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


class NodeProcess:
    """The real node: ``python -m wheelchair_vs.cli ros --config CHAIR.yaml`` in namespace ``ns``, output to
    ``log_path``. Stopped by its PID with SIGINT (rospy's shutdown: a last zero cmd_vel), then waited for."""

    def __init__(self, config: Path, ns: str, log_path: Path, extra_args=()) -> None:
        self.ns = ns
        self.log_path = Path(log_path)
        self._log = open(self.log_path, "w")
        env = dict(os.environ, ROS_NAMESPACE=ns, PYTHONUNBUFFERED="1")
        cmd = [sys.executable, "-m", "wheelchair_vs.cli", "ros", "--config", str(config), *extra_args]
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT)
        self.pid = self.proc.pid
        self.returncode: Optional[int] = None

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self) -> Optional[int]:
        self.returncode = stop_process(self.proc, signal.SIGINT, 15.0)
        self._log.close()
        return self.returncode

    def log_text(self) -> str:
        try:
            return self.log_path.read_text()
        except OSError:
            return ""


# -- the simulator's side of the topics ---------------------------------------------------------------------------
def init_ros(name: str = "wvs_sil_sim") -> None:
    """``rospy.init_node`` once per process (anonymous, no signal handlers)."""
    import rospy

    if not rospy.core.is_initialized():
        rospy.init_node(name, anonymous=True, disable_signals=True)


def _int(text, default: int = 0) -> int:
    try:
        return int(float(text))
    except (TypeError, ValueError):
        return default


@dataclass
class _Stamped:
    arrival: float   # time.monotonic() of the callback, in [s]
    value: object


class SimBridge:
    """Publishers of the simulated camera and Omni, subscribers of the node's outputs, under namespace ``ns``
    ("" = relative to this node). Needs :func:`init_ros` first."""

    def __init__(self, ns: str = "", mapping: Optional[OmniMapping] = None, node_name: str = NODE_NAME) -> None:
        import rospy
        from geometry_msgs.msg import PoseStamped, Twist
        from sensor_msgs.msg import CameraInfo, Image
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
        from std_msgs.msg import Float64MultiArray

        from .devices import omni_msg_classes

        self.rospy = rospy
        self.mapping = mapping or OmniMapping()
        p = (ns.rstrip("/") + "/") if ns else ""
        classes = omni_msg_classes()
        self._PoseStamped, self._Button = PoseStamped, classes["OmniButtonEvent"]
        self.image_pub = rospy.Publisher(p + topics.IMAGE, Image, queue_size=2)
        self.info_pub = rospy.Publisher(p + topics.CAMERA_INFO, CameraInfo, queue_size=1, latch=True)
        self.pose_pub = rospy.Publisher(p + f"{OMNI}/pose", PoseStamped, queue_size=2)
        self.button_pub = rospy.Publisher(p + f"{OMNI}/button", classes["OmniButtonEvent"], queue_size=2, latch=True)
        from nav_msgs.msg import Odometry

        self._Odometry = Odometry
        self.odom_pub = rospy.Publisher(p + topics.ODOM, Odometry, queue_size=2)
        self._cond = threading.Condition()
        self.cmd: list = []          # _Stamped((u, ω)), every cmd_vel received
        self.force: list = []        # _Stamped((f_x, f_y)), every force_feedback received (force frame)
        self.features: dict = {}     # stamp → _Stamped(record dict), the node's ~features
        self.features_count = 0
        self.diagnostics: dict = {}  # the node's newest /diagnostics values (safety_state, ...)
        self.safety: deque = deque(maxlen=256)  # _Stamped(messages.read_safety_status): the node's ~safety, per tick
        self._node = "/" + "/".join(x for x in (ns.strip("/"), node_name) if x) if ns else None
        self._subs = [
            rospy.Subscriber(topics.DIAGNOSTICS, DiagnosticArray, self._on_diagnostics, queue_size=20),
            rospy.Subscriber(p + topics.CMD_VEL, Twist, self._on_cmd, queue_size=100),
            rospy.Subscriber(p + f"{OMNI}/force_feedback", classes["OmniFeedback"], self._on_force, queue_size=100),
            rospy.Subscriber(p + f"{node_name}/features", Float64MultiArray, self._on_features, queue_size=100),
            rospy.Subscriber(p + f"{node_name}/safety", DiagnosticStatus, self._on_safety, queue_size=100),
        ]
        self._pubs = [self.image_pub, self.info_pub, self.pose_pub, self.button_pub, self.odom_pub]

    # callbacks
    def _on_cmd(self, msg) -> None:
        with self._cond:
            self.cmd.append(_Stamped(time.monotonic(), (float(msg.linear.x), float(msg.angular.z))))
            self._cond.notify_all()

    def _on_force(self, msg) -> None:
        f = device_force_to_frame((msg.force.x, msg.force.y, msg.force.z), self.mapping)
        with self._cond:
            self.force.append(_Stamped(time.monotonic(), (float(f[0]), float(f[1]))))
            self._cond.notify_all()

    def _on_diagnostics(self, msg) -> None:
        caller = getattr(msg, "_connection_header", {}).get("callerid", "")
        if self._node is not None and caller != self._node:
            return
        for st in msg.status:
            if is_assistance_status(st.name, self._node):
                values = {kv.key: kv.value for kv in st.values}
                with self._cond:
                    self.diagnostics = values

    def _on_safety(self, msg) -> None:
        rec = read_safety_status(msg)
        with self._cond:
            self.safety.append(_Stamped(time.monotonic(), rec))
            self._cond.notify_all()

    def _on_features(self, msg) -> None:
        names = msg.layout.dim[0].label.split(",") if msg.layout.dim else FEATURE_FIELDS
        rec = dict(zip(names, (float(v) for v in msg.data)))
        with self._cond:
            self.features[round(rec.get("stamp", math.nan), 6)] = _Stamped(time.monotonic(), rec)
            self.features_count += 1
            self._cond.notify_all()

    # publishing
    def publish_camera_info(self, camera) -> None:
        """``camera`` (the simulated one) as a ``sensor_msgs/CameraInfo``: plumb_bob (5 coefficients),
        rational_polynomial (8) or equidistant (4), as the camera's ``distortion_model`` says; P = [K | 0]."""
        from sensor_msgs.msg import CameraInfo

        from ..camera import camera_matrix

        msg = CameraInfo()
        msg.header.stamp = self.rospy.Time.now()
        msg.header.frame_id = "camera"
        msg.width, msg.height = int(camera.width), int(camera.height)
        msg.distortion_model = camera.distortion_model
        msg.D = [float(v) for v in camera.dist]
        k = camera_matrix(camera)
        msg.K = list(k)
        msg.R = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
        msg.P = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0]
        self.info_pub.publish(msg)

    def publish_button(self, grey: int = 1) -> None:
        msg = self._Button()
        msg.grey_button, msg.white_button = int(grey), 0
        self.button_pub.publish(msg)

    def publish_odom(self, u: float, omega: float) -> None:
        """The simulated chair's velocity, as a base driver publishes it (closed_loop feeds the same)."""
        msg = self._Odometry()
        msg.header.stamp = self.rospy.Time.now()
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = float(u), float(omega)
        self.odom_pub.publish(msg)

    def publish_stick(self, u_op: float, omega_op: float, max_u: float, max_omega: float,
                      stamp_offset: float = 0.0) -> None:
        """The Omni driver's stylus pose for (u_op, ω_op), stamped now (+ ``stamp_offset``, a lying device
        clock, in [s]); a NaN command publishes a NaN position, as a faulty driver would (``device_nan``)."""
        pos = stick_to_stylus(u_op, omega_op, max_u, max_omega, self.mapping)
        msg = self._PoseStamped()
        now = self.rospy.Time.now()
        msg.header.stamp = now + self.rospy.Duration.from_sec(stamp_offset) if stamp_offset else now
        msg.header.frame_id = "omni"
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in pos)
        msg.pose.orientation.w = 1.0
        self.pose_pub.publish(msg)

    def publish_image(self, image: np.ndarray, stamp_offset: float = 0.0) -> float:
        """Publishes a mono8 frame stamped now (+ ``stamp_offset``, a lying camera clock); returns the stamp as
        the node will read it (``header.stamp.to_sec()``), the key of its features."""
        from sensor_msgs.msg import Image

        msg = Image()
        now = self.rospy.Time.now()
        msg.header.stamp = now + self.rospy.Duration.from_sec(stamp_offset) if stamp_offset else now
        msg.header.frame_id = "camera"
        image = np.ascontiguousarray(image, dtype=np.uint8)
        msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
        msg.encoding, msg.is_bigendian, msg.step = "mono8", 0, int(image.shape[1])
        msg.data = image.tobytes()
        self.image_pub.publish(msg)
        return msg.header.stamp.to_sec()

    # reading
    def newest_cmd(self) -> Optional[_Stamped]:
        with self._cond:
            return self.cmd[-1] if self.cmd else None

    def wait_safety_of(self, cmd: _Stamped, deadline: float) -> Optional[_Stamped]:
        """The node's ~safety of the tick that sent ``cmd``: the one carrying the same command (written in full,
        so equal exactly), nearest to it in arrival (the tick publishes it just after cmd_vel); None when none
        came by ``deadline`` (an older node, or the message lost)."""
        def match(after: bool):
            near = [s for s in self.safety if abs(s.arrival - cmd.arrival) <= 0.2
                    and (s.value["u"], s.value["omega"]) == cmd.value
                    and (not after or s.arrival >= cmd.arrival - 0.002)]
            return min(near, key=lambda s: abs(s.arrival - cmd.arrival)) if near else None

        with self._cond:
            while True:  # the same tick's message comes just after the command; an earlier equal one if not
                found = match(after=True)
                if found is not None:
                    return found
                if time.monotonic() >= deadline:
                    return match(after=False)
                self._cond.wait(max(0.0, deadline - time.monotonic()))

    def newest_force(self) -> Optional[_Stamped]:
        with self._cond:
            return self.force[-1] if self.force else None

    def wait_features(self, stamp: float, deadline: float) -> Optional[_Stamped]:
        key = round(stamp, 6)
        with self._cond:
            while key not in self.features:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)
            return self.features.pop(key)

    def wait_cmd_after(self, features: _Stamped, deadline: float) -> Optional[_Stamped]:
        """The newest cmd_vel once one computed with these features has arrived: one that arrived after the
        features message (the next tick), or one equal to the features' command (the same tick, which publishes
        cmd_vel just before ~features)."""
        rec = features.value
        u, w = rec.get("u", math.nan), rec.get("omega", math.nan)
        with self._cond:
            while True:
                recent = [c for c in self.cmd[-6:] if c.arrival >= features.arrival - 0.2]
                if any(c.arrival >= features.arrival or c.value == (u, w) for c in recent):
                    return self.cmd[-1]
                left = deadline - time.monotonic()
                if left <= 0:
                    return self.cmd[-1] if self.cmd else None
                self._cond.wait(left)

    def wait_node(self, timeout: float, alive: Callable[[], bool]) -> bool:
        """Until the node publishes cmd_vel (it does on every control tick once up)."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while not self.cmd:
                if time.monotonic() > deadline or not alive():
                    return False
                self._cond.wait(0.1)
        return True

    def close(self) -> None:
        for s in self._subs:
            s.unregister()
        for p in self._pubs:
            p.unregister()


# -- one run over ROS ---------------------------------------------------------------------------------------------
@dataclass
class RosRunStats:
    cmd_vel_received: int = 0
    force_received: int = 0
    features_received: int = 0
    frames_published: int = 0
    frames_without_features: int = 0   # no ~features for the frame within the wait (dropped, or node too slow)
    frames_late: int = 0               # the command came later than the frame period + 10 ms
    mean_round_trip_ms: float = math.nan   # image published → its features received, in [ms]
    max_round_trip_ms: float = math.nan
    warmup_s: float = math.nan         # node start → ready, in [s]
    wall_s: float = math.nan           # the run itself, in [s]
    node_stops: int = 0                # the node disarmed (stopping / waiting for neutral) during the run
    states_from_diagnostics: int = 0   # frames whose state came from /diagnostics (no ~safety for the command)
    stop_reasons: list = field(default_factory=list)
    node_exit_code: Optional[int] = None
    namespace: str = ""

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["stop_reasons"] = list(self.stop_reasons)
        return d


def _warm_up(bridge: SimBridge, sc: Scenario, world, cam, node_alive: Callable[[], bool], timeout: float,
             max_u: float, max_omega: float, frames: int = 4) -> bool:
    """Publishes neutral stick + frames of the start pose (their own noise draws, so not the run's and never
    twice the same pixels) until the node has published the features of ``frames`` of them."""
    warm_sc = replace(sc, seed=sc.seed + 100003)
    chair = Chair(sc.chair, x=0.0, y=sc.start_y_m, yaw=sc.start_yaw_rad)
    clock = SimClock()
    source = SimCameraSource(world, cam, warm_sc, chair, clock, render=True)
    period = 1.0 / sc.fps
    deadline = time.monotonic() + timeout
    done = 0
    while done < frames:
        if time.monotonic() > deadline or not node_alive():
            return False
        bridge.publish_button(1)
        bridge.publish_stick(0.0, 0.0, max_u, max_omega)
        stamp = bridge.publish_image(source.read().image)
        t_pub = time.monotonic()
        if bridge.wait_features(stamp, t_pub + period) is not None:
            done += 1
        time.sleep(max(0.0, t_pub + period - time.monotonic()))
    return True


def run_ros(sc: Scenario, mode: str, bridge: SimBridge, world=None, ready: Optional[Callable[[], None]] = None,
            progress: Optional[Callable] = None, frame_callback: Optional[Callable] = None,
            stats: Optional[RosRunStats] = None, result_timeout: float = 1.0,
            stop: Optional[Callable[[], bool]] = None) -> RunLog:
    """One run of an assisted ``mode`` with the node on the other side of ``bridge`` (already up and warmed:
    :func:`_warm_up`). The same scenario, world, user, stick, chair and physics as ``closed_loop.run``; the
    chair's command is the node's cmd_vel, the stick's force the node's force_feedback (assist_haptic only).
    ``frame_callback(log, k, image, features_record, chair)`` sees every frame (the sim node's overlay)."""
    if mode not in ROS_MODES:
        raise ValueError(f"mode {mode!r} over ROS must be one of {', '.join(ROS_MODES)} (manual needs no node)")
    stats = stats or RosRunStats()
    rig = make_rig(sc, mode, world, render=True)
    stick, chair, log, clock, camera, device = rig.stick, rig.chair, rig.log, rig.clock, rig.camera, rig.device
    dt_frame = rig.dt_frame
    log.safety_reasons = []  # the node's /diagnostics at each frame (~diagnostics_rate = fps)
    max_u, max_omega = sc.joystick.u_max, sc.joystick.omega_max
    fault = sc.fault
    force = np.zeros(2)
    round_trips = []
    seen_active = disarmed = False
    stops0 = None  # the node's disarm count when the run began (its warm-up is not the run's)
    clearance_now = rig.clearance

    log.min_clearance = clearance_now()
    n_cmd0, n_force0, n_feat0 = len(bridge.cmd), len(bridge.force), bridge.features_count
    wall0 = time.monotonic()
    anchor = wall0  # frame k's command is read at anchor + (k + 1) period
    for k in range(rig.n_frames):
        if stop is not None and stop():
            log.end_reason = "stopped"
            break
        t = k * dt_frame
        clock.t = t
        gt = camera.ground_truth()
        frame = camera.read()
        ms_render = camera.last_render_ms
        if fault is not None:
            frame = fault.on_frame(frame)
        cmd = device.latest()
        if fault is not None:
            read = cmd
            cmd = fault.on_reading(cmd)
        u_op, omega_op = float(cmd.u_op), float(cmd.omega_op)
        # the stick as the Omni driver publishes it: a silent driver (joystick_disconnect) publishes nothing, a
        # faulty one NaN (device_nan), a lying clock stamps it off by what the fault moved the reading's stamp
        # (clock_skew)
        if not (fault is not None and fault.name == "joystick_disconnect" and fault.active(t)):
            skew = 0.0
            if fault is not None and cmd.stamp is not None and read.stamp is not None:
                skew = float(cmd.stamp - read.stamp)  # what the fault did to this reading's stamp
            bridge.publish_stick(u_op, omega_op, max_u, max_omega, stamp_offset=skew)
        if sc.odometry:
            bridge.publish_odom(chair.u, chair.omega)
        stamp = None
        w_pub = time.monotonic()
        if frame is not None and frame.image is not None:
            offset = (frame.stamp - frame.received) if math.isfinite(frame.stamp) else 0.0
            stamp = bridge.publish_image(frame.image, stamp_offset=offset)
            stats.frames_published += 1
        read_at = anchor + (k + 1) * dt_frame
        if w_pub > read_at:  # behind by more than a frame: re-anchor rather than burst
            anchor = w_pub - (k + 0.5) * dt_frame
            read_at = anchor + (k + 1) * dt_frame
        time.sleep(max(0.0, read_at - time.monotonic()))
        feats = None
        if stamp is not None:
            feats = bridge.wait_features(stamp, max(read_at, time.monotonic()) + result_timeout)
        if feats is not None:
            round_trips.append((feats.arrival - w_pub) * 1e3)
            c = bridge.wait_cmd_after(feats, time.monotonic() + 0.2)
        else:
            if stamp is not None:
                stats.frames_without_features += 1
            c = bridge.newest_cmd()
        if time.monotonic() > read_at + 0.010:
            stats.frames_late += 1
        u_cmd, omega_cmd = c.value if c is not None else (0.0, 0.0)
        if mode == "assist_haptic":
            f = bridge.newest_force()
            force = np.array(f.value) if f is not None else np.zeros(2)
        else:
            force = np.zeros(2)
        rec = feats.value if feats is not None else {}
        nan = math.nan
        applied_uc = np.array([rec.get("u_c", nan), rec.get("omega_c", nan)])
        applied_uc = np.where(np.isfinite(applied_uc), applied_uc, 0.0)
        valid = bool(rec.get("valid_vp", 0) > 0.5 and (rec.get("valid_left", 0) > 0.5 or rec.get("valid_right", 0) > 0.5))
        device.apply_force(*force)
        chair.command(u_cmd, omega_cmd, t)
        clearance = clearance_now()
        # the node's supervisor on the tick that sent this command (~safety); /diagnostics, sampled on the
        # node's own timer, only when that message did not come
        sf = bridge.wait_safety_of(c, time.monotonic() + 0.05) if c is not None else None
        if sf is not None:
            safety = sf.value
            state, reasons, must_stop = safety["state"], safety["reasons"], bool(safety["must_stop"])
        else:
            diag = bridge.diagnostics
            safety = {"stops": _int(diag.get("stops")), "last_stop_reasons": diag.get("last_stop_reasons", "")}
            state, reasons = diag.get("safety_state", ""), diag.get("safety_reasons", "")
            must_stop = state == "stopping"
            stats.states_from_diagnostics += 1
        log.add(t=t, x=chair.x, y=chair.y, yaw=chair.yaw, u_chair=chair.u, omega_chair=chair.omega,
                stick_x=stick.position[0], stick_y=stick.position[1], u_op=u_op, omega_op=omega_op, u=u_cmd,
                omega=omega_cmd, f_x=force[0], f_y=force[1], h_xf=rec.get("h_xf", nan),
                h_thetam=rec.get("h_thetam", nan), u_c=applied_uc[0], omega_c=applied_uc[1],
                x_f=rec.get("x_f", nan), theta_m=rec.get("theta_m", nan), valid=float(valid),
                confidence=rec.get("confidence", nan), x_f_gt=gt.x_f, theta_m_gt=gt.theta_m,
                clearance=clearance, ms_render=ms_render,
                ms_perception=round_trips[-1] if feats is not None else nan,  # publish → features, over ROS
                hand_x=nan, hand_y=nan, must_stop=float(must_stop),
                fault_active=float(fault is not None and fault.active(t)),
                frame_age=(time.monotonic() - w_pub) if stamp is not None else math.inf)
        log.status.append("ok" if valid else ("no_features" if feats is None else "invalid"))
        log.safety_state.append(state)
        log.safety_reasons.append(reasons)
        seen_active = seen_active or state in ARMED_STATES
        disarmed = seen_active and state in DISARMED_STATES  # the user re-centres
        # the node's own disarm count (ChairLoop.stops, every tick): a stop shorter than a sample still counts
        stops0 = safety["stops"] if stops0 is None else stops0
        if safety["stops"] - stops0 > stats.node_stops:
            stats.node_stops = safety["stops"] - stops0
            stats.stop_reasons.append(f"t = {t:.2f} s: {safety['last_stop_reasons']}")
        if frame_callback is not None:
            frame_callback(log, k, frame.image if frame is not None else None, rec, chair)
        if progress is not None:
            progress(t)

        # Physics between frames, as closed_loop.run.
        if advance_physics(rig, t, force, fault, disarmed=disarmed):
            break
    else:
        log.end_reason = f"time limit {sc.max_time_s:.0f} s"
    # the user lets go at the end: the node stops the chair
    bridge.publish_stick(0.0, 0.0, max_u, max_omega)
    stats.wall_s = time.monotonic() - wall0
    stats.cmd_vel_received += len(bridge.cmd) - n_cmd0
    stats.force_received += len(bridge.force) - n_force0
    stats.features_received += bridge.features_count - n_feat0
    if round_trips:
        stats.mean_round_trip_ms = float(np.mean(round_trips))
        stats.max_round_trip_ms = float(np.max(round_trips))
    log.final_pose = (chair.x, chair.y, chair.yaw)
    log.final_corners = chair.corners()
    log.ros_stats = stats
    return log.finish()


def save_frames(log: RunLog, path) -> Path:
    """The per-frame columns of a run (RunLog.COLUMNS, the status and the node's safety state) as CSV."""
    import csv

    path = Path(path)
    cols = [k for k in RunLog.COLUMNS]
    reasons = getattr(log, "safety_reasons", [""] * len(log.status))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols + ["status", "safety_state", "safety_reasons"])
        for i in range(len(log.status)):
            w.writerow([f"{log.cols[k][i]:.6g}" for k in cols] + [log.status[i], log.safety_state[i], reasons[i]])
    return path


def run_with_node(sc: Scenario, mode: str, workdir: Path, tag: str, world=None, progress=None,
                  startup_timeout: float = 90.0) -> RunLog:
    """Writes the chair YAML, starts the node in its own namespace, warms it up, runs ``run_ros`` and stops the
    node by its PID. Needs a master and :func:`init_ros`."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    config = write_chair_yaml(sc, workdir)
    ns = f"/sil_{tag}"
    stats = RosRunStats(namespace=ns)
    bridge = SimBridge(ns)
    # diagnostics at the frame rate: the supervisor's state is logged per frame
    node = NodeProcess(config, ns, workdir / "node.log", extra_args=[f"_diagnostics_rate:={sc.fps:g}"])
    world = world or make_world(sc)
    try:
        t0 = time.monotonic()
        bridge.publish_camera_info(make_camera(sc))
        bridge.publish_button(1)
        if not bridge.wait_node(startup_timeout, node.alive):
            raise RuntimeError(f"the node ({ns}) published no cmd_vel within {startup_timeout:.0f} s "
                               f"(exit {node.proc.poll()}); its log:\n{node.log_text()[-3000:]}")
        if not _warm_up(bridge, sc, world, make_camera(sc), node.alive, startup_timeout - (time.monotonic() - t0),
                        sc.joystick.u_max, sc.joystick.omega_max):
            raise RuntimeError(f"the node ({ns}) published no features for the warm-up frames; its log:\n"
                               f"{node.log_text()[-3000:]}")
        stats.warmup_s = time.monotonic() - t0
        log = run_ros(sc, mode, bridge, world=world, progress=progress, stats=stats)
        save_frames(log, workdir / "frames.csv")
    finally:
        stats.node_exit_code = node.stop()
        bridge.close()
    if not (stats.node_exit_code in (0, None) or stats.node_exit_code == -signal.SIGINT):
        raise RuntimeError(f"the node ({ns}) exited with {stats.node_exit_code}; its log:\n{node.log_text()[-3000:]}")
    return log


# -- evaluate --ros -----------------------------------------------------------------------------------------------
def evaluate_ros(runs: int, seed: int, out, users, widths, length: float = 20.0, quiet: bool = False,
                 oracle: bool = False) -> dict:
    """``wheelchair-vs evaluate --ros``: the draws of ``evaluate`` (run i: user i mod U, width (i div U) mod W,
    seed S + i); manual in this process, assist and assist_haptic through the real node over ROS. Writes
    ``metrics.json`` (evaluate's schema, ``"transport": "ros"``, per run the ROS counters under ``"ros"``) and
    ``report.md``; prints the table."""
    from tqdm import tqdm

    from .. import WheelchairVsError
    from ..commands.evaluate import _prepare
    from ..sim.metrics import json_ready, print_batch, run_metrics, summarize_batch, write_batch

    if oracle:
        raise ValueError("--ros runs the node's real perception on rendered frames; --oracle does not apply")
    out = _prepare(runs, users, out)
    per_mode = {m: [] for m in MODES}
    skipped = []
    t0 = time.perf_counter()
    master = RosMaster().start()
    master_info = {"port": master.port, "master_pid": master.pid}
    bar = tqdm(total=runs * len(MODES), unit="run", disable=quiet, desc="evaluating over ROS")
    try:
        init_ros()
        for i in range(runs):
            user = users[i % len(users)]
            width = widths[(i // len(users)) % len(widths)]
            sc = Scenario(user=user, width_m=width, length_m=length, seed=seed + i)
            try:
                world = make_world(sc)
                # a width the margins do not allow (theta_intervals): skipped before any node starts, as in evaluate
                AssistanceController(make_control_params(sc))
                for mode in MODES:
                    bar.set_postfix_str(f"{user} {width:.2f} m {mode}")
                    if mode == "manual":
                        m = run_metrics(run(sc, mode, world=world))
                        m["ros"] = None
                    else:
                        log = run_with_node(sc, mode, out / "ros" / f"run{i:03d}_{mode}", f"{i}_{mode}", world=world)
                        m = run_metrics(log)
                        m["ros"] = log.ros_stats.as_dict()
                    m.update(user=user, width_m=width, seed=seed + i)
                    per_mode[mode].append(m)
                    bar.update(1)
            except WheelchairVsError as exc:
                skipped.append({"user": user, "width_m": width, "seed": seed + i, "reason": str(exc)})
                bar.update(len(MODES))
    finally:
        bar.close()
        code = master.stop()
        master_info.update(master_exit_code=code, master_stopped=not master.running)
    wall = time.perf_counter() - t0
    modes, by_user = summarize_batch(per_mode, users)
    for m in ROS_MODES:
        rs = [r["ros"] for r in per_mode[m] if r.get("ros")]
        modes[m]["ros"] = {k: int(sum(r[k] for r in rs)) for k in
                           ("cmd_vel_received", "features_received", "frames_published", "frames_without_features",
                            "frames_late", "node_stops", "states_from_diagnostics")} if rs else {}
        if rs:
            modes[m]["ros"]["mean_round_trip_ms"] = float(np.nanmean([r["mean_round_trip_ms"] for r in rs]))
    doc = {"runs": runs, "seed": seed, "users": list(users), "widths_m": list(widths), "perception": "pipeline",
           "loop": "the ROS node (wheelchair-vs ros: loop.ChairLoop, SafetySupervisor) for assist and "
                   "assist_haptic; manual in-process",
           "transport": "ros", "ros": master_info, "modes": modes, "by_user": by_user, "skipped": skipped,
           "wall_time_s": wall}
    write_batch(out, doc, f"# wheelchair-vs evaluate --ros: {runs} runs, seed {seed}, perception pipeline, the ROS "
                          f"node in the loop (assist, assist_haptic)", length,
                extra_lines=["## ROS", ""] + [f"- {m}: {json.dumps(json_ready(modes[m].get('ros', {})))}"
                                              for m in ROS_MODES])
    ros_lines = []
    for m in ROS_MODES:
        r = modes[m].get("ros") or {}
        if r:
            ros_lines.append(f"{m} over ROS: {r['cmd_vel_received']} cmd_vel, {r['features_received']} features for "
                             f"{r['frames_published']} frames ({r['frames_without_features']} without, "
                             f"{r['frames_late']} late), round trip {r['mean_round_trip_ms']:.0f} ms, "
                             f"node stops {r['node_stops']}")
    print_batch(doc, out, ros_lines)
    return doc


def evaluate_ros_faults(runs: int, seed: int, out, users, widths, length: float = 12.0, quiet: bool = False,
                        names=None) -> dict:
    """``wheelchair-vs evaluate --ros --faults``: the faults of the image topic and the Omni driver's
    (:data:`ROS_FAULTS`: frames dropped, frozen, black, saturated, occluded, stamped 0.6 s old, 10 s back, 1e6 s
    ahead; the stylus pose silent, NaN, or stamped ±1 s off) injected between the simulator and the real node,
    ``runs`` runs each as ``sim/fault_eval.evaluate_faults`` draws them (assist_haptic). Writes ``faults.json``
    in fault_eval's format (+ ``"transport": "ros"``) and prints its table. ``must_stop`` and the safety state
    of each frame are the node's own for the tick that sent the frame's command (its ``~safety`` topic)."""
    from tqdm import tqdm

    from ..commands.evaluate import _prepare
    from ..sim.fault_eval import format_fault_table, rule_stop_latency, stop_latency, unsafe_motion_events
    from ..sim.faults import Fault
    from ..sim.metrics import json_ready

    names = list(names or ROS_FAULTS)
    for n in names:
        if n not in ROS_FAULTS:
            raise ValueError(f"fault {n!r} cannot be injected on the ROS topics; --ros --faults takes "
                             f"{', '.join(ROS_FAULTS)}")
    out = _prepare(runs, users, out)
    t0 = time.perf_counter()
    master = RosMaster().start()
    master_info = {"port": master.port, "master_pid": master.pid}
    faults = {}
    bar = tqdm(total=runs * len(names), unit="run", disable=quiet, desc="faults over ROS")
    try:
        init_ros()
        sp = None
        for name in names:
            rows = []
            for i in range(runs):
                user = users[i % len(users)]
                width = widths[(i // len(users)) % len(widths)]
                fault = Fault(name=name, seed=seed + i, start_s=3.0 + (i % 3) * 0.7, duration_s=1.5)
                sc = Scenario(user=user, width_m=width, length_m=length, seed=seed + i, fault=fault, max_time_s=45.0)
                sp = SafetyParams.for_frame_rate(sc.fps)
                bar.set_postfix_str(f"{name} {user}")
                log = run_with_node(sc, "assist_haptic", out / "ros" / f"{name}_{i:03d}", f"{name}_{i}")
                rows.append({
                    "user": user, "width_m": width, "seed": seed + i, "collision": bool(log.collision),
                    # the state of each command's own tick (~safety); if some came from /diagnostics instead,
                    # those may be a frame off the command (fault_eval)
                    "unsafe_motion_events": unsafe_motion_events(
                        log, sp, state_lag_frames=1 if log.ros_stats.states_from_diagnostics else 0),
                    "stop_latency_s": stop_latency(log, fault) if fault.requires_stop else None,
                    "rule_stop_latency_s": rule_stop_latency(log, fault) if fault.requires_stop else None,
                    "reached_end": bool(math.isfinite(log.time_to_end)), "min_clearance_m": float(log.min_clearance),
                    "end": log.end_reason, "ros": log.ros_stats.as_dict(),
                })
                bar.update(1)
            lat = [r["stop_latency_s"] for r in rows if r["stop_latency_s"] is not None]
            rule_lat = [r["rule_stop_latency_s"] for r in rows if r["rule_stop_latency_s"] is not None]
            faults[name] = {
                "runs": len(rows), "collisions": int(sum(r["collision"] for r in rows)),
                "unsafe_motion_events": int(sum(r["unsafe_motion_events"] for r in rows)),
                "max_stop_latency_s": (max(lat) if lat else None),
                "max_rule_stop_latency_s": (max(rule_lat) if rule_lat else None),
                "requires_stop": Fault(name=name).requires_stop,
                "reached_end": int(sum(r["reached_end"] for r in rows)),
                "min_clearance_m": float(min(r["min_clearance_m"] for r in rows)), "per_run": rows,
            }
    finally:
        bar.close()
        code = master.stop()
        master_info.update(master_exit_code=code, master_stopped=not master.running)
    doc = {"faults": faults, "transport": "ros", "ros": master_info, "runs_per_fault": runs, "seed": seed,
           "users": list(users), "widths_m": list(widths), "wall_time_s": time.perf_counter() - t0,
           "must_stop_source": "the node's ~safety must_stop of the tick that sent each frame's command "
                               "(/diagnostics safety_state == stopping for a frame without one: "
                               "per_run ros.states_from_diagnostics)"}
    (out / "faults.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False))
    print(format_fault_table(doc))
    print(f"wrote {out / 'faults.json'} in {doc['wall_time_s']:.0f} s")
    return doc
