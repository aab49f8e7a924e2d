"""``wheelchair-vs config``: print a commented example chair configuration, or check one.

``config --check CHAIR.yaml`` does what ``run`` would do up to the first frame, with the same builders
(``load_config``, ``chair.make_camera`` / ``make_perception`` / ``make_chair_supervisor`` / ``make_device``,
``sources.open_source``, ``ros.master.master_online``), and prints one line per step:

1. ``config``       the YAML loads (its errors name the field); if not, nothing else is checked;
2. ``calibration``  the calibration file loads with run's reader and is plausible (fx, fy, field of view);
3. ``ros master``   when the file uses ROS (``ChairConfig.uses_ros``: run refuses to start without a master);
4. ``source``       the source opens and gives one frame within a few seconds (``--no-source`` skips it);
5. ``frame``        the frame's size against the calibration, and one perception pass on it;
6. ``device``       the device built as run builds it; a ROS device must have messages (``--no-device`` skips);
7. ``output``       the log / rosbag folders can be written;
8. ``control``      the derived parameters: margins, theta_m and x_f intervals, gains, the safety caps in force,
                    and what the user feels at this corridor width.

The steps are independent: a failing one does not hide the others (except the YAML itself). Exit 0 only when
every step passed (a skipped one counts as passed), else 2. docs/config-check.md shows the outputs.
"""
from __future__ import annotations

import glob
import io
import math
import os
import sys
import threading
import time
from pathlib import Path

from ..ros import topics

FIRST_FRAME_TIMEOUT = 3.0   # a source must deliver its first frame within this, in [s] (camera start-up)
CAMERA_INFO_WAIT = 1.0      # after the first ROS frame, wait this long for camera_info, in [s]
MASTER_WAIT = 1.0           # the ROS master must answer within this, in [s]
DEVICE_WAIT = 1.0           # a ROS device is listened to for this long, in [s]
# Plausible pinhole calibrations of a corridor camera (a wider lens needs a fisheye model, a narrower one
# sees too little of the floor; fx in mm instead of px gives a field of view near 180 deg).
HFOV_RANGE_DEG = (20.0, 160.0)
PIXEL_ASPECT_RANGE = (0.67, 1.5)  # fy / fx


def register(subparsers) -> None:
    p = subparsers.add_parser("config", help="print an example chair configuration (--example) or check one",
                              description="Chair configuration files (YAML) for 'wheelchair-vs run --config'. "
                                          "--check loads the calibration, opens the source (one frame), checks "
                                          "the ROS master and the device, and prints the derived intervals; "
                                          "exit 0 only when every step passed (docs/config-check.md).")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--example", action="store_true", help="print a commented example YAML on stdout")
    g.add_argument("--check", metavar="CHAIR.yaml",
                   help="check a configuration the way 'run' would use it: one line per step, OK or FAIL")
    p.add_argument("--no-source", action="store_true",
                   help="with --check: do not open the camera source (no frame is read)")
    p.add_argument("--no-device", action="store_true",
                   help="with --check: do not build or listen to the input device")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..config import EXAMPLE

    if args.example:
        sys.stdout.write(EXAMPLE)
        return 0
    return check(args.check, no_source=args.no_source, no_device=args.no_device)


# --------------------------------------------------------------------------------------------------------------
class _Report:
    """One line per step: ``name  OK|FAIL|SKIP  text``; remembers the failed steps."""

    def __init__(self, out) -> None:
        self.out = out
        self.failed: list = []
        self.count = 0

    def line(self, step: str, status: str, text: str) -> None:
        self.count += 1
        if status == "FAIL":
            self.failed.append(step)
        text = " ".join(str(text).split())  # one line per step, even for a multi-line parser message
        print(f"{step:<12} {status:<4}  {text}", file=self.out, flush=True)

    def ok(self, step: str, text: str) -> None:
        self.line(step, "OK", text)

    def fail(self, step: str, text: str) -> None:
        self.line(step, "FAIL", text)

    def skip(self, step: str, text: str) -> None:
        self.line(step, "SKIP", text)

    def detail(self, text: str) -> None:
        print(f"{'':<12} {'':<4}  {text}", file=self.out, flush=True)


