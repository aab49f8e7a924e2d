"""One YAML file per chair: camera source and calibration, mount geometry, margins and gains, device backend
and topics, outputs. :func:`load_config` validates every field and names the offending one in its error
(``ConfigError: camera.fps: must be a number > 0, got 'fast'``). :data:`EXAMPLE` is the commented example
printed by ``wheelchair-vs config --example``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Optional

import yaml

from . import SAFETY_CAPS, CameraMount, PerceptionParams
from .devices import AxisScaling
from .ros import topics

EXAMPLE = """\
# wheelchair-vs chair configuration. Units: metres, radians, seconds, newtons.
# Validate with:  wheelchair-vs config --check CHAIR.yaml      Run with:  wheelchair-vs run --config CHAIR.yaml

camera:
  # A device index (0), a V4L2 path (/dev/video0), a GStreamer pipeline (contains '!'), a video file,
  # a folder of images, or ros:TOPIC for a sensor_msgs/Image topic.
  source: /dev/video0
  # Calibration: ROS camera_info YAML, OpenCV YAML or a JSON camera block (relative to this file).
  # Empty with a ros: source = use the camera_info topic.
  calibration: camera.yaml
  width: 640          # requested image width [px]
  height: 480         # requested image height [px]
  fps: 90             # requested frame rate [Hz] (also the rate of an image folder)
  fourcc: ""          # requested pixel format of a device, e.g. MJPG for high rates on USB cameras; "" = driver's
  timeout: 0.25       # no frame for this long -> stop the chair [s], 0 < timeout <= 0.3
  tracking: true      # line tracking between full detections, ~2 ms instead of ~10 per frame (docs/line-tracking.md);
                      # false: a full detection on every frame
  line_detector: lsd  # full detection: lsd (OpenCV's LSD) or edlines (EDLines, 5.4 instead of 11.4 ms; on the held-out
                      # photographs it let 2 of 21 wrong corridors through where lsd let none: docs/perception-integrity.md)
  boundary_hold: 3    # boundary hysteresis of a full detection (0 = off): a wall/floor line near the last frame's
                      # scores up to 1 + this times more; 3 nearly halves the boundary swaps between frames on real
                      # textures (docs/perception-integrity.md, "Frame to frame"); SAFETY.md's faults measured with it

mount:                # camera on the chair, paper eq (1)-(2)
  h: 0.8              # camera height above the floor [m]
  w: 0.32             # camera offset to the LEFT of the chair's centre [m]
  l: 0.4              # camera ahead of the wheel axle [m]
  # Overall width of the chair [m]. > 0: the hard margins are set from the footprint, so that at the
  # tolerated θ_m limits the chair's SIDE is control.wall_clearance from the wall (margin_l = max(0, width/2 - w)
  # + clearance, margin_r = width/2 + w + clearance); then control.margin_l/margin_r must not be given.
  # 0: use control.margin_l/margin_r as camera-to-wall distances (the paper's 0.15/0.60 m were for its chair;
  # on a 0.65 m chair they put the right side at the wall, SAFETY.md).
  chair_width: 0.65
  # true: the camera's optical axis is level, as eq (1)-(2) assume; the vanishing-point search then uses the
  # floor's normal (0, 1, 0) whenever the measured vertical is more than 5 deg off it (turning blur skews it).
  # Leave false for a pitched camera.
  level_camera: false

