"""The figures of the demo report: the paper-layout figures of the runs (plots.plot_runs: Figs. 12-14 and 17-21)
and a top-down map of the trajectories; and a run as a frame log (the same columns and writer as ``run``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plots import MODE_COLOURS, pyplot, save_figure
from ..plots import plot_runs as plot_run_figures

__all__ = ["plot_runs", "write_log_csv", "MODE_COLOURS"]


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
    and the ROS node, so ``wheelchair-vs plot`` reads it), plus the simulator's own columns (pose, ground truth,
    clearance, render time)."""
    from ..frame_log import COLUMNS, FrameLogger

    keys = list(log.cols.keys())
    with FrameLogger(path, extra_columns=[k for k in keys if k not in COLUMNS]) as out:
        for i in range(len(log.cols["t"])):
            row = {k: float(log.cols[k][i]) for k in keys}
            row.update(status=log.status[i], safety_state=log.safety_state[i])
            out.write(row)
    return Path(path)
