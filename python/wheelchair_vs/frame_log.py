"""Per-frame log: one CSV row per processed frame (and optionally a rosbag).

Columns (units): ``t`` (s since the first frame), ``stamp`` (capture time, s), the features (``vp_u``, ``vp_v``
in pixels of the input image; ``x_f``, ``y_f``, ``rho_m`` normalized; ``theta_l``, ``theta_r``, ``theta_m`` in
rad; ``width_m`` in m; ``valid_*`` 0/1; ``confidence`` in [0, 1]), the weights ``h_xf``, ``h_thetam`` of eq (9),
the user's command ``u_op`` (m/s), ``omega_op`` (rad/s) and the device state, the command sent ``u``, ``omega``,
the correction ``u_c``, ``omega_c`` (§6.3), the force ``f_x``, ``f_y`` (N), the gate that decided the command,
the safety layer's state and reasons, the law's own command ``u_law``, ``omega_law`` (before the safety layer
and the gate), the latency (ms) and the per-stage timings ``ms_<stage>`` (ms).

:func:`read_log` reads a log back as a dict of numpy arrays (no pandas needed). :class:`BagRecorder` writes
the same rows as ROS messages (rosbag imported only when used).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Dict, Iterable, Optional

import numpy as np

from . import topics

COLUMNS = [
    "t", "stamp", "frame",
    "vp_u", "vp_v", "x_f", "y_f", "theta_l", "theta_r", "theta_m", "rho_m", "width_m",
    "valid_vp", "valid_left", "valid_right", "confidence",
    "h_xf", "h_thetam",
    "u_op", "omega_op", "device_state",
    "u", "omega", "u_c", "omega_c", "f_x", "f_y",
    "gate", "status", "safety_state", "safety_reasons", "u_law", "omega_law", "latency_ms",
]
TEXT_COLUMNS = {"device_state", "gate", "status", "safety_state", "safety_reasons"}

# What the Float64MultiArray on ~features carries, in this order (its layout label lists them too).
FEATURE_FIELDS = ["stamp", "x_f", "y_f", "theta_m", "rho_m", "theta_l", "theta_r", "vp_u", "vp_v", "width_m",
                  "valid_vp", "valid_left", "valid_right", "confidence", "h_xf", "h_thetam",
                  "u_op", "omega_op", "u", "omega", "u_c", "omega_c", "f_x", "f_y"]


def _fmt(value) -> str:
    if value is None:
        return "nan"
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value)) if math.isfinite(value) else "nan"
    return str(value)


class FrameLogger:
    """CSV writer. The timing columns ``ms_<stage>`` are fixed by the first row's timings."""

    def __init__(self, path, extra_columns: Iterable[str] = ()) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", newline="")
        self._writer = None
        self._extra = list(extra_columns)
        self.columns: list = []
        self.rows = 0

    def write(self, record: Dict) -> None:
        if self._writer is None:
            extra = [c for c in self._extra if c not in COLUMNS]
            timings = [k for k in record if k.startswith("ms_") and k not in extra]
            self.columns = COLUMNS + extra + timings
            self._writer = csv.writer(self._file)
            self._writer.writerow(self.columns)
        self._writer.writerow([_fmt(record.get(c)) for c in self.columns])
        self.rows += 1
        if self.rows % 50 == 0:
            self._file.flush()

    def close(self) -> None:
        if self._file.closed:
            return
        if self._writer is None:  # no frame: still a valid, empty log
            csv.writer(self._file).writerow(COLUMNS + [c for c in self._extra if c not in COLUMNS])
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_log(path) -> Dict[str, np.ndarray]:
    """A CSV log → {column: array}; numeric columns as float64, text columns as str arrays."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"log not found: {path}")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise ValueError(f"{path}: empty log (no header)") from None
        rows = list(reader)
    out: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        col = [r[j] if j < len(r) else "nan" for r in rows]
        if name in TEXT_COLUMNS:
            out[name] = np.array(col, dtype=str)
            continue
        try:
            out[name] = np.array([float(v) for v in col], dtype=float)
        except ValueError:
            out[name] = np.array(col, dtype=str)
    missing = [c for c in ("t", "x_f", "theta_m", "u", "omega") if c not in out]
    if missing:
        raise ValueError(f"{path}: not a wheelchair-vs frame log, missing columns {', '.join(missing)}")
    return out


def feature_vector(record: Dict) -> list:
    """The ~features payload for one record (NaN for what is missing)."""
    out = []
    for name in FEATURE_FIELDS:
        v = record.get(name)
        try:
            v = float(v)
        except (TypeError, ValueError):
            v = float("nan")
        out.append(v)
    return out


class BagRecorder:
    """Writes each frame to a rosbag: ``cmd_vel`` (Twist), ``features`` (Float64MultiArray, :data:`FEATURE_FIELDS`),
    ``force`` (Vector3Stamped, the (f_x, f_y) of eq (14)), ``joy_command`` (Vector3Stamped: u_op, ω_op), and the
    input image on ``camera/image_raw`` when ``images`` is true."""

    def __init__(self, path, images: bool = False) -> None:
        import rosbag

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._bag = rosbag.Bag(str(self.path), "w")
        self.images = images

    def write(self, record: Dict, image: Optional[np.ndarray] = None) -> None:
        import rospy
        from geometry_msgs.msg import Twist, Vector3Stamped

        stamp = rospy.Time.from_sec(max(float(record.get("stamp") or 0.0), 1e-3))
        twist = Twist()
        twist.linear.x = float(record.get("u") or 0.0)
        twist.angular.z = float(record.get("omega") or 0.0)
        self._bag.write(topics.BAG_CMD_VEL, twist, stamp)
        self._bag.write(topics.BAG_FEATURES, features_msg(record), stamp)
        force = Vector3Stamped()
        force.header.stamp = stamp
        force.vector.x = float(record.get("f_x") or 0.0)
        force.vector.y = float(record.get("f_y") or 0.0)
        self._bag.write(topics.BAG_FORCE, force, stamp)
        user = Vector3Stamped()
        user.header.stamp = stamp
        user.vector.x = float(record.get("u_op") or 0.0)
        user.vector.z = float(record.get("omega_op") or 0.0)
        self._bag.write(topics.BAG_USER, user, stamp)
        if self.images and image is not None:
            from .sources import image_to_msg

            self._bag.write(topics.BAG_IMAGE, image_to_msg(image, stamp.to_sec()), stamp)

    def close(self) -> None:
        self._bag.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def features_msg(record: Dict):
    """A ``std_msgs/Float64MultiArray`` with :data:`FEATURE_FIELDS`; the layout's label names them."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=",".join(FEATURE_FIELDS), size=len(FEATURE_FIELDS),
                                          stride=len(FEATURE_FIELDS))]
    msg.data = feature_vector(record)
    return msg
