"""Metrics of a run (issue 4) and their aggregation over runs, in the ``metrics.json`` format:

    {"modes": {"manual": {...}, "assist": {...}, "assist_haptic": {...}}}

Per run:
- ``collision``: any point of the footprint touched a wall; ``min_clearance_m``: closest approach, in [m];
- ``time_to_end_s``: time to the goal line (NaN if not reached);
- ``authority``: share of frames with h_xf = h_θm = 0 (manual: 1, the assistance is off);
- ``mean_abs_du`` [m/s], ``mean_abs_domega`` [rad/s]: mean |u - u_op|, |ω - ω_op| (command vs user);
- ``mean_correction``: corrective effort, mean ‖u_c‖ of §6.3 with u_c = -λ J^⊕H e as (m/s, rad/s), plus its
  parts ``mean_abs_u_c`` [m/s] and ``mean_abs_omega_c`` [rad/s];
- ``rms_force_n``, ``peak_force_n``: of ‖F‖ applied to the stick (0 without a haptic device);
- perception against ground truth: ``xf_mae``, ``theta_m_mae_rad`` (frames where the perception was valid),
  ``perception_valid`` (share of frames).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["run_metrics", "aggregate", "format_table", "json_ready", "TABLE_KEYS"]


def json_ready(obj):
    """A copy with NaN/inf replaced by None (strict JSON has no NaN) and numpy scalars as Python numbers."""
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)


def _mean(a) -> float:
    a = np.asarray(a, float)
    a = a[np.isfinite(a)]
    return float(a.mean()) if a.size else math.nan


def run_metrics(log) -> dict:
    c = log.cols
    manual = log.mode == "manual"
    h_both_zero = (np.nan_to_num(c["h_xf"], nan=1.0) == 0.0) & (np.nan_to_num(c["h_thetam"], nan=1.0) == 0.0)
    fnorm = np.hypot(c["f_x"], c["f_y"])
    valid = c["valid"] > 0.5
    return {
        "collision": bool(log.collision),
        "min_clearance_m": float(log.min_clearance),
        "time_to_end_s": float(log.time_to_end),
        "end": log.end_reason,
        "frames": int(c["t"].size),
        "authority": 1.0 if manual else float(h_both_zero.mean()) if h_both_zero.size else math.nan,
        "mean_abs_du": _mean(np.abs(c["u"] - c["u_op"])),
        "mean_abs_domega": _mean(np.abs(c["omega"] - c["omega_op"])),
        "mean_correction": _mean(np.hypot(c["u_c"], c["omega_c"])),
        "mean_abs_u_c": _mean(np.abs(c["u_c"])),
        "mean_abs_omega_c": _mean(np.abs(c["omega_c"])),
        "rms_force_n": float(np.sqrt(np.mean(fnorm ** 2))) if fnorm.size else math.nan,
        "peak_force_n": float(fnorm.max()) if fnorm.size else math.nan,
        "xf_mae": _mean(np.abs(c["x_f"] - c["x_f_gt"])[valid]),
        "theta_m_mae_rad": _mean(np.abs(c["theta_m"] - c["theta_m_gt"])[valid]),
        "perception_valid": float(valid.mean()) if valid.size and getattr(log, "perceived", True) else math.nan,
        "ms_render": _mean(c["ms_render"]),
        "ms_perception": _mean(c["ms_perception"]),
    }


def aggregate(per_run: list[dict]) -> dict:
    """One mode over runs: counts, worst clearance, means (maxima for the peak force)."""
    if not per_run:
        return {"runs": 0}
    out = {
        "runs": len(per_run),
        "collisions": int(sum(r["collision"] for r in per_run)),
        "min_clearance_m": float(min(r["min_clearance_m"] for r in per_run)),
        "mean_min_clearance_m": _mean([r["min_clearance_m"] for r in per_run]),
        "reached_end": int(sum(math.isfinite(r["time_to_end_s"]) for r in per_run)),
        "time_to_end_s": _mean([r["time_to_end_s"] for r in per_run]),
        "peak_force_n": float(max(r["peak_force_n"] for r in per_run)),
    }
    for k in ("authority", "mean_abs_du", "mean_abs_domega", "mean_correction", "mean_abs_u_c", "mean_abs_omega_c",
              "rms_force_n", "xf_mae", "theta_m_mae_rad", "perception_valid", "ms_render", "ms_perception"):
        out[k] = _mean([r[k] for r in per_run])
    return out


TABLE_KEYS = (
    ("runs", "runs", "{:d}"),
    ("collisions", "collisions", "{:d}"),
    ("min_clearance_m", "min clear. [m]", "{:.3f}"),
    ("time_to_end_s", "t end [s]", "{:.1f}"),
    ("authority", "authority", "{:.2f}"),
    ("mean_abs_du", "|u-u_op| [m/s]", "{:.3f}"),
    ("mean_abs_domega", "|w-w_op| [rad/s]", "{:.3f}"),
    ("mean_correction", "|u_c| mean", "{:.3f}"),
    ("rms_force_n", "F rms [N]", "{:.2f}"),
    ("peak_force_n", "F peak [N]", "{:.2f}"),
    ("xf_mae", "x_f err", "{:.3f}"),
    ("theta_m_mae_rad", "th_m err [rad]", "{:.3f}"),
)


def format_table(modes: dict, markdown: bool = False) -> str:
    """The metrics table, one row per mode."""
    head = ["mode"] + [label for _, label, _ in TABLE_KEYS]
    rows = []
    for name, m in modes.items():
        row = [name]
        for key, _, fmt in TABLE_KEYS:
            v = m.get(key, math.nan)
            if isinstance(v, float) and not math.isfinite(v):
                row.append("-")
            else:
                row.append(fmt.format(v))
        rows.append(row)
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)
    widths = [max(len(str(x[i])) for x in [head] + rows) for i in range(len(head))]
    fmt_row = lambda r: "  ".join(str(x).rjust(w) for x, w in zip(r, widths))
    return "\n".join([fmt_row(head), fmt_row(["-" * w for w in widths])] + [fmt_row(r) for r in rows])


def summarize_batch(per_mode: dict, users) -> tuple:
    """(modes, by_user) of a Monte Carlo batch: per mode the aggregate with every run, and per user model."""
    modes = {m: dict(aggregate(rs), per_run=rs) for m, rs in per_mode.items()}
    by_user = {u: {m: aggregate([r for r in rs if r["user"] == u]) for m, rs in per_mode.items()} for u in users}
    return modes, by_user


def write_batch(out, doc: dict, title: str, length: float, extra_lines=()) -> None:
    """``out/metrics.json`` (doc) and ``out/report.md``: the table over all runs, per user model, ``extra_lines``,
    the skipped draws. doc holds users, widths_m, modes, by_user and skipped."""
    import json
    from pathlib import Path

    out = Path(out)
    (out / "metrics.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False))
    first_mode = next(iter(doc["modes"]))
    lines = [title, "",
             f"Users {', '.join(doc['users'])}; widths {', '.join(f'{w:.2f}' for w in doc['widths_m'])} m; "
             f"corridor {length:.0f} m.", "",
             "## All runs", "", format_table(doc["modes"], markdown=True), ""]
    for u, ms in doc["by_user"].items():
        if ms[first_mode].get("runs", 0):
            lines += [f"## {u}", "", format_table(ms, markdown=True), ""]
    lines += list(extra_lines)
    if doc["skipped"]:
        lines += ([""] if extra_lines else []) + ["## Skipped", ""] + [
            f"- {s['user']} {s['width_m']} m seed {s['seed']}: {s['reason']}" for s in doc["skipped"]]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def print_batch(doc: dict, out, extra_lines=()) -> None:
    """The table, ``extra_lines``, the skipped draws and where the files went, on stdout."""
    from pathlib import Path

    print(format_table(doc["modes"]))
    for line in extra_lines:
        print(line)
    for s in doc["skipped"]:
        print(f"skipped {s['user']} {s['width_m']} m (seed {s['seed']}): {s['reason']}")
    print(f"wrote {Path(out) / 'metrics.json'}, {Path(out) / 'report.md'} in {doc['wall_time_s']:.0f} s")


def effort_line(modes: dict) -> str:
    """How much lower the corrective effort (mean ‖(u_c, ω_c)‖) is with haptics than with assistance alone."""
    a, h = modes.get("assist", {}), modes.get("assist_haptic", {})
    ea, eh = a.get("mean_correction", math.nan), h.get("mean_correction", math.nan)
    if not (math.isfinite(ea) and math.isfinite(eh)) or ea <= 0:
        return "corrective effort with haptics vs assistance alone: -"
    return (f"corrective effort with haptics vs assistance alone: {100.0 * (eh - ea) / ea:+.0f} % "
            f"(mean |u_c| {eh:.4f} vs {ea:.4f})")


def batch_summary(doc: dict) -> dict:
    """A batch's figures without the per-run rows: what ships with the package as the last measured Monte Carlo
    (sim/monte_carlo_summary.json, shown in the demo's report)."""
    keep = ("command", "date", "runs", "seed", "users", "widths_m", "length_m", "perception", "perception_error",
            "render_step", "tracking", "boundary_hold",
            "law", "overrides", "jobs", "wall_time_s", "loop", "transport")
    out = {k: doc[k] for k in keep if k in doc}
    out["modes"] = {m: {k: v for k, v in agg.items() if k != "per_run"} for m, agg in doc["modes"].items()}
    out["by_user"] = doc["by_user"]
    out["skipped"] = len(doc.get("skipped", []))
    out["effort"] = effort_line(doc["modes"])
    return out


SHIPPED_SUMMARY = "monte_carlo_summary.json"  # beside this module: the last measured batch (docs/simulator.md)


def load_shipped_summary():
    """The Monte Carlo summary shipped with the package, or None when there is none."""
    import json
    from pathlib import Path

    path = Path(__file__).with_name(SHIPPED_SUMMARY)
    if not path.is_file():
        return None
    return json.loads(path.read_text())


def summary_lines(summary: dict) -> list:
    """Markdown lines of a shipped summary: per user model, collisions in the three modes and authority."""
    lines = [f"{summary['runs']} draws, corridor widths {', '.join(f'{w:g}' for w in summary['widths_m'])} m, "
             f"perception {summary.get('perception', '?')}"
             f"{'' if summary.get('perception_error', 'none') == 'none' else ' + error model ' + summary['perception_error']}"
             f", law {summary.get('law', '?')}; measured {summary.get('date', '?')} in "
             f"{summary.get('wall_time_s', math.nan) / 60:.0f} min; {summary.get('skipped', 0)} draws skipped.", "",
             "| user model | draws | manual collisions | assist collisions | assist + haptics collisions | "
             "authority assist / haptics | min clearance assisted [m] |", "|---|---|---|---|---|---|---|"]
    rows = list(summary["by_user"].items()) + [("**all**", summary["modes"])]
    for user, ms in rows:
        m, a, h = ms.get("manual", {}), ms.get("assist", {}), ms.get("assist_haptic", {})
        if not m.get("runs"):
            continue
        clear = min(a.get("min_clearance_m", math.nan), h.get("min_clearance_m", math.nan))
        lines.append(f"| {user} | {m['runs']} | {m['collisions']} | {a.get('collisions', '-')} | "
                     f"{h.get('collisions', '-')} | {a.get('authority', math.nan):.2f} / "
                     f"{h.get('authority', math.nan):.2f} | {clear:.3f} |")
    lines += ["", f"{summary.get('effort', '')}.", "", f"Reproduce: `{summary.get('command', '?')}`"]
    return lines