class _State:
    """What the steps hand on to each other."""

    def __init__(self) -> None:
        self.camera = None       # the calibration's Camera, when it loaded
        self.calibration = ""    # its path
        self.pipeline = None     # the perception Pipeline, as run builds it
        self.frame = None        # the first frame of the source
        self.camera_info = None  # from a ros: source without a calibration file
        self.camera_info_error = None  # why that source's camera_info was refused
        self.master = None       # True / False when checked, None when ROS is not used
        self.node = False        # rospy.init_node done


def check(path, no_source: bool = False, no_device: bool = False, out=None, err=None) -> int:
    """``config --check``: 0 when every step passed, 2 otherwise (the failing lines say what to do)."""
    from .. import WheelchairVsError
    from ..config import load_config

    out = out or sys.stdout
    err = err or sys.stderr  # the verdict of a failed check goes there, like the CLI's other errors
    report = _Report(out)
    try:
        cfg = load_config(path)
    except (ValueError, OSError, WheelchairVsError) as exc:
        report.fail("config", f"{exc} -> fix that field ('wheelchair-vs config --example' shows every field)")
        print(f"config --check: {path} does not load ({' '.join(str(exc).split())}); nothing else was checked",
              file=err)
        return 2
    c, d = cfg.camera, cfg.device
    report.ok("config", f"{path}: camera {c.source!r}, device {d.backend}, mode {cfg.control.mode}, "
                        f"law {cfg.control.law}, ROS {'on' if cfg.uses_ros else 'off'} (output.ros {cfg.output.ros})")
    state = _State()
    steps = [_check_calibration, _check_master, _check_source, _check_frame, _check_device, _check_output,
             _check_control]
    try:
        for step in steps:
            try:
                step(cfg, state, report, no_source=no_source, no_device=no_device)
            except Exception as exc:  # noqa: BLE001 - a step's unexpected error must not hide the others
                name = {"_check_master": "ros master"}.get(step.__name__, step.__name__[len("_check_"):])
                report.fail(name, f"unexpected error: {type(exc).__name__}: {exc}")
    finally:
        if state.node:
            from ..ros import master

            master.shutdown("config --check done")
    if report.failed:
        print(f"config --check: {len(report.failed)} of {report.count} steps FAILED ({', '.join(report.failed)}); "
              f"'wheelchair-vs run --config {path}' would not work as configured", file=err)
        return 2
    print(f"config --check: all {report.count} steps passed; 'wheelchair-vs run --config {path}' starts with "
          "this file", file=out)
    return 0


# --------------------------------------------------------------------------------------------------------------
def _is_ros_source(spec: str) -> bool:
    return spec.startswith("ros:")


def _is_capture(spec: str) -> bool:
    return spec.isdigit() or spec.startswith("/dev/video")


def _info_topic() -> str:
    """The camera_info topic a ros: source listens to (open_source's ros.image_source.RosImageSource default)."""
    import inspect

    from ..ros.image_source import RosImageSource

    return inspect.signature(RosImageSource.__init__).parameters["info_topic"].default


