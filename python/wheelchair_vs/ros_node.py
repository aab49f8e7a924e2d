"""The ROS 1 node: an adapter around the one frame loop (``loop.ChairLoop``). It feeds the loop its inputs and
publishes its outputs; it holds no safety rule of its own (the core's SafetySupervisor is the only place one
lives: stale or inconsistent inputs, interlock, limits, feature hold, dead-man switch).

    camera/image_raw ──callback (receipt = time.monotonic(), convert)──▶ newest-only mailbox
                                                                              │ perception thread
                                                                              ▼
                                              loop.on_frame(image, header stamp, receipt)  (features only)
    joy | phantom/* ──device.latest()──┐
                                       ▼
    control timer (~control_rate) ─▶ loop.on_user, loop.tick ─▶ cmd_vel, force, ~features, log row

The control timer publishes ``cmd_vel`` on every tick, with or without a new frame, so a silent camera, a
stalled perception thread or a broken stamp clock all reach the chair as the supervisor's stop (zero within
the frame timeout + braking at 4 m/s²), never as silence. The image callback never waits for perception.

Topics (relative, remap them):
  in   ``camera/image_raw`` (sensor_msgs/Image), ``camera/camera_info`` (sensor_msgs/CameraInfo, the
       calibration when no ``~camera_file``), ``joy`` (sensor_msgs/Joy) with ``~device: joy``, or
       ``phantom/pose`` + ``phantom/button`` with ``omni``, ``odom`` (nav_msgs/Odometry, optional: the chair's
       measured velocity; while it is fresh the supervisor predicts held features from it, else from its commands)
  out  ``cmd_vel`` (geometry_msgs/Twist, one per control tick; zero until a calibration is known),
       ``phantom/force_feedback`` (omni_msgs/OmniFeedback, ``omni`` only), ``~features``
       (std_msgs/Float64MultiArray, one per new frame, fields in the layout label, frame_log.FEATURE_FIELDS),
       ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), ``~overlay`` (sensor_msgs/Image bgr8, drawn only
       while someone subscribes)
  live tuning (dynamic_reconfigure, ``reconfigure.py``): ``~parameter_descriptions``, ``~parameter_updates``,
       ``~set_parameters`` for alpha, lambda, margin_act, xf_min/xf_safe_min/xf_safe_max/xf_max, max_u, max_omega
       (rqt_reconfigure; bounded by the caps; every change logged, in diagnostics and in the CSV log)

Private parameters (defaults; the chair YAML ``~config`` gives the defaults it has, explicit parameters win):
``~camera_file`` ("": the camera_info topic), ``~config`` (""), ``~device`` ("joy"), ``~max_u`` (0.5 m/s,
at most 0.8), ``~max_omega`` (0.8 rad/s, at most 1.0), ``~deadzone`` (0.05), ``~device_timeout`` (0.2 s, at
most 0.2: the supervisor's joystick timeout), ``~camera_timeout`` (the YAML's ``camera.timeout``, else 0.3 s;
at most 0.3, 0 means the default: the supervisor's frame timeout), ``~omni_name`` ("phantom"),
``~require_button`` (false, or the YAML's ``device.omni.require_button``: the Omni's grey button is a dead-man
switch), ``~control_rate`` (30 Hz, at least 10), ``~diagnostics_rate`` (1 Hz), ``~publish_overlay`` (true),
``~overlay_every`` (1), ``~log_csv`` (""), ``~rosbag`` (""), ``~rosbag_images`` (false: also record the input
images, so that ``wheelchair-vs replay`` can rerun the ride).

Refused at start (ValueError naming the parameter and its bound; ``main`` logs it with logfatal and returns
2): ``~safety`` false (there is no switch that sends the raw law to a chair; true changes nothing),
``~allow_neutral_motion`` true, a ``~device_timeout``, ``~camera_timeout``, ``~max_u`` or ``~max_omega`` above
its cap (``SAFETY_CAPS``); ``config.load_config`` refuses the same in the chair YAML (ConfigError, also
exit 2).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import queue
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64MultiArray

from . import AssistanceController, SAFETY_CAPS
from . import devices as dev
from . import topics
from .runner import build_device
from . import reconfigure
from .frame_log import BagRecorder, FrameLogger, features_msg
from .loop import ChairLoop, make_supervisor
from .sources import _NewestItem, camera_info_from_msg, image_from_msg, image_to_msg
from .status import explain, overlay_extras

CAPS = dict(SAFETY_CAPS)
DEVICE_TIMEOUT = CAPS["joystick_timeout"]   # default and cap of ~device_timeout, in [s]
CAMERA_TIMEOUT = CAPS["frame_timeout"]      # default and cap of ~camera_timeout, in [s]
MIN_CONTROL_RATE = 10.0                     # in [Hz]: a stop reaches cmd_vel within one period (0.1 s)
DEFAULT_CONTROL_RATE = 30.0                 # in [Hz]


# -- parameters -------------------------------------------------------------------------------------------------
def _as_bool(name: str, value) -> bool:
    """A parameter as a boolean, strictly: "false" (a string from a launch file) is false, not a truthy str."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0", "yes", "no"):
        return value.strip().lower() in ("true", "1", "yes")
    raise ValueError(f"{name}: must be true or false, got {value!r}")


