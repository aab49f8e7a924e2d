"""The ROS 1 node: camera + joystick in, ``cmd_vel`` + force + features + diagnostics + overlay out.

Topics (relative, remap them):
  in   ``camera/image_raw`` (sensor_msgs/Image), ``camera/camera_info`` (sensor_msgs/CameraInfo),
       ``joy`` (sensor_msgs/Joy) with ``~device: joy``, or ``phantom/pose`` + ``phantom/button`` with ``omni``
  out  ``cmd_vel`` (geometry_msgs/Twist, one per camera frame, zero from the watchdog),
       ``phantom/force_feedback`` (omni_msgs/OmniFeedback, ``omni`` only), ``~features``
       (std_msgs/Float64MultiArray, fields in the layout label, see frame_log.FEATURE_FIELDS),
       ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), ``~overlay`` (sensor_msgs/Image, bgr8)

Private parameters (defaults): ``~camera_file`` (""; else the camera_info topic gives the calibration),
``~config`` ("" — a chair YAML, see ``wheelchair-vs config --example``: control parameters, calibration, device
backend, speeds, dead zone, timeout and Omni mapping; the parameters below override it),
``~device`` ("joy"), ``~max_u`` (0.5 m/s), ``~max_omega`` (0.8 rad/s), ``~deadzone`` (0.05),
``~device_timeout`` (0.5 s joy / 0.2 s omni), ``~omni_name`` ("phantom"), ``~camera_timeout`` (default: 3 periods
of the measured camera rate, within [0.1, 0.3] s, 0.3 s until the rate is known; 0 means that default; an
explicit value is capped at 0.3), ``~watchdog_rate`` (20 Hz), ``~diagnostics_rate`` (1 Hz), ``~publish_overlay`` (true), ``~overlay_every``
(1), ``~allow_neutral_motion`` (false), ``~rosbag_images`` (false: also record the input images in ``~rosbag``,
so that ``wheelchair-vs replay`` can rerun the ride), ``~safety`` (true: the core's SafetySupervisor between the law and
``cmd_vel`` — start-up interlock, speed/acceleration/force limits, feature hold, no reversal), ``~log_csv`` (""),
``~rosbag`` ("").

Watchdog: no camera frame for ``~camera_timeout`` or a stale / faulty joystick → zero ``cmd_vel`` (and zero
force) every watchdog period, so the chair gets a stop within timeout + 1/rate (≤ 0.35 s with the defaults);
with ``~safety`` the chair then resumes only after fresh inputs and a neutral stick.
"""
from __future__ import annotations

import functools
import math
import threading
import time
from collections import deque
from typing import Callable, Optional

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64MultiArray

from . import devices as dev
from .frame_log import BagRecorder, FrameLogger, features_msg
from .runner import AssistanceLoop, draw_overlay
from .sources import SourceError, camera_info_from_msg, image_from_msg, image_to_msg

MAX_CAMERA_TIMEOUT = 0.3  # in [s]: the watchdog never waits longer than this for a frame
MIN_AUTO_CAMERA_TIMEOUT = 0.1  # in [s]: floor of the rate-derived timeout (scheduling jitter of a Python node)


class _Rate:
    """Events per second over a sliding window."""

    def __init__(self, window: float = 2.0) -> None:
        self.window = window
        self._times: deque = deque()

    def tick(self, now: float) -> None:
        self._times.append(now)
        while self._times and now - self._times[0] > self.window:
            self._times.popleft()

    def hz(self, now: float) -> float:
        while self._times and now - self._times[0] > self.window:
            self._times.popleft()
        if len(self._times) < 2:
            return 0.0
        span = max(now - self._times[0], self._times[-1] - self._times[0])
        return (len(self._times) - 1) / span if span > 0 else 0.0