def _check_calibration(cfg, state, report, **_) -> None:
    from .. import WheelchairVsError
    from ..chair import make_camera, make_perception

    calib = cfg.path(cfg.camera.calibration)
    if not calib:  # load_config allows it only with a ros: source
        report.ok("calibration", f"none given: taken from the camera_info topic {_info_topic()!r} of the ros: "
                                 "source (checked with the source)")
        return
    what = ("-> give camera.calibration the camera_info YAML written by camera_calibration for this camera "
            "(or an OpenCV YAML / JSON camera block, docs/config-check.md)")
    try:
        camera = make_camera(calib)  # run's reader
        pipeline = make_perception(camera_file=calib, control_params=cfg.control_params(),
                                   perception_params=cfg.perception_params())
    except (WheelchairVsError, ValueError, OSError) as exc:
        text = str(exc)
        if calib not in text:
            text = f"{calib}: {text}"
        report.fail("calibration", f"{text} {what}")
        return
    hfov = math.degrees(camera.horizontal_fov)
    aspect = camera.fy / camera.fx
    # A fisheye is perceived through the pinhole of its own K: the field of view said is that view's.
    view = "the rectified view's horizontal field of view" if camera.fisheye else "horizontal field of view"
    text = (f"{calib}: {camera.width}x{camera.height}, fx {camera.fx:.1f} fy {camera.fy:.1f} px ({view} "
            f"{hfov:.1f} deg), cx {camera.cx:.1f} cy {camera.cy:.1f}, "
            + (f"distortion {camera.distortion_model} " + ", ".join(f"{v:.3g}" for v in camera.dist)
               if camera.has_distortion else "no distortion"))
    state.calibration = calib
    problems = []
    if not (HFOV_RANGE_DEG[0] <= hfov <= HFOV_RANGE_DEG[1]):
        problems.append(f"fx {camera.fx:.4g} px gives a {hfov:.1f} deg field of view at {camera.width} px, outside "
                        f"the plausible {HFOV_RANGE_DEG[0]:g}-{HFOV_RANGE_DEG[1]:g} deg (fx in mm, or the "
                        "calibration of another image size?)")
    if not (PIXEL_ASPECT_RANGE[0] <= aspect <= PIXEL_ASPECT_RANGE[1]):
        problems.append(f"fy / fx = {aspect:.3g} is not a plausible pixel aspect "
                        f"({PIXEL_ASPECT_RANGE[0]:g}-{PIXEL_ASPECT_RANGE[1]:g})")
    if problems:
        report.fail("calibration", f"{calib}: " + "; ".join(problems) + " -> recalibrate the camera at the size "
                    "it runs at")
        return
    state.camera, state.pipeline = camera, pipeline
    report.ok("calibration", text)


def _ros_users(cfg) -> list:
    users = []
    if _is_ros_source(cfg.camera.source):
        users.append(f"source {cfg.camera.source}")
    if cfg.device.backend in ("joy", "omni"):
        users.append(f"device {cfg.device.backend}")
    if cfg.output.ros == "true":
        users.append("output.ros: true")
    return users


def _master_hint() -> str:
    return "start roscore / check ROS_MASTER_URI"


def _check_master(cfg, state, report, no_source=False, no_device=False) -> None:
    users = _ros_users(cfg)
    if not cfg.uses_ros:
        if users:  # a ROS source or device with output.ros: false: run never starts a node (source / device fail)
            report.skip("ros master", f"not checked: output.ros is false, yet {' and '.join(users)} "
                                      f"{'needs' if len(users) == 1 else 'need'} ROS (see below)")
        else:
            report.skip("ros master", "ROS not used (source, device and output are not ROS)")
        return
    from ..ros.master import master_online

    uri = os.environ.get("ROS_MASTER_URI") or "http://localhost:11311 (ROS_MASTER_URI unset)"
    answer = {}

    def ask():
        answer["online"] = master_online(MASTER_WAIT, out=io.StringIO())  # its own message is replaced below

    # master_online polls; a host that drops packets could hold one poll for minutes: a thread bounds it.
    t0 = time.monotonic()
    thread = threading.Thread(target=ask, name="wvs-check-master", daemon=True)
    thread.start()
    thread.join(MASTER_WAIT + 2.0)
    state.master = bool(answer.get("online"))
    needed = f"needed by {', '.join(users)}" if users else "needed for the ROS output"
    if state.master:
        report.ok("ros master", f"{uri} answers ({needed})")
        return
    report.fail("ros master", f"no ROS master at {uri} within {time.monotonic() - t0:.1f} s ({needed}; run "
                              f"refuses to start without it) -> {_master_hint()}")


def _init_node(state) -> None:
    if not state.node:
        from ..ros import master

        master.init_node("wheelchair_vs_check", anonymous=True, disable_signals=True)
        state.node = True


def _source_hint(spec: str) -> str:
    if _is_capture(spec):
        found = sorted(glob.glob("/dev/video*"))
        return ("-> plug the camera in, close any other program using it, check camera.source "
                f"(found: {', '.join(found) if found else 'no /dev/video* device'})")
    if "!" in spec:
        return "-> test the pipeline with gst-launch-1.0 and check camera.source"
    if _is_ros_source(spec):
        return (f"-> start the camera driver publishing sensor_msgs/Image on {spec[4:] or 'camera/image_raw'} "
                "(rostopic hz shows it) or check camera.source")
    return ("-> check camera.source: a device (/dev/video0, 0), a folder of images, a video file, a GStreamer "
            "pipeline (with '!') or ros:TOPIC")


