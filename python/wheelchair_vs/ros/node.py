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
       ``~safety`` (diagnostic_msgs/DiagnosticStatus, one per control tick after its cmd_vel: the supervisor's
       state, reasons, must_stop, disarm count, the command sent, the user device's state and reading age,
       messages.safety_status),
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
import math
import queue
import threading
import time
from collections import deque
from typing import Callable, Optional

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64MultiArray

from .. import AssistanceController
from ..chair import Chair, build_device
from ..frame_log import FrameLogger
from ..loop import ChairLoop
from ..sources.live import _NewestItem
from ..status import explain, overlay_extras
from . import reconfigure, topics
from .bag_recorder import BagRecorder
from .master import master_online
from .messages import (camera_info_from_msg, features_msg, header_stamp, image_from_msg, image_to_msg,
                       safety_level, safety_status, twist)
from .node_settings import CAPS, read_settings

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


class AssistanceNode:
    """The node. ``make_process(camera_file, camera_info, control_params)`` builds the perception, a callable
    ``(image, t) -> result`` with ``.features`` (x_f, y_f, theta_m, rho_m, confidence, valid, valid_vp,
    valid_left, valid_right), ``.status`` and ``.timings_ms`` (default: ``Pipeline.perceive``; tests inject a
    fake). Raises ValueError from the constructor for a parameter that would loosen safety."""

    def __init__(self, camera_file: Optional[str] = None, device: Optional[str] = None,
                 config_file: Optional[str] = None, make_process: Optional[Callable] = None) -> None:
        self._read_settings(camera_file, device, config_file)
        self._build_chair(make_process)
        self._init_state()
        self._open_logs()
        self._advertise()
        if self.camera_file:
            self.loop = self._make_loop(self.camera_file, None)
        self._start_perception()
        self._subscribe()
        self._start_tuning()
        self._start_timers()

    # -- start-up, in order ---------------------------------------------------------------------------------------
    def _read_settings(self, camera_file, device, config_file) -> None:
        """The chair YAML (``~config``) gives the defaults; explicit private parameters still win (node_settings)."""
        config_file = config_file if config_file is not None else rospy.get_param("~config", "")
        self.config = None
        if config_file:
            from ..config import load_config

            self.config = load_config(config_file)
        self.settings = s = read_settings(rospy.get_param, camera_file, device, self.config, config_file or "")
        self.camera_file, self.device_kind = s.camera_file, s.device

    def _build_chair(self, make_process) -> None:
        """The chair (chair.Chair) with the node's timeouts and device. Its supervisor is built here once, before
        the device: its checks run at start, not at the first camera_info."""
        s, cfg = self.settings, self.config
        self.chair = Chair(control_params=cfg.control_params() if cfg is not None else None,
                           perception_params=cfg.perception_params() if cfg is not None else None,
                           supervisor_fields={"joystick_timeout": s.device_timeout, "frame_timeout": s.camera_timeout},
                           clock=time.monotonic, make_process=make_process)
        self.chair.supervisor()
        self.chair.device = self.device = build_device(
            s.device, topics.JOY if s.device == "joy" else s.omni_name, s.max_u, s.max_omega, s.deadzone,
            s.device_timeout, omni=cfg.device.omni if cfg is not None else None, require_button=s.require_button)

    def _init_state(self) -> None:
        s = self.settings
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
        self.tracked: deque = deque(maxlen=100)         # whether each of those frames was tracked (line tracking)
        self.frame_age_ms: deque = deque(maxlen=100)    # receipt -> first tick that uses it, in [ms]
        self.bad_images = 0                 # messages that did not convert (not frames)
        self.uncalibrated_images = 0        # frames before any calibration
        self.tick_errors = 0
        self.first_tick_error: Optional[str] = None
        self.io_errors = 0
        self.log_dropped = 0
        self.odom_messages = 0
        self._images: deque = deque(maxlen=8)   # (reading, image) of the recent frames, for the bag
        self._bagged = None                     # the last reading whose frame went to the bag
        self.bag_frames_lost = 0                # times perceived frames left _images before they reached the bag
        self._closed = False

    def _open_logs(self) -> None:
        """The CSV log and the rosbag, written by their own thread (a slow disk never delays cmd_vel)."""
        s = self.settings
        self.logger = FrameLogger(s.log_csv, extra_columns=("frame_freshness", "joystick_freshness", "joystick_age_s",
                                                            "new_frame",
                                                            *self.tuning.values)) if s.log_csv else None
        self.bag = BagRecorder(s.rosbag, images=s.rosbag_images, perception=self.chair.perception()) \
            if s.rosbag else None
        self._io_queue: queue.Queue = queue.Queue(maxsize=512)
        self._io_thread = None
        if self.logger or self.bag:
            self._io_thread = threading.Thread(target=self._io_worker, name="wvs-log", daemon=True)
            self._io_thread.start()

    def _advertise(self) -> None:
        self.cmd_pub = rospy.Publisher(topics.CMD_VEL, Twist, queue_size=1)
        self.features_pub = rospy.Publisher(topics.FEATURES, Float64MultiArray, queue_size=1)
        self.diag_pub = rospy.Publisher(topics.DIAGNOSTICS, DiagnosticArray, queue_size=1)
        self.safety_pub = rospy.Publisher(topics.SAFETY, DiagnosticStatus, queue_size=10)
        self.overlay_pub = rospy.Publisher(topics.OVERLAY, Image, queue_size=1)

    def _start_perception(self) -> None:
        self._mailbox = _NewestItem()
        self._worker = threading.Thread(target=self._perception_worker, name="wvs-perception", daemon=True)
        self._worker.start()

    def _subscribe(self) -> None:
        self.info_sub = rospy.Subscriber(topics.CAMERA_INFO, CameraInfo, self.on_camera_info, queue_size=1)
        self.image_sub = rospy.Subscriber(topics.IMAGE, Image, self.on_image, queue_size=1,
                                          buff_size=2 ** 24)
        self.odom_sub = None
        try:
            from nav_msgs.msg import Odometry

            self.odom_sub = rospy.Subscriber(topics.ODOM, Odometry, self.on_odom, queue_size=1)
        except ImportError:  # python3-nav-msgs not installed: predictions from the commands
            rospy.logwarn("wheelchair_vs: nav_msgs not installed, odom not read")

    def _start_tuning(self) -> None:
        try:  # live tuning; values already on the parameter server apply now, before the first tick
            self.reconfigure_server = reconfigure.start_server(self.tuning)
        except ImportError:
            rospy.logwarn("wheelchair_vs: dynamic_reconfigure not installed (python3-dynamic-reconfigure): "
                          "no live tuning")

    def _start_timers(self) -> None:
        s = self.settings
        self.control_timer = rospy.Timer(rospy.Duration(1.0 / s.control_rate), self.on_control)
        self.diag_timer = rospy.Timer(rospy.Duration(1.0 / s.diagnostics_rate), self.on_diagnostics)
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("wheelchair_vs: device %s%s, camera %s, control %.0f Hz, frame timeout %.2f s, "
                      "device timeout %.2f s, max_u %.2f m/s, max_omega %.2f rad/s, line tracking %s",
                      s.device, " (dead-man button)" if s.device == "omni" and s.require_button else "",
                      self.camera_file or "from camera_info", s.control_rate, s.camera_timeout,
                      s.device_timeout, s.max_u, s.max_omega, "on" if self.chair.perception_tracking() else "off")

    @property
    def control_params(self):
        """The law's parameters the loop is built with (None: the product's defaults); live tuning changes them."""
        return self.chair.control_params

    def _make_loop(self, camera_file, camera_info) -> ChairLoop:
        perceive = self.chair.perceive(camera_file, camera_info)
        owner = getattr(perceive, "__self__", None)
        self._overlay_owner = owner if hasattr(owner, "overlay") else None
        return self.chair.loop(perceive=perceive)

    # -- live tuning (reconfigure.py) ----------------------------------------------------------------------------
    def _law_params(self):
        """The law's parameters in force (the loop's, or those it will be built with)."""
        if self.control_params is None:
            from ..config import default_control_params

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
            self.chair.control_params = params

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
                                      info.width, info.height, info.fx)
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
        self._mailbox.put((image, header_stamp(msg), received, msg.header.frame_id))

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
            self.tracked.append(bool(getattr(reading.result, "tracked", False)))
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
        self.cmd_pub.publish(twist(u, omega))
        self.cmd_rate.tick()
        try:
            self.device.apply_force(fx, fy)
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: could not send the force: {exc}")

    def publish_stop(self) -> None:
        self._send(0.0, 0.0, 0.0, 0.0)

    def _publish_safety(self, state: str, reasons: str, must_stop: bool, u: float, omega: float,
                        device_state: str = "", joystick_age_s: float = math.nan) -> None:
        """~safety: this tick's supervisor state beside the command it just sent (cmd_vel), every tick, so a
        reader (the SIL bridge, a rosbag) knows the state of each command, not a /diagnostics sample."""
        loop = self.loop
        try:
            self.safety_pub.publish(safety_status(
                f"{rospy.get_name()}: safety", loop.last.record.get("t", math.nan) if loop and loop.last else math.nan,
                state, reasons, must_stop, loop.stops if loop else 0, loop.last_stop_reasons if loop else "",
                u, omega, device_state, joystick_age_s))
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: safety state not published: {exc}")

    def on_control(self, _event=None) -> None:
        loop = self.loop
        if loop is None or self._closed:
            self.publish_stop()
            self._publish_safety("waiting_for_calibration" if loop is None else "stopping",
                                 "no_calibration" if loop is None else "shutdown", True, 0.0, 0.0)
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
            self._publish_safety("stopping", "tick_error", True, 0.0, 0.0)
            return
        self._send(*values)
        self._publish_safety(out.state, out.reasons, out.must_stop, out.u, out.omega,
                             str(out.record.get("device_state", "")), out.record.get("joystick_age_s", math.nan))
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
            image, perceived_only = None, []
            if self.bag is not None and self.bag.images:
                image, perceived_only = self._frames_for_bag(out.reading)
            try:
                for stamp, img in perceived_only:
                    self._io_queue.put_nowait(("perceived", stamp, img))
                self._io_queue.put_nowait(("frame", dict(rec, **self.tuning.values) if self.logger else rec, image,
                                           loop.stops, loop.last_stop_reasons))
            except queue.Full:
                self.log_dropped += 1
                rospy.logwarn_throttle(5.0, f"wheelchair_vs: log writer behind, {self.log_dropped} rows dropped")

    def _frames_for_bag(self, reading):
        """The image of the frame this tick acted on, and (stamp, image) of the frames perceived since the last one
        that went to the bag and replaced before a tick acted on them: the perception's state moved on them, so
        the bag has them too (BagRecorder.write_perceived)."""
        recent = list(self._images)
        at = next((i for i, (r, _) in enumerate(recent) if r is reading), None)
        if at is None:
            return None, []
        start = next((i + 1 for i, (r, _) in enumerate(recent[:at]) if r is self._bagged), None)
        if start is None:
            start = 0
            if self._bagged is not None:  # the last bagged frame left the buffer: frames between are lost
                self.bag_frames_lost += 1
        self._bagged = reading
        return recent[at][1], [(r.stamp, img) for r, img in recent[start:at]]

    def _io_worker(self) -> None:
        """CSV and rosbag writes, off the control timer (a slow disk never delays cmd_vel)."""
        while True:
            item = self._io_queue.get()
            if item is None:
                return
            if item[0] == "perceived":
                try:
                    self.bag.write_perceived(item[2], item[1])
                except Exception as exc:
                    self.io_errors += 1
                    rospy.logerr_throttle(5.0, f"wheelchair_vs: bag write failed: {exc}")
                continue
            _, rec, image, stops, last_stop_reasons = item
            try:
                if self.logger:
                    self.logger.write(rec)
                if self.bag:
                    self.bag.write(rec, image, stops, last_stop_reasons)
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
            # line tracking (camera.tracking) and the share of the last 100 frames it tracked (the rest: full
            # detections, at start, on a loss and every revalidate_frames)
            "tracking": "on" if self.chair.perception_tracking() else "off",
            "tracked_share": sum(self.tracked) / len(self.tracked) if self.tracked else math.nan,
            "frame_age_ms_mean": sum(ages) / len(ages) if ages else math.nan,
            "camera_timeout_s": s.camera_timeout, "device_timeout_s": s.device_timeout,
            "control_rate_hz": s.control_rate,
            "confidence": rec.get("confidence", math.nan), "valid_vp": rec.get("valid_vp", 0),
            "valid_left": rec.get("valid_left", 0), "valid_right": rec.get("valid_right", 0),
            "h_xf": rec.get("h_xf", math.nan), "h_thetam": rec.get("h_thetam", math.nan),
            "u": rec.get("u", 0.0), "omega": rec.get("omega", 0.0),
            "device_state": cmd.state, "device_enabled": int(bool(getattr(cmd, "enabled", True))),
            "frames": loop.frames if loop else 0, "frames_dropped": self._mailbox.dropped,
            # every disarm since start, counted on the control ticks (this status is only sampled): why the
            # chair last stopped, even when /diagnostics only caught the waiting_for_neutral that followed
            "stops": loop.stops if loop else 0,
            "last_stop_reasons": loop.last_stop_reasons if loop else "",
            "last_stop_t": loop.last_stop_t if loop else math.nan,
            "bad_images": self.bad_images, "uncalibrated_images": self.uncalibrated_images,
            "perception_errors": perception_errors, "tick_errors": self.tick_errors,
            "errors": self.bad_images + perception_errors + self.tick_errors + self.io_errors,
            "device_faults": self.device.faults, "log_dropped": self.log_dropped,
            "bag_frames_lost": self.bag_frames_lost,
            "odom_messages": self.odom_messages, "odom_used": rec.get("odom_used", 0),
            **self.tuning.diagnostic_values(),
        }

    def diagnostics(self) -> DiagnosticArray:
        values = self.diagnostic_values()
        status = DiagnosticStatus()
        status.name = f"{rospy.get_name()}: assistance"  # the node's full name: several chairs on one master
        status.hardware_id = self.device_kind
        state = values["safety_state"]
        # a node whose control ticks have failed is not OK, whatever its last state said
        status.level = DiagnosticStatus.ERROR if state == "active" and self.tick_errors else safety_level(state)
        reasons = values["safety_reasons"]
        status.message = explain(state, reasons)  # in words: why the chair does (not) move (status.py)

        def fmt(v):
            if isinstance(v, str):
                return v
            if isinstance(v, int):  # counters in full (bool as 0/1)
                return str(int(v))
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
