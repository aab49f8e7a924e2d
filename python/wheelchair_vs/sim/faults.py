"""Fault injection for the closed-loop simulator, at the chair's interfaces (issues 6 and 10).

A :class:`Fault` is active over ``[start_s, start_s + duration_s)`` and acts where a real fault would, between
the simulated hardware and the chair's loop (``loop.ChairLoop``):

- ``on_frame(frame)`` → the camera ``Frame`` as the loop receives it, or None (dropped): drop, freeze, blacken,
  saturate or occlude it, or lie in its stamp (a latency spike, a clock that jumps back or forward, a NaN stamp);
- ``stalls_perception(t)``: frames keep arriving but the perception does not return (``stalled_processing``);
- ``on_reading(cmd)`` → the device reading as the loop receives it: frozen (disconnect: no new message), NaN
  (a device fault), or with a stamp skewed by ±1 s against the camera's (``clock_skew``);
- ``on_hand(t, hand, armed)``: the simulated user re-centres the stick once the chair has stopped on its own
  after the fault, which is what the start-up interlock asks of a real user.

``requires_stop`` says whether a safety rule requires the chair to stop while the fault lasts; the others
require the features to be held and then the speed limited.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

__all__ = ["Fault", "FAULTS", "TIMING_FAULTS", "make_fault"]

TIMING_FAULTS = ("clock_jump_back", "clock_jump_forward", "clock_skew", "nan_stamp", "stalled_processing")
FAULTS = ("dropped_frames", "frozen_camera", "black_frames", "saturated_frames", "occluder", "latency_spike",
          "joystick_disconnect", "device_nan") + TIMING_FAULTS

_REQUIRES_STOP = {"dropped_frames", "frozen_camera", "latency_spike", "joystick_disconnect", "device_nan"} | set(
    TIMING_FAULTS)


@dataclass
class Fault:
    name: str
    start_s: float = 4.0        # onset, in [s] of simulated time
    duration_s: float = 1.5     # in [s]
    seed: int = 0
    drop_fraction: float = 0.5  # dropped_frames: share of frames lost before the total outage
    spike_s: float = 0.6        # latency_spike: age of the frames during the spike, in [s]
    jump_back_s: float = 10.0   # clock_jump_back: the camera's stamps jump back this much, in [s]
    jump_forward_s: float = 1e6  # clock_jump_forward: ... ahead, in [s]
    skew_s: float = 1.0         # clock_skew: the joystick's stamps against the camera's, in [s] (sign by seed)

    def __post_init__(self):
        if self.name not in FAULTS:
            raise ValueError(f"fault {self.name!r} must be one of {', '.join(FAULTS)}")
        if not (math.isfinite(self.start_s) and self.start_s >= 0):
            raise ValueError(f"Fault.start_s = {self.start_s!r} must be >= 0")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"Fault.duration_s = {self.duration_s!r} must be > 0")
        self._rng = np.random.default_rng(self.seed)
        self._frozen = None
        self._last_cmd = None

    @property
    def requires_stop(self) -> bool:
        return self.name in _REQUIRES_STOP

    def active(self, t: float) -> bool:
        return self.start_s <= t < self.start_s + self.duration_s

    def ended(self, t: float) -> bool:
        return t >= self.start_s + self.duration_s

    def on_frame(self, frame):
        """The frame as the loop receives it (None: dropped)."""
        if frame is None:
            return None
        t = frame.received
        if not self.active(t):
            self._frozen = frame.image
            return frame
        n = self.name
        image = frame.image
        if n == "dropped_frames":
            # the first half of the window loses drop_fraction of the frames, the second half all of them
            total = t >= self.start_s + 0.5 * self.duration_s
            return None if total or self._rng.random() < self.drop_fraction else frame
        if image is not None:
            if n == "frozen_camera" and self._frozen is not None:
                return replace(frame, image=self._frozen)  # the same pixels, a new stamp and receipt
            if n == "black_frames":
                return replace(frame, image=np.zeros_like(image))
            if n == "saturated_frames":
                return replace(frame, image=np.full_like(image, 255))
            if n == "occluder":
                return replace(frame, image=_occlude(image, t - self.start_s, self.duration_s))
        if n == "latency_spike":
            return replace(frame, stamp=frame.stamp - self.spike_s)  # captured spike_s before it arrived
        if n == "clock_jump_back":
            return replace(frame, stamp=frame.stamp - self.jump_back_s)
        if n == "clock_jump_forward":
            return replace(frame, stamp=frame.stamp + self.jump_forward_s)
        if n == "nan_stamp":
            return replace(frame, stamp=math.nan)
        return frame

    def stalls_perception(self, t: float) -> bool:
        """stalled_processing: the perception takes the frame and does not return while the fault lasts."""
        return self.name == "stalled_processing" and self.active(t)

    def on_reading(self, cmd):
        """The device reading as the loop receives it."""
        t = cmd.received
        if t is None or not self.active(t):
            self._last_cmd = cmd
            return cmd
        if self.name == "joystick_disconnect":
            # no new message: the last reading, with its old receipt time
            return self._last_cmd if self._last_cmd is not None else replace(cmd, state="none")
        if self.name == "device_nan":
            return replace(cmd, u_op=math.nan, omega_op=math.nan)
        if self.name == "clock_skew" and cmd.stamp is not None:
            sign = 1.0 if self.seed % 2 == 0 else -1.0
            return replace(cmd, stamp=cmd.stamp + sign * self.skew_s)
        return cmd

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