def _relative_note(cfg, spec: str) -> str:
    """run opens a relative source path against the current directory, not the YAML's folder."""
    p = Path(spec).expanduser()
    if p.is_absolute() or p.exists() or _is_capture(spec) or "!" in spec or _is_ros_source(spec):
        return ""
    beside = Path(cfg.path(spec))
    if beside.exists():
        return (f" (a relative camera.source is opened from the current directory {Path.cwd()}, as run does; "
                f"{beside} exists beside the YAML: give that absolute path)")
    return ""


def _check_source(cfg, state, report, no_source=False, **_) -> None:
    from ..sources import SourceError, SourceTimeout, open_source

    c = cfg.camera
    spec = c.source
    if no_source:
        report.skip("source", f"{spec!r} not opened (--no-source)")
        return
    if _is_ros_source(spec):
        if not cfg.uses_ros:
            report.fail("source", f"{spec}: not opened: a ros: source needs output.ros: auto or true")
            return
        if not state.master:
            report.fail("source", f"{spec}: not opened: no ROS master -> {_master_hint()}")
            return
        _init_node(state)
    try:
        source = open_source(spec, fps=c.fps, width=c.width, height=c.height, timeout=c.timeout, realtime=False,
                             fourcc=c.fourcc or None)
    except (SourceError, OSError, ValueError, ImportError) as exc:
        report.fail("source", f"{exc}{_relative_note(cfg, spec)} {_source_hint(spec)}")
        return
    try:
        t0 = time.monotonic()
        try:
            frame = source.read(FIRST_FRAME_TIMEOUT)
        except SourceTimeout as exc:
            report.fail("source", f"{source.info.summary()}: opened, but {exc} {_source_hint(spec)}")
            return
        except (SourceError, OSError, ValueError) as exc:
            report.fail("source", f"{source.info.summary()}: opened, but the first frame failed: {exc} "
                                  f"{_source_hint(spec)}")
            return
        took = time.monotonic() - t0
        if frame is None:
            report.fail("source", f"{source.info.summary()}: opened, but it holds no frame -> check the file")
            return
        state.frame = frame
        h, w = frame.image.shape[:2]
        kind = "gray" if frame.image.ndim == 2 else "colour"
        text = f"{source.info.summary()}; first frame {w}x{h} {kind} in {took:.2f} s"
        if frame.path:
            text += f" ({Path(frame.path).name})"
        if _is_ros_source(spec) and not state.calibration:
            deadline = time.monotonic() + CAMERA_INFO_WAIT
            while (getattr(source, "camera_info", None) is None
                   and getattr(source, "camera_info_error", None) is None and time.monotonic() < deadline):
                time.sleep(0.05)
            state.camera_info = getattr(source, "camera_info", None)
            state.camera_info_error = getattr(source, "camera_info_error", None)
            if state.camera_info_error is not None:
                text += "; camera_info received (refused, see frame)"
            elif state.camera_info is None:
                report.fail("source", f"{text}, but no camera_info on {_info_topic()!r} within "
                                      f"{CAMERA_INFO_WAIT:g} s and camera.calibration is empty: run would wait "
                                      "for it with the chair stopped -> publish camera_info or set "
                                      "camera.calibration")
                return
            else:
                text += (f"; camera_info {state.camera_info.width}x{state.camera_info.height}, "
                         f"fx {state.camera_info.fx:.1f} px")
        report.ok("source", text)
    finally:
        source.close()


