"""Conversions between ROS messages and the package's types: ``sensor_msgs/Image`` to and from numpy
(np.frombuffer, no cv_bridge), ``CameraInfo`` to :class:`camera.Camera`, header stamps, the features
and Twist messages. rospy and the message types are imported inside the functions that build messages: the
conversions from a message work on any object with its fields."""
from __future__ import annotations

import time
from typing import Dict, Optional

import numpy as np

from ..frame_log import FEATURE_FIELDS, feature_vector
from ..camera import Camera
from ..sources.frame_source import SourceError

_ENCODINGS = {  # encoding -> (channels, dtype)
    "mono8": (1, np.uint8), "8UC1": (1, np.uint8), "bgr8": (3, np.uint8), "rgb8": (3, np.uint8),
    "8UC3": (3, np.uint8), "bgra8": (4, np.uint8), "rgba8": (4, np.uint8), "8UC4": (4, np.uint8),
    "mono16": (1, np.uint16), "16UC1": (1, np.uint16),
}


def image_from_msg(msg) -> np.ndarray:
    """``sensor_msgs/Image`` → HxW uint8 gray or HxWx3 uint8 BGR (a copy owned by numpy)."""
    enc = msg.encoding
    if enc not in _ENCODINGS:
        raise SourceError(f"unsupported image encoding {enc!r} (supported: {', '.join(_ENCODINGS)})")
    channels, dtype = _ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    itemsize = np.dtype(dtype).itemsize
    if h <= 0 or w <= 0 or step < w * channels * itemsize or len(msg.data) < h * step:
        raise SourceError(f"inconsistent image message: {w}x{h}, step {step}, {len(msg.data)} bytes, {enc}")
    rows = np.frombuffer(msg.data, np.uint8, count=h * step).reshape(h, step)
    pixels = rows[:, : w * channels * itemsize]
    if itemsize > 1:
        big = bool(msg.is_bigendian)
        pixels = pixels.copy().view(np.dtype(dtype).newbyteorder(">" if big else "<")).reshape(h, w)
        return (pixels >> 8).astype(np.uint8)
    image = pixels.reshape(h, w, channels) if channels > 1 else pixels.reshape(h, w)
    if enc == "rgb8":
        image = image[:, :, ::-1]
    elif enc in ("bgra8", "8UC4"):
        image = image[:, :, :3]
    elif enc == "rgba8":
        image = image[:, :, 2::-1]
    return np.ascontiguousarray(image)


def image_to_msg(image: np.ndarray, stamp: Optional[float] = None, frame_id: str = "camera"):
    """HxW uint8 (mono8) or HxWx3 uint8 BGR (bgr8) → ``sensor_msgs/Image``."""
    import rospy
    from sensor_msgs.msg import Image

    image = np.ascontiguousarray(image)
    if image.dtype != np.uint8 or image.ndim not in (2, 3):
        raise SourceError(f"image_to_msg: expected uint8 HxW or HxWx3, got {image.dtype} {image.shape}")
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(time.time() if stamp is None else stamp)
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding = "mono8" if image.ndim == 2 else "bgr8"
    msg.is_bigendian = 0
    msg.step = int(image.shape[1] * (1 if image.ndim == 2 else image.shape[2]))
    msg.data = image.tobytes()
    return msg


def camera_info_from_msg(msg) -> Camera:
    """The calibration of a ``sensor_msgs/CameraInfo``; a zero, NaN or missing value raises WheelchairVsError
    naming it (``camera file camera_info: fx = 0.0 px is implausible ...``)."""
    return Camera.from_camera_info(int(msg.width), int(msg.height), [float(v) for v in msg.K],
                                   [float(v) for v in msg.D], msg.distortion_model or "plumb_bob")


def stamp_or(msg, fallback: float) -> float:
    stamp = msg.header.stamp.to_sec() if getattr(msg, "header", None) is not None else 0.0
    return stamp if stamp > 0 else fallback


def header_stamp(msg) -> Optional[float]:
    """A message's header stamp in [s]; None when the sender left it zero, as many joystick drivers do."""
    s = msg.header.stamp
    return None if (s.secs == 0 and s.nsecs == 0) else s.to_sec()


