"""Paper-layout figures from a frame log (matplotlib, Agg backend, no display needed):

- ``features.png``: x_f with h_xf and θ_m with h_θm (the paper's Figs. 17-18: feature on the left axis, its
  activation weight on the right axis, the safe and tolerated bounds as horizontal lines when given);
- ``force.png``: f_x and f_y (Fig. 19);
- ``velocities.png``: u_op vs u and ω_op vs ω (Fig. 20);
- ``correction.png``: u_c and ω_c (Fig. 21).
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .frame_log import read_log


def _plt():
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


def _save(plt, fig, axes, path: Path, paths: List[Path]) -> None:
    """Grid and legend on each of `axes`, then write `path` (100 dpi), close the figure, record the path."""
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    paths.append(path)


def plot_records(log: Dict[str, np.ndarray], out_dir, bounds: Optional[dict] = None,
                 title: str = "") -> List[Path]:
    plt = _plt()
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
    fig.tight_layout()
    paths.append(out / "features.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)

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