def _check_frame(cfg, state, report, no_source=False, **_) -> None:
    """The frame's size against the calibration (the pipeline refuses any other size), one perception pass."""
    c = cfg.camera
    if state.camera_info_error is not None:
        report.fail("frame", f"camera_info on {_info_topic()!r} is not usable: {state.camera_info_error} -> fix "
                             "the driver's calibration or set camera.calibration")
        return
    if state.camera_info is not None:  # a ros: source's camera_info is the calibration
        from ..chair import make_camera, make_perception

        try:
            state.camera = make_camera(camera_info=state.camera_info)
            state.pipeline = make_perception(camera_info=state.camera_info, control_params=cfg.control_params(),
                                             perception_params=cfg.perception_params())
            state.calibration = f"camera_info on {_info_topic()!r}"
        except ValueError as exc:
            report.fail("frame", f"camera_info on {_info_topic()!r} is not usable: {exc} -> fix the driver's "
                                 "calibration or set camera.calibration")
            return
    cam = state.camera
    if cam is None:
        report.skip("frame", "not compared: no usable calibration" + ("" if state.frame is not None else
                                                                       " and no frame"))
        return
    calib = f"calibration {state.calibration}"
    fix = (f"-> calibrate the camera at the size of its frames, or make the frames {cam.width}x{cam.height}"
           + (" (camera.width / camera.height)" if _is_capture(c.source) else ""))
    if state.frame is None:
        if no_source and _is_capture(c.source) and (c.width, c.height) != (cam.width, cam.height):
            report.fail("frame", f"camera.width x height {c.width}x{c.height} requested, {calib} is for "
                                 f"{cam.width}x{cam.height} {fix}")
        elif no_source:
            report.skip("frame", f"size not compared (--no-source); {calib} is for {cam.width}x{cam.height}")
        else:
            report.skip("frame", "not compared: no frame (see source)")
        return
    h, w = state.frame.image.shape[:2]
    if (w, h) != (cam.width, cam.height):
        report.fail("frame", f"the frames are {w}x{h}, {calib} is for {cam.width}x{cam.height}: run's perception "
                             f"refuses every frame {fix}")
        return
    try:
        result = state.pipeline.perceive(state.frame.image, 0.0)
    except Exception as exc:  # noqa: BLE001 - any refusal of the core, named
        report.fail("frame", f"{w}x{h} = {calib}, but perception failed on the first frame: {exc}")
        return
    f = result.features
    if f.valid_vp:
        seen = (f"corridor seen: x_f {f.x_f:+.3f}, theta_m {f.theta_m:+.3f} rad "
                f"({'both walls' if f.valid_left and f.valid_right else 'one wall'})")
    else:
        seen = f"no corridor seen in this frame ({result.message}; fine if the camera is not in a corridor now)"
    report.ok("frame", f"{w}x{h} = {calib}; perception on it: {seen}, "
                       f"{sum(result.timings_ms.values()):.0f} ms")


def _check_device(cfg, state, report, no_device=False, **_) -> None:
    from ..chair import make_device

    d = cfg.device
    if no_device:
        report.skip("device", f"{d.backend} not built (--no-device)")
        return
    if d.backend == "constant":
        device = make_device(cfg)
        cmd = device.latest()
        report.ok("device", f"constant: u_op {cmd.u_op:.2f} m/s, omega_op {cmd.omega_op:.2f} rad/s, no user input "
                            "(replay / bench only: the chair drives by itself)")
        device.close()
        return
    if d.backend == "joy":
        topic, what = d.topic or "joy", "sensor_msgs/Joy"
        driver = "rosrun joy joy_node _autorepeat_rate:=20"
    else:
        topic, what = f"{d.topic or topics.OMNI}/pose", "geometry_msgs/PoseStamped"
        driver = "roslaunch omni_common omni.launch"
    if not cfg.uses_ros:
        report.fail("device", f"{d.backend} reads {what} on ROS, but output.ros is false: run never starts a ROS "
                              "node, the stick would never be read (the chair would not move) -> set output.ros: auto")
        return
    if not state.master:
        report.fail("device", f"{d.backend} on {topic!r} needs the ROS master -> {_master_hint()}")
        return
    _init_node(state)
    from ..ros.master import resolve_name

    device = make_device(cfg)
    try:
        name = resolve_name(topic)
        t0 = device.clock()
        time.sleep(DEVICE_WAIT)
        now = device.clock()
        times = [t for t in list(device.message_times) if t0 <= t <= now]
        cmd = device.latest()
    finally:
        device.close()
    need = 1.0 / d.timeout
    n = len(times)
    if n == 0:
        report.fail("device", f"{d.backend}: no {what} on {name} within {DEVICE_WAIT:g} s -> start the driver "
                              f"({driver}) or check device.topic")
        return
    # The rate between the messages (the subscription takes a moment to connect), at most one per DEVICE_WAIT.
    rate = (n - 1) / (times[-1] - times[0]) if n >= 2 and times[-1] > times[0] else 1.0 / DEVICE_WAIT
    if rate < need:
        report.fail("device", f"{d.backend}: {n} message(s) on {name} in {DEVICE_WAIT:g} s ({rate:.1f} Hz): held "
                              f"still, the stick reads as stale after device.timeout {d.timeout:g} s and the chair "
                              f"stops -> make the driver publish above {need:g} Hz ({driver})")
        return
    state_text = f"reads u_op {cmd.u_op:+.2f} m/s, omega_op {cmd.omega_op:+.2f} rad/s" if cmd.ok else \
        f"state {cmd.state} ({cmd.detail})"
    extra = ""
    if d.backend == "omni" and d.omni.require_button:
        extra = f", dead-man button {'held' if cmd.enabled else 'released'}"
    report.ok("device", f"{d.backend}: {n} messages on {name} in {DEVICE_WAIT:g} s ({rate:.0f} Hz >= {need:g} Hz), "
                        f"{state_text}{extra}")


