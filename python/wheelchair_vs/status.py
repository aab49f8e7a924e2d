"""Why the chair does (not) move, in words a user can act on, from the supervisor's state and reasons.

``explain(state, reasons)`` turns ``SafetyOutput`` (``LoopOutput.state``, ``LoopOutput.reasons``: the names of
``safety_supervisor.hpp``'s SafetyReason bits, comma-separated) into one sentence: what holds the chair and
what to do. ``run``'s status line, its summary and the ROS node's ``/diagnostics`` message use it, so the
three say the same thing. ROS-free.
"""
from __future__ import annotations

import math

__all__ = ["explain", "REASONS", "STATES", "StatusLine"]

# What each state means for the user.
STATES = {
    "waiting_for_neutral": "not armed",
    "active": "assisting",
    "degraded": "degraded: slow, no correction",
    "stopping": "stopping",
    "starting": "starting",
    "waiting_for_calibration": "waiting for the camera's calibration",
}

# Reasons in the order a user should act on them (the first present one is named first), with what to do.
REASONS = (
    ("deadman_released", "the dead-man switch is released (press it to drive)"),
    ("stale_frame", "camera stale: no fresh frame within the camera timeout (is the camera running? cable?)"),
    ("frozen_frame", "camera frozen: identical frames (the driver delivers the same image)"),
    ("frame_stamp_fault", "camera stamps inconsistent (backwards, far off the receipt clock or not finite)"),
    ("stale_joystick", "joystick stale: no reading within the device timeout (is the device connected?)"),
    ("joystick_stamp_fault", "joystick stamps inconsistent"),
    ("bad_user_input", "joystick reading not usable (non-finite or out of range)"),
    ("bad_time", "the loop's clock went backwards or is not finite"),
    ("controller_error", "the control law failed on this frame"),
    ("not_armed", "waiting for a neutral stick (release the joystick to centre, then drive)"),
    ("features_unconfirmed", "confirming the corridor: the camera's readings must agree for a moment before "
                             "the chair drives on them (at start-up it does not move until then)"),
    ("feature_conflict", "the camera's corridor contradicts the one held: no correction, crawling until one "
                         "of them is confirmed"),
    ("blind_stop", "corridor not seen for too long: stopped until the camera sees it again"),
    ("features_lost", "corridor not seen for longer than the hold time (walls and floor not found)"),
    ("bad_features", "the corridor features are not usable"),
    ("feature_outlier", "the corridor features jumped (outlier held back)"),
    ("features_held", "corridor features held from the last good frame"),
    ("features_reanchored", "a newly confirmed corridor replaced the one held"),
    ("reversal_blocked", "reversing is blocked"),
    ("neutral_stick", "the stick is neutral"),
    ("limited", "speed limited to the caps"),
)

_KNOWN = frozenset(name for name, _ in REASONS)


def explain(state: str, reasons: str) -> str:
    """One sentence: the state in words, then every reason present, most actionable first."""
    have = {r.strip() for r in (reasons or "").split(",") if r.strip()}
    words = [text for name, text in REASONS if name in have]
    words += sorted(have - _KNOWN)  # a reason this table does not know yet
    head = STATES.get(state, state or "unknown state")
    return head + (": " + "; ".join(words) if words else "")


class StatusLine:
    """``run``'s live status: the state in words, the command and the camera, rewritten in place on a terminal
    (``\\r``) and printed as a new line on a pipe only when the state changes; ``summary()`` counts the ticks
    spent in each explanation, so the end of a run says why the chair did not move."""

    def __init__(self, stream, interval_s: float = 0.5) -> None:
        self.stream = stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.interval_s = interval_s
        self._last_t = -1e9
        self._last_text = None
        self.counts: dict = {}

    def update(self, now: float, state: str, reasons: str, u: float, omega: float, frames: int) -> None:
        text = explain(state, reasons)
        first = text.split("; ")[0]  # the summary counts the state and its most actionable reason
        self.counts[first] = self.counts.get(first, 0) + 1
        if self.tty:
            if now - self._last_t >= self.interval_s or text != self._last_text:
                line = f"{text} | u {u:+.2f} m/s, ω {omega:+.2f} rad/s | {frames} frames"
                self.stream.write("\r" + line[:150].ljust(150))
                self.stream.flush()
                self._last_t = now
        elif text != self._last_text:
            self.stream.write(f"run: {text}\n")
            self.stream.flush()
        self._last_text = text

    def close(self) -> None:
        if self.tty and self._last_text is not None:
            self.stream.write("\n")
            self.stream.flush()

    def summary(self) -> str:
        total = sum(self.counts.values())
        if not total:
            return "no ticks"
        parts = sorted(self.counts.items(), key=lambda kv: -kv[1])
        return "; ".join(f"{100.0 * n / total:.0f} % {text}" for text, n in parts[:4])


def overlay_extras(record: dict) -> dict:
    """The keyword arguments of ``Pipeline.overlay`` for a loop record (``LoopOutput.record``, a log row): the
    weights and the corridor width (its θ_m limits) the supervisor's law used, and the panel's lines — the command
    sent, the force and the state in words."""
    def num(key):
        try:
            return float(record.get(key, float("nan")))
        except (TypeError, ValueError):
            return float("nan")

    lines = [f"u {num('u'):+.2f} m/s  w {num('omega'):+.2f} rad/s  (user {num('u_op'):+.2f}, {num('omega_op'):+.2f})",
             f"force ({num('f_x'):+.2f}, {num('f_y'):+.2f}) N"]
    if math.isfinite(num("law_width_m")):
        lines.append(f"theta_m limits at W {num('law_width_m'):.2f} m")
    state = str(record.get("safety_state", "") or "")
    if state:
        lines.append(explain(state, str(record.get("safety_reasons", "") or ""))[:70])
    return {"h_xf": num("h_xf"), "h_theta": num("h_thetam"), "lines": lines, "corridor_width_m": num("law_width_m")}