def _as_float(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


@dataclass
class NodeSettings:
    """What the node runs with, after the parameters are read and checked (``read_settings``)."""
    camera_file: str = ""
    device: str = "joy"
    max_u: float = dev.AxisScaling.max_u            # in [m/s], at full stick (devices.AxisScaling's defaults)
    max_omega: float = dev.AxisScaling.max_omega    # in [rad/s]
    deadzone: float = dev.AxisScaling.deadzone
    device_timeout: float = DEVICE_TIMEOUT  # → SafetyParams.joystick_timeout, in [s]
    camera_timeout: float = CAMERA_TIMEOUT  # → SafetyParams.frame_timeout, in [s]
    omni_name: str = topics.OMNI
    require_button: bool = False
    control_rate: float = DEFAULT_CONTROL_RATE
    diagnostics_rate: float = 1.0
    publish_overlay: bool = True
    overlay_every: int = 1
    log_csv: str = ""
    rosbag: str = ""
    rosbag_images: bool = False


_MISSING = object()


def read_settings(get_param: Callable, camera_file: Optional[str] = None, device: Optional[str] = None,
                  config=None, config_file: str = "") -> NodeSettings:
    """The node's settings from its private parameters (``get_param(name, default)``, names with ``~``) over
    the chair YAML's values (``config``, a ChairConfig). Raises ValueError, one line naming the parameter and
    its bound, for any value that would loosen safety."""
    s = NodeSettings()
    src = {}  # parameter -> where its value came from, for the error message

    if config is not None:  # load_config has refused looser values than the caps already
        dc = config.device
        if dc.backend in ("joy", "omni"):
            s.device = dc.backend
        s.max_u, s.max_omega, s.deadzone = float(dc.max_u), float(dc.max_omega), float(dc.deadzone)
        s.device_timeout, s.camera_timeout = float(dc.timeout), float(config.camera.timeout)
        for name, field_ in (("max_u", "device.max_u"), ("max_omega", "device.max_omega"),
                             ("device_timeout", "device.timeout"), ("camera_timeout", "camera.timeout")):
            src[name] = f"{field_} in {config_file}"
        s.camera_file = config.path(config.camera.calibration)
        if dc.backend == "omni":
            s.omni_name = dc.topic or topics.OMNI
        s.require_button = bool(dc.omni.require_button)

    default_camera_timeout, default_camera_src = s.camera_timeout, src.get("camera_timeout")

    def param(name):
        """The explicit parameter, or _MISSING; an empty string (an unset launch argument) is missing."""
        v = get_param(f"~{name}", _MISSING)
        return _MISSING if (v is _MISSING or v == "" or v is None) else v

    # Switches that would loosen safety: refused whatever else is set.
    v = param("safety")
    if v is not _MISSING and not _as_bool("~safety", v):
        raise ValueError("~safety: false is refused: there is no switch that sends the raw law to a chair "
                         "(the SafetySupervisor always runs; true is accepted and changes nothing)")
    v = param("allow_neutral_motion")
    if v is not _MISSING and _as_bool("~allow_neutral_motion", v):
        raise ValueError("~allow_neutral_motion: true is refused: a neutral stick always stops the chair "
                         "(ISO 7176-14 practice); only false is accepted")

    given = camera_file or (param("camera_file") if param("camera_file") is not _MISSING else "")
    if given:
        s.camera_file = str(given)
    given = device or (param("device") if param("device") is not _MISSING else "")
    if given:
        s.device = str(given)
    if s.device not in ("joy", "omni"):
        raise ValueError(f"~device: must be 'joy' or 'omni', got {s.device!r}")
    for name in ("max_u", "max_omega", "deadzone", "device_timeout", "camera_timeout", "control_rate",
                 "diagnostics_rate"):
        v = param(name)
        if v is not _MISSING:
            setattr(s, name, _as_float(f"~{name}", v))
            src[name] = f"~{name}"
    for name in ("omni_name", "log_csv", "rosbag"):
        v = param(name)
        if v is not _MISSING:
            setattr(s, name, str(v))
    for name in ("require_button", "publish_overlay", "rosbag_images"):
        v = param(name)
        if v is not _MISSING:
            setattr(s, name, _as_bool(f"~{name}", v))
    v = param("overlay_every")
    if v is not _MISSING:
        s.overlay_every = max(1, int(_as_float("~overlay_every", v)))
    if src.get("camera_timeout") == "~camera_timeout" and s.camera_timeout == 0.0:
        s.camera_timeout = default_camera_timeout  # 0: the default (the YAML's camera.timeout, else 0.3 s)
        src["camera_timeout"] = default_camera_src

    def bound(name, value, cap, unit, cap_name):
        where = src.get(name, f"~{name}")
        origin = "" if where == f"~{name}" else f" (from {where})"
        if not (value > 0 and value <= cap):
            raise ValueError(f"~{name}: {value:g} {unit}{origin} is refused: it must be in (0, {cap:g}] {unit} "
                             f"(SafetyCaps.{cap_name}; a smaller value tightens it)")

    bound("device_timeout", s.device_timeout, DEVICE_TIMEOUT, "s", "joystick_timeout")
    bound("camera_timeout", s.camera_timeout, CAMERA_TIMEOUT, "s", "frame_timeout")
    bound("max_u", s.max_u, CAPS["u_max"], "m/s", "u_max")
    bound("max_omega", s.max_omega, CAPS["omega_max"], "rad/s", "omega_max")
    if not (0.0 <= s.deadzone < 1.0):
        raise ValueError(f"~deadzone: must be in [0, 1), got {s.deadzone:g}")
    if s.control_rate < MIN_CONTROL_RATE:
        raise ValueError(f"~control_rate: {s.control_rate:g} Hz is refused: it must be >= {MIN_CONTROL_RATE:g} Hz "
                         "(a stop reaches cmd_vel within one control period)")
    if not s.diagnostics_rate > 0:
        raise ValueError(f"~diagnostics_rate: must be > 0 Hz, got {s.diagnostics_rate:g}")
    return s


# -- the node -----------------------------------------------------------------------------------------------------
class _Rate:
    """Events per second over a sliding window (monotonic clock)."""

    def __init__(self, window: float = 2.0) -> None:
        self.window = window
        self._times: deque = deque(maxlen=2000)
        self._lock = threading.Lock()

    def tick(self, now: Optional[float] = None) -> None:
        with self._lock:
            self._times.append(time.monotonic() if now is None else now)

    def hz(self, now: Optional[float] = None) -> float:
        now = time.monotonic() if now is None else now
        with self._lock:
            recent = [t for t in self._times if now - t <= self.window]
        if len(recent) < 2:
            return 0.0
        span = max(now - recent[0], recent[-1] - recent[0])
        return (len(recent) - 1) / span if span > 0 else 0.0


def _stamp_of(msg) -> Optional[float]:
    """The header stamp in [s]; None when the sender left it zero."""
    s = msg.header.stamp
    return None if (s.secs == 0 and s.nsecs == 0) else s.to_sec()


class AssistanceNode:
    """The node. ``make_process(camera_file, camera_info, control_params)`` builds the perception, a callable
    ``(image, t) -> result`` with ``.features`` (x_f, y_f, theta_m, rho_m, confidence, valid, valid_vp,
    valid_left, valid_right), ``.status`` and ``.timings_ms`` (default: ``Pipeline.perceive``; tests inject a
    fake). Raises ValueError from the constructor for a parameter that would loosen safety."""

    def __init__(self, camera_file: Optional[str] = None, device: Optional[str] = None,
                 config_file: Optional[str] = None, make_process: Optional[Callable] = None) -> None:
        config_file = config_file if config_file is not None else rospy.get_param("~config", "")
        self.config = None
        self.control_params = None
        if config_file:  # the chair YAML gives the defaults; explicit private parameters still win
            from .config import load_config

            self.config = load_config(config_file)
            self.control_params = self.config.control_params()
        self.settings = s = read_settings(rospy.get_param, camera_file, device, self.config, config_file or "")
        self.camera_file, self.device_kind = s.camera_file, s.device
        # The supervisor is built here once (its checks run at start, not at the first camera_info).
        make_supervisor(self.control_params, joystick_timeout=s.device_timeout, frame_timeout=s.camera_timeout)

        perception = self.config.perception_params() if self.config is not None else None
        self._make_process = make_process or functools.partial(default_process_factory,
                                                                perception_params=perception)
        self.device = build_device(s.device, topics.JOY if s.device == "joy" else s.omni_name, s.max_u,
                                   s.max_omega, s.deadzone, s.device_timeout,
                                   omni=self.config.device.omni if self.config is not None else None,
                                   require_button=s.require_button)

        self._loop_lock = threading.Lock()
        self.loop: Optional[ChairLoop] = None
        self.tuning = reconfigure.LiveTuning(self._law_params, self.apply_control_params, self.apply_speed_scaling,
                                             s.max_u, s.max_omega, _tuning_log)
        self.reconfigure_server = None
        self._overlay_owner = None          # the Pipeline, when the perception is its perceive
        self.camera_info = None
        self.last = None                    # the last LoopOutput
        self.last_record: dict = {}
        self.frame_rate, self.cmd_rate, self.perception_rate = _Rate(), _Rate(), _Rate()
        self.perception_ms: deque = deque(maxlen=100)   # on_frame duration, in [ms]
        self.frame_age_ms: deque = deque(maxlen=100)    # receipt -> first tick that uses it, in [ms]
        self.bad_images = 0                 # messages that did not convert (not frames)
        self.uncalibrated_images = 0        # frames before any calibration
        self.tick_errors = 0
        self.first_tick_error: Optional[str] = None
        self.io_errors = 0
        self.log_dropped = 0
        self._images: deque = deque(maxlen=4)   # (reading, image) of the recent frames, for the bag
        self._closed = False

        self.logger = FrameLogger(s.log_csv, extra_columns=("frame_freshness", "joystick_freshness", "new_frame",
                                                            *self.tuning.values)) if s.log_csv else None
        self.bag = BagRecorder(s.rosbag, images=s.rosbag_images) if s.rosbag else None
        self._io_queue: queue.Queue = queue.Queue(maxsize=512)
        self._io_thread = None
        if self.logger or self.bag:
            self._io_thread = threading.Thread(target=self._io_worker, name="wvs-log", daemon=True)
            self._io_thread.start()

        self.cmd_pub = rospy.Publisher(topics.CMD_VEL, Twist, queue_size=1)
        self.features_pub = rospy.Publisher(topics.FEATURES, Float64MultiArray, queue_size=1)
        self.diag_pub = rospy.Publisher(topics.DIAGNOSTICS, DiagnosticArray, queue_size=1)
        self.overlay_pub = rospy.Publisher(topics.OVERLAY, Image, queue_size=1)

        if self.camera_file:
            self.loop = self._make_loop(self.camera_file, None)

        self._mailbox = _NewestItem()
        self._worker = threading.Thread(target=self._perception_worker, name="wvs-perception", daemon=True)
        self._worker.start()
        self.info_sub = rospy.Subscriber(topics.CAMERA_INFO, CameraInfo, self.on_camera_info, queue_size=1)
        self.image_sub = rospy.Subscriber(topics.IMAGE, Image, self.on_image, queue_size=1,
                                          buff_size=2 ** 24)
        self.odom_sub = None
        try:
            from nav_msgs.msg import Odometry

            self.odom_sub = rospy.Subscriber(topics.ODOM, Odometry, self.on_odom, queue_size=1)
        except ImportError:  # python3-nav-msgs not installed: predictions from the commands
            rospy.logwarn("wheelchair_vs: nav_msgs not installed, odom not read")
        self.odom_messages = 0
        try:  # live tuning; values already on the parameter server apply now, before the first tick
            self.reconfigure_server = reconfigure.start_server(self.tuning)
        except ImportError:
            rospy.logwarn("wheelchair_vs: dynamic_reconfigure not installed (python3-dynamic-reconfigure): "
                          "no live tuning")
        self.control_timer = rospy.Timer(rospy.Duration(1.0 / s.control_rate), self.on_control)
        self.diag_timer = rospy.Timer(rospy.Duration(1.0 / s.diagnostics_rate), self.on_diagnostics)
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("wheelchair_vs: device %s%s, camera %s, control %.0f Hz, frame timeout %.2f s, "
                      "device timeout %.2f s, max_u %.2f m/s, max_omega %.2f rad/s",
                      s.device, " (dead-man button)" if s.device == "omni" and s.require_button else "",
                      self.camera_file or "from camera_info", s.control_rate, s.camera_timeout,
                      s.device_timeout, s.max_u, s.max_omega)

    def _make_loop(self, camera_file, camera_info) -> ChairLoop:
        s = self.settings
        perceive = self._make_process(camera_file, camera_info, self.control_params)
        owner = getattr(perceive, "__self__", None)
        self._overlay_owner = owner if hasattr(owner, "overlay") else None
        supervisor = make_supervisor(self.control_params, joystick_timeout=s.device_timeout,
                                     frame_timeout=s.camera_timeout)
        return ChairLoop(perceive, supervisor, clock=time.monotonic)

    # -- live tuning (reconfigure.py) ----------------------------------------------------------------------------
    def _law_params(self):
        """The law's parameters in force (the loop's, or those it will be built with)."""
        if self.control_params is None:
            from .config import default_control_params

            return default_control_params()
        return self.control_params

    def apply_control_params(self, params) -> None:
        """Live tuning: the law's parameters from the next tick on (ChairLoop.set_control_params; before a
        calibration, for the loop built then). The core's WheelchairVsError names a bad field; the old stay."""
        with self._loop_lock:
            if self.loop is not None:
                self.loop.set_control_params(params)
            else:
                AssistanceController(params)  # the same checks; nothing to replace yet
            self.control_params = params

    def apply_speed_scaling(self, max_u: float, max_omega: float) -> None:
        """Live tuning: the device's full-stick speeds, from its next message on; ValueError above a cap."""
        for name, v, cap in (("max_u", max_u, CAPS["u_max"]), ("max_omega", max_omega, CAPS["omega_max"])):
            if not (v > 0 and v <= cap):
                raise ValueError(f"~{name}: {v:g} is refused: it must be in (0, {cap:g}]")
        scaling = dataclasses.replace(self.device.scaling, max_u=float(max_u), max_omega=float(max_omega))
        scaling.validate()
        self.device.scaling = scaling
        self.settings.max_u, self.settings.max_omega = scaling.max_u, scaling.max_omega

    # -- inputs -------------------------------------------------------------------------------------------------
    def on_odom(self, msg) -> None:
        received = time.monotonic()
        loop = self.loop
        if loop is not None:
            loop.on_odom(msg.twist.twist.linear.x, msg.twist.twist.angular.z, received)
            self.odom_messages += 1

    def on_camera_info(self, msg: CameraInfo) -> None:
        try:
            info = camera_info_from_msg(msg)
            if self.loop is None and not self.camera_file:
                with self._loop_lock:
                    if self.loop is None:
                        self.loop = self._make_loop(None, info)
                        rospy.loginfo("wheelchair_vs: calibration from camera_info (%dx%d, fx %.1f)",
                                      info.width, info.height, info.K[0])
            self.camera_info = info
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: bad camera_info: {exc}")

    def on_image(self, msg: Image) -> None:
        """Receipt time first, then convert and hand over; never waits for perception."""
        received = time.monotonic()
        self.frame_rate.tick(received)
        try:
            image = image_from_msg(msg)
        except Exception as exc:  # not a frame: counted and logged, the supervisor sees no new frame
            self.bad_images += 1
            rospy.logerr_throttle(1.0, f"wheelchair_vs: image message dropped ({self.bad_images} so far): {exc}")
            return
        if self.loop is None:
            self.uncalibrated_images += 1
            rospy.logwarn_throttle(5.0, "wheelchair_vs: no calibration yet (no ~camera_file, no camera_info): "
                                        "cmd_vel stays zero")
            return
        self._mailbox.put((image, _stamp_of(msg), received, msg.header.frame_id))

    def _perception_worker(self) -> None:
        """Takes the newest frame, runs the loop's perception on it (older unread frames were dropped)."""
        while not self._closed:
            try:
                item = self._mailbox.take(timeout=0.5)
            except queue.Empty:
                continue
            if item is None:
                return
            loop = self.loop
            if loop is None:
                continue
            image, stamp, received, frame_id = item
            t0 = time.monotonic()
            reading = loop.on_frame(image, stamp, received)  # never raises: an error is a frame without features
            self.perception_ms.append((time.monotonic() - t0) * 1e3)
            self.perception_rate.tick()
            self._images.append((reading, image))
            try:
                self._publish_overlay(image, reading, stamp, frame_id)
            except Exception as exc:
                rospy.logwarn_throttle(10.0, f"wheelchair_vs: overlay failed: {exc}")

    def _publish_overlay(self, image, reading, stamp, frame_id) -> None:
        """Here, not on the control timer: the pipeline's overlay shares its lock with perception."""
        s = self.settings
        if not s.publish_overlay or self._overlay_owner is None or reading.result is None \
                or self.overlay_pub.get_num_connections() == 0 or self.loop.frames % s.overlay_every:
            return
        drawn = self._overlay_owner.overlay(image, reading.result, **overlay_extras(self.last_record))
        self.overlay_pub.publish(image_to_msg(drawn, stamp if stamp is not None else time.time(),
                                              frame_id or "camera"))

    # -- the control tick ---------------------------------------------------------------------------------------
    def _send(self, u: float, omega: float, fx: float, fy: float) -> None:
        twist = Twist()
        twist.linear.x, twist.angular.z = u, omega
        self.cmd_pub.publish(twist)
        self.cmd_rate.tick()
        try:
            self.device.apply_force(fx, fy)
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: could not send the force: {exc}")

    def publish_stop(self) -> None:
        self._send(0.0, 0.0, 0.0, 0.0)

    def on_control(self, _event=None) -> None:
        loop = self.loop
        if loop is None or self._closed:
            self.publish_stop()
            return
        try:
            loop.on_user(self.device.latest())
            out = loop.tick()
            values = (out.u, out.omega, out.f_x, out.f_y)
            if not all(math.isfinite(v) for v in values):
                raise FloatingPointError(f"non-finite output {values}")
        except Exception as exc:  # should not happen: the supervisor never raises; stop and say so
            self.tick_errors += 1
            if self.first_tick_error is None:
                self.first_tick_error = f"{type(exc).__name__}: {exc}"
            rospy.logerr_throttle(1.0, f"wheelchair_vs: control tick failed ({self.tick_errors}): {exc}; stop")
            self.publish_stop()
            return
        self._send(*values)
        self.last, self.last_record = out, out.record
        if not out.new_frame:
            return
        rec = out.record
        self.frame_age_ms.append(rec.get("latency_ms", math.nan))
        try:
            self.features_pub.publish(features_msg(rec))
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: features not published: {exc}")
        if self._io_thread is not None:
            image = None
            if self.bag is not None and self.bag.images:
                image = next((img for r, img in list(self._images) if r is out.reading), None)
            try:
                self._io_queue.put_nowait((dict(rec, **self.tuning.values) if self.logger else rec, image))
            except queue.Full:
                self.log_dropped += 1
                rospy.logwarn_throttle(5.0, f"wheelchair_vs: log writer behind, {self.log_dropped} rows dropped")

    def _io_worker(self) -> None:
        """CSV and rosbag writes, off the control timer (a slow disk never delays cmd_vel)."""
        while True:
            item = self._io_queue.get()
            if item is None:
                return
            rec, image = item
            try:
                if self.logger:
                    self.logger.write(rec)
                if self.bag:
                    self.bag.write(rec, image)
            except Exception as exc:
                self.io_errors += 1
                rospy.logerr_throttle(5.0, f"wheelchair_vs: log write failed: {exc}")

    # -- diagnostics --------------------------------------------------------------------------------------------
    def on_diagnostics(self, _event=None) -> None:
        try:
            self.diag_pub.publish(self.diagnostics())
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: diagnostics error: {exc}")

    def diagnostic_values(self) -> dict:
        rec, loop, s = self.last_record, self.loop, self.settings
        cmd = self.device.read()
        perc, ages = list(self.perception_ms), [a for a in self.frame_age_ms if math.isfinite(a)]
        perception_errors = loop.errors if loop else 0
        state = rec.get("safety_state", "waiting_for_calibration" if loop is None else "starting")
        return {
            "safety_state": state, "safety_reasons": rec.get("safety_reasons", ""),
            "frame_freshness": rec.get("frame_freshness", "no_message"),
            "joystick_freshness": rec.get("joystick_freshness", "no_message"),
            "camera_rate_hz": self.frame_rate.hz(), "perception_rate_hz": self.perception_rate.hz(),
            "cmd_vel_rate_hz": self.cmd_rate.hz(), "device_rate_hz": self.device.message_rate(),
            "perception_ms_mean": sum(perc) / len(perc) if perc else math.nan,
            "perception_ms_max": max(perc) if perc else math.nan,
            "frame_age_ms_mean": sum(ages) / len(ages) if ages else math.nan,
            "camera_timeout_s": s.camera_timeout, "device_timeout_s": s.device_timeout,
            "control_rate_hz": s.control_rate,
            "confidence": rec.get("confidence", math.nan), "valid_vp": rec.get("valid_vp", 0),
            "valid_left": rec.get("valid_left", 0), "valid_right": rec.get("valid_right", 0),
            "h_xf": rec.get("h_xf", math.nan), "h_thetam": rec.get("h_thetam", math.nan),
            "u": rec.get("u", 0.0), "omega": rec.get("omega", 0.0),
            "device_state": cmd.state, "device_enabled": int(bool(getattr(cmd, "enabled", True))),
            "frames": loop.frames if loop else 0, "frames_dropped": self._mailbox.dropped,
            "bad_images": self.bad_images, "uncalibrated_images": self.uncalibrated_images,
            "perception_errors": perception_errors, "tick_errors": self.tick_errors,
            "errors": self.bad_images + perception_errors + self.tick_errors + self.io_errors,
            "device_faults": self.device.faults, "log_dropped": self.log_dropped,
            "odom_messages": self.odom_messages, "odom_used": rec.get("odom_used", 0),
            **self.tuning.diagnostic_values(),
        }

    def diagnostics(self) -> DiagnosticArray:
        values = self.diagnostic_values()
        status = DiagnosticStatus()
        status.name = f"{rospy.get_name()}: assistance"  # the node's full name: several chairs on one master
        status.hardware_id = self.device_kind
        state = values["safety_state"]
        if state == "active" and not self.tick_errors:
            status.level = DiagnosticStatus.OK
        elif state in ("degraded", "waiting_for_neutral", "starting"):
            status.level = DiagnosticStatus.WARN
        else:
            status.level = DiagnosticStatus.ERROR
        reasons = values["safety_reasons"]
        status.message = explain(state, reasons)  # in words: why the chair does (not) move (status.py)

        def fmt(v):
            if isinstance(v, str):
                return v
            try:
                return f"{float(v):.4g}"
            except (TypeError, ValueError):
                return str(v)

        status.values = [KeyValue(key=k, value=fmt(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = rospy.Time.now()
        msg.status = [status]
        return msg

    # -- shutdown -----------------------------------------------------------------------------------------------
    def shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        for timer in (self.control_timer, self.diag_timer):
            try:
                timer.shutdown()
            except Exception:
                pass
        self._mailbox.end()
        try:
            self.publish_stop()
        except Exception:
            pass
        if self._io_thread is not None:
            self._io_queue.put(None)
            self._io_thread.join(timeout=10.0)
        if self.logger:
            self.logger.close()
        if self.bag:
            self.bag.close()

    def close(self) -> None:
        """Shut down and leave the topics (for a node run inside another process)."""
        self.shutdown()
        for sub in (self.info_sub, self.image_sub):
            sub.unregister()
        try:
            self.device.close()
        except Exception:
            pass
        for pub in (self.cmd_pub, self.features_pub, self.diag_pub, self.overlay_pub):
            pub.unregister()
        srv = self.reconfigure_server
        if srv is not None:
            srv.set_service.shutdown()
            srv.descr_topic.unregister()
            srv.update_topic.unregister()


def _tuning_log(level: str, text: str) -> None:
    (rospy.loginfo if level == "info" else rospy.logwarn)(f"wheelchair_vs: {text}")


def default_process_factory(camera_file, camera_info, control_params, perception_params=None):
    """``Pipeline(camera, control_params, perception_params).perceive`` (features only; the SafetySupervisor
    runs the law). A bound method, so that ``.__self__.overlay`` draws the pipeline's overlay."""
    from .runner import make_perception

    return make_perception(camera_file, camera_info, control_params, perception_params).perceive


def master_online(wait_s: float = 3.0, out=None) -> bool:
    """True when the ROS master answers within ``wait_s``; else one line on stderr naming roscore and
    ROS_MASTER_URI (rospy.init_node would otherwise retry for ever)."""
    import os
    import sys

    import rosgraph

    uri = os.environ.get("ROS_MASTER_URI", "http://localhost:11311 (ROS_MASTER_URI unset)")
    deadline = time.monotonic() + wait_s
    while True:
        try:
            if rosgraph.is_master_online():
                return True
        except Exception:
            pass
        if time.monotonic() > deadline:
            print(f"wheelchair-vs: no ROS master at {uri}: start one with 'roscore' (or set ROS_MASTER_URI to "
                  "the running master) and try again", file=out or sys.stderr)
            return False
        time.sleep(0.2)


def main(camera_file: Optional[str] = None, device: Optional[str] = None, config_file: Optional[str] = None,
         argv: Optional[list] = None, make_process: Optional[Callable] = None) -> int:
    """Entry point: ``init_node`` here only. 2 when a parameter is refused (logged with logfatal)."""
    import sys

    if not master_online():
        return 2
    rospy.init_node("wheelchair_vs", argv=argv if argv is not None else sys.argv, anonymous=False)
    try:
        node = AssistanceNode(camera_file=camera_file, device=device, config_file=config_file,
                              make_process=make_process)
    except ValueError as exc:  # includes ConfigError and the core's parameter errors
        rospy.logfatal(f"wheelchair_vs: refusing to start: {exc}")
        rospy.signal_shutdown("refused to start")
        return 2
    rospy.spin()
    node.shutdown()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
