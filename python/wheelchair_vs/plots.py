"""The paper-layout figures, in one module (matplotlib, Agg backend, no display needed).

From one frame log (:func:`plot_log`, :func:`plot_records`: ``replay`` and ``plot``):

- ``features.png``: x_f with h_xf and θ_m with h_θm (the paper's Figs. 17-18: feature on the left axis, its
  activation weight on the right axis, the safe and tolerated bounds as horizontal lines when given);
- ``force.png``: f_x and f_y (Fig. 19);
- ``velocities.png``: u_op vs u and ω_op vs ω (Fig. 20), and what the chair sent (chair_u, chair_omega) in a replay
  of a bag the chair wrote;
- ``correction.png``: u_c and ω_c (Fig. 21).

From simulated runs, one row or one line per mode (:func:`plot_runs`; the demo report, sim/report.py, adds
its top-down map):

- ``fig_xf.png``, ``fig_theta_m.png``: the feature measured and its ground truth, the intervals and the
  activation h (Figs. 12-13 and 17-18);
- ``fig_velocities.png``: u vs u_op and ω vs ω_op (Figs. 14 and 20);
- ``fig_forces.png``: the force on the stick (Fig. 19); ``fig_corrections.png``: u_c and ω_c (Fig. 21).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .frame_log import read_log

MODE_COLOURS = {"manual": "tab:red", "assist": "tab:blue", "assist_haptic": "tab:green"}


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _col(log: Dict[str, np.ndarray], name: str, n: int) -> np.ndarray:
    v = log.get(name)
    if v is None or v.dtype.kind not in "fiu":
        return np.full(n, np.nan)
    return v.astype(float)


def plot_log(log_path, out_dir, bounds: Optional[dict] = None) -> List[Path]:
    """Writes the four figures into ``out_dir`` and returns their paths. ``bounds`` may hold
    ``{"x_f": (min, safe_min, safe_max, max), "theta_m": (...)}`` to draw the intervals."""
    log = read_log(log_path)
    return plot_records(log, out_dir, bounds=bounds, title=Path(log_path).name)


def save_figure(plt, fig, path: Path, paths: List[Path], dpi: int = 100) -> None:
    """Lay the figure out, write `path`, close the figure, record the path."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    paths.append(path)


def _save(plt, fig, axes, path: Path, paths: List[Path]) -> None:
    """Grid and legend on each of `axes`, then write `path` (100 dpi)."""
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend()
    save_figure(plt, fig, path, paths)


def plot_records(log: Dict[str, np.ndarray], out_dir, bounds: Optional[dict] = None,
                 title: str = "") -> List[Path]:
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = log["t"].astype(float)
    n = len(t)
    bounds = bounds or {}
    paths = []

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, feat, weight, label, wlabel in ((axes[0], "x_f", "h_xf", "$x_f$", "$h_{x_f}$"),
                                            (axes[1], "theta_m", "h_thetam", r"$\theta_m$ [rad]",
                                             r"$h_{\theta_m}$")):
        ax.plot(t, _col(log, feat, n), "b-", lw=1.2, label=label)
        for b in bounds.get(feat, ()):
            ax.axhline(b, color="gray", ls="--", lw=0.8)
        ax.set_ylabel(label, color="b")
        ax.grid(True, alpha=0.3)
        ax2 = ax.twinx()
        ax2.plot(t, _col(log, weight, n), "r-", lw=1.0, label=wlabel)
        ax2.set_ylim(-0.05, 1.05)
        ax2.set_ylabel(wlabel, color="r")
    axes[0].set_title(f"Visual features and activation (Figs. 17-18) {title}".strip())
    axes[1].set_xlabel("t [s]")
    save_figure(plt, fig, out / "features.png", paths)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, _col(log, "f_x", n), label="$f_x$")
    ax.plot(t, _col(log, "f_y", n), label="$f_y$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.set_title("Force on the haptic device (Fig. 19)")
    _save(plt, fig, [ax], out / "force.png", paths)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, _col(log, "u_op", n), "k--", label="$u_{op}$")
    axes[0].plot(t, _col(log, "u", n), "b-", label="$u$")
    axes[0].set_ylabel("[m/s]")
    axes[1].plot(t, _col(log, "omega_op", n), "k--", label=r"$\omega_{op}$")
    axes[1].plot(t, _col(log, "omega", n), "b-", label=r"$\omega$")
    if "chair_u" in log:  # a replay of a bag the chair wrote: what the chair itself sent on each frame
        axes[0].plot(t, _col(log, "chair_u", n), "r:", label="$u$ on the chair")
        axes[1].plot(t, _col(log, "chair_omega", n), "r:", label=r"$\omega$ on the chair")
    axes[1].set_ylabel("[rad/s]")
    axes[1].set_xlabel("t [s]")
    axes[0].set_title("User and system velocities (Fig. 20)")
    _save(plt, fig, axes, out / "velocities.png", paths)

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axes[0].plot(t, _col(log, "u_c", n), "g-", label="$u_c$")
    axes[0].set_ylabel("[m/s]")
    axes[1].plot(t, _col(log, "omega_c", n), "g-", label=r"$\omega_c$")
    axes[1].set_ylabel("[rad/s]")
    axes[1].set_xlabel("t [s]")
    axes[0].set_title("Automatic correction $u_c = -\\lambda J^{\\oplus H} e$ (Fig. 21)")
    _save(plt, fig, axes, out / "correction.png", paths)
    return paths