def features_msg(record: Dict):
    """A ``std_msgs/Float64MultiArray`` with :data:`FEATURE_FIELDS`; the layout's label names them."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=",".join(FEATURE_FIELDS), size=len(FEATURE_FIELDS),
                                          stride=len(FEATURE_FIELDS))]
    msg.data = feature_vector(record)
    return msg


SAFETY_KEYS = ("t", "state", "reasons", "must_stop", "stops", "last_stop_reasons", "u", "omega", "device_state",
               "joystick_age_s")


def safety_level(state: str) -> int:
    """The DiagnosticStatus level of a supervisor state: OK active; WARN degraded, waiting_for_neutral, starting;
    ERROR anything else (stopping, waiting_for_calibration, ...)."""
    from diagnostic_msgs.msg import DiagnosticStatus

    if state == "active":
        return DiagnosticStatus.OK
    if state in ("degraded", "waiting_for_neutral", "starting"):
        return DiagnosticStatus.WARN
    return DiagnosticStatus.ERROR


def safety_status(name: str, t: float, state: str, reasons: str, must_stop: bool, stops: int,
                  last_stop_reasons: str, u: float, omega: float, device_state: str = "",
                  joystick_age_s: float = float("nan")):
    """A ``diagnostic_msgs/DiagnosticStatus`` of one control tick, for the node's ``~safety`` topic: the
    supervisor's ``state`` (message), its ``reasons``, ``must_stop`` (0/1), the disarm count ``stops`` and the
    ``last_stop_reasons``, and the command ``u`` [m/s], ``omega`` [rad/s] it sent on ``cmd_vel`` in that tick,
    written in full (repr) so that a reader pairs the two exactly; ``t`` is the node loop's time in [s];
    ``device_state`` the user device's state the tick had (devices.UserCommand.state: ok, stale, fault, none) and
    ``joystick_age_s`` the age of its reading, in [s] (NaN: none reached the supervisor), so that a replay gives
    its supervisor the same input (commands/replay.py)."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    st = DiagnosticStatus()
    st.name = name
    st.message = state
    st.level = safety_level(state)
    values = {"t": repr(float(t)), "state": state, "reasons": reasons, "must_stop": "1" if must_stop else "0",
              "stops": str(int(stops)), "last_stop_reasons": last_stop_reasons, "u": repr(float(u)),
              "omega": repr(float(omega)), "device_state": device_state,
              "joystick_age_s": repr(float(joystick_age_s))}
    st.values = [KeyValue(key=k, value=values[k]) for k in SAFETY_KEYS]
    return st


def read_safety_status(msg) -> Dict:
    """The fields of a :func:`safety_status` message: floats for t, u, omega, joystick_age_s, int for must_stop and
    stops, strings for state, reasons, last_stop_reasons and device_state (a field it lacks is NaN, 0 or "")."""
    kv = {v.key: v.value for v in msg.values}

    def num(key, cast, default):
        try:
            return cast(kv[key])
        except (KeyError, ValueError):
            return default

    return {"t": num("t", float, float("nan")), "u": num("u", float, float("nan")),
            "omega": num("omega", float, float("nan")), "must_stop": num("must_stop", int, 0),
            "joystick_age_s": num("joystick_age_s", float, float("nan")),
            "stops": num("stops", int, 0), "state": kv.get("state", ""), "reasons": kv.get("reasons", ""),
            "last_stop_reasons": kv.get("last_stop_reasons", ""), "device_state": kv.get("device_state", "")}


# The perception settings a chair YAML sets (config.ChairConfig.perception_params), as PerceptionParams names:
# what a bag records once so that a replay perceives as the chair did (ros/bag_recorder.py, commands/replay.py).
# Each with its type.
PERCEPTION_SETTINGS = {"tracking": bool, "line_detector": str, "boundary_hold_gain": float,
                       "level_camera_prior": bool}


def perception_settings(params) -> Dict:
    """The :data:`PERCEPTION_SETTINGS` of a ``PerceptionParams``: {name: bool, str or float}."""
    return {k: kind(getattr(params, k)) for k, kind in PERCEPTION_SETTINGS.items()}


def perception_msg(params):
    """A ``diagnostic_msgs/DiagnosticStatus`` named "wheelchair_vs: perception" with the chair's
    :func:`perception_settings` (booleans "true"/"false", the gain written in full)."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    st = DiagnosticStatus()
    st.name = "wheelchair_vs: perception"
    settings = perception_settings(params)
    text = {k: ("true" if v else "false") if isinstance(v, bool) else repr(v) if isinstance(v, float) else v
            for k, v in settings.items()}
    st.values = [KeyValue(key=k, value=text[k]) for k in PERCEPTION_SETTINGS]
    return st


def read_perception_msg(msg) -> Dict:
    """The settings of a :func:`perception_msg` it has, typed as :func:`perception_settings`; raises ValueError
    naming a value it cannot read."""
    out = {}
    for kv in msg.values:
        kind = PERCEPTION_SETTINGS.get(kv.key)
        if kind is bool:
            if kv.value not in ("true", "false"):
                raise ValueError(f"recorded perception {kv.key} = {kv.value!r} must be true or false")
            out[kv.key] = kv.value == "true"
        elif kind is float:
            try:
                out[kv.key] = float(kv.value)
            except ValueError:
                raise ValueError(f"recorded perception {kv.key} = {kv.value!r} is not a number") from None
        elif kind is str:
            out[kv.key] = kv.value
    return out


def twist(u: float, omega: float):
    """A ``geometry_msgs/Twist`` with linear.x = u [m/s] and angular.z = omega [rad/s], the rest zero."""
    from geometry_msgs.msg import Twist

    msg = Twist()
    msg.linear.x, msg.angular.z = float(u), float(omega)
    return msg
