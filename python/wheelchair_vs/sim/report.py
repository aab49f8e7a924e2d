"""The figures of the demo report: the paper-layout figures of the runs (plots.plot_runs: Figs. 12-14 and 17-21)
and a top-down map of the trajectories; and a run as a frame log (the same columns and writer as ``run``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plots import MODE_COLOURS, pyplot, save_figure
from ..plots import plot_runs as plot_run_figures

__all__ = ["plot_runs", "write_log_csv", "MODE_COLOURS"]

# ChairLoop's record beyond frame_log.COLUMNS (loop.ChairLoop._record; the ROS node logs the first four too).
CHAIR_EXTRA_COLUMNS = ("frame_freshness", "joystick_freshness", "joystick_age_s", "new_frame", "odom_used")


def plot_runs(logs, world, out: Path) -> list[Path]:
    """Writes the figures for a list of runs (one per mode) into `out`: plots.plot_runs's, then the map; returns
    their paths."""
    plt = pyplot()
    out = Path(out)
    paths = plot_run_figures(logs, out)

    # Top-down map of the trajectories.
    fig, ax = plt.subplots(figsize=(14, 3.4))
    for seg in world.wall_segments():
        ax.plot([seg[0], seg[2]], [seg[1], seg[3]], color="k", lw=2)
    for log in logs:
        col = MODE_COLOURS.get(log.mode, "k")
        tr = log.trajectory
        if len(tr):
            ax.plot(tr[:, 1], tr[:, 2], color=col, lw=1.4, label=f"{log.mode}" + (" (collision)" if log.collision else ""))
            # footprint outlines every 2 s and at the end
            from .chair import Chair

            ch = Chair(log.scenario.chair)
            step = max(1, int(2.0 * log.scenario.physics_hz))
            idx = list(range(0, len(tr), step)) + [len(tr) - 1]
            for i in idx:
                ch.x, ch.y, ch.yaw = tr[i, 1], tr[i, 2], tr[i, 3]
                cr = np.vstack([ch.corners(), ch.corners()[:1]])
                ax.plot(cr[:, 0], cr[:, 1], color=col, lw=0.6, alpha=0.6)
        if log.collision and log.collision_point is not None:
            ax.plot(*log.collision_point, marker="x", color=col, ms=12, mew=3)
    ax.set_xlabel("x along the corridor [m]")
    ax.set_ylabel("y [m] (left +)")
    ax.set_title("Top-down: mid-axle trajectories and footprints every 2 s (lateral axis stretched)")
    ax.legend(loc="upper right", fontsize=8)
    w = world.spec.width
    ax.set_ylim(-w / 2 - 0.2, w / 2 + 0.2)
    save_figure(plt, fig, out / "map.png", paths, dpi=110)
    return paths


def write_log_csv(log, path: Path) -> Path:
    """A simulated run as the chair's frame log (frame_log.FrameLogger: the same columns and writer as ``run``
    and the ROS node, so ``wheelchair-vs plot`` and a chair log's readers read it), plus the simulator's own
    columns (pose, ground truth, clearance, render time).

    Every frame-log column is ChairLoop's record of that frame (``RunLog.chair_records``: stamp, vanishing
    point, validity flags, frame_rival, the supervisor's gate and reasons, latency, per-stage ``ms_*`` and the
    node's freshness columns), but for what the simulated chair did, which the RunLog holds: the command
    applied (u, omega; in manual mode the stick's), the force applied (0 without haptics), the correction
    applied and the status (``no_new_frame`` between frames). In manual mode nothing of the loop drives the
    chair, so its supervisor columns (safety_state, gate, safety_reasons) are empty; the law's own columns
    (h, u_law, omega_law) still say what it computed."""
    from ..frame_log import COLUMNS, FrameLogger

    keys = list(log.cols.keys())
    n = len(log.cols["t"])
    records = list(getattr(log, "chair_records", ()))
    records = records if len(records) == n else [{}] * n  # a RunLog built by hand: the simulator's columns only
    chair_extra = [k for k in CHAIR_EXTRA_COLUMNS if n and k in records[0]]
    manual = log.mode == "manual"
    with FrameLogger(path, extra_columns=chair_extra + [k for k in keys if k not in COLUMNS]) as out:
        for i in range(n):
            row = {k: v for k, v in records[i].items() if k in COLUMNS or k in chair_extra or k.startswith("ms_")}
            row.update({k: float(log.cols[k][i]) for k in keys})
            row.update(status=log.status[i], safety_state=log.safety_state[i])
            if manual:
                row.update(gate="", safety_reasons="")
            out.write(row)
    return Path(path)
