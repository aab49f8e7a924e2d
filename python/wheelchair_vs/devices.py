"""Joystick / haptic devices: one interface to read the user's command (u_op, ω_op) and apply a force.

- ``ros.devices.JoyDevice``: a plain joystick through ``sensor_msgs/Joy`` (the paper's "traditional joystick"):
  ``axes[1]`` forward, ``axes[0]`` turn, +1 = full forward / full left, scaled by the maximum speeds. No force.
- ``ros.devices.OmniDevice``: a Phantom Omni / Geomagic Touch through the ROS 1 driver (``omni_common``):
  ``<name>/pose`` (PoseStamped) and ``<name>/button`` in, ``<name>/force_feedback`` (omni_msgs/OmniFeedback)
  out. Stylus displacement from a neutral point → (u_op, ω_op) with a dead zone; the force (f_x, f_y) of
  eq (14) → device axes, capped.
- :class:`SimulatedJoystickDevice`: the simulator's joystick behind the same interface.
- :class:`ConstantDevice`: a fixed command (offline replay without a joystick).

Every device gives its newest reading with ``latest()``: the command, the device's own stamp and the time the
loop received it (``received``, on the loop's monotonic clock), and whether its dead-man switch is held
(``enabled``). Whether that reading is fresh enough to drive is the SafetySupervisor's decision (the one loop,
``loop.py``), not the device's. ``read()`` adds a ``stale`` state after ``timeout`` for diagnostics only.
A non-finite value from a device is a **fault** reading (neutral, logged).

The mappings are plain functions (:func:`joy_to_command`, :func:`stylus_to_command`, :func:`force_to_device`),
ROS-free and testable; the ROS transports of the Joy and the Omni live in ``ros/devices.py``.
"""
from __future__ import annotations

import logging
import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

log = logging.getLogger("wheelchair_vs.devices")

OK, STALE, FAULT, NONE = "ok", "stale", "fault", "none"  # UserCommand.state


@dataclass
class UserCommand:
    u_op: float = 0.0        # user's forward velocity, in [m/s]
    omega_op: float = 0.0    # user's angular velocity, positive to the left, in [rad/s]
    stamp: float = 0.0       # time of the device message this came from, in [s] (0 when none)
    state: str = NONE        # "ok", "stale" (timed out), "fault" (non-finite input), "none" (nothing yet)
    buttons: tuple = ()      # device buttons, when it has any
    detail: str = ""         # why the state is not ok
    received: Optional[float] = None  # when the loop received it, loop clock (time.monotonic), in [s]
    enabled: bool = True     # the dead-man switch is held (True for a device without one)

    @property
    def ok(self) -> bool:
        return self.state == OK

    @property
    def neutral(self) -> bool:
        """No motion requested: the stick is centred, or the device is stale / faulty / silent."""
        return self.state != OK or (self.u_op == 0.0 and self.omega_op == 0.0)