def _writable(path: Path) -> bool:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p.is_dir() and os.access(p, os.W_OK | os.X_OK)


def _check_output(cfg, state, report, **_) -> None:
    o = cfg.output
    parts, bad = [], []
    if cfg.uses_ros:
        parts.append(f"cmd_vel on {o.cmd_vel_topic or 'cmd_vel'}")
    else:
        parts.append("no cmd_vel (ROS off: nothing drives the chair's base)")
    for name, value in (("log_csv", o.log_csv), ("rosbag", o.rosbag)):
        if not value:
            continue
        p = Path(cfg.path(value))
        (parts if _writable(p.parent) else bad).append(f"output.{name} {p}")
    if o.rosbag:
        from ..ros.bag_recorder import rosbag_missing

        missing = rosbag_missing()
        if missing:
            bad.append(f"output.rosbag needs the rosbag module ({missing})")
    if bad:
        report.fail("output", f"cannot be written: {'; '.join(bad)} -> give a folder you can write to")
    else:
        report.ok("output", ", ".join(parts))


def derived_parameters(cfg) -> dict:
    """The parameters run uses, from the SafetySupervisor that run builds (``chair.make_chair_supervisor``)."""
    from ..chair import make_chair_supervisor

    sup = make_chair_supervisor(cfg)
    ctl = sup.controller
    p = ctl.params
    th, xf = ctl.theta_interval, ctl.xf_interval
    W, h = p.corridor_width, p.h
    # The activation band the core uses at this width (theta_intervals.hpp: min(margin_act, 0.4 F)), read
    # back from its interval: theta_m^s+ = atan((W - 2 margin_r - 2 band) / (2h)).
    band = (W - 2.0 * p.margin_r - 2.0 * h * math.tan(th.safe_max)) / 2.0
    return {"supervisor": sup, "params": p, "theta": th, "xf": xf, "theta_star": ctl.theta_star, "band": band,
            "free_travel": W - p.margin_l - p.margin_r}