# -- simulated runs, one per mode (the demo report) --------------------------------------------------------------
def _save_pair(plt, fig, axes, path, paths) -> None:
    """The time axis and legends of a two-row figure, then write `path` (110 dpi)."""
    axes[1].set_xlabel("t [s]")
    for a in axes:
        a.legend(loc="upper right", fontsize=7)
    save_figure(plt, fig, path, paths, dpi=110)


def _interval_band(ax, iv, colour="tab:gray"):
    if iv is None:
        return
    ax.axhspan(iv.safe_min, iv.safe_max, color="tab:green", alpha=0.08, lw=0)
    for v, ls in ((iv.min, "-"), (iv.safe_min, "--"), (iv.safe_max, "--"), (iv.max, "-")):
        ax.axhline(v, color=colour, ls=ls, lw=0.8)


def _feature_figure(plt, logs, key, gt_key, h_key, iv_attr, label, path, paths):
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
    save_figure(plt, fig, path, paths, dpi=110)


def _modes_figure(plt, logs, rows, title, path, paths) -> None:
    """Two rows, one line per mode: ``rows`` = ((column, y label, line label after the mode), (...))."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for log in logs:
        c = log.cols
        col = MODE_COLOURS.get(log.mode, "k")
        for ax, (key, _, suffix) in zip(axes, rows):
            ax.plot(c["t"], c[key], color=col, lw=1.0, label=f"{log.mode}{suffix}")
    for ax, (_, ylabel, _) in zip(axes, rows):
        ax.set_ylabel(ylabel)
    axes[0].set_title(title)
    _save_pair(plt, fig, axes, path, paths)


def plot_runs(logs, out) -> List[Path]:
    """Writes the figures of simulated runs (sim.RunLog, one per mode: ``cols``, ``mode``, the intervals,
    ``theta_star``) into `out`; returns their paths."""
    plt = pyplot()
    out = Path(out)
    paths = []

    _feature_figure(plt, logs, "x_f", "x_f_gt", "h_xf", "xf_interval", "x_f", out / "fig_xf.png", paths)  # Figs. 12, 17
    _feature_figure(plt, logs, "theta_m", "theta_m_gt", "h_thetam", "theta_interval", "θ_m [rad]",
                    out / "fig_theta_m.png", paths)  # Figs. 13 and 18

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
    save_figure(plt, fig, out / "fig_velocities.png", paths, dpi=110)

    # Fig. 19: forces on the stick (haptic runs); Fig. 21: corrections u_c, ω_c (assisted runs).
    assisted = [lg for lg in logs if lg.mode != "manual"]
    if assisted:
        _modes_figure(plt, assisted, (("f_x", "f_x [N] (forward)", " f_x"), ("f_y", "f_y [N] (right)", " f_y")),
                      "Force applied on the joystick (Fig. 19); zero without a haptic device", out / "fig_forces.png",
                      paths)
        _modes_figure(plt, assisted, (("omega_c", "ω_c [rad/s]", ""), ("u_c", "u_c [m/s]", "")),
                      "Corrective velocities u_c = -λ J^⊕H e (Fig. 21)", out / "fig_corrections.png", paths)
    return paths