@dataclass
class AxisScaling:
    """Dead zone and scaling from a normalized deflection in [-1, 1] to a command."""

    max_u: float = 0.5          # forward speed at full deflection, in [m/s]
    max_omega: float = 0.8      # angular speed at full deflection, in [rad/s]
    deadzone: float = 0.05      # deflection treated as neutral, normalized in [0, 1)
    allow_reverse: bool = True  # full backward deflection gives -max_u (False: clamp at 0)

    def validate(self) -> None:
        for name in ("max_u", "max_omega"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        if not (math.isfinite(self.deadzone) and 0 <= self.deadzone < 1):
            raise ValueError(f"deadzone must be in [0, 1), got {self.deadzone}")


def apply_deadzone(x: float, deadzone: float) -> float:
    """Deflection in [-1, 1] → [-1, 1], 0 inside the dead zone, continuous at its edge, saturated at ±1."""
    a = abs(x)
    if a <= deadzone:
        return 0.0
    return math.copysign(min(1.0, (a - deadzone) / (1.0 - deadzone)), x)


def _finite(values) -> bool:
    return all(math.isfinite(float(v)) for v in values)


def joy_to_command(axes: Sequence[float], scaling: AxisScaling, forward_axis: int = 1,
                   turn_axis: int = 0) -> tuple:
    """``sensor_msgs/Joy`` axes → (u_op, ω_op): +1 on ``forward_axis`` = full forward, +1 on ``turn_axis`` =
    full left. Raises ValueError on non-finite or missing axes."""
    if len(axes) <= max(forward_axis, turn_axis):
        raise ValueError(f"Joy message has {len(axes)} axes, needs index {max(forward_axis, turn_axis)}")
    fwd, turn = float(axes[forward_axis]), float(axes[turn_axis])
    if not _finite((fwd, turn)):
        raise ValueError(f"non-finite joystick axes: forward {fwd}, turn {turn}")
    n_fwd = apply_deadzone(max(-1.0, min(1.0, fwd)), scaling.deadzone)
    n_turn = apply_deadzone(max(-1.0, min(1.0, turn)), scaling.deadzone)
    if not scaling.allow_reverse:
        n_fwd = max(0.0, n_fwd)
    return n_fwd * scaling.max_u, n_turn * scaling.max_omega


# Device axes are named "x", "-x", "y", "-y", "z", "-z" in the driver's frame (Omni / "sensable" frame:
# x to the user's right, y up, z toward the user).
def _axis_vector(name: str) -> np.ndarray:
    name = name.strip().lower()
    sign = -1.0 if name.startswith("-") else 1.0
    key = name.lstrip("+-")
    if key not in ("x", "y", "z"):
        raise ValueError(f"device axis must be one of x, -x, y, -y, z, -z; got {name!r}")
    v = np.zeros(3)
    v["xyz".index(key)] = sign
    return v


@dataclass
class OmniMapping:
    """How the Omni's stylus maps to (u_op, ω_op) and (f_x, f_y) to its motors.

    Defaults: pushing the stylus away from the user (-z) drives forward, moving it left (-x) turns left.
    The force frame of the paper's Fig. 2d as the core fixes it (haptic_force.hpp): f_x pushes the stick
    FORWARD (more u), f_y pushes it to the user's RIGHT (a right turn, ω < 0). Both go out on the same device
    axes as the command: f_x along ``forward_axis``, f_y against ``left_axis``.
    """

    forward_axis: str = "-z"               # device axis that commands forward speed
    left_axis: str = "-x"                  # device axis that commands a left turn (ω > 0)
    neutral: tuple = (0.0, 0.0, 0.0)       # stylus position at rest, in the pose's units (see position_scale)
    position_scale: float = 1.0            # pose units → metres (0.001 if the driver publishes mm)
    full_deflection: float = 0.04          # stylus displacement for a full command, in [m]
    deadzone: float = 0.004                # displacement treated as neutral, in [m]
    max_force: float = 2.31                # cap on the force magnitude sent, in [N] (α f_max of the paper)
    lock_position_scale: float = 1000.0    # metres → units of OmniFeedback.position (the driver works in mm)

    def validate(self) -> None:
        for name in ("forward_axis", "left_axis"):
            try:
                _axis_vector(getattr(self, name))
            except ValueError as exc:
                raise ValueError(f"{name}: {exc}") from None
        if _axis_vector(self.forward_axis).dot(_axis_vector(self.left_axis)) != 0:
            raise ValueError(f"forward_axis {self.forward_axis!r} and left_axis {self.left_axis!r} must differ")
        if len(self.neutral) != 3 or not _finite(self.neutral):
            raise ValueError(f"neutral must be 3 finite numbers, got {self.neutral}")
        for name in ("position_scale", "full_deflection", "max_force", "lock_position_scale"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        if not (math.isfinite(self.deadzone) and 0 <= self.deadzone < self.full_deflection):
            raise ValueError(f"deadzone must be in [0, full_deflection={self.full_deflection}), got {self.deadzone}")


def stylus_to_command(position: Sequence[float], mapping: OmniMapping, scaling: AxisScaling) -> tuple:
    """Stylus position (driver frame and units) → (u_op, ω_op). Raises ValueError on non-finite input."""
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"non-finite or malformed stylus position {list(p.ravel())}")
    d = (p - np.asarray(mapping.neutral, dtype=float)) * mapping.position_scale  # in [m]
    ratio = mapping.deadzone / mapping.full_deflection
    fwd = float(d.dot(_axis_vector(mapping.forward_axis))) / mapping.full_deflection
    left = float(d.dot(_axis_vector(mapping.left_axis))) / mapping.full_deflection
    n_fwd = apply_deadzone(max(-1.0, min(1.0, fwd)), ratio)
    n_left = apply_deadzone(max(-1.0, min(1.0, left)), ratio)
    if not scaling.allow_reverse:
        n_fwd = max(0.0, n_fwd)
    return n_fwd * scaling.max_u, n_left * scaling.max_omega


def force_to_device(fx: float, fy: float, mapping: OmniMapping) -> np.ndarray:
    """Force (f_x forward, f_y to the user's right) of eq (14) → a 3-vector in the device frame, its
    magnitude capped at ``max_force``.
    Non-finite input gives zero force (a fault, logged by the caller)."""
    if not _finite((fx, fy)):
        return np.zeros(3)
    f = float(fx) * _axis_vector(mapping.forward_axis) - float(fy) * _axis_vector(mapping.left_axis)
    norm = float(np.linalg.norm(f))
    if norm > mapping.max_force:
        f *= mapping.max_force / norm
    return f


# --------------------------------------------------------------------------------------------------------------
class InputDevice:
    """Base: ``read(now)`` → :class:`UserCommand`; ``apply_force(fx, fy)``; ``close()``."""

    has_force = False

    def __init__(self, timeout: float, clock: Callable[[], float] = time.monotonic) -> None:
        if not (math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"device timeout must be finite and > 0 s, got {timeout}")
        self.timeout = float(timeout)    # in [s], for read()'s diagnostic state only
        self.clock = clock               # the loop's clock, in [s]
        self._lock = threading.Lock()
        self._cmd = UserCommand()        # last decoded command
        self._received = None            # wall time of the last message, in [s]
        self.faults = 0                  # count of non-finite / malformed messages
        self.message_times = deque(maxlen=500)  # wall times of the recent messages, in [s]

    def message_rate(self, now: Optional[float] = None, window: float = 2.0) -> float:
        """Messages per second over the last ``window`` seconds, in [Hz]."""
        now = self.clock() if now is None else now
        recent = [t for t in list(self.message_times) if now - t <= window]
        if len(recent) < 2:
            return 0.0
        return (len(recent) - 1) / max(now - recent[0], recent[-1] - recent[0])

    def _set(self, u: float, omega: float, stamp, buttons: tuple = (), enabled: bool = True) -> None:
        with self._lock:
            self._received = self.clock()
            self._cmd = UserCommand(u, omega, stamp, OK, buttons, received=self._received, enabled=enabled)
            self.message_times.append(self._received)

    def _fault(self, detail: str, stamp=None) -> None:
        self.faults += 1
        log.error("device fault (treated as neutral): %s", detail)
        with self._lock:
            self._received = self.clock()
            self._cmd = UserCommand(0.0, 0.0, stamp, FAULT, self._cmd.buttons, detail, received=self._received)
            self.message_times.append(self._received)

    def latest(self) -> UserCommand:
        """The newest reading as it came, with its receipt time; state "none" before the first message."""
        with self._lock:
            if self._received is None:
                return UserCommand(state=NONE, detail="no message yet")
            return self._cmd

    def read(self, now: Optional[float] = None) -> UserCommand:
        """For diagnostics: the newest reading; neutral with state "stale" when older than the timeout."""
        now = self.clock() if now is None else now
        with self._lock:
            cmd, received = self._cmd, self._received
        if received is None:
            return UserCommand(state=NONE, detail="no message yet")
        age = now - received
        if age > self.timeout:
            return UserCommand(0.0, 0.0, cmd.stamp, STALE, cmd.buttons,
                               f"last message {age:.3f} s ago (timeout {self.timeout:.3f} s)")
        return cmd

    def apply_force(self, fx: float, fy: float) -> None:
        """Send the force (f_x, f_y), in [N]. Devices without motors ignore it."""

    def close(self) -> None:
        pass


class ConstantDevice(InputDevice):
    """A fixed user command, never stale (offline replay of a source without a joystick)."""

    def __init__(self, u_op: float = 0.3, omega_op: float = 0.0, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(timeout=1.0, clock=clock)
        if not _finite((u_op, omega_op)):
            raise ValueError(f"constant command must be finite, got u_op={u_op}, omega_op={omega_op}")
        self.u_op, self.omega_op = float(u_op), float(omega_op)

    def read(self, now: Optional[float] = None) -> UserCommand:
        now = self.clock() if now is None else now
        return UserCommand(self.u_op, self.omega_op, None, OK, received=now)

    def latest(self) -> UserCommand:
        return self.read()


class SimulatedJoystickDevice(InputDevice):
    """The simulator's haptic joystick (``wheelchair_vs.sim.joystick.HapticJoystick``) behind the device interface.

    ``hand(t)`` gives where the user's hand wants the stick, (p_x forward, p_y right) in [-1, 1] (for example a
    ``sim.users.User``'s ``hand`` fed with the observation at t); each ``read`` moves the stick toward it for the
    elapsed simulated time under the last force sent with ``apply_force`` — so the guidance force changes what
    the user commands (§5.3). Without ``hand`` the stick is read where it is. ``clock`` gives the simulated
    time, in [s]. A non-finite hand, force or command is a fault (neutral), like any device.
    """

    has_force = True

    def __init__(self, joystick, hand: Optional[Callable[[float], Sequence[float]]] = None,
                 clock: Callable[[], float] = time.monotonic, timeout: float = 0.2) -> None:
        super().__init__(timeout, clock)
        self.joystick = joystick
        self.hand = hand
        self.force = (0.0, 0.0)          # last force applied, force frame, in [N]
        self._last_t: Optional[float] = None

    def read(self, now: Optional[float] = None) -> UserCommand:
        t = self.clock() if now is None else now
        try:
            if self.hand is not None:
                target = [float(v) for v in self.hand(t)]
                if not _finite(target):
                    raise ValueError(f"non-finite hand position {target}")
                dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
                self.joystick.update(target, self.force, dt)
            self._last_t = t
            u, omega = (float(v) for v in self.joystick.command())
            if not _finite((u, omega)):
                raise ValueError(f"non-finite command ({u}, {omega})")
        except Exception as exc:
            self._fault(f"simulated joystick: {exc}", t)
            return UserCommand(state=FAULT, stamp=t, detail=str(exc), received=t)
        return UserCommand(u, omega, t, OK, received=t)

    def latest(self) -> UserCommand:
        """The stick as it is now, sampled (and stamped) on the simulated clock."""
        return self.read()

    def apply_force(self, fx: float, fy: float) -> None:
        self.force = (float(fx), float(fy)) if _finite((fx, fy)) else (0.0, 0.0)
