"""The one frame loop: what the ROS node, ``run``, ``replay --safety`` and the simulator all run.

    camera source ──frame──▶ on_frame: digest + perception (features only, Pipeline.perceive) ─┐
    device ──reading──▶ on_user                                                               ├─▶ tick(now)
                                                   SafetySupervisor.step (the only caller of the law, and the
                                                   only place a safety rule lives) ──▶ u, ω, force, state

Time: every input is stamped with its time of receipt on the loop's clock (``clock``, ``time.monotonic`` on a
chair, the simulated time in the simulator); the sources' own stamps travel beside it, and the supervisor
judges freshness on receipt and the stamps' consistency (``input_clock.hpp``). A tick can come with or without
a new frame (the ROS node ticks on a timer, so a stalled perception or a silent camera still stops the chair).

Nothing here decides whether the chair moves: the adapters feed inputs and publish outputs. ROS-free.
"""
from __future__ import annotations

import logging
import math
import threading
import time
import zlib
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import AssistanceController, Features, SafetyInput, SafetyParams, SafetySupervisor
from .devices import FAULT, OK, UserCommand

log = logging.getLogger("wheelchair_vs.loop")

ARMED_STATES = ("active", "degraded")                  # the supervisor lets the chair move
DISARMED_STATES = ("stopping", "waiting_for_neutral")  # it does not; leaving ARMED_STATES for one is a stop

__all__ = ["ChairLoop", "FrameReading", "LoopOutput", "frame_digest", "make_supervisor"]


def frame_digest(image: np.ndarray, row_step: int = 7) -> int:
    """A 64-bit hash of the frame's pixels (CRC-32 of every 7th row, and of the shape), never 0. A real sensor
    never delivers two bit-identical frames (noise), so equal digests mean a frozen driver."""
    a = np.ascontiguousarray(np.asarray(image)[::row_step])
    crc = zlib.crc32(a.tobytes())
    return ((zlib.crc32(repr(a.shape).encode()) << 32) | crc) or 1


@dataclass
class FrameReading:
    """The perception of one frame, as the loop received it."""
    received: float                 # loop clock, in [s]
    stamp: Optional[float]          # the camera's stamp (capture time), its clock, in [s]; None: none given
    digest: int                     # frame_digest of the image
    result: object = None           # the perception result (PipelineResult-like), None when perception failed
    error: str = ""                 # why there is no result

    @property
    def features(self):
        return getattr(self.result, "features", None)


@dataclass
class LoopOutput:
    u: float                        # to the motors, in [m/s]
    omega: float                    # in [rad/s]
    f_x: float                      # to the device, force frame, in [N]
    f_y: float
    state: str                      # the supervisor's state
    reasons: str                    # its reasons, comma-separated
    must_stop: bool
    record: dict = field(default_factory=dict)  # the log row (frame_log.COLUMNS + ms_<stage>)
    safety: object = None           # the SafetyOutput
    reading: Optional[FrameReading] = None  # the frame the features came from
    new_frame: bool = False         # this tick is the first to see that frame


def make_supervisor(control_params=None, fps: Optional[float] = None, **fields):
    """The core's SafetySupervisor over an AssistanceController with these control parameters; ``fps`` sets its
    frame timeout (3 frame periods, at most 0.3 s). ``fields`` may tighten SafetyParams; a looser value than the
    caps (``SAFETY_CAPS``) is a WheelchairVsError naming the field and the bound."""
    params = SafetyParams.for_frame_rate(fps) if fps else SafetyParams()
    for k, v in fields.items():
        if not hasattr(params, k) or k.startswith("_"):
            raise ValueError(f"unknown SafetyParams field {k!r}")
        setattr(params, k, v)
    params.validate()
    if control_params is None:  # the product's defaults (a chair YAML with nothing in it), not the paper's law
        from .config import default_control_params

        control_params = default_control_params()
    control = control_params
    return SafetySupervisor(AssistanceController(control), params)


def _f(value, default=math.nan) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return default
    return v


