"""Fault injection for the closed-loop simulator (issue 6).

A :class:`Fault` is active over ``[start_s, start_s + duration_s)`` and acts at three points of each frame of
``closed_loop.run``:

- ``on_frame(k, t, image)`` → ``(image or None, capture_time)``: drop, freeze, blacken, saturate or occlude the
  rendered frame, or stamp it late (latency spike);
- ``on_joystick(t, u_op, omega_op, joystick_t)`` → the user's command as the loop receives it: frozen
  (disconnect: no new message, the last reading stale) or NaN (a device fault);
- ``on_hand(t, hand, armed)``: the simulated user re-centres the stick once the chair has stopped on its own
  after the fault, which is what the start-up interlock asks of a real user.

``requires_stop`` says whether a safety rule requires the chair to stop while the fault lasts (stale camera or
joystick, device fault); the other faults require the features to be held and then the speed limited.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Fault", "FAULTS", "make_fault"]

FAULTS = ("dropped_frames", "frozen_camera", "black_frames", "saturated_frames", "occluder", "latency_spike",
          "joystick_disconnect", "device_nan")

_REQUIRES_STOP = {"dropped_frames", "frozen_camera", "latency_spike", "joystick_disconnect", "device_nan"}


@dataclass
class Fault:
    name: str
    start_s: float = 4.0        # onset, in [s] of simulated time
    duration_s: float = 1.5     # in [s]
    seed: int = 0
    drop_fraction: float = 0.5  # dropped_frames: share of frames lost before the total outage
    spike_s: float = 0.6        # latency_spike: age of the frames during the spike, in [s]

    def __post_init__(self):
        if self.name not in FAULTS:
            raise ValueError(f"fault {self.name!r} must be one of {', '.join(FAULTS)}")
        if not (math.isfinite(self.start_s) and self.start_s >= 0):
            raise ValueError(f"Fault.start_s = {self.start_s!r} must be >= 0")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"Fault.duration_s = {self.duration_s!r} must be > 0")
        self._rng = np.random.default_rng(self.seed)
        self._frozen = None
        self._last_cmd = (0.0, 0.0)

    @property
    def requires_stop(self) -> bool:
        return self.name in _REQUIRES_STOP

    def active(self, t: float) -> bool:
        return self.start_s <= t < self.start_s + self.duration_s

    def ended(self, t: float) -> bool:
        return t >= self.start_s + self.duration_s

    def on_frame(self, k: int, t: float, image):
        """The frame as the loop receives it: (image or None when dropped, capture time [s])."""
        if not self.active(t):
            self._frozen = None if image is None else image
            return image, t
        n = self.name
        if n == "dropped_frames":
            # the first half of the window loses drop_fraction of the frames, the second half all of them
            total = t >= self.start_s + 0.5 * self.duration_s
            return (None, t) if total or self._rng.random() < self.drop_fraction else (image, t)
        if n == "frozen_camera":
            return (self._frozen if self._frozen is not None else image), t
        if n == "black_frames":
            return np.zeros_like(image), t
        if n == "saturated_frames":
            return np.full_like(image, 255), t
        if n == "occluder":
            return _occlude(image, t - self.start_s, self.duration_s), t
        if n == "latency_spike":
            return image, t - self.spike_s
        self._frozen = image
        return image, t

    def on_joystick(self, t: float, u_op: float, omega_op: float, joystick_t: float):
        """(u_op, omega_op, joystick_t) as the loop receives them."""
        if not self.active(t):
            self._last_cmd = (u_op, omega_op)
            return u_op, omega_op, joystick_t
        if self.name == "joystick_disconnect":
            if not hasattr(self, "_t_lost"):
                self._t_lost = joystick_t
            return self._last_cmd[0], self._last_cmd[1], self._t_lost  # stale: last reading, old stamp
        if self.name == "device_nan":
            return math.nan, math.nan, joystick_t
        return u_op, omega_op, joystick_t

    def on_hand(self, t: float, hand, armed: bool):
        """After the fault, a user whose chair stopped lets the stick return to neutral, then drives on."""
        if self.ended(t) and not armed:
            return np.zeros(2)
        return hand


def _occlude(image, tau: float, duration: float):
    """A person crossing close in front of the camera: a dark, roughly textured body-shaped blob sweeping
    across the image, covering up to about 45 % of it."""
    out = image.copy()
    h, w = out.shape[:2]
    cx = int(w * (0.1 + 0.8 * min(max(tau / duration, 0.0), 1.0)))
    half = int(0.22 * w)
    x0, x1 = max(0, cx - half), min(w, cx + half)
    ys = np.arange(h)[:, None]
    xs = np.arange(x0, x1)[None, :]
    body = ((xs - cx) / half) ** 2 + ((ys - 0.62 * h) / (0.62 * h)) ** 2 <= 1.0
    head = ((xs - cx) / (0.35 * half)) ** 2 + ((ys - 0.12 * h) / (0.1 * h)) ** 2 <= 1.0
    mask = body | head
    shade = (40 + 25 * np.sin(ys / 9.0 + xs / 13.0)).astype(out.dtype)
    region = out[:, x0:x1]
    if region.ndim == 3:
        region[mask] = shade[mask][:, None] if shade.shape == mask.shape else 40
    else:
        region[mask] = np.broadcast_to(shade, mask.shape)[mask]
    return out


def make_fault(name: str, seed: int = 0, **kw) -> Fault:
    return Fault(name=name, seed=seed, **kw)
