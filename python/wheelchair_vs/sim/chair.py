"""The simulated power wheelchair: a unicycle about the mid-axle (paper §3) with velocity and acceleration
limits, a command latency, and a rectangular footprint for collisions.

State: mid-axle position (x, y) [m] and heading yaw [rad] (left positive) in the corridor's world frame
(``CorridorWorld``: x along the first leg, y left). Each ``step(dt)`` first releases the command sent
``latency_s`` ago, ramps the wheel velocities toward it within the acceleration limits, then integrates
the unicycle exactly (arcs of constant (u, ω) over the step).
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ChairParams", "Chair", "integrate_unicycle"]


@dataclass
class ChairParams:
    length_m: float = 1.1          # footprint along x
    width_m: float = 0.65          # footprint along y
    rear_overhang_m: float = 0.45  # footprint behind the axle (so 0.65 m ahead of it)
    u_max: float = 1.0             # forward speed limit, in [m/s]
    u_min: float = -0.3            # reverse speed limit, in [m/s]
    omega_max: float = 1.2         # turn rate limit, in [rad/s]
    accel_max: float = 1.0         # in [m/s²]
    alpha_max: float = 3.0         # angular acceleration limit, in [rad/s²]
    latency_s: float = 0.1         # command to wheels

    def validate(self) -> None:
        for name in ("length_m", "width_m", "u_max", "omega_max", "accel_max", "alpha_max"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"ChairParams.{name} = {v!r} must be > 0")
        if not (0 <= self.rear_overhang_m < self.length_m):
            raise ValueError(f"ChairParams.rear_overhang_m = {self.rear_overhang_m!r} must lie in [0, length_m)")
        if not (self.u_min <= 0):
            raise ValueError(f"ChairParams.u_min = {self.u_min!r} must be <= 0")
        if not (math.isfinite(self.latency_s) and self.latency_s >= 0):
            raise ValueError(f"ChairParams.latency_s = {self.latency_s!r} must be >= 0")


def integrate_unicycle(x: float, y: float, yaw: float, u: float, omega: float, dt: float):
    """Exact unicycle motion over dt with constant (u, ω): an arc of radius u/ω (a line if ω ≈ 0)."""
    if abs(omega) < 1e-9:
        return x + u * dt * math.cos(yaw), y + u * dt * math.sin(yaw), yaw
    yaw1 = yaw + omega * dt
    r = u / omega
    return x + r * (math.sin(yaw1) - math.sin(yaw)), y - r * (math.cos(yaw1) - math.cos(yaw)), yaw1


class Chair:
    """Mid-axle unicycle with limits and latency. ``command(u, ω, t)`` queues; ``step(t, dt)`` moves."""

    def __init__(self, params: ChairParams | None = None, x: float = 0.0, y: float = 0.0, yaw: float = 0.0):
        self.params = params or ChairParams()
        self.params.validate()
        self.x, self.y, self.yaw = float(x), float(y), float(yaw)
        self.u = 0.0        # current forward velocity, in [m/s]
        self.omega = 0.0    # current angular velocity, in [rad/s]
        self._target = (0.0, 0.0)
        self._queue: collections.deque = collections.deque()

    def command(self, u: float, omega: float, t: float) -> None:
        """Send a velocity command at time t [s]; it reaches the wheels at t + latency."""
        if not (math.isfinite(u) and math.isfinite(omega)):
            u, omega = 0.0, 0.0  # a non-finite command stops the chair
        self._queue.append((t + self.params.latency_s, float(u), float(omega)))

    def step(self, t: float, dt: float) -> None:
        """Advance from t to t + dt [s]."""
        p = self.params
        while self._queue and self._queue[0][0] <= t + 1e-12:
            _, u, w = self._queue.popleft()
            self._target = (min(max(u, p.u_min), p.u_max), min(max(w, -p.omega_max), p.omega_max))
        du = np.clip(self._target[0] - self.u, -p.accel_max * dt, p.accel_max * dt)
        dw = np.clip(self._target[1] - self.omega, -p.alpha_max * dt, p.alpha_max * dt)
        u0, w0 = self.u, self.omega
        self.u, self.omega = float(u0 + du), float(w0 + dw)
        # Mid-point velocities over the step.
        self.x, self.y, self.yaw = integrate_unicycle(self.x, self.y, self.yaw, 0.5 * (u0 + self.u),
                                                      0.5 * (w0 + self.omega), dt)

    def stop(self) -> None:
        self.u = self.omega = 0.0
        self._target = (0.0, 0.0)
        self._queue.clear()

    def footprint(self, spacing_m: float = 0.1) -> np.ndarray:
        """Points on the footprint's outline in the world, (N, 2) [m] (corners included)."""
        p = self.params
        x0, x1 = -p.rear_overhang_m, p.length_m - p.rear_overhang_m
        y0, y1 = -p.width_m / 2, p.width_m / 2
        pts = []
        for (ax, ay), (bx, by) in (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))):
            n = max(1, int(math.ceil(math.hypot(bx - ax, by - ay) / spacing_m)))
            for k in range(n):
                f = k / n
                pts.append((ax + f * (bx - ax), ay + f * (by - ay)))
        local = np.asarray(pts)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.column_stack((self.x + c * local[:, 0] - s * local[:, 1], self.y + s * local[:, 0] + c * local[:, 1]))

    def corners(self) -> np.ndarray:
        """The footprint's four corners in the world, (4, 2) [m], for drawing."""
        p = self.params
        x0, x1 = -p.rear_overhang_m, p.length_m - p.rear_overhang_m
        local = np.array([[x0, -p.width_m / 2], [x1, -p.width_m / 2], [x1, p.width_m / 2], [x0, p.width_m / 2]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.column_stack((self.x + c * local[:, 0] - s * local[:, 1], self.y + s * local[:, 0] + c * local[:, 1]))
