"""A 2-DOF haptic joystick held by the user's hand (paper §3, Fig. 2d, §5.3).

Stick position p = (p_x, p_y) in [-1, 1]²: p_x forward, p_y to the user's RIGHT — the force frame of
``haptic_force.hpp`` (f_x pushes the stick forward, f_y to the right). The stick maps to the user's command

    u_op = u_max p_x,    ω_op = -ω_max p_y      (ω positive to the left)

The hand holds the stick where it wants it (``hand``); a feedback force F [N] moves the stick against the
hand by ``compliance`` [1/N] (full deflection = 1), so haptic guidance changes what the user commands:

    p → clip(hand + compliance F)   with a first-order lag of ``time_constant_s`` (stick + hand dynamics).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["JoystickParams", "HapticJoystick"]


@dataclass
class JoystickParams:
    u_max: float = 0.8             # forward speed at full forward deflection, in [m/s]
    omega_max: float = 0.8         # turn rate at full sideways deflection, in [rad/s]
    compliance: float = 0.15       # stick deflection per newton against the hand, in [1/N]
    time_constant_s: float = 0.05  # stick + hand response, in [s]
    deadzone: float = 0.03         # |p| below this reads as neutral (per axis)

    def validate(self) -> None:
        for name in ("u_max", "omega_max"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"JoystickParams.{name} = {v!r} must be > 0")
        for name in ("compliance", "time_constant_s", "deadzone"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"JoystickParams.{name} = {v!r} must be >= 0")


class HapticJoystick:
    def __init__(self, params: JoystickParams | None = None):
        self.params = params or JoystickParams()
        self.params.validate()
        self.position = np.zeros(2)  # (p_x forward, p_y right), unitless in [-1, 1]

    def update(self, hand, force_n, dt: float) -> np.ndarray:
        """Move the stick for dt [s] given the hand's target position and the device force (f_x, f_y) [N]."""
        p = self.params
        target = np.clip(np.asarray(hand, float) + p.compliance * np.asarray(force_n, float), -1.0, 1.0)
        a = 1.0 if p.time_constant_s <= 0 else 1.0 - math.exp(-dt / p.time_constant_s)
        self.position = self.position + a * (target - self.position)
        return self.position

    def command(self) -> tuple[float, float]:
        """(u_op [m/s], ω_op [rad/s]) of the current stick position."""
        px, py = (0.0 if abs(v) < self.params.deadzone else float(v) for v in self.position)
        return self.params.u_max * px, -self.params.omega_max * py

    @property
    def neutral(self) -> bool:
        return bool(np.all(np.abs(self.position) < self.params.deadzone))
