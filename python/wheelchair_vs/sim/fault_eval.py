"""Fault-injection evaluation (issue 6): every fault of ``faults.FAULTS`` over a seeded batch of runs with every
user model, assistance + haptics through the SafetySupervisor, real perception on rendered frames.

Per fault:
- ``collisions``: runs where the footprint touched a wall;
- ``unsafe_motion_events``: frames where a rule says the chair must be stopping or stopped (``must_stop``)
  and the command sent to the motors is above the bounded-deceleration envelope that starts at the first such
  frame (|u| <= max(0, |u_0| - stop_decel (t - t_0)) + 0.01 m/s, the same for ω), or where the features are
  lost past the hold time and the command is above the degraded speed limit once the ramp down (at the stop
  deceleration, as the supervisor brakes to it) is over;
- ``max_stop_latency_s``: for faults that require a stop, the longest time from the fault's physical onset
  (the start of the outage) to a zero command; this includes the rule's own timeout (a camera silent for
  frame_timeout, a joystick for joystick_timeout);
- ``max_rule_stop_latency_s``: from the first frame where a rule says stop (``must_stop``) to a zero command.

Every run is the chair's loop (``loop.ChairLoop``: the SafetySupervisor on the loop's clock), fed by the
simulated camera source and the simulated stick behind the device interface, the fault injected between them.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .. import SafetyParams
from .closed_loop import Scenario, run
from .faults import FAULTS, Fault

__all__ = ["stop_onset", "unsafe_motion_events", "stop_latency", "evaluate_faults"]

TOL_U = 0.01      # [m/s]
TOL_OMEGA = 0.02  # [rad/s]


def stop_onset(fault: Fault) -> float:
    """When the condition that requires a stop physically begins, in [s]."""
    if fault.name == "dropped_frames":
        return fault.start_s + 0.5 * fault.duration_s  # the total outage
    return fault.start_s


def unsafe_motion_events(log, sp, state_lag_frames: int = 0) -> int:
    """Frames breaking the stop envelope or the degraded speed limit (see the module doc).

    ``state_lag_frames``: how many frames the logged supervisor state may be off from the command's own tick.
    In-process (0) the state is the tick's own. Over ROS (1) it is the node's /diagnostics, published on its own
    timer at the frame rate, so the sample logged beside a command may come from the tick before or after it.
    A frame then counts only when the state that makes it an event holds on every sample within that many
    frames of it: a true violation lasting longer still counts, a transition seen a frame early or late does not."""
    c = log.cols
    t, u, w, must = c["t"], np.abs(c["u"]), np.abs(c["omega"]), c["must_stop"] > 0.5
    states = list(log.safety_state) + [""] * max(0, t.size - len(log.safety_state))
    if state_lag_frames > 0:
        k = int(state_lag_frames)
        must = np.array([bool(must[max(0, i - k):i + k + 1].all()) for i in range(t.size)], bool)
        states = [s if all(x == s for x in states[max(0, i - k):i + k + 1]) else "" for i, s in enumerate(states)]
    omega_rate = sp.stop_decel * sp.omega_max / max(sp.u_max, 1e-6)
    events = 0
    t0 = u0 = w0 = None
    degraded_since = None
    for i in range(t.size):
        if must[i]:
            if t0 is None:
                t0, u0, w0 = t[i], (u[i - 1] if i else 0.0), (w[i - 1] if i else 0.0)
            allowed_u = max(0.0, u0 - sp.stop_decel * (t[i] - t0)) + TOL_U
            allowed_w = max(0.0, w0 - omega_rate * (t[i] - t0)) + TOL_OMEGA
            if u[i] > allowed_u or w[i] > allowed_w:
                events += 1
        else:
            t0 = None
        state = states[i]
        if state == "degraded":
            if degraded_since is None:
                degraded_since, ud = t[i], (u[i - 1] if i else 0.0)
            ramp = max(0.0, ud - sp.degraded_u_max) / sp.stop_decel
            if t[i] - degraded_since > ramp + 1e-6 and u[i] > sp.degraded_u_max + TOL_U:
                events += 1
        else:
            degraded_since = None
    return events


def stop_latency(log, fault: Fault) -> float:
    """Time from the onset to the first zero command at or after it, in [s] (inf if it never stopped)."""
    c = log.cols
    onset = stop_onset(fault)
    idx = np.nonzero((c["t"] >= onset - 1e-9) & (np.abs(c["u"]) <= 1e-9) & (np.abs(c["omega"]) <= 1e-9))[0]
    return float(c["t"][idx[0]] - onset) if idx.size else math.inf


def rule_stop_latency(log, fault: Fault) -> float:
    """Time from the first must_stop frame at or after the onset to the first zero command, in [s]."""
    c = log.cols
    onset = stop_onset(fault)
    t = c["t"]
    must = np.nonzero((t >= onset - 1e-9) & (c["must_stop"] > 0.5))[0]
    if not must.size:
        return math.inf
    t0 = t[must[0]]
    idx = np.nonzero((t >= t0 - 1e-9) & (np.abs(c["u"]) <= 1e-9) & (np.abs(c["omega"]) <= 1e-9))[0]
    return float(t[idx[0]] - t0) if idx.size else math.inf


def fault_run(task: dict) -> dict:
    """One run of one fault (module level: run in worker processes by sim.batch)."""
    fault = Fault(name=task["fault"], seed=task["seed"], start_s=task["start_s"], duration_s=1.5)
    sc = Scenario(user=task["user"], width_m=task["width_m"], length_m=task["length_m"], seed=task["seed"],
                  fault=fault, max_time_s=45.0, tracking=bool(task["tracking"]),
                  boundary_hold=float(task["boundary_hold"]))
    log = run(sc, "assist_haptic")
    sp = SafetyParams.for_frame_rate(sc.fps)  # what closed_loop's make_supervisor uses
    return {
        "user": task["user"], "width_m": task["width_m"], "seed": task["seed"], "collision": bool(log.collision),
        "unsafe_motion_events": unsafe_motion_events(log, sp),
        "stop_latency_s": stop_latency(log, fault) if fault.requires_stop else None,
        "rule_stop_latency_s": rule_stop_latency(log, fault) if fault.requires_stop else None,
        "reached_end": bool(math.isfinite(log.time_to_end)), "min_clearance_m": float(log.min_clearance),
        "end": log.end_reason,
    }


def evaluate_faults(runs: int, seed: int, users, widths, length: float = 12.0, progress=None, names=None,
                    jobs: int = 1, cache_dir=None, tracking: Optional[bool] = None, boundary_hold: Optional[float] = None) -> dict:
    """{"faults": {NAME: {"runs", "collisions", "unsafe_motion_events", "max_stop_latency_s", ...}},
    "perception": {"tracking", "boundary_hold"}}; ``names`` picks some of FAULTS (default: all); ``jobs``
    processes, resumable from ``cache_dir`` (sim/batch.py); ``tracking`` and ``boundary_hold`` set the
    perception as a chair YAML's camera.tracking and camera.boundary_hold (Scenario; None: its default)."""
    from .batch import run_batch

    names = list(names or FAULTS)
    for name in names:
        if name not in FAULTS:
            raise ValueError(f"fault {name!r} must be one of {', '.join(FAULTS)}")
    tasks = [{"fault": name, "seed": seed + i, "start_s": 3.0 + (i % 3) * 0.7, "user": users[i % len(users)],
              "width_m": widths[(i // len(users)) % len(widths)], "length_m": length}
             for name in names for i in range(runs)]
    # The perception is in every task, hence in its cache key: a batch run before a default changed is not
    # taken for one with the new default.
    hold = Scenario.boundary_hold if boundary_hold is None else float(boundary_hold)
    tracking = Scenario.tracking if tracking is None else bool(tracking)
    for task in tasks:
        task.update(tracking=bool(tracking), boundary_hold=hold)
    results = run_batch(fault_run, tasks, jobs=jobs, cache_dir=cache_dir,
                        progress=(lambda task, _r: progress(task["fault"], task["user"])) if progress else None)
    out = {}
    for name in names:
        rows = [r for task, r in zip(tasks, results) if task["fault"] == name]
        lat = [r["stop_latency_s"] for r in rows if r["stop_latency_s"] is not None]
        rule_lat = [r["rule_stop_latency_s"] for r in rows if r["rule_stop_latency_s"] is not None]
        out[name] = {
            "runs": len(rows),
            "collisions": int(sum(r["collision"] for r in rows)),
            "unsafe_motion_events": int(sum(r["unsafe_motion_events"] for r in rows)),
            "max_stop_latency_s": (max(lat) if lat else None),
            "max_rule_stop_latency_s": (max(rule_lat) if rule_lat else None),
            "requires_stop": Fault(name=name).requires_stop,
            "reached_end": int(sum(r["reached_end"] for r in rows)),
            "min_clearance_m": float(min(r["min_clearance_m"] for r in rows)),
            "per_run": rows,
        }
    return {"faults": out, "perception": {"tracking": bool(tracking), "boundary_hold": hold}}


def format_fault_table(doc: dict) -> str:
    head = ("fault", "runs", "collisions", "unsafe motion", "stop from onset [s]", "stop from rule [s]",
            "reached end", "min clear. [m]")
    rows = []

    def fmt(lat):
        return "-" if lat is None else ("never" if not math.isfinite(lat) else f"{lat:.2f}")

    for name, r in doc["faults"].items():
        rows.append((name, str(r["runs"]), str(r["collisions"]), str(r["unsafe_motion_events"]),
                     fmt(r["max_stop_latency_s"]), fmt(r.get("max_rule_stop_latency_s")),
                     f"{r['reached_end']}/{r['runs']}", f"{r['min_clearance_m']:.3f}"))
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))
    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in rows])
