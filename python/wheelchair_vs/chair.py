"""One place that builds a chair from its configuration: the camera (a calibration file or a camera_info), the
control and perception parameters, the perception ``Pipeline``, the ``SafetySupervisor``, the input device and
the loop (``loop.ChairLoop``). ``run``, ``replay``, ``config --check`` and the ROS node build through it, so what
is checked is what drives. ROS-free: a Joy or Omni device imports ``ros.devices`` only when built.

    cfg (config.ChairConfig) ──build_chair──▶ Chair ─ device          (make_device: joy, omni or constant)
                                                    ─ loop(camera)    (pipeline(camera).perceive + supervisor())
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Optional

from .loop import ChairLoop, make_supervisor


def make_camera(camera_file=None, camera_info=None):
    """The perception Camera from a calibration file (ROS camera_info YAML, OpenCV YAML, JSON camera block),
    else ``camera_info``, the Camera of a camera_info topic (``ros.messages.camera_info_from_msg``, checked)."""
    from . import Camera

    if camera_file:
        return Camera.from_file(str(camera_file))
    if camera_info is None:
        raise ValueError("no calibration: give a camera file (--camera, ~camera_file) or publish camera_info")
    return camera_info


def make_perception(camera_file=None, camera_info=None, control_params=None, perception_params=None):
    """The perception ``Pipeline`` (use its ``perceive`` in the chair's loop; its ``step`` is the raw law)."""
    from . import Pipeline
    from .config import default_control_params

    camera = make_camera(camera_file, camera_info)
    params = control_params if control_params is not None else default_control_params()
    return Pipeline(camera, params, perception_params)


def _supervisor_fields(cfg, fps=None) -> dict:
    """The SafetyParams fields of a chair YAML: the camera timeout (at most 3 frame periods and 0.3 s) and the
    device timeout (at most 0.2 s) as the frame and joystick timeouts."""
    fps = fps or cfg.camera.fps
    frame_timeout = min(cfg.camera.timeout, 3.0 / fps if fps else cfg.camera.timeout)
    return {"frame_timeout": frame_timeout, "joystick_timeout": cfg.device.timeout}


def make_chair_supervisor(cfg, fps=None):
    """The SafetySupervisor of a chair YAML (config.ChairConfig): its control parameters and timeouts. A looser
    value than the caps is an error naming the field (the config loader checks it first). ``run``'s own
    (build_chair's) unless ``fps`` gives another frame rate for the frame timeout."""
    return make_supervisor(cfg.control_params(), **_supervisor_fields(cfg, fps))


def make_device(cfg):
    """The input device of a chair YAML's ``device`` section: what ``run`` drives with and ``config --check``
    checks (one builder, so the check exercises the run's device)."""
    from .ros import topics

    d = cfg.device
    if d.backend == "constant":
        from .devices import ConstantDevice

        return ConstantDevice(d.constant_u, d.constant_omega)
    return build_device(d.backend, d.topic or (topics.JOY if d.backend == "joy" else topics.OMNI), d.max_u,
                        d.max_omega, d.deadzone, d.timeout, omni=d.omni if d.backend == "omni" else None,
                        require_button=d.omni.require_button)


def build_device(backend: str, topic: str, max_u: float, max_omega: float, deadzone: float, timeout: float,
                 omni=None, require_button: bool = False):
    """A ROS input device: ``joy`` on ``topic``, or ``omni`` (the driver named ``topic``; ``omni`` a
    config.OmniConfig for its mapping, None for the driver's defaults). The one builder of ``run``,
    ``config --check`` (through make_device) and the ROS node (its settings may override the YAML's)."""
    from .devices import AxisScaling, OmniMapping

    scaling = AxisScaling(max_u=max_u, max_omega=max_omega, deadzone=deadzone)
    if backend not in ("joy", "omni"):
        raise ValueError(f"device backend {backend!r} must be joy, omni or constant")
    from .ros.devices import JoyDevice, OmniDevice  # rospy: only for a ROS device

    if backend == "joy":
        return JoyDevice(topic, scaling=scaling, timeout=timeout)
    mapping = None
    if omni is not None:
        mapping = OmniMapping(omni.forward_axis, omni.left_axis, omni.neutral, omni.position_scale,
                              omni.full_deflection, omni.deadzone, omni.max_force)
    return OmniDevice(topic, mapping=mapping, scaling=scaling, timeout=timeout, require_button=require_button)


@dataclass
class Chair:
    """What a chair runs with. ``loop(camera_file=..., camera_info=...)`` builds the loop once the calibration
    is known (at start from a file, or at the first camera_info); ``supervisor()`` a SafetySupervisor with the
    chair's timeouts (checked at start: a parameter that would loosen safety raises before anything runs)."""
    control_params: object = None          # ControlParams; None: the product's defaults (config.default_control_params)
    perception_params: object = None       # PerceptionParams; None: the pipeline's defaults
    supervisor_fields: dict = field(default_factory=dict)  # SafetyParams fields: frame_timeout, joystick_timeout [s]
    fps: Optional[float] = None            # frame rate for SafetyParams.for_frame_rate, in [Hz]; None: the defaults
    device: object = None                  # devices.InputDevice, or None (replay: the command comes from the source)
    clock: Callable[[], float] = time.monotonic   # the loop's monotonic clock, in [s]
    make_process: Optional[Callable] = None  # (camera_file, camera_info, control_params) -> perceive; None: Pipeline's

    def supervisor(self):
        return make_supervisor(self.control_params, fps=self.fps, **self.supervisor_fields)

    def pipeline(self, camera_file=None, camera_info=None):
        """The perception ``Pipeline`` on this calibration (its ``step`` is the raw law: offline only)."""
        return make_perception(camera_file, camera_info, self.control_params, self.perception_params)

    def perception(self):
        """The PerceptionParams the pipeline is built with: ``perception_params``, else the core's defaults."""
        from . import PerceptionParams

        return self.perception_params if self.perception_params is not None else PerceptionParams()

    def perception_tracking(self) -> bool:
        """Whether the perception tracks lines between full detections."""
        return bool(self.perception().tracking)

    def perceive(self, camera_file=None, camera_info=None) -> Callable:
        """The perception of the loop: ``Pipeline(camera, control_params, perception_params).perceive`` (features
        only; the supervisor runs the law), a bound method so that ``.__self__.overlay`` draws the pipeline's
        overlay; or ``make_process``'s callable (tests inject a fake)."""
        if self.make_process is not None:
            return self.make_process(camera_file, camera_info, self.control_params)
        return self.pipeline(camera_file, camera_info).perceive

    def loop(self, camera_file=None, camera_info=None, perceive: Optional[Callable] = None) -> ChairLoop:
        """The chair's loop on this calibration (or on ``perceive``, already built)."""
        perceive = perceive or self.perceive(camera_file, camera_info)
        return ChairLoop(perceive, self.supervisor(), clock=self.clock)


def build_chair(cfg, device: bool = True, clock: Callable[[], float] = time.monotonic) -> Chair:
    """The chair of a YAML (config.ChairConfig): its parameters, its supervisor's timeouts (make_chair_supervisor's)
    and, with ``device``, its input device (make_device). ``run`` builds this; the node and ``replay`` build a
    :class:`Chair` with their own timeouts and device."""
    return Chair(control_params=cfg.control_params(), perception_params=cfg.perception_params(),
                 supervisor_fields=_supervisor_fields(cfg), device=make_device(cfg) if device else None, clock=clock)
