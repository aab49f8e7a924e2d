"""Per-frame log: one CSV row per processed frame (a rosbag of the same rows: ``ros/bag_recorder.py``).

Columns (units): ``t`` (s since the first frame), ``stamp`` (capture time, s), the features (``vp_u``, ``vp_v``
in pixels of the input image; ``x_f``, ``y_f``, ``rho_m`` normalized; ``theta_l``, ``theta_r``, ``theta_m`` in
rad; ``width_m`` in m (this frame's, both boundaries); ``law_width_m`` the W_cor of the law's θ_m intervals on
that tick, in m (the width the last frames measured, or the configured one: ControlParams.measured_width); ``valid_*`` 0/1; ``confidence`` in [0, 1]; ``frame_rival``: the best other Manhattan
frame's horizon vote over the winning frame's, which the integrity check refuses above ``max_rival_ratio``,
docs/perception-integrity.md; 0 when no other frame has votes, nan when no horizon vote was made; a tracked
frame keeps its detection's),
the weights ``h_xf``, ``h_thetam`` of eq (9), the user's command ``u_op`` (m/s), ``omega_op`` (rad/s) and the
device state, the command sent ``u``, ``omega``, the correction ``u_c``, ``omega_c`` (§6.3), the force ``f_x``,
``f_y`` (N), the gate that decided the command,
the safety layer's state and reasons, the law's own command ``u_law``, ``omega_law`` (before the safety layer
and the gate), the latency (ms) and the per-stage timings ``ms_<stage>`` (ms).

:func:`read_log` reads a log back as a dict of numpy arrays (no pandas needed). ``ros.bag_recorder.BagRecorder`` writes
the same rows as ROS messages.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Dict, Iterable

import numpy as np

COLUMNS = [
    "t", "stamp", "frame",
    "vp_u", "vp_v", "x_f", "y_f", "theta_l", "theta_r", "theta_m", "rho_m", "width_m", "law_width_m",
    "valid_vp", "valid_left", "valid_right", "confidence", "frame_rival",
    "h_xf", "h_thetam",
    "u_op", "omega_op", "device_state",
    "u", "omega", "u_c", "omega_c", "f_x", "f_y",
    "gate", "status", "safety_state", "safety_reasons", "u_law", "omega_law", "latency_ms",
]
TEXT_COLUMNS = {"device_state", "gate", "status", "safety_state", "safety_reasons"}

# Every stage of PipelineResult.timings_ms, in pipeline order (cpp/src/pipeline.cpp, feature_extractor.cpp):
# a full detection times lsd, merge and vanishing_point; a tracked frame times track (and the boundaries);
# `control` only Pipeline.step. The log has a ms_<stage> column for each, whichever frame comes first.
STAGES = ["rectify", "track", "lsd", "merge", "vanishing_point", "boundaries", "track_calibrate", "control",
          "total"]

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
    """CSV writer. The timing columns are ``ms_<stage>`` for every stage of STAGES, then any other ``ms_*`` key
    of the first row (a tracked frame's stages and a detected frame's share the header, and a first row
    without a frame still gives the timing columns)."""

    def __init__(self, path, extra_columns: Iterable[str] = ()) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", newline="")
        self._writer = None
        self._extra = list(extra_columns)
        self.columns: list = []
        self.rows = 0

    def _header(self, first: Dict) -> list:
        """COLUMNS, the extra columns, ms_<stage> of every STAGES, then the first row's other ms_* keys."""
        extra = [c for c in self._extra if c not in COLUMNS]
        timings = [f"ms_{s}" for s in STAGES if f"ms_{s}" not in extra]
        timings += [k for k in first if k.startswith("ms_") and k not in extra and k not in timings]
        return COLUMNS + extra + timings

    def write(self, record: Dict) -> None:
        if self._writer is None:
            self.columns = self._header(record)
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
            csv.writer(self._file).writerow(self._header({}))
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