def _check_control(cfg, state, report, **_) -> None:
    from .. import WheelchairVsError

    try:
        dp = derived_parameters(cfg)
    except (WheelchairVsError, ValueError) as exc:
        report.fail("control", f"{exc} -> fix the control / mount fields it names")
        return
    p, th, xf, sp = dp["params"], dp["theta"], dp["xf"], dp["supervisor"].params
    m, ctl = cfg.mount, cfg.control
    mode = str(p.mode)
    law = f"law {p.law}" + (f" (response_time {p.response_time:g} s, gain_boost {p.gain_boost:g})"
                            if str(p.law) == "reach" else "")
    report.ok("control", f"mode {mode}, {law}, lambda {getattr(p, 'lambda'):g} 1/s, alpha {p.alpha:g}, "
                         f"f_max {p.f_max:g} N (the law asks up to {p.alpha * p.f_max:.2f} N; at the hand at most "
                         f"{min(p.alpha * p.f_max, sp.force_max):.2f} N, the safety cap), force_sign {p.force_sign}")
    if m.chair_width > 0:
        origin = (f"from the {m.chair_width:g} m chair's footprint + {ctl.wall_clearance:g} m wall clearance, "
                  f"camera {m.w:g} m left of its centre")
    else:
        origin = "control.margin_l / margin_r as given (camera-to-wall; mount.chair_width 0)"
    report.detail(f"margins: margin_l {p.margin_l:.4f} m, margin_r {p.margin_r:.4f} m ({origin}); activation "
                  f"band {dp['band']:.4f} m (margin_act {p.margin_act:g} m)")
    report.detail(f"theta_m [min, safe_min, safe_max, max] = [{th.min:.4f}, {th.safe_min:.4f}, {th.safe_max:.4f}, "
                  f"{th.max:.4f}] rad, theta_m* = {dp['theta_star']:.4f} rad (corridor_width {p.corridor_width:g} m, "
                  f"h {p.h:g} m)")
    if p.measured_width:
        from .. import PerceptionParams, law_corridor_width_bounds

        lo, hi = law_corridor_width_bounds(p)
        report.detail(f"corridor width: measured (control.measured_width): the theta_m limits follow the width the "
                      f"camera measures with both boundaries (median of the last {PerceptionParams().width_memory_s:g} "
                      f"s), within [{lo:.2f}, {hi:.2f}] m; corridor_width {p.corridor_width:g} m until it has one, "
                      f"and for the width check")
    else:
        report.detail(f"corridor width: configured (control.measured_width false): the theta_m limits always use "
                      f"{p.corridor_width:g} m; in a corridor of another width they lie (W - {p.corridor_width:g}) / 2 "
                      f"off the margins on each side")
    report.detail(f"x_f [min, safe_min, safe_max, max] = [{xf.min:.4f}, {xf.safe_min:.4f}, {xf.safe_max:.4f}, "
                  f"{xf.max:.4f}]")
    report.detail(f"safety caps in force: no frame for {sp.frame_timeout:.3f} s -> stop (camera.timeout "
                  f"{cfg.camera.timeout:g} s, at most 3 frame periods at {cfg.camera.fps:g} fps); no device message "
                  f"for {sp.joystick_timeout:.3f} s -> stop (device.timeout); |u| <= {sp.u_max:g} m/s (reverse "
                  f"{sp.u_reverse_max:g}), |omega| <= {sp.omega_max:g} rad/s, force <= {sp.force_max:g} N; full stick "
                  f"= {cfg.device.max_u:g} m/s, {cfg.device.max_omega:g} rad/s")
    report.detail(_feel(cfg, dp))


def _feel(cfg, dp) -> str:
    """What the user feels at this corridor width, in one sentence."""
    p, xf, band = dp["params"], dp["xf"], dp["band"]
    m, W = cfg.mount, p.corridor_width
    mode = str(p.mode)
    if mode == "autonomous":
        return (f"feel: mode autonomous: the chair follows the {W:g} m corridor by itself at u* = {p.u_star:g} m/s "
                "(the stick's deflection is not used; a released stick still stops it)")
    # The chair's centre (camera w to its left) is free while the camera is inside the safe interval:
    # margin_r + band <= d_r(camera) <= W - margin_l - band.
    right = W / 2.0 - (p.margin_r + band - p.w)      # how far right of the centre line the centre may go
    left = (W - p.margin_l - band - p.w) - W / 2.0   # how far left
    heading = math.degrees(math.atan(min(abs(xf.safe_min), abs(xf.safe_max))))
    share = "takes a growing share of the steering" if mode == "assist" else \
        "pushes the stick back with a growing force (the command itself is only changed through the stick)"
    text = (f"feel: in this {W:g} m corridor the chair goes where it is steered while its centre stays between "
            f"{right:.3f} m right and {left:.3f} m left of the centre line and its heading within about "
            f"{heading:.0f} deg of the corridor; nearer a wall the assistance {share} over the {band:.3f} m band")
    if m.chair_width > 0:
        text += f", all of it when the chair's side is {cfg.control.wall_clearance:g} m from the wall"
    else:
        text += ", all of it at the hard margins"
    if str(p.law) == "reach":
        text += f" (law reach: earlier when the stick would get there within {p.response_time:g} s)"
    if band < p.margin_act - 1e-9:
        text += (f". Narrow corridor: the activation band is narrowed from margin_act {p.margin_act:g} m to "
                 f"{band:.3f} m to fit the {dp['free_travel']:.3f} m of free travel between the hard margins, so the "
                 f"assistance starts as soon as the chair leaves the centre line by about "
                 f"{100 * min(right, left):.1f} cm")
    return text + "."
