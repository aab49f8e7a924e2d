"""The ROS node's settings: its private parameters over the chair YAML's values, checked against the safety caps
(``SAFETY_CAPS``). ROS-free: ``read_settings`` takes the parameter getter (``rospy.get_param`` in the node)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

from .. import SAFETY_CAPS
from .. import devices as dev
from . import topics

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
