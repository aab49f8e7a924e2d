"""Simulated drivers: where the hand wants the stick, given what the user sees.

Every user is the same driver — keep going at a cruise deflection, steer back toward the corridor's centre
line (heading target -atan(k_lat · lateral offset), turn rate ∝ heading error) after a reaction delay — with
one impairment on top:

- ``ideal``: none.
- ``drifting``: a slow heading bias (the user believes the chair is straighter than it is) and weak centring.
- ``tremor``: a 4–6 Hz oscillation of the hand on the stick.
- ``jerky``: random impulses of the hand sideways (the paper's "joystick jerks", §1), Poisson in time.
- ``inattentive``: visually impaired / inattentive: a long reaction delay, a wide dead zone on the lateral
  error (steers late or not at all) and a small constant heading bias.

All randomness comes from ``numpy.random.default_rng(seed)`` drawn at construction, so a (model, seed) pair
is the same user in every mode. Hand positions are in the joystick frame: (p_x forward, p_y right), [-1, 1].
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Observation", "User", "USER_MODELS", "make_user"]


@dataclass
class Observation:
    """What the user perceives of the chair in the corridor (the true state)."""
    t: float            # in [s]
    lateral_m: float    # chair centre from the leg's centre line, left positive, in [m]
    heading_rad: float  # chair heading minus the leg's direction, left positive, in [rad]


class User:
    """The base driver (``ideal``)."""

    name = "ideal"

    def __init__(self, seed: int = 0, cruise: float = 0.75, k_lat: float = 0.9, k_head: float = 1.6,
                 reaction_s: float = 0.25, omega_max: float = 0.8, horizon_s: float = 300.0):
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.cruise = cruise            # forward deflection, unitless
        self.k_lat = k_lat              # heading target per metre of lateral offset, in [rad/m] (small angles)
        self.k_head = k_head            # turn rate per radian of heading error, in [1/s]
        self.reaction_s = reaction_s    # perception-to-hand delay, in [s]
        self.omega_max = omega_max      # joystick scale, in [rad/s] (to turn a wanted ω into p_y)
        self.horizon_s = horizon_s      # how long impairments are drawn for, in [s]
        self._seen: collections.deque = collections.deque()

    # -- what the user sees, delayed ---------------------------------------------------------------
    def _delayed(self, obs: Observation) -> Observation:
        self._seen.append(obs)
        while len(self._seen) > 1 and self._seen[1].t <= obs.t - self.reaction_s + 1e-9:
            self._seen.popleft()
        return self._seen[0]

    def heading_bias(self, t: float) -> float:
        return 0.0

    def lateral_error(self, lateral_m: float) -> float:
        return lateral_m

    def steer(self, obs: Observation) -> float:
        """Sideways hand position p_y (right positive) of the driver without hand disturbances."""
        lat = self.lateral_error(obs.lateral_m)
        target = -math.atan(self.k_lat * lat)
        heading = obs.heading_rad + self.heading_bias(obs.t)
        omega = self.k_head * (target - heading)
        return float(np.clip(-omega / self.omega_max, -1.0, 1.0))

    def disturbance(self, t: float) -> tuple[float, float]:
        return 0.0, 0.0

    def hand(self, obs: Observation) -> np.ndarray:
        """Where the hand wants the stick at obs.t: (p_x, p_y)."""
        seen = self._delayed(obs)
        dx, dy = self.disturbance(obs.t)
        return np.clip(np.array([self.cruise + dx, self.steer(seen) + dy]), -1.0, 1.0)

    def describe(self) -> str:
        return f"{self.name} (seed {self.seed})"


class DriftingUser(User):
    name = "drifting"

    def __init__(self, seed: int = 0, **kw):
        kw.setdefault("k_lat", 0.3)
        super().__init__(seed, **kw)
        self.bias_amp = float(self.rng.uniform(0.15, 0.25))      # in [rad]
        self.bias_period = float(self.rng.uniform(20.0, 35.0))   # in [s]
        self.bias_phase = float(self.rng.uniform(0, 2 * math.pi))

    def heading_bias(self, t: float) -> float:
        return self.bias_amp * math.sin(2 * math.pi * t / self.bias_period + self.bias_phase)


class TremorUser(User):
    name = "tremor"

    def __init__(self, seed: int = 0, **kw):
        super().__init__(seed, **kw)
        self.freq = float(self.rng.uniform(4.0, 6.0))      # in [Hz]
        self.amp = float(self.rng.uniform(0.2, 0.35))      # sideways deflection
        self.phase = float(self.rng.uniform(0, 2 * math.pi))

    def disturbance(self, t: float) -> tuple[float, float]:
        s = math.sin(2 * math.pi * self.freq * t + self.phase)
        return 0.3 * self.amp * s, self.amp * s


class JerkyUser(User):
    """Random sideways impulses: Poisson times (rate_hz), half-sine pulses of random sign and size."""

    name = "jerky"

    def __init__(self, seed: int = 0, rate_hz: float = 0.2, **kw):
        super().__init__(seed, **kw)
        self.rate_hz = rate_hz
        self.jerks = []  # (start [s], duration [s], amplitude, signed)
        t = float(self.rng.exponential(1.0 / rate_hz))
        while t < self.horizon_s:
            dur = float(self.rng.uniform(0.4, 0.9))
            amp = float(self.rng.uniform(0.6, 1.0)) * (1.0 if self.rng.random() < 0.5 else -1.0)
            self.jerks.append((t, dur, amp))
            t += dur + float(self.rng.exponential(1.0 / rate_hz))

    def disturbance(self, t: float) -> tuple[float, float]:
        for start, dur, amp in self.jerks:
            if start > t:
                break
            if t < start + dur:
                return 0.0, amp * math.sin(math.pi * (t - start) / dur)
        return 0.0, 0.0


class InattentiveUser(User):
    name = "inattentive"

    def __init__(self, seed: int = 0, **kw):
        kw.setdefault("reaction_s", 1.2)
        super().__init__(seed, **kw)
        self.deadzone_m = float(self.rng.uniform(0.3, 0.45))   # lateral error ignored below this, in [m]
        self.bias = float(self.rng.uniform(0.04, 0.08)) * (1.0 if self.rng.random() < 0.5 else -1.0)  # [rad]

    def heading_bias(self, t: float) -> float:
        return self.bias

    def lateral_error(self, lateral_m: float) -> float:
        if abs(lateral_m) < self.deadzone_m:
            return 0.0
        return lateral_m - math.copysign(self.deadzone_m, lateral_m)


USER_MODELS = {cls.name: cls for cls in (User, DriftingUser, TremorUser, JerkyUser, InattentiveUser)}


def make_user(name: str, seed: int, **kw) -> User:
    try:
        cls = USER_MODELS[name]
    except KeyError:
        raise ValueError(f"user model {name!r} must be one of {', '.join(USER_MODELS)}") from None
    return cls(seed, **kw)
