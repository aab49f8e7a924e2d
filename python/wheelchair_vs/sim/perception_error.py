"""Perception as bad as the real one (issue 14): perturb the simulator's perception with the errors measured on
the real photographs.

The simulator's perception (the pipeline on rendered frames, or the oracle) is much better than the pipeline on
real photographs: rendered frames give |x_f| errors of about 0.002, real photographs a forward vanishing-point
error of about 1 deg, with a wrong reading now and then. :class:`RealErrorPerception` wraps a perception callable
``perceive(image, t)`` and adds, per frame:

- a bias and an AR(1) jitter on x_f (normalized) and on θ_m (rad): ``e_k = a e_(k-1) + sqrt(1 - a^2) sigma n_k``,
  started stationary (``e_0 = sigma n_0``), with ``a`` the frame-to-frame correlation at ``ErrorModel.fps``
  (converted to the wrapper's frame rate as ``a^(model fps / fps)``, i.e. the same correlation time);
- dropouts: in a frame that is not in a dropout, one of ``dropout_burst_frames`` frames starts with probability
  ``dropout_prob``; during it the features are reported invalid (``valid`` and ``valid_vp`` False, status
  ``perception_error_dropout``); with bursts of 1 frame, ``dropout_prob`` is the per-frame probability;
- wrong readings: in a frame that is not in a burst, a burst of ``wrong_burst_frames`` frames starts with
  probability ``wrong_rate``; during it x_f and θ_m carry an offset drawn once at the burst start, of magnitude
  uniform in ``[wrong_x_f_min, wrong_x_f_max]`` (resp. θ_m) and random sign; the features stay valid (the
  perception does not know it is wrong) and the status is unchanged.

``rho_m`` is recomputed from the perturbed x_f, θ_m with eq (4) (``line_rho_through``: ``x_f cos θ_m + y_f sin θ_m``). Features
that were invalid stay invalid and are passed through unchanged. The fitted values are in ``perception_error.yaml``
beside this file (written by ``wheelchair-vs fit-perception-error``; docs/perception-error.md).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from types import SimpleNamespace
from typing import Callable, Optional, Union

import numpy as np

from .. import line_rho_through

__all__ = ["ErrorModel", "RealErrorPerception", "DEFAULT_PATH", "STRESS_PATH", "DROPOUT_STATUS", "load_error_model",
           "burst_fraction", "burst_start_probability"]

DEFAULT_PATH = Path(__file__).with_name("perception_error.yaml")          # "real": fitted on the current pipeline
STRESS_PATH = Path(__file__).with_name("perception_error_stress.yaml")    # "stress": the first fit, an older one
DROPOUT_STATUS = "perception_error_dropout"

_FEATURE_KEYS = ("x_f", "y_f", "theta_m", "rho_m", "confidence", "valid", "valid_vp", "valid_left", "valid_right")


def burst_fraction(p: float, frames: int) -> float:
    """Long-run fraction of frames inside a burst of ``frames`` frames that starts with probability ``p`` in each
    frame outside one: f = p L / (p L + 1 - p)."""
    return 0.0 if p == 0 else p * frames / (p * frames + 1.0 - p)


def burst_start_probability(fraction: float, frames: int) -> float:
    """The inverse of burst_fraction: the start probability p = f / (L (1 - f) + f) giving the fraction f."""
    return fraction / (frames * (1.0 - fraction) + fraction) if fraction > 0 else 0.0


@dataclass(frozen=True)
class ErrorModel:
    """Perception error per camera frame; units in the field comments. ``ErrorModel()`` is no error."""
    x_f_bias: float = 0.0            # x_f bias, normalized (tan of the angle)
    x_f_sigma: float = 0.0           # x_f jitter standard deviation (stationary), normalized
    x_f_ar: float = 0.0              # x_f jitter frame-to-frame AR(1) coefficient at `fps`, in [0, 1)
    theta_m_bias: float = 0.0        # θ_m bias, in [rad]
    theta_m_sigma: float = 0.0       # θ_m jitter standard deviation (stationary), in [rad]
    theta_m_ar: float = 0.0          # θ_m jitter frame-to-frame AR(1) coefficient at `fps`, in [0, 1)
    dropout_prob: float = 0.0        # per frame probability (outside a dropout) that a dropout starts, in [0, 1)
    dropout_burst_frames: int = 1    # frames per dropout, at `fps`, >= 1 (1: independent frames)
    wrong_rate: float = 0.0          # per frame probability (outside a burst) that a burst of wrong readings starts
    wrong_burst_frames: int = 1      # frames per burst of wrong readings, at `fps`, >= 1
    wrong_x_f_min: float = 0.0       # |x_f offset| of a wrong reading: uniform in [min, max], random sign, normalized
    wrong_x_f_max: float = 0.0
    wrong_theta_m_min: float = 0.0   # |θ_m offset| of a wrong reading: uniform in [min, max], random sign, [rad]
    wrong_theta_m_max: float = 0.0
    fps: float = 15.0                # frame rate the per-frame figures above refer to, in [Hz]

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        def bad(name, why):
            raise ValueError(f"ErrorModel.{name} = {getattr(self, name)!r}: {why}")

        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                bad(f.name, "must be a number")
            if not math.isfinite(float(v)):
                bad(f.name, "must be finite")
        for name in ("x_f_bias", "theta_m_bias"):
            if abs(getattr(self, name)) > 1.0:
                bad(name, "must be within [-1, 1]")
        for name in ("x_f_sigma", "theta_m_sigma", "wrong_x_f_min", "wrong_x_f_max", "wrong_theta_m_min",
                     "wrong_theta_m_max"):
            if not 0.0 <= getattr(self, name) <= 2.0:
                bad(name, "must be within [0, 2]")
        for name in ("x_f_ar", "theta_m_ar", "dropout_prob"):
            if not 0.0 <= getattr(self, name) < 1.0:
                bad(name, "must be within [0, 1)")
        if not 0.0 <= self.wrong_rate <= 1.0:
            bad("wrong_rate", "must be within [0, 1]")
        for name in ("wrong_burst_frames", "dropout_burst_frames"):
            if int(getattr(self, name)) != getattr(self, name) or getattr(self, name) < 1:
                bad(name, "must be an integer >= 1")
        if self.wrong_x_f_max < self.wrong_x_f_min:
            bad("wrong_x_f_max", f"must be >= wrong_x_f_min = {self.wrong_x_f_min!r}")
        if self.wrong_theta_m_max < self.wrong_theta_m_min:
            bad("wrong_theta_m_max", f"must be >= wrong_theta_m_min = {self.wrong_theta_m_min!r}")
        if self.fps <= 0.0:
            bad("fps", "must be > 0")

    # -- construction ---------------------------------------------------------------------------------------
    @classmethod
    def none(cls) -> "ErrorModel":
        """No error: the wrapper is the identity (it still copies the result)."""
        return cls()

    @classmethod
    def from_dict(cls, d: dict) -> "ErrorModel":
        if not isinstance(d, dict):
            raise ValueError(f"ErrorModel: expected a mapping of parameters, got {type(d).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"ErrorModel: unknown parameter(s) {unknown} (known: {sorted(known)})")
        return cls(**d)

    @classmethod
    def load(cls, path: Optional[Union[str, Path]] = None) -> "ErrorModel":
        """The model in a YAML file (default: the fitted one shipped beside this module). The parameters are the
        top-level keys, or under a ``model:`` key (other top-level keys, e.g. ``fit:``, are then ignored)."""
        import yaml

        p = DEFAULT_PATH if path is None else Path(path)
        try:
            doc = yaml.safe_load(p.read_text())
        except OSError as exc:
            raise ValueError(f"ErrorModel: cannot read {p}: {exc}") from exc
        if isinstance(doc, dict) and "model" in doc:
            doc = doc["model"]
        try:
            return cls.from_dict(doc)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{p}: {exc}") from exc

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def is_none(self) -> bool:
        return (self.x_f_bias == 0 and self.x_f_sigma == 0 and self.theta_m_bias == 0 and self.theta_m_sigma == 0
                and self.dropout_prob == 0 and (self.wrong_rate == 0 or (
                    self.wrong_x_f_max == 0 and self.wrong_theta_m_max == 0)))

    # -- derived quantities -----------------------------------------------------------------------------------
    def correlation_time_s(self, which: str = "x_f") -> float:
        """Correlation time of a jitter, ``-1 / (fps ln a)`` in [s] (0 for white jitter)."""
        a = getattr(self, f"{which}_ar")
        return 0.0 if a <= 0 else -1.0 / (self.fps * math.log(a))

    def wrong_fraction(self) -> float:
        """Long-run fraction of frames inside a burst of wrong readings (burst_fraction)."""
        return burst_fraction(self.wrong_rate, self.wrong_burst_frames)

    def dropout_fraction(self) -> float:
        """Long-run fraction of frames inside a dropout (burst_fraction; p for 1-frame dropouts)."""
        return burst_fraction(self.dropout_prob, self.dropout_burst_frames)

    def at_fps(self, fps: float) -> "ErrorModel":
        """The same process at another frame rate: same correlation times, same burst durations, same burst
        start rates per second (wrong readings; dropouts longer than a frame); the probability of 1-frame
        dropouts stays per frame."""
        fps = float(fps)
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps = {fps!r}: must be > 0")
        if fps == self.fps:
            return self
        r = self.fps / fps
        d = self.to_dict()
        d.update(x_f_ar=self.x_f_ar ** r, theta_m_ar=self.theta_m_ar ** r,
                 wrong_rate=1.0 - (1.0 - self.wrong_rate) ** r,
                 wrong_burst_frames=max(1, int(round(self.wrong_burst_frames / r))), fps=fps)
        if self.dropout_burst_frames > 1:
            d.update(dropout_prob=1.0 - (1.0 - self.dropout_prob) ** r,
                     dropout_burst_frames=max(1, int(round(self.dropout_burst_frames / r))))
        return ErrorModel(**d)


def _copy_features(f) -> SimpleNamespace:
    out = {}
    for k in _FEATURE_KEYS:
        out[k] = getattr(f, k, math.nan if k not in ("valid", "valid_vp", "valid_left", "valid_right") else False)
    for k in ("vp_px", "left_boundary", "right_boundary", "floor_end_v", "width_m", "recent_width_m", "theta_l",
              "theta_r"):
        if hasattr(f, k):
            out[k] = getattr(f, k)
    out["valid"] = bool(out["valid"])
    for k in ("valid_vp", "valid_left", "valid_right"):
        out[k] = bool(out[k])
    return SimpleNamespace(**out)


def _finite(*v) -> bool:
    try:
        return all(math.isfinite(float(x)) for x in v)
    except (TypeError, ValueError):
        return False


class RealErrorPerception:
    """``perceive(image, t)`` with the errors of :class:`ErrorModel` added; a callable of the same shape.

    Every call draws the same number of random numbers from ``numpy.random.default_rng(seed)`` (whatever the
    input), so the same seed and the same sequence of calls give the same perturbations. The input result is
    never modified: a new ``SimpleNamespace`` with ``features``, ``status``, ``timings_ms`` (and ``error``, what
    was applied to this frame) is returned. When ``perceive`` returns None, None is returned (the draws of the
    frame are still made)."""

    def __init__(self, perceive: Callable, model: ErrorModel, seed: int, fps: float) -> None:
        if not callable(perceive):
            raise ValueError("RealErrorPerception: perceive must be callable")
        if not isinstance(model, ErrorModel):
            raise ValueError(f"RealErrorPerception: model must be an ErrorModel, got {type(model).__name__}")
        self.perceive = perceive
        self.model = model.at_fps(fps)
        self.fps = float(fps)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.frames = 0
        self._e_x = None            # AR(1) states
        self._e_t = None
        self._burst_left = 0        # frames still to come in the current wrong burst
        self._dropout_left = 0      # frames still to come in the current dropout
        self._off_x = 0.0
        self._off_t = 0.0
        self.counts = {"frames": 0, "dropouts": 0, "wrong": 0}

    def _draw(self):
        """One frame of the error process; always 7 draws, in this order."""
        m = self.model
        n = self.rng.standard_normal(2)                 # jitter innovations x_f, θ_m
        u = self.rng.random(5)                          # dropout, burst start, |x off|, |θ off|, signs
        if self._e_x is None:
            self._e_x, self._e_t = m.x_f_sigma * n[0], m.theta_m_sigma * n[1]
        else:
            self._e_x = m.x_f_ar * self._e_x + math.sqrt(1.0 - m.x_f_ar ** 2) * m.x_f_sigma * n[0]
            self._e_t = m.theta_m_ar * self._e_t + math.sqrt(1.0 - m.theta_m_ar ** 2) * m.theta_m_sigma * n[1]
        if self._dropout_left == 0 and u[0] < m.dropout_prob:
            self._dropout_left = int(m.dropout_burst_frames)
        dropout = self._dropout_left > 0
        if dropout:
            self._dropout_left -= 1
        if self._burst_left == 0 and m.wrong_rate > 0 and u[1] < m.wrong_rate:
            self._burst_left = int(m.wrong_burst_frames)
            sign_x = 1.0 if u[4] < 0.5 else -1.0
            sign_t = 1.0 if (u[4] * 2.0) % 1.0 < 0.5 else -1.0   # the second bit of the same uniform
            self._off_x = sign_x * (m.wrong_x_f_min + u[2] * (m.wrong_x_f_max - m.wrong_x_f_min))
            self._off_t = sign_t * (m.wrong_theta_m_min + u[3] * (m.wrong_theta_m_max - m.wrong_theta_m_min))
        wrong = self._burst_left > 0
        if wrong:
            self._burst_left -= 1
        return dropout, wrong

    def __call__(self, image, t):
        res = self.perceive(image, t)
        dropout, wrong = self._draw()
        m = self.model
        self.frames += 1
        if res is None:
            return None
        f_in = getattr(res, "features", None)
        timings = dict(getattr(res, "timings_ms", None) or {})
        status = str(getattr(res, "status", ""))
        applied = {"dropout": False, "wrong": False, "dx_f": 0.0, "dtheta_m": 0.0}
        if f_in is None:
            return SimpleNamespace(features=None, status=status, timings_ms=timings, error=applied)
        f = _copy_features(f_in)
        self.counts["frames"] += 1
        if m.is_none:
            return SimpleNamespace(features=f, status=status, timings_ms=timings, error=applied)
        if f.valid_vp and _finite(f.x_f):
            dx = m.x_f_bias + self._e_x + (self._off_x if wrong else 0.0)
            f.x_f = float(f.x_f) + dx
            applied["dx_f"] = dx
        if (f.valid or f.valid_left or f.valid_right) and _finite(f.theta_m):
            dt = m.theta_m_bias + self._e_t + (self._off_t if wrong else 0.0)
            th = float(f.theta_m) + dt
            f.theta_m = max(-1.5, min(1.5, th))       # a boundary normal angle stays within (-pi/2, pi/2)
            applied["dtheta_m"] = f.theta_m - float(getattr(f_in, "theta_m"))
        if (applied["dx_f"] or applied["dtheta_m"]) and _finite(f.x_f, f.y_f, f.theta_m):
            f.rho_m = line_rho_through(float(f.x_f), float(f.y_f), float(f.theta_m))  # eq (4)
        if wrong and f.valid_vp:
            applied["wrong"] = True
            self.counts["wrong"] += 1
        if dropout and (f.valid or f.valid_vp):
            f.valid = False
            f.valid_vp = False
            f.confidence = 0.0
            status = DROPOUT_STATUS
            applied["dropout"] = True
            self.counts["dropouts"] += 1
        return SimpleNamespace(features=f, status=status, timings_ms=timings, error=applied)


def load_error_model(spec: str) -> ErrorModel:
    """``"none"``: no error; ``"real"``: the fitted model shipped with the package (DEFAULT_PATH); ``"stress"``: the
    first fit, on the pipeline before issue 13, with wrong readings 30-58° off (STRESS_PATH); anything else: the
    path of a YAML model. The value of ``Scenario.perception_error`` and ``evaluate --perception-error``."""
    if spec == "none":
        return ErrorModel.none()
    if spec == "real":
        return ErrorModel.load()
    if spec == "stress":
        return ErrorModel.load(STRESS_PATH)
    if not Path(spec).is_file():
        raise ValueError(f"perception error model {spec!r} is not one of: none, real, stress, nor a YAML file")
    return ErrorModel.load(spec)
