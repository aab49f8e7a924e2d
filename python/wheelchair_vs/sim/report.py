"""Figures and the Markdown report of simulated runs, in the layout of the paper's Figs. 12-14 and 17-21
plus a top-down map of the trajectories; and the video frame (camera view with overlay | top-down view)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_runs", "write_log_csv", "draw_gt_overlay", "MODE_COLOURS"]

MODE_COLOURS = {"manual": "tab:red", "assist": "tab:blue", "assist_haptic": "tab:green"}


def _save_pair(plt, fig, axes, path, paths) -> None:
    """The time axis and legends of a two-row figure, then write `path` (110 dpi), close it, record it."""
    axes[1].set_xlabel("t [s]")
    for a in axes:
        a.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _interval_band(ax, iv, colour="tab:gray"):
    if iv is None:
        return
    ax.axhspan(iv.safe_min, iv.safe_max, color="tab:green", alpha=0.08, lw=0)
    for v, ls in ((iv.min, "-"), (iv.safe_min, "--"), (iv.safe_max, "--"), (iv.max, "-")):
        ax.axhline(v, color=colour, ls=ls, lw=0.8)


def _feature_figure(plt, logs, key, gt_key, h_key, iv_attr, label, path):
    fig, axes = plt.subplots(len(logs), 1, figsize=(10, 2.6 * len(logs)), sharex=True, squeeze=False)
    for ax, log in zip(axes[:, 0], logs):
        c = log.cols
        ax.plot(c["t"], c[key], color="k", lw=1.2, label=f"{label} (measured)")
        ax.plot(c["t"], c[gt_key], color="tab:orange", lw=1.0, ls="--", label=f"{label} (ground truth)")
        _interval_band(ax, getattr(log, iv_attr))
        if iv_attr == "theta_interval" and math.isfinite(log.theta_star):
            ax.axhline(log.theta_star, color="tab:purple", lw=0.8, ls=":", label="θ_m*")
        iv = getattr(log, iv_attr)
        lo, hi = iv.min - 0.25 * (iv.max - iv.min), iv.max + 0.25 * (iv.max - iv.min)
        ax.set_ylim(lo, hi)
        ax.set_ylabel(label)
        ax2 = ax.twinx()
        ax2.fill_between(c["t"], 0, np.nan_to_num(c[h_key]), color="tab:blue", alpha=0.25, step="mid",
                         label=f"h ({label})")
        ax2.set_ylim(0, 1.05)
        ax2.set_ylabel("activation h")
        ax.set_title(f"{log.mode}: {label} with its activation factor h")
        ax.legend(loc="upper left", fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_runs(logs, world, out: Path) -> list[Path]:
    """Writes the figures for a list of runs (one per mode) into `out`; returns their paths."""
    plt = _plt()
    out = Path(out)
    paths = []

    p = out / "fig_xf.png"  # Figs. 12 and 17
    _feature_figure(plt, logs, "x_f", "x_f_gt", "h_xf", "xf_interval", "x_f", p)
    paths.append(p)
    p = out / "fig_theta_m.png"  # Figs. 13 and 18
    _feature_figure(plt, logs, "theta_m", "theta_m_gt", "h_thetam", "theta_interval", "θ_m [rad]", p)
    paths.append(p)

    # Figs. 14 and 20: u vs u_op and ω vs ω_op.
    fig, axes = plt.subplots(len(logs), 2, figsize=(12, 2.5 * len(logs)), sharex=True, squeeze=False)
    for row, log in zip(axes, logs):
        c = log.cols
        row[0].plot(c["t"], c["u_op"], color="tab:orange", lw=1.0, label="u_op (user)")
        row[0].plot(c["t"], c["u"], color="k", lw=1.0, label="u (sent)")
        row[0].set_ylabel("[m/s]")
        row[0].set_title(f"{log.mode}: u and u_op")
        row[1].plot(c["t"], c["omega_op"], color="tab:orange", lw=1.0, label="ω_op (user)")
        row[1].plot(c["t"], c["omega"], color="k", lw=1.0, label="ω (sent)")
        row[1].set_ylabel("[rad/s]")
        row[1].set_title(f"{log.mode}: ω and ω_op")
        for a in row:
            a.legend(loc="upper right", fontsize=7)
    for a in axes[-1]:
        a.set_xlabel("t [s]")
    fig.tight_layout()
    p = out / "fig_velocities.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)

    # Fig. 19: forces on the stick (haptic runs); Fig. 21: corrections u_c, ω_c (assisted runs).
    assisted = [lg for lg in logs if lg.mode != "manual"]
    if assisted:
        fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
        for log in assisted:
            c = log.cols
            col = MODE_COLOURS.get(log.mode, "k")
            axes[0].plot(c["t"], c["f_x"], color=col, lw=1.0, label=f"{log.mode} f_x")
            axes[1].plot(c["t"], c["f_y"], color=col, lw=1.0, label=f"{log.mode} f_y")
        axes[0].set_ylabel("f_x [N] (forward)")
        axes[1].set_ylabel("f_y [N] (right)")
        axes[0].set_title("Force applied on the joystick (Fig. 19); zero without a haptic device")
        _save_pair(plt, fig, axes, out / "fig_forces.png", paths)

        fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
        for log in assisted:
            c = log.cols
            col = MODE_COLOURS.get(log.mode, "k")
            axes[0].plot(c["t"], c["omega_c"], color=col, lw=1.0, label=log.mode)
            axes[1].plot(c["t"], c["u_c"], color=col, lw=1.0, label=log.mode)
        axes[0].set_ylabel("ω_c [rad/s]")
        axes[1].set_ylabel("u_c [m/s]")
        axes[0].set_title("Corrective velocities u_c = -λ J^⊕H e (Fig. 21)")
        _save_pair(plt, fig, axes, out / "fig_corrections.png", paths)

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
    fig.tight_layout()
    p = out / "map.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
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


def draw_gt_overlay(image_gray, gt):
    """BGR copy of a frame with the ground-truth features (CorridorFeatures) drawn (oracle runs: no perception
    overlay)."""
    import cv2

    bgr = cv2.cvtColor(image_gray, cv2.COLOR_GRAY2BGR)
    if gt.valid_vp:
        u, v = int(round(gt.vp_u)), int(round(gt.vp_v))
        cv2.drawMarker(bgr, (u, v), (0, 200, 0), cv2.MARKER_CROSS, 18, 2)
    for seg, col in ((gt.left_boundary, (255, 0, 255)), (gt.right_boundary, (255, 0, 255))):
        if seg is not None:  # [[u1, v1], [u2, v2]], None when not valid
            (u1, v1), (u2, v2) = seg
            cv2.line(bgr, (int(u1), int(v1)), (int(u2), int(v2)), col, 2, cv2.LINE_AA)
    return bgr