class AssistanceNode:
    """The node. ``make_process(camera_file, camera_info, control_params)`` builds the per-frame processing
    (default: the perception Pipeline's ``step``); tests may pass their own."""

    def __init__(self, camera_file: Optional[str] = None, device: Optional[str] = None,
                 config_file: Optional[str] = None, make_process: Optional[Callable] = None) -> None:
        config_file = config_file if config_file is not None else rospy.get_param("~config", "")
        self.config = None
        self.control_params = None
        d = {"device": "joy", "max_u": 0.5, "max_omega": 0.8, "deadzone": 0.05, "device_timeout": None,
             "omni_name": "phantom", "camera_file": "", "allow_neutral_motion": False, "safety": True}
        mapping = None
        if config_file:  # the chair YAML gives the defaults; explicit private parameters still win
            from .config import load_config

            self.config = cfg = load_config(config_file)
            self.control_params = cfg.control_params()
            dc = cfg.device
            if dc.backend in ("joy", "omni"):
                d["device"] = dc.backend
            d.update(max_u=dc.max_u, max_omega=dc.max_omega, deadzone=dc.deadzone, device_timeout=dc.timeout,
                     camera_file=cfg.path(cfg.camera.calibration),
                     allow_neutral_motion=cfg.control.allow_neutral_motion, safety=cfg.control.safety)
            if dc.backend == "omni":
                d["omni_name"] = dc.topic or "phantom"
            o = dc.omni
            mapping = dev.OmniMapping(o.forward_axis, o.left_axis, o.neutral, o.position_scale,
                                      o.full_deflection, o.deadzone, o.max_force)
        self.omni_mapping = mapping
        # Empty strings (what a launch file passes for an unset argument) mean "the default".
        self.camera_file = camera_file or rospy.get_param("~camera_file", "") or d["camera_file"]
        self.device_kind = device or rospy.get_param("~device", "") or d["device"]
        self.max_u = float(rospy.get_param("~max_u", d["max_u"]))
        self.max_omega = float(rospy.get_param("~max_omega", d["max_omega"]))
        self.deadzone = float(rospy.get_param("~deadzone", d["deadzone"]))
        default_dev_timeout = d["device_timeout"] or (0.2 if self.device_kind == "omni" else 0.5)
        self.device_timeout = float(rospy.get_param("~device_timeout", default_dev_timeout))
        self.omni_name = rospy.get_param("~omni_name", "") or d["omni_name"]
        explicit = rospy.get_param("~camera_timeout", None)
        self.camera_timeout_auto = explicit is None or explicit == "" or float(explicit) <= 0
        self.camera_timeout = MAX_CAMERA_TIMEOUT if self.camera_timeout_auto else min(float(explicit),
                                                                                        MAX_CAMERA_TIMEOUT)
        watchdog_rate = float(rospy.get_param("~watchdog_rate", 20.0))
        diagnostics_rate = float(rospy.get_param("~diagnostics_rate", 1.0))
        self.publish_overlay = bool(rospy.get_param("~publish_overlay", True))
        self.overlay_every = max(1, int(rospy.get_param("~overlay_every", 1)))
        allow_neutral = bool(rospy.get_param("~allow_neutral_motion", d["allow_neutral_motion"]))
        self.use_safety = bool(rospy.get_param("~safety", d["safety"]))
        log_csv = rospy.get_param("~log_csv", "")
        bag_path = rospy.get_param("~rosbag", "")
        bag_images = bool(rospy.get_param("~rosbag_images", False))
        for name, value in (("max_u", self.max_u), ("max_omega", self.max_omega),
                            ("device_timeout", self.device_timeout), ("camera_timeout", self.camera_timeout),
                            ("watchdog_rate", watchdog_rate), ("diagnostics_rate", diagnostics_rate)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"~{name} must be finite and > 0, got {value}")

        perception = self.config.perception_params() if self.config is not None else None
        self._make_process = make_process or functools.partial(default_process_factory,
                                                                perception_params=perception)
        self._process_lock = threading.Lock()
        self.loop: Optional[AssistanceLoop] = None
        self.allow_neutral = allow_neutral
        self.camera_info = None
        if self.camera_file:
            self.loop = self._make_loop(self.camera_file, None)

        scaling = dev.AxisScaling(max_u=self.max_u, max_omega=self.max_omega, deadzone=self.deadzone)
        if self.device_kind == "joy":
            self.device = dev.JoyDevice("joy", scaling=scaling, timeout=self.device_timeout)
        elif self.device_kind == "omni":
            self.device = dev.OmniDevice(self.omni_name, mapping=self.omni_mapping, scaling=scaling,
                                         timeout=self.device_timeout)
        else:
            raise ValueError(f"~device must be 'joy' or 'omni', got {self.device_kind!r}")

        self.logger = FrameLogger(log_csv) if log_csv else None
        self.bag = BagRecorder(bag_path, images=bag_images) if bag_path else None
        self._io_lock = threading.Lock()

        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.features_pub = rospy.Publisher("~features", Float64MultiArray, queue_size=1)
        self.diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        self.overlay_pub = rospy.Publisher("~overlay", Image, queue_size=1)

        self.last_frame_wall: Optional[float] = None
        self.frame_rate, self.cmd_rate = _Rate(), _Rate()
        self.latencies: deque = deque(maxlen=100)   # receipt → publish (processing), in [ms]
        self.ages: deque = deque(maxlen=100)        # capture stamp → publish, in [ms] (needs synced clocks)
        self.last_record: dict = {}
        self.watchdog_state = "waiting for camera"
        self.watchdog_trips = 0
        self.errors = 0
        self.frames = 0
        self._tripped = False

        self.info_sub = rospy.Subscriber("camera/camera_info", CameraInfo, self.on_camera_info, queue_size=1)
        self.image_sub = rospy.Subscriber("camera/image_raw", Image, self.on_image, queue_size=1,
                                          buff_size=2 ** 24)
        self.watchdog_timer = rospy.Timer(rospy.Duration(1.0 / watchdog_rate), self.on_watchdog)
        self.diag_timer = rospy.Timer(rospy.Duration(1.0 / diagnostics_rate), self.on_diagnostics)
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("wheelchair_vs: device %s, camera %s, camera timeout %s, device timeout %.2f s, safety %s",
                      self.device_kind, self.camera_file or "from camera_info",
                      "3 frame periods (0.1-0.3 s)" if self.camera_timeout_auto else f"{self.camera_timeout:.2f} s",
                      self.device_timeout, "on" if self.use_safety else "off")

    def _make_loop(self, camera_file, camera_info) -> AssistanceLoop:
        safety = None
        if self.use_safety:
            from .runner import make_safety

            safety = make_safety(self.control_params, allow_neutral_motion=self.allow_neutral)
        return AssistanceLoop(self._make_process(camera_file, camera_info, self.control_params),
                              allow_neutral_motion=self.allow_neutral, safety=safety)

    # -- inputs -------------------------------------------------------------------------------------------------
    def on_camera_info(self, msg: CameraInfo) -> None:
        try:
            info = camera_info_from_msg(msg)
            if self.loop is None and not self.camera_file:
                with self._process_lock:
                    if self.loop is None:
                        self.loop = self._make_loop(None, info)
                        rospy.loginfo("wheelchair_vs: calibration from camera_info (%dx%d, fx %.1f)",
                                      info.width, info.height, info.fx)
            self.camera_info = info
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: bad camera_info: {exc}")

    def on_image(self, msg: Image) -> None:
        try:
            self._process_image(msg)
        except Exception as exc:  # log, stop the chair, keep the node alive
            self.errors += 1
            rospy.logerr_throttle(1.0, f"wheelchair_vs: frame dropped: {exc}")
            self.publish_stop()

    def _process_image(self, msg: Image) -> None:
        now = time.time()
        stamp = msg.header.stamp.to_sec() or rospy.get_time()
        self.last_frame_wall = now
        self.frame_rate.tick(now)
        if self.camera_timeout_auto and self.frames >= 10:
            hz = self.frame_rate.hz(now)
            if hz > 0:
                self.camera_timeout = min(MAX_CAMERA_TIMEOUT, max(MIN_AUTO_CAMERA_TIMEOUT, 3.0 / hz))
        cmd = self.device.read(now)
        if self.loop is None:
            rospy.logwarn_throttle(5.0, "wheelchair_vs: no calibration yet (no ~camera_file, no camera_info)")
            self.publish_stop()
            return
        try:
            image = image_from_msg(msg)
        except SourceError as exc:
            self.errors += 1
            rospy.logerr_throttle(1.0, f"wheelchair_vs: {exc}")
            self.publish_stop()
            return
        out = self.loop.step(image, stamp, cmd, received=now)
        watchdog_stale = (time.time() - (self.last_frame_wall or 0)) > self.camera_timeout
        twist = Twist()
        if not watchdog_stale:
            twist.linear.x, twist.angular.z = out.u, out.omega
        self.cmd_pub.publish(twist)
        self.cmd_rate.tick(time.time())
        self.device.apply_force(out.f_x, out.f_y)
        rec = out.record
        self.latencies.append((time.time() - now) * 1e3)
        if msg.header.stamp.to_sec() > 0:
            self.ages.append((rospy.get_time() - msg.header.stamp.to_sec()) * 1e3)
        self.last_record = rec
        self.frames += 1
        self.features_pub.publish(features_msg(rec))
        if self.publish_overlay and self.overlay_pub.get_num_connections() > 0 \
                and self.frames % self.overlay_every == 0:
            self.overlay_pub.publish(image_to_msg(self._overlay(image, out), stamp, msg.header.frame_id))
        with self._io_lock:
            if self.logger:
                self.logger.write(rec)
            if self.bag:
                self.bag.write(rec, image)

    def _overlay(self, image, out):
        process = self.loop.process if self.loop else None
        owner = getattr(process, "__self__", None)
        if owner is not None and hasattr(owner, "overlay") and out.result is not None:
            try:
                return owner.overlay(image, out.result)
            except Exception as exc:
                rospy.logwarn_throttle(10.0, f"wheelchair_vs: pipeline overlay failed ({exc}), plain overlay")
        return draw_overlay(image, out.record)

    # -- watchdog and diagnostics -------------------------------------------------------------------------------
    def publish_stop(self) -> None:
        self.cmd_pub.publish(Twist())
        self.cmd_rate.tick(time.time())
        try:
            self.device.apply_force(0.0, 0.0)
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: could not zero the force: {exc}")

    def on_watchdog(self, _event) -> None:
        try:
            now = time.time()
            cmd = self.device.read(now)
            if self.last_frame_wall is None:
                state = "waiting for camera"
            elif now - self.last_frame_wall > self.camera_timeout:
                state = f"camera stale ({now - self.last_frame_wall:.2f} s)"
            elif not cmd.ok:
                state = f"device {cmd.state}"
            else:
                state = "ok"
            if state != "ok":
                if not self._tripped:
                    self.watchdog_trips += 1
                    rospy.logwarn("wheelchair_vs: watchdog: %s -> stop", state)
                    if self.loop is not None:
                        self.loop.trip()
                self._tripped = True
                self.publish_stop()
            elif self._tripped:
                rospy.loginfo("wheelchair_vs: watchdog: inputs fresh again")
                self._tripped = False
            self.watchdog_state = state
        except Exception as exc:
            rospy.logerr_throttle(1.0, f"wheelchair_vs: watchdog error: {exc}")

    def on_diagnostics(self, _event) -> None:
        try:
            self.diag_pub.publish(self.diagnostics())
        except Exception as exc:
            rospy.logerr_throttle(5.0, f"wheelchair_vs: diagnostics error: {exc}")

    def diagnostics(self) -> DiagnosticArray:
        now = time.time()
        rec = self.last_record
        cmd = self.device.read(now)
        lat = list(self.latencies)
        status = DiagnosticStatus()
        status.name = "wheelchair_vs: assistance"
        status.hardware_id = self.device_kind
        if self.watchdog_state == "ok":
            status.level, status.message = DiagnosticStatus.OK, "running"
        else:
            status.level, status.message = DiagnosticStatus.ERROR, f"stopped: {self.watchdog_state}"

        def fmt(v):
            try:
                return f"{float(v):.4g}"
            except (TypeError, ValueError):
                return str(v)

        values = {
            "watchdog": self.watchdog_state, "watchdog_trips": self.watchdog_trips,
            "camera_rate_hz": self.frame_rate.hz(now), "cmd_vel_rate_hz": self.cmd_rate.hz(now),
            "device_rate_hz": self.device.message_rate(now),
            "latency_ms_mean": sum(lat) / len(lat) if lat else math.nan,
            "latency_ms_max": max(lat) if lat else math.nan,
            "capture_age_ms_mean": sum(self.ages) / len(self.ages) if self.ages else math.nan,
            "camera_timeout_s": self.camera_timeout,
            "confidence": rec.get("confidence", math.nan), "valid_vp": rec.get("valid_vp", 0),
            "valid_left": rec.get("valid_left", 0), "valid_right": rec.get("valid_right", 0),
            "h_xf": rec.get("h_xf", math.nan), "h_thetam": rec.get("h_thetam", math.nan),
            "device_state": cmd.state, "gate": rec.get("gate", ""), "frames": self.frames,
            "safety_state": rec.get("safety_state", "off"), "safety_reasons": rec.get("safety_reasons", ""),
            "errors": self.errors + (self.loop.errors if self.loop else 0),
            "device_faults": self.device.faults,
        }
        status.values = [KeyValue(key=k, value=fmt(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = rospy.Time.now()
        msg.status = [status]
        return msg

    def shutdown(self) -> None:
        try:
            self.publish_stop()
        except Exception:
            pass
        with self._io_lock:
            if self.logger:
                self.logger.close()
                self.logger = None
            if self.bag:
                self.bag.close()
                self.bag = None


def default_process_factory(camera_file, camera_info, control_params, perception_params=None):
    from .runner import make_pipeline_process

    return make_pipeline_process(camera_file=camera_file, camera_info=camera_info, control_params=control_params,
                                 perception_params=perception_params)


def main(camera_file: Optional[str] = None, device: Optional[str] = None, config_file: Optional[str] = None,
         argv: Optional[list] = None) -> int:
    """Entry point: ``init_node`` here only."""
    import sys

    rospy.init_node("wheelchair_vs", argv=argv if argv is not None else sys.argv, anonymous=False)
    node = AssistanceNode(camera_file=camera_file, device=device, config_file=config_file)
    rospy.spin()
    node.shutdown()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