control:
  mode: assist        # assist (eq 13) | passive (eq 16) | autonomous (corridor following)
  corridor_width: 1.8 # W_cor [m]: the width check's reference; the theta_m limits use it until the camera measured one
  measured_width: true  # the theta_m limits follow the width the camera measured over the last 3 s (within +-50 %
                      # of corridor_width): with 1.8 m configured in a 1.2 m corridor the limits otherwise fall 0.3 m
                      # beyond the margins, past the wall (docs/simulator.md, "Corridor width"); false: corridor_width
  wall_clearance: 0.05  # chair side to wall at the tolerated limits, with mount.chair_width > 0 [m]
  # margin_l: 0.15    # hard camera-to-left-wall margin [m], only with mount.chair_width: 0
  # margin_r: 0.60    # hard camera-to-right-wall margin [m], only with mount.chair_width: 0
  margin_act: 0.30    # activation band inside the hard margins [m]
  xf_min: -0.9        # x_f tolerated limits and safe interval (normalized image x)
  xf_safe_min: -0.3
  xf_safe_max: 0.3
  xf_max: 0.9
  lambda: 0.3         # servo gain [1/s]
  alpha: 0.9          # force normalization, in [0, 1] (paper: 0.7): the law asks up to alpha f_max = 2.97 N; the
                      # supervisor caps the force at the hand at 2.31 N (SafetyCaps.force_max)
  f_max: 3.3          # device maximum force [N]
  force_sign: correction  # correction (signs of the correction, continuous) | paper (eq 15 as printed: the force
                      # jumps by 2 alpha h f_max where theta_m crosses theta_m*, haptic_force.hpp)
  u_star: 0.4         # forward speed of the autonomous mode [m/s]
  law: reach          # reach (default: the activation also looks response_time ahead under the user's command:
                      # time to the limit, not only distance; docs/simulator.md) | paper (eq 9 on the measured features)
  response_time: 0.6  # reach law: prediction horizon [s]
  gain_boost: 0.0     # reach law: lambda (1 + gain_boost h) while active
  # There is no switch for the safety layer: every chair runs the SafetySupervisor (SAFETY.md), and a released
  # stick always stops the chair (allow_neutral_motion and safety: false are refused).

device:
  backend: joy        # joy (sensor_msgs/Joy) | omni (Phantom Omni ROS driver) | constant (fixed command)
  topic: joy          # Joy topic, or the Omni driver's name (its topics: NAME/pose, NAME/button, NAME/force_feedback)
  max_u: 0.5          # forward speed at full deflection [m/s], <= 0.8 (the supervisor's cap)
  max_omega: 0.8      # turn rate at full deflection [rad/s], <= 1.0
  deadzone: 0.05      # joystick dead zone, fraction of full deflection
  timeout: 0.2        # no device message for this long -> stale -> stop [s], 0 < timeout <= 0.2
  constant_u: 0.3     # backend constant: u_op [m/s]
  constant_omega: 0.0 # backend constant: omega_op [rad/s]
  omni:
    forward_axis: -z  # device axis that drives forward (x right, y up, z toward the user)
    left_axis: -x     # device axis that turns left
    neutral: [0.0, 0.0, 0.0]   # stylus rest position, in the pose's units
    position_scale: 1.0        # pose units -> metres (0.001 for mm)
    full_deflection: 0.04      # displacement for a full command [m]
    deadzone: 0.004            # displacement treated as neutral [m]
    max_force: 2.31            # cap on the force sent [N]
    require_button: false      # grey button as a dead-man switch

output:
  ros: auto           # publish cmd_vel and the force on ROS: true | false | auto (when source or device is ROS)
  cmd_vel_topic: cmd_vel
  log_csv: run/log.csv        # per-frame log (relative to this file); empty = none
  rosbag: ""                  # per-frame rosbag; empty = none
"""


class ConfigError(ValueError):
    """A configuration field is missing, unknown or invalid; the message starts with its dotted name."""


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader with two YAML 1.2 habits: ``1e9`` and ``5e-3`` are numbers (YAML 1.1 reads them as
    strings without a dot), and a key given twice in one mapping is an error (1.1 keeps the last silently)."""


_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    __import__("re").compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def _mapping_without_duplicates(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise ConfigError(f"line {key_node.start_mark.line + 1}: key {key!r} given twice (first on line "
                              f"{seen[key] + 1}); give each field once")
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                              lambda loader, node: _mapping_without_duplicates(loader, node, deep=True))


def read_yaml(text: str):
    """YAML text → Python, with the strict loader (numbers as YAML 1.2, no duplicate keys)."""
    return yaml.load(text, Loader=_StrictLoader)