class ChairLoop:
    """``on_frame`` / ``on_user`` feed it, ``tick`` gives the command. Thread-safe: the ROS node calls
    ``on_frame`` from its perception thread, ``on_user`` from the device callbacks and ``tick`` from a timer.

    ``perceive(image, t)`` returns the features of a frame (``Pipeline.perceive``; the simulator's oracle gives
    the ground truth the same way). ``clock()`` is the loop's monotonic clock, in [s].
    """

    def __init__(self, perceive: Callable, supervisor, clock: Callable[[], float] = time.monotonic) -> None:
        self.perceive = perceive
        self.supervisor = supervisor
        self.clock = clock
        self._lock = threading.Lock()
        self._step_lock = threading.Lock()  # a supervisor step, or a change of its law's parameters
        self._reading: Optional[FrameReading] = None
        self._cmd = UserCommand(state="none")
        self._cmd_received = -math.inf
        self._odom = (-math.inf, 0.0, 0.0)  # (received, u, omega) of the newest odometry
        self._last_seen: Optional[FrameReading] = None
        self.frames = 0                 # frames received
        self.errors = 0                 # perception errors
        self.first_error: Optional[str] = None
        self.ticks = 0
        # Disarm events: the supervisor left active/degraded for stopping/waiting_for_neutral. Counted on every
        # tick, with the reasons of the disarming tick, so a reader sampling the loop less often than it ticks
        # (the ROS node's /diagnostics on its own timer) still sees each stop and why, even when the stopping
        # state lasted less than one of its samples and it only ever saw waiting_for_neutral (not_armed).
        self.stops = 0
        self.last_stop_reasons = ""     # the supervisor's reasons on the tick it disarmed
        self.last_stop_t = math.nan     # that tick's time, the log's t (loop clock from the first tick), in [s]
        self._armed = False
        self.t0: Optional[float] = None
        self.last: Optional[LoopOutput] = None

    # -- inputs ---------------------------------------------------------------------------------------------
    def on_frame(self, image, stamp: Optional[float] = None, received: Optional[float] = None) -> FrameReading:
        """A frame arrived (``received`` on the loop clock, default now): digest, perceive, keep as the newest.
        A perception error gives a reading without features (logged, counted); it never raises."""
        received = self.clock() if received is None else float(received)
        stamp = None if stamp is None else _f(stamp)
        try:
            digest = frame_digest(image)
        except Exception:  # not an array: no digest, and the perception will say what is wrong
            digest = 0
        reading = FrameReading(received=received, stamp=stamp, digest=digest)
        try:
            reading.result = self.perceive(image, received)
        except Exception as exc:  # a bad frame or a core error is a frame without features, never a crash
            reading.error = f"{type(exc).__name__}: {exc}"
            self.errors += 1
            if self.first_error is None:
                self.first_error = reading.error
            if self.errors <= 3 or self.errors % 100 == 0:
                log.error("perception failed (%d errors so far): %s", self.errors, reading.error)
        with self._lock:
            self._reading = reading
            self.frames += 1
        return reading

    def on_user(self, cmd: UserCommand, received: Optional[float] = None) -> None:
        """The device's newest reading (``cmd.received`` or ``received`` on the loop clock, default now)."""
        if received is None:
            received = getattr(cmd, "received", None)
        received = self.clock() if received is None else float(received)
        with self._lock:
            self._cmd, self._cmd_received = cmd, received

    def on_odom(self, u: float, omega: float, received: Optional[float] = None) -> None:
        """The chair's measured velocity (ROS odom, the simulated chair): u [m/s], omega [rad/s]. The supervisor
        predicts held features from it while it is fresh (SafetyParams.odom_timeout), else from its commands."""
        received = self.clock() if received is None else float(received)
        with self._lock:
            self._odom = (received, _f(u), _f(omega))

    def set_control_params(self, params) -> None:
        """Live tuning: the law's parameters replaced between two ticks (never during one); the supervisor keeps
        its safety state and caps. The core's WheelchairVsError names a bad field, and the old ones stay."""
        with self._step_lock:
            self.supervisor.set_control_params(params)

    # -- the tick -------------------------------------------------------------------------------------------
    def tick(self, now: Optional[float] = None) -> LoopOutput:
        now = self.clock() if now is None else now
        with self._lock:
            reading, cmd, cmd_received, odom = self._reading, self._cmd, self._cmd_received, self._odom
        new_frame = reading is not None and reading is not self._last_seen
        self._last_seen = reading
        si = SafetyInput()
        si.t = _f(now)
        feats = reading.features if reading is not None else None
        if reading is not None:
            si.frame_t = reading.received
            si.frame_stamp = reading.stamp
            si.frame_digest = int(reading.digest)
            valid = bool(getattr(feats, "valid", False)) if feats is not None else False
            law = {k: _f(getattr(feats, k, math.nan)) for k in ("x_f", "y_f", "theta_m", "rho_m")}
            confidence = _f(getattr(feats, "confidence", math.nan))
            finite = all(math.isfinite(v) for v in law.values()) and math.isfinite(confidence)
            si.features_valid = valid and finite
            if finite:
                si.s = Features(**law)
                si.confidence = confidence
                # the width the last frames measured: the law's W_cor (ControlParams.measured_width); NaN: none
                si.corridor_width_m = _f(getattr(feats, "recent_width_m", math.nan))
            else:
                si.confidence = 0.0
        if cmd.state in (OK, FAULT):
            si.joystick_t = cmd_received
            si.joystick_stamp = None if cmd.stamp is None else _f(cmd.stamp)
            si.u_op = math.nan if cmd.state == FAULT else _f(cmd.u_op)
            si.omega_op = math.nan if cmd.state == FAULT else _f(cmd.omega_op)
            si.enabled = bool(getattr(cmd, "enabled", True))
        si.odom_t, si.odom_u, si.odom_omega = odom
        with self._step_lock:
            out = self.supervisor.step(si)
        fx, fy = (float(v) for v in np.asarray(out.force, float).ravel()[:2])
        if self.t0 is None:
            self.t0 = si.t if math.isfinite(si.t) else 0.0
        rec = self._record(si, out, reading, cmd, new_frame)
        self.ticks += 1
        armed = out.state in ARMED_STATES
        if self._armed and out.state in DISARMED_STATES:
            self.stops += 1
            self.last_stop_reasons, self.last_stop_t = out.reason_names, rec["t"]
        self._armed = armed
        self.last = LoopOutput(float(out.u), float(out.omega), fx, fy, out.state, out.reason_names,
                               bool(out.must_stop), rec, out, reading, new_frame)
        return self.last

    def _record(self, si, out, reading: Optional[FrameReading], cmd: UserCommand, new_frame: bool) -> dict:
        """The log row (frame_log.COLUMNS): features of the frame in use, the user's command, the command sent."""
        res = reading.result if reading is not None else None
        f = getattr(res, "features", None)

        def feat(name):
            return _f(getattr(f, name, math.nan)) if f is not None else math.nan

        vp = getattr(f, "vp_px", None) if f is not None else None
        vp_u, vp_v = (float(vp[0]), float(vp[1])) if vp is not None else (feat("vp_u"), feat("vp_v"))
        ctl = out.control if out.law_ran else None
        h = tuple(ctl.h) if ctl is not None else (math.nan, math.nan)
        u_c = tuple(ctl.u_c) if ctl is not None else (math.nan, math.nan)
        force = np.asarray(out.force, float).ravel()
        rec = {
            "t": si.t - (self.t0 or 0.0), "stamp": reading.stamp if reading is not None else math.nan,
            "frame": self.frames,
            "vp_u": vp_u, "vp_v": vp_v,
            **{k: feat(k) for k in ("x_f", "y_f", "theta_l", "theta_r", "theta_m", "rho_m", "width_m", "confidence",
                                      "frame_rival")},
            "valid_vp": int(bool(getattr(f, "valid_vp", False))) if f is not None else 0,
            "valid_left": int(bool(getattr(f, "valid_left", False))) if f is not None else 0,
            "valid_right": int(bool(getattr(f, "valid_right", False))) if f is not None else 0,
            "h_xf": h[0], "h_thetam": h[1],
            "u_op": _f(cmd.u_op), "omega_op": _f(cmd.omega_op), "device_state": cmd.state,
            # How old the reading the supervisor got is (joystick_t of SafetyInput), in [s]; NaN: it got none.
            "joystick_age_s": si.t - si.joystick_t if cmd.state in (OK, FAULT) else math.nan,
            "u": float(out.u), "omega": float(out.omega), "u_c": u_c[0], "omega_c": u_c[1],
            "f_x": float(force[0]), "f_y": float(force[1]),
            "gate": "stop" if out.must_stop else "ok",
            "status": (str(getattr(res, "status", "")) if res is not None else (reading.error if reading else "no_frame")),
            "safety_state": out.state, "safety_reasons": out.reason_names,
            "u_law": _f(ctl.u) if ctl is not None else math.nan,
            "omega_law": _f(ctl.omega) if ctl is not None else math.nan,
            "latency_ms": (si.t - reading.received) * 1e3 if reading is not None else math.nan,
            "frame_freshness": out.frame_freshness, "joystick_freshness": out.joystick_freshness,
            "new_frame": int(new_frame), "odom_used": int(bool(out.odom_used)),
            "law_width_m": _f(out.corridor_width_m),
        }
        timings = getattr(res, "timings_ms", None)
        if isinstance(timings, dict):
            for k, v in timings.items():
                rec[f"ms_{k}"] = _f(v)
        return rec
