"""What the entry points build a chair's loop from (the loop itself is ``loop.ChairLoop``): the perception
from a calibration, the supervisor from a chair YAML, and the offline helpers of the raw law (``replay``
without ``--safety``): a log record of a ``Pipeline.step`` result and a plain overlay. ROS-free.
"""
from __future__ import annotations

import logging
import math

import numpy as np

from . import topics
from .devices import UserCommand

log = logging.getLogger("wheelchair_vs.runner")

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


def make_chair_supervisor(cfg, fps=None):
    """The SafetySupervisor of a chair YAML (config.ChairConfig): its control parameters, the camera timeout
    (at most 3 frame periods and 0.3 s) and the device timeout (at most 0.2 s) as the frame and joystick
    timeouts. A looser value than the caps is an error naming the field (the config loader checks it first)."""
    from .loop import make_supervisor

    fps = fps or cfg.camera.fps
    frame_timeout = min(cfg.camera.timeout, 3.0 / fps if fps else cfg.camera.timeout)
    return make_supervisor(cfg.control_params(), frame_timeout=frame_timeout, joystick_timeout=cfg.device.timeout)


def make_device(cfg):
    """The input device of a chair YAML's ``device`` section: what ``run`` drives with and ``config --check``
    checks (one builder, so the check exercises the run's device)."""
    d = cfg.device
    if d.backend == "constant":
        from . import devices as dev

        return dev.ConstantDevice(d.constant_u, d.constant_omega)
    return build_device(d.backend, d.topic or (topics.JOY if d.backend == "joy" else topics.OMNI), d.max_u,
                        d.max_omega, d.deadzone, d.timeout, omni=d.omni if d.backend == "omni" else None,
                        require_button=d.omni.require_button)


def build_device(backend: str, topic: str, max_u: float, max_omega: float, deadzone: float, timeout: float,
                 omni=None, require_button: bool = False):
    """A ROS input device: ``joy`` on ``topic``, or ``omni`` (the driver named ``topic``; ``omni`` a
    config.OmniConfig for its mapping, None for the driver's defaults). The one builder of ``run``,
    ``config --check`` (through make_device) and the ROS node."""
    from . import devices as dev

    scaling = dev.AxisScaling(max_u=max_u, max_omega=max_omega, deadzone=deadzone)
    if backend == "joy":
        return dev.JoyDevice(topic, scaling=scaling, timeout=timeout)
    if backend != "omni":
        raise ValueError(f"device backend {backend!r} must be joy, omni or constant")
    mapping = None
    if omni is not None:
        mapping = dev.OmniMapping(omni.forward_axis, omni.left_axis, omni.neutral, omni.position_scale,
                                  omni.full_deflection, omni.deadzone, omni.max_force)
    return dev.OmniDevice(topic, mapping=mapping, scaling=scaling, timeout=timeout, require_button=require_button)


def make_perception(camera_file=None, camera_info=None, control_params=None, perception_params=None):
    """The perception ``Pipeline`` (use its ``perceive`` in the chair's loop; its ``step`` is the raw law)."""
    from . import Pipeline
    from .config import default_control_params

    camera = make_camera(camera_file, camera_info)
    params = control_params if control_params is not None else default_control_params()
    return Pipeline(camera, params, perception_params)


# --------------------------------------------------------------------------------------------------------------
def camera_info_yaml(info, camera_name: str = "camera", P=None, header=()) -> str:
    """A ROS ``camera_info`` YAML text (what camera_calibration writes) for a :class:`sources.CameraInfoData`:
    ``P`` the 3x4 projection (default [K | 0]), ``header`` lines written first as # comments."""
    def matrix(name, rows, cols, data):
        values = ", ".join(repr(float(v)) for v in data)
        return f"{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{values}]\n"

    d = list(info.D)[:5] + [0.0] * max(0, 5 - len(info.D))
    k = list(info.K)
    p = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0] if P is None \
        else [float(v) for v in np.asarray(P, float).ravel()]
    return ("".join(f"# {h}\n" for h in header)
            + f"image_width: {int(info.width)}\nimage_height: {int(info.height)}\ncamera_name: {camera_name}\n"
            + matrix("camera_matrix", 3, 3, k)
            + f"distortion_model: {info.distortion_model or 'plumb_bob'}\n"
            + matrix("distortion_coefficients", 1, 5, d)
            + matrix("rectification_matrix", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1])
            + matrix("projection_matrix", 3, 4, p))


def make_camera(camera_file=None, camera_info=None):
    """The perception Camera from a calibration file (ROS camera_info YAML, OpenCV YAML, JSON camera block)
    or from a ``CameraInfoData`` (a camera_info topic)."""
    from . import Camera

    if camera_file:
        return Camera.from_file(str(camera_file))
    if camera_info is None:
        raise ValueError("no calibration: give a camera file (--camera, ~camera_file) or publish camera_info")
    return Camera.from_dict({"image_width": camera_info.width, "image_height": camera_info.height,
                             "K": list(camera_info.K), "D": list(camera_info.D)[:5],
                             "distortion_model": camera_info.distortion_model or "plumb_bob"}, source="camera_info")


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