def _number(path: str, value: Any, *, positive: bool = False, minimum: Optional[float] = None,
            maximum: Optional[float] = None, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{path}: must be a number, got {value!r}")
    if integer and not float(value).is_integer():
        raise ConfigError(f"{path}: must be an integer, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(f"{path}: must be finite, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{path}: must be > 0, got {value!r}")
    if minimum is not None and value < minimum:
        raise ConfigError(f"{path}: must be >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ConfigError(f"{path}: must be <= {maximum}, got {value!r}")
    return int(value) if integer else float(value)


def _choice(path: str, value: Any, choices) -> str:
    if value not in choices:
        raise ConfigError(f"{path}: must be one of {', '.join(map(str, choices))}; got {value!r}")
    return value


def _string(path: str, value: Any) -> str:
    if value is None:
        return ""
    if not isinstance(value, (str, int)) or isinstance(value, bool):
        raise ConfigError(f"{path}: must be a string, got {value!r}")
    return str(value)


def _caps() -> dict:
    """The supervisor's bounds that no configuration can loosen (safety_supervisor.hpp SafetyCaps)."""
    return dict(SAFETY_CAPS)


def _refused_false(path: str, value: Any) -> bool:
    if _boolean(path, value) is not True:
        raise ConfigError(f"{path}: false is refused: there is no switch that sends the raw law to a chair "
                          "(the SafetySupervisor always runs; remove the field)")
    return True


def _refused_true(path: str, value: Any) -> bool:
    if _boolean(path, value) is not False:
        raise ConfigError(f"{path}: true is refused: a released stick must stop the chair (SAFETY.md, "
                          "neutral stick -> stop); remove the field")
    return False


def _boolean(path: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"{path}: must be true or false, got {value!r}")
    return value


@dataclass
class CameraConfig:
    source: str = "/dev/video0"
    calibration: str = ""
    width: int = 640
    height: int = 480
    fps: float = 30.0
    fourcc: str = ""
    timeout: float = 0.25
    tracking: bool = PerceptionParams().tracking  # line tracking between full detections; the core's default
    line_detector: str = "lsd"  # detector of a full detection: "lsd" or "edlines" (docs/perception-integrity.md)
    # boundary hysteresis gain of a full detection, 0 = off; the core's default (BoundaryParams::hold_gain)
    boundary_hold: float = PerceptionParams().boundary_hold_gain


_MOUNT = CameraMount()  # the core's defaults: the mount is declared once, in camera_mount.hpp


@dataclass
class MountConfig:
    h: float = _MOUNT.h  # camera height above the floor [m]
    w: float = _MOUNT.w  # camera offset to the LEFT of the chair's centre [m]
    l: float = _MOUNT.l  # camera ahead of the wheel axle [m]
    # > 0: margins from the footprint (ControlParams.set_margins_from_footprint); 0: control.margin_l/margin_r.
    # The default chair is 0.65 m wide (the simulated one): no entry point uses the paper's bare margins, which
    # put such a chair's side at the wall (SAFETY.md).
    chair_width: float = 0.65
    level_camera: bool = False  # PerceptionParams.level_camera_prior

    def camera_mount(self) -> CameraMount:
        """The core's CameraMount of this section (validated by the core)."""
        return CameraMount(h=self.h, w=self.w, l=self.l)


@dataclass
class ControlConfig:
    mode: str = "assist"
    corridor_width: float = 1.8
    measured_width: bool = True  # ControlParams.measured_width: the law's W_cor is the one the camera measured
    wall_clearance: float = 0.05
    margin_l: float = 0.15
    margin_r: float = 0.60
    margin_act: float = 0.30
    xf_min: float = -0.9
    xf_safe_min: float = -0.3
    xf_safe_max: float = 0.3
    xf_max: float = 0.9
    lambda_: float = 0.3
    alpha: float = 0.9  # paper 0.7; haptic effort vs assist over 50 oracle draws: 0.7 -27 %, 0.85 -31 %, 1.0 -35 %
    f_max: float = 3.3
    force_sign: str = "correction"
    u_star: float = 0.4
    law: str = "reach"  # measured: 0 assisted collisions where the paper's law had 4 (docs/simulator.md)
    response_time: float = 0.6
    gain_boost: float = 0.0
    allow_neutral_motion: bool = False
    safety: bool = True


@dataclass
class OmniConfig:
    forward_axis: str = "-z"
    left_axis: str = "-x"
    neutral: tuple = (0.0, 0.0, 0.0)
    position_scale: float = 1.0
    full_deflection: float = 0.04
    deadzone: float = 0.004
    max_force: float = 2.31
    require_button: bool = False


@dataclass
class DeviceConfig:
    backend: str = "joy"
    topic: str = topics.JOY
    max_u: float = AxisScaling.max_u          # the joystick scaling's defaults (devices.AxisScaling), one place
    max_omega: float = AxisScaling.max_omega
    deadzone: float = AxisScaling.deadzone
    timeout: float = 0.2
    constant_u: float = 0.3
    constant_omega: float = 0.0
    omni: OmniConfig = field(default_factory=OmniConfig)


@dataclass
class OutputConfig:
    ros: str = "auto"
    cmd_vel_topic: str = topics.CMD_VEL
    log_csv: str = ""
    rosbag: str = ""


@dataclass
class ChairConfig:
    camera: CameraConfig = field(default_factory=CameraConfig)
    mount: MountConfig = field(default_factory=MountConfig)
    control: ControlConfig = field(default_factory=ControlConfig)
    device: DeviceConfig = field(default_factory=DeviceConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    base_dir: Path = field(default_factory=Path.cwd)  # relative paths are relative to this (the YAML's folder)

    def path(self, value: str) -> str:
        """A path of the file resolved against the YAML's folder ('' stays '')."""
        if not value:
            return ""
        p = Path(value).expanduser()
        return str(p if p.is_absolute() else self.base_dir / p)

    @property
    def uses_ros(self) -> bool:
        if self.output.ros == "true":
            return True
        if self.output.ros == "false":
            return False
        return self.camera.source.startswith("ros:") or self.device.backend in ("joy", "omni")

    def perception_params(self):
        """The core's PerceptionParams for this mount."""
        from . import PerceptionParams

        p = PerceptionParams()
        p.level_camera_prior = bool(self.mount.level_camera)
        p.tracking = bool(self.camera.tracking)
        p.line_detector = self.camera.line_detector
        p.boundary_hold_gain = float(self.camera.boundary_hold)
        return p

    def control_params(self):
        """The core's ControlParams (validated by the core; its error is re-raised naming ``control``)."""
        from . import ControlParams

        c = self.control
        kwargs = {"mode": c.mode,
                  "corridor_width": c.corridor_width, "measured_width": bool(c.measured_width),
                  "margin_l": c.margin_l, "margin_r": c.margin_r,
                  "margin_act": c.margin_act, "xf_min": c.xf_min, "xf_safe_min": c.xf_safe_min,
                  "xf_safe_max": c.xf_safe_max, "xf_max": c.xf_max, "lambda": c.lambda_, "alpha": c.alpha,
                  "f_max": c.f_max, "force_sign": c.force_sign, "u_star": c.u_star, "law": c.law,
                  "response_time": c.response_time, "gain_boost": c.gain_boost}
        try:
            params = ControlParams(mount=self.mount.camera_mount(), **kwargs)
            if self.mount.chair_width > 0:
                params.set_margins_from_footprint(self.mount.chair_width, c.wall_clearance)
                params.validate()
            return params
        except ValueError as exc:
            raise ConfigError(f"control: {exc}") from exc


def _fill(obj, data: Any, path: str, spec: dict) -> None:
    """Set the dataclass ``obj`` from the mapping ``data`` with per-field validators in ``spec``."""
    if data is None:
        return
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a mapping of fields, got {type(data).__name__}")
    names = {f.name.rstrip("_"): f.name for f in fields(obj)}
    for key, value in data.items():
        if key not in spec:
            known = ", ".join(sorted(spec))
            raise ConfigError(f"{path}.{key}: unknown field (known: {known})")
        setattr(obj, names[key], spec[key](f"{path}.{key}", value))


def _fourcc(path: str, value: Any) -> str:
    v = _string(path, value)
    if v and len(v) != 4:
        raise ConfigError(f"{path}: must be 4 characters (e.g. MJPG) or empty, got {value!r}")
    return v


def _axis(path: str, value: Any) -> str:
    return _choice(path, value, ("x", "-x", "y", "-y", "z", "-z", "+x", "+y", "+z"))


def _triple(path: str, value: Any) -> tuple:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(f"{path}: must be a list of 3 numbers, got {value!r}")
    return tuple(_number(f"{path}[{i}]", v) for i, v in enumerate(value))


def config_from_dict(data: Any, base_dir: Optional[Path] = None) -> ChairConfig:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"configuration: must be a mapping with sections camera, mount, control, device, "
                          f"output; got {type(data).__name__}")
    cfg = ChairConfig(base_dir=Path(base_dir) if base_dir else Path.cwd())
    sections = {"camera", "mount", "control", "device", "output"}
    for key in data:
        if key not in sections:
            raise ConfigError(f"{key}: unknown section (known: {', '.join(sorted(sections))})")
    pos = dict(positive=True)
    _fill(cfg.camera, data.get("camera"), "camera", {
        "source": _string, "calibration": _string,
        "width": lambda p, v: _number(p, v, integer=True, minimum=8, maximum=20000),
        "height": lambda p, v: _number(p, v, integer=True, minimum=8, maximum=20000),
        "fps": lambda p, v: _number(p, v, maximum=1000.0, **pos),
        "fourcc": _fourcc,
        "timeout": lambda p, v: _number(p, v, maximum=_caps()["frame_timeout"], **pos),
        "tracking": _boolean,
        "line_detector": lambda p, v: _choice(p, v, ("lsd", "edlines")),
        "boundary_hold": lambda p, v: _number(p, v, minimum=0.0, maximum=100.0)})
    _fill(cfg.mount, data.get("mount"), "mount", {
        # Plausible for a camera on a wheelchair, in [m]: 0.2 to 2.5 m above the floor, within 1 m of the
        # chair's centre line, from 1 m behind to 2 m ahead of the axle.
        "h": lambda p, v: _number(p, v, minimum=0.2, maximum=2.5),
        "w": lambda p, v: _number(p, v, minimum=-1.0, maximum=1.0),
        "l": lambda p, v: _number(p, v, minimum=-1.0, maximum=2.0),
        "chair_width": lambda p, v: _number(p, v, minimum=0.0, maximum=5.0), "level_camera": _boolean})
    control = data.get("control")
    if cfg.mount.chair_width > 0 and isinstance(control, dict):
        given = [k for k in ("margin_l", "margin_r") if k in control]
        if given:
            raise ConfigError(f"control.{'/'.join(given)}: not used with mount.chair_width = "
                              f"{cfg.mount.chair_width} (the margins come from the footprint); give one or the other")
    _fill(cfg.control, data.get("control"), "control", {
        "mode": lambda p, v: _choice(p, v, ("assist", "passive", "autonomous")),
        "corridor_width": lambda p, v: _number(p, v, minimum=0.5, maximum=20.0),
        "measured_width": _boolean,
        "wall_clearance": lambda p, v: _number(p, v, minimum=0.0, maximum=1.0),
        "margin_l": lambda p, v: _number(p, v, minimum=0.0, maximum=3.0),
        "margin_r": lambda p, v: _number(p, v, minimum=0.0, maximum=3.0),
        "margin_act": lambda p, v: _number(p, v, maximum=3.0, **pos),
        # normalized image abscissae: |x_f| <= 5 is 79° off the optical axis
        "xf_min": lambda p, v: _number(p, v, minimum=-5.0, maximum=5.0),
        "xf_safe_min": lambda p, v: _number(p, v, minimum=-5.0, maximum=5.0),
        "xf_safe_max": lambda p, v: _number(p, v, minimum=-5.0, maximum=5.0),
        "xf_max": lambda p, v: _number(p, v, minimum=-5.0, maximum=5.0),
        "lambda": lambda p, v: _number(p, v, maximum=5.0, **pos),  # [1/s]: the paper's 0.3; 5 is a 0.2 s servo
        "alpha": lambda p, v: _number(p, v, minimum=0.0, maximum=1.0),
        "f_max": lambda p, v: _number(p, v, maximum=20.0, **pos),  # [N]: a hand-held stick's device
        "force_sign": lambda p, v: _choice(p, v, ("paper", "correction")),
        "u_star": lambda p, v: _number(p, v, minimum=0.0),
        "law": lambda p, v: _choice(p, v, ("paper", "reach")),
        "response_time": lambda p, v: _number(p, v, minimum=0.0, maximum=3.0),
        "gain_boost": lambda p, v: _number(p, v, minimum=0.0, maximum=10.0),
        "allow_neutral_motion": _refused_true, "safety": _refused_false})
    device = data.get("device") or {}
    omni = None
    if isinstance(device, dict):
        device = dict(device)
        omni = device.pop("omni", None)
    _fill(cfg.device, device, "device", {
        "backend": lambda p, v: _choice(p, v, ("joy", "omni", "constant")), "topic": _string,
        "max_u": lambda p, v: _number(p, v, maximum=_caps()["u_max"], **pos),
        "max_omega": lambda p, v: _number(p, v, maximum=_caps()["omega_max"], **pos),
        "deadzone": lambda p, v: _number(p, v, minimum=0.0, maximum=0.95),
        "timeout": lambda p, v: _number(p, v, maximum=_caps()["joystick_timeout"], **pos),
        "constant_u": _number, "constant_omega": _number})
    _fill(cfg.device.omni, omni, "device.omni", {
        "forward_axis": _axis, "left_axis": _axis, "neutral": _triple,
        "position_scale": lambda p, v: _number(p, v, **pos),
        "full_deflection": lambda p, v: _number(p, v, **pos),
        "deadzone": lambda p, v: _number(p, v, minimum=0.0),
        "max_force": lambda p, v: _number(p, v, **pos), "require_button": _boolean})
    _fill(cfg.output, data.get("output"), "output", {
        "ros": lambda p, v: _choice(p, {True: "true", False: "false"}.get(v, v) if isinstance(v, bool) else v,
                                    ("true", "false", "auto")),
        "cmd_vel_topic": _string, "log_csv": _string, "rosbag": _string})
    _check(cfg)
    return cfg


def _check(cfg: ChairConfig) -> None:
    """Cross-field rules, each naming its fields."""
    c = cfg.control
    if not (c.xf_min < c.xf_safe_min < c.xf_safe_max < c.xf_max):
        raise ConfigError(f"control.xf_min/xf_safe_min/xf_safe_max/xf_max: must be strictly ordered, got "
                          f"{c.xf_min}, {c.xf_safe_min}, {c.xf_safe_max}, {c.xf_max}")
    if not cfg.camera.source:
        raise ConfigError("camera.source: must not be empty")
    if cfg.camera.calibration and not Path(cfg.path(cfg.camera.calibration)).is_file():
        raise ConfigError(f"camera.calibration: file not found: {cfg.path(cfg.camera.calibration)}")
    if not cfg.camera.calibration and not cfg.camera.source.startswith("ros:"):
        raise ConfigError("camera.calibration: required unless camera.source is a ros: topic with camera_info")
    o = cfg.device.omni
    from .devices import OmniMapping

    try:
        OmniMapping(o.forward_axis, o.left_axis, o.neutral, o.position_scale, o.full_deflection, o.deadzone,
                    o.max_force).validate()
    except ValueError as exc:
        raise ConfigError(f"device.omni: {exc}") from exc
    if cfg.device.backend == "omni" and cfg.device.topic == "joy":
        cfg.device.topic = topics.OMNI  # the driver's default name
    cfg.control_params()  # the core's own checks (θ_m intervals from the width and margins), named "control"


def load_config(path) -> ChairConfig:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"configuration file not found: {path}")
    try:
        data = read_yaml(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    except ConfigError as exc:  # a duplicate key
        raise ConfigError(f"{path}: {exc}") from exc
    return config_from_dict(data, base_dir=path.resolve().parent)


def example_dict() -> dict:
    return read_yaml(EXAMPLE)


def default_control_params():
    """The control parameters of a chair YAML with nothing in it: the documented default chair (0.65 m wide,
    margins from its footprint), the product's law and alpha. What every entry point uses without a config."""
    return ChairConfig().control_params()
