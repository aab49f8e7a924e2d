"""One frame through the assistance, the same for the ROS node, ``run`` and ``replay``:

    frame (sources) → user command (devices) → process = Pipeline.step (features → control → force)
        → gate (stale / faulty device or neutral stick → zero command) → command + force + log record

``process(image, t, u_op, omega_op)`` is any callable returning an object with ``features``, ``u``, ``omega``,
``force``, ``h`` and ``timings_ms`` (the perception :class:`Pipeline`'s ``step``). ROS-free.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from .devices import UserCommand

log = logging.getLogger("wheelchair_vs.runner")

# Gate values (column "gate" of the log).
GATE_OK = "ok"                 # the assistance's command is sent
GATE_NEUTRAL = "neutral"       # stick at neutral → stop (paper-notes item 6, ISO 7176-14 practice)
GATE_DEVICE = "device"         # device stale / faulty / silent → stop
GATE_CAMERA = "camera"         # camera stale (watchdog) → stop
GATE_ERROR = "error"           # the processing raised or gave non-finite output → stop


@dataclass
class StepOutput:
    u: float                        # forward velocity sent to the chair, in [m/s]
    omega: float                    # angular velocity sent to the chair, in [rad/s]
    f_x: float                      # force sent to the device, force frame, in [N]
    f_y: float
    gate: str                       # why the command is what it is (GATE_*)
    record: dict = field(default_factory=dict)  # the log row (frame_log.COLUMNS + ms_<stage>)
    result: object = None           # the raw processing result (None on error)


def _get(obj, *names, default=math.nan):
    for name in names:
        if obj is None:
            return default
        if isinstance(obj, dict) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return default


def _pair(value):
    if value is None:
        return math.nan, math.nan
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return math.nan, math.nan
    return (float(a[0]), float(a[1])) if a.size >= 2 else (math.nan, math.nan)


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def record_from_result(result, stamp: float, cmd: UserCommand) -> dict:
    """The log fields of a processing result (pipeline's step); missing fields are NaN. The control fields
    are read from the result itself or from its ``control`` member."""
    feats = _get(result, "features", default=None)
    control = _get(result, "control", default=None)

    def ctl(name):
        value = _get(result, name, default=None)
        return _get(control, name, default=None) if value is None else value

    vp_u, vp_v = _float(_get(feats, "vp_u")), _float(_get(feats, "vp_v"))
    if not math.isfinite(vp_u):
        vp_u, vp_v = _pair(_get(feats, "vp_px", default=None))
    h_xf, h_th = _pair(ctl("h"))
    f_x, f_y = _pair(ctl("force"))
    u_c, omega_c = _pair(ctl("u_c"))
    rec = {
        "stamp": stamp,
        "vp_u": vp_u, "vp_v": vp_v,
        "x_f": _float(_get(feats, "x_f")), "y_f": _float(_get(feats, "y_f")),
        "theta_l": _float(_get(feats, "theta_l")), "theta_r": _float(_get(feats, "theta_r")),
        "theta_m": _float(_get(feats, "theta_m")), "rho_m": _float(_get(feats, "rho_m")),
        "width_m": _float(_get(feats, "width_m")),
        "valid_vp": int(bool(_get(feats, "valid_vp", default=False))),
        "valid_left": int(bool(_get(feats, "valid_left", default=False))),
        "valid_right": int(bool(_get(feats, "valid_right", default=False))),
        "confidence": _float(_get(feats, "confidence")),
        "h_xf": h_xf, "h_thetam": h_th,
        "u_op": cmd.u_op, "omega_op": cmd.omega_op, "device_state": cmd.state,
        "u": _float(ctl("u")), "omega": _float(ctl("omega")),
        "u_c": u_c, "omega_c": omega_c, "f_x": f_x, "f_y": f_y,
        "status": str(_get(result, "status", default="")),
    }
    timings = _get(result, "timings_ms", default=None)
    if isinstance(timings, dict):
        for k, v in timings.items():
            rec[f"ms_{k}"] = _float(v)
    return rec


class AssistanceLoop:
    """Runs ``process`` on frames with the user's command, then the safety layer, then the gate.

    ``safety`` (optional) is the core's :class:`SafetySupervisor` (issue 6: start-up interlock, limits,
    feature hold / degraded mode, no reversal, force cap and rate); when given, the command and force sent are
    its output. The gate applies on top, whatever the law or the supervisor say: a stale, faulty or silent
    device, or a neutral stick, gives a zero command at once (unless ``allow_neutral_motion``); a processing
    error or non-finite output gives a zero command and zero force, logged.
    """

    def __init__(self, process: Callable, allow_neutral_motion: bool = False, safety=None) -> None:
        self.process = process
        self.allow_neutral_motion = bool(allow_neutral_motion)
        self.safety = safety
        self.t0: Optional[float] = None
        self.frames = 0
        self.errors = 0
        self.first_error: Optional[str] = None  # the first processing error, in words

    def _error(self, stamp: float, what: str, exc: Exception) -> None:
        self.errors += 1
        if self.first_error is None:
            self.first_error = f"{what}: {exc}"
        if self.errors <= 3 or self.errors % 100 == 0:  # do not flood the log with one error per frame
            log.error("%s failed at t=%.3f (%d errors so far): %s", what, stamp, self.errors, exc)

    def trip(self) -> None:
        """An input went stale outside a frame (the watchdog): back to the start-up interlock, so that the
        chair resumes only after fresh inputs and a neutral stick."""
        if self.safety is not None:
            self.safety.reset()

    def _supervise(self, rec: dict, stamp: float, cmd: UserCommand):
        fault = cmd.state == "fault"
        fresh = cmd.ok or fault
        sout = self.safety.step(
            t=stamp, frame_t=stamp, joystick_t=stamp if fresh else -1e300,
            u_op=math.nan if fault else cmd.u_op, omega_op=math.nan if fault else cmd.omega_op,
            features_valid=bool(rec["valid_vp"] and (rec["valid_left"] or rec["valid_right"])),
            confidence=rec["confidence"] if math.isfinite(rec["confidence"]) else 0.0,
            x_f=rec["x_f"], y_f=rec["y_f"], theta_m=rec["theta_m"], rho_m=rec["rho_m"])
        rec["safety_state"] = sout.state
        rec["safety_reasons"] = sout.reason_names
        fx, fy = _pair(sout.force)
        return float(sout.u), float(sout.omega), fx, fy

    def step(self, image: np.ndarray, stamp: float, cmd: UserCommand, received: Optional[float] = None) -> StepOutput:
        if self.t0 is None:
            self.t0 = stamp
        u_op, omega_op = (cmd.u_op, cmd.omega_op) if cmd.ok else (0.0, 0.0)
        try:
            result = self.process(image, stamp, u_op, omega_op)
            rec = record_from_result(result, stamp, cmd)
        except Exception as exc:  # a bad frame or a core error stops the chair, never the program
            self._error(stamp, "processing", exc)
            result = None
            rec = record_from_result(None, stamp, cmd)
        rec["u_law"], rec["omega_law"] = rec["u"], rec["omega"]
        u, omega, fx, fy = rec["u"], rec["omega"], rec["f_x"], rec["f_y"]
        if self.safety is not None and result is not None:
            try:
                u, omega, fx, fy = self._supervise(rec, stamp, cmd)
            except Exception as exc:
                self._error(stamp, "safety layer", exc)
                result = None
        if result is None or not all(math.isfinite(v) for v in (u, omega)):
            gate, u, omega = GATE_ERROR, 0.0, 0.0
            fx, fy = 0.0, 0.0
        elif not cmd.ok:
            gate, u, omega = GATE_DEVICE, 0.0, 0.0
            fx, fy = 0.0, 0.0
        elif cmd.neutral and not self.allow_neutral_motion:
            gate, u, omega = GATE_NEUTRAL, 0.0, 0.0
        else:
            gate = GATE_OK
        if not all(math.isfinite(v) for v in (fx, fy)):
            fx, fy = 0.0, 0.0
        rec.update({"t": stamp - self.t0, "frame": self.frames, "u": u, "omega": omega, "f_x": fx, "f_y": fy,
                    "gate": gate,
                    "latency_ms": (time.time() - received) * 1e3 if received else math.nan})
        self.frames += 1
        return StepOutput(u, omega, fx, fy, gate, rec, result)


def make_safety(control_params=None, fps: Optional[float] = None, allow_neutral_motion: bool = False, **fields):
    """The core's SafetySupervisor over an AssistanceController with these control parameters; ``fps`` sets
    its frame timeout (3 frame periods, at most 0.3 s); other SafetyParams fields by keyword."""
    from . import AssistanceController, ControlParams, SafetyParams, SafetySupervisor

    params = SafetyParams.for_frame_rate(fps) if fps else SafetyParams()
    params.allow_correction_at_standstill = bool(allow_neutral_motion)
    for k, v in fields.items():
        setattr(params, k, v)
    params.validate()
    control = control_params if control_params is not None else ControlParams.paper_defaults()
    return SafetySupervisor(AssistanceController(control), params)


# --------------------------------------------------------------------------------------------------------------
def camera_info_yaml(info) -> str:
    """A ROS ``camera_info`` YAML text (what camera_calibration writes) for a :class:`sources.CameraInfoData`."""
    def matrix(name, rows, cols, data):
        values = ", ".join(repr(float(v)) for v in data)
        return f"{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{values}]\n"

    d = list(info.D)[:5] + [0.0] * max(0, 5 - len(info.D))
    k = list(info.K)
    p = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0]
    return (f"image_width: {int(info.width)}\nimage_height: {int(info.height)}\ncamera_name: camera\n"
            + matrix("camera_matrix", 3, 3, k)
            + f"distortion_model: {info.distortion_model or 'plumb_bob'}\n"
            + matrix("distortion_coefficients", 1, 5, d)
            + matrix("rectification_matrix", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1])
            + matrix("projection_matrix", 3, 4, p))


def make_camera(camera_file=None, camera_info=None):
    """The perception Camera from a calibration file (ROS camera_info YAML, OpenCV YAML, JSON camera block)
    or from a ``CameraInfoData`` (through its camera_info YAML)."""
    from . import Camera

    if camera_file:
        return Camera.from_file(str(camera_file))
    if camera_info is None:
        raise ValueError("no calibration: give a camera file (--camera) or publish camera_info")
    import os
    import tempfile

    fd, path = tempfile.mkstemp(prefix="wvs-camera-info-", suffix=".yaml")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(camera_info_yaml(camera_info))
        return Camera.from_file(path)
    finally:
        os.unlink(path)


def make_pipeline_process(camera_file=None, camera_info=None, control_params=None, perception_params=None):
    """``Pipeline(camera, params, perception).step`` (bound method, so ``.__self__.overlay`` is reachable)."""
    from . import ControlParams, Pipeline

    camera = make_camera(camera_file, camera_info)
    params = control_params if control_params is not None else ControlParams.paper_defaults()
    pipe = Pipeline(camera, params, perception_params)
    return pipe.step


def draw_overlay(image: np.ndarray, record: dict) -> np.ndarray:
    """A plain overlay (BGR copy): vanishing-point cross, the command and the weights as text. Used when the
    pipeline's own overlay is not available."""
    import cv2

    bgr = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image.copy()
    u, v = record.get("vp_u", math.nan), record.get("vp_v", math.nan)
    if all(isinstance(x, (int, float)) and math.isfinite(x) for x in (u, v)):
        active = (record.get("h_xf") or 0) > 0
        color = (255, 0, 0) if active else (0, 200, 0)
        cv2.drawMarker(bgr, (int(round(u)), int(round(v))), color, cv2.MARKER_CROSS, 24, 2)

    def num(name):
        value = record.get(name, math.nan)
        return value if isinstance(value, (int, float)) else math.nan

    lines = [f"x_f {num('x_f'):+.2f}  th_m {num('theta_m'):+.2f}  h {num('h_xf'):.2f}/{num('h_thetam'):.2f}",
             f"u_op {num('u_op'):+.2f} w_op {num('omega_op'):+.2f}  u {num('u'):+.2f} w {num('omega'):+.2f}",
             f"F ({num('f_x'):+.2f}, {num('f_y'):+.2f}) N  {record.get('gate', '')}"]
    for i, text in enumerate(lines):
        cv2.putText(bgr, text, (8, 20 + 18 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 255, 255), 1, cv2.LINE_AA)
    return bgr
