"""``wheelchair-vs demo [--out DIR]``: the simulator's default scenario — a jerky user in a 1.5 m corridor,
fixed seed — driven three ways: manual, assistance (eq 13), assistance with haptic guidance (eq 14), with the
real perception on rendered frames. Writes a Markdown report with the paper-layout figures and a top-down map,
an MP4 (camera view with the overlay | top-down view), ``metrics.json`` and the per-frame logs, and prints
the metrics table."""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

from . import output_folder


def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="simulate the default scenario in the three modes and write a report",
                              description=__doc__)
    p.add_argument("--out", metavar="DIR", default="wheelchair-vs-demo", help="output folder (default: %(default)s)")
    # The default scenario is a driver the product is for: a drifting user in a 1.2 m corridor (the common
    # accessible width) who hits the wall without assistance (picked from the Monte Carlo, docs/simulator.md).
    p.add_argument("--user", default="drifting",
                   help="user model: ideal, drifting, tremor, jerky, inattentive (default: %(default)s)")
    p.add_argument("--width", type=float, default=1.2, help="corridor width [m] (default: %(default)s)")
    p.add_argument("--length", type=float, default=20.0, help="corridor length [m] (default: %(default)s)")
    p.add_argument("--seed", type=int, default=3, help="user and corridor seed (default: %(default)s)")
    p.add_argument("--fps", type=float, default=15.0, help="camera frame rate (default: %(default)s)")
    p.add_argument("--lighting", type=float, default=1.0,
                   help="corridor light level, 1 = nominal (the paper's dim corridor: about 0.4)")
    p.add_argument("--size", default="640x480", help="camera image WxH, e.g. 808x480 (default: %(default)s)")
    p.add_argument("--oracle", action="store_true", help="drive the controller with ground-truth features")
    p.add_argument("--no-video", action="store_true", help="skip the MP4")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _video_writer(path: Path, fps: float):
    import imageio.v2 as imageio

    # x264 "veryfast": about 15 ms of CPU per 960x480 frame instead of 40 ms (the default preset), same size here
    return imageio.get_writer(str(path), fps=fps, codec="libx264", quality=6, macro_block_size=16,
                              ffmpeg_log_level="error", output_params=["-preset", "veryfast"])


def _frame_writer(writer, world, fov, camera):
    import cv2
    import numpy as np

    from .. import Overlay
    from ..sim.topdown import TopDownView
    from ..status import overlay_extras

    view = TopDownView(world, width_px=320, height_px=480)
    trail = []
    oracle = []  # the Overlay of the oracle runs' camera (no pipeline): the ground truth in orange

    def on_frame(log, k, image, result, pipeline, chair):
        if k == 0:
            trail.clear()
        trail.append((chair.x, chair.y))
        last = {key: log.rows[key][-1] for key in ("u", "omega", "u_op", "omega_op", "f_x", "f_y", "h_xf",
                                                   "h_thetam")}
        last.update(safety_state=log.safety_state[-1] if log.safety_state else "")
        # the width the supervisor's law used (its θ_m limits are drawn at it)
        last["law_width_m"] = log.chair_records[-1].get("law_width_m", float("nan")) if log.chair_records else float("nan")
        if pipeline is not None:
            cam_img = pipeline.overlay(image, result, **overlay_extras(last))
        else:  # the oracle: the law ran on the ground truth, nothing was measured
            if not oracle:
                oracle.append(Overlay(camera))
            cam_img = oracle[0].draw(image, None, truth=result, **overlay_extras(last))
        row = {key: log.rows[key][-1] for key in ("t", "u_op", "omega_op", "u", "omega", "h_xf", "h_thetam", "f_x", "f_y")}
        label = (f"{log.mode}  t = {row['t']:.1f} s\nu_op {row['u_op']:+.2f}  w_op {row['omega_op']:+.2f}\n"
                 f"u    {row['u']:+.2f}  w    {row['omega']:+.2f}\nh = ({row['h_xf']:.2f}, {row['h_thetam']:.2f})\n"
                 f"clearance {log.rows['clearance'][-1]:.2f} m")
        cam_xy = _core_camera_xy(chair)
        top = view.draw((chair.x, chair.y, chair.yaw), chair.corners(), trail, fov, cam_xy=cam_xy,
                        collided=log.rows["clearance"][-1] <= 0, label=label,
                        h=(np.nan_to_num(row["h_xf"]), np.nan_to_num(row["h_thetam"])),
                        force=(row["f_x"], row["f_y"]), people=world.people_at(row["t"]))
        if cam_img.shape[0] != top.shape[0]:
            cam_img = cv2.resize(cam_img, (int(cam_img.shape[1] * top.shape[0] / cam_img.shape[0]), top.shape[0]))
        writer.append_data(cv2.cvtColor(np.hstack([cam_img, top]), cv2.COLOR_BGR2RGB))

    return on_frame


def _core_camera_xy(chair):
    from .. import CameraMount
    from ..sim.core import camera_pose, ChairPose
    p = camera_pose(ChairPose(chair.x, chair.y, chair.yaw), CameraMount())
    return float(p.position[0]), float(p.position[1])


def run_demo(out: Path, user: str = "drifting", width: float = 1.2, length: float = 20.0, seed: int = 3,
             fps: float = 15.0, oracle: bool = False, video: bool = True, quiet: bool = False,
             size: str = "640x480", lighting: float = 1.0) -> dict:
    from tqdm import tqdm

    from ..sim import MODES, Scenario, aggregate, format_table, make_camera, make_world, run, run_metrics
    from ..sim.metrics import json_ready
    from ..sim.report import plot_runs, write_log_csv

    out = output_folder(out)
    try:
        iw, ih = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size {size!r} must be WIDTHxHEIGHT, e.g. 640x480") from None
    sc = Scenario(user=user, width_m=width, length_m=length, seed=seed, fps=fps, image_width=iw, image_height=ih, lighting=lighting,
                  perception="oracle" if oracle else "pipeline", render=True if video else None)
    world = make_world(sc)
    goal = world.first_leg().end - sc.goal_margin_m
    est_frames = int(goal / (sc.joystick.u_max * 0.75) * fps) + 1
    bar = tqdm(total=est_frames * len(MODES), unit="frame", disable=quiet, desc="simulating")
    writer = _video_writer(out / "demo.mp4", fps) if video else None
    on_frame = _frame_writer(writer, world, math.radians(sc.hfov_deg), make_camera(sc)) if writer else None
    logs, modes = [], {}
    t0 = time.perf_counter()
    try:
        for mode in MODES:
            bar.set_postfix_str(mode)
            log = run(sc, mode, frame_callback=on_frame, progress=lambda t: bar.update(1), world=world)
            logs.append(log)
            m = run_metrics(log)
            modes[mode] = dict(aggregate([m]), per_run=[m])
            write_log_csv(log, out / f"log_{mode}.csv")
    finally:
        bar.close()
        if writer is not None:
            writer.close()
    wall = time.perf_counter() - t0
    figures = plot_runs(logs, world, out)
    doc = {"scenario": sc.to_dict(), "modes": modes, "wall_time_s": wall}
    (out / "metrics.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False))
    _write_report(out, sc, logs, modes, figures, video, wall)
    print(format_table(modes))
    for mode, log in zip(MODES, logs):
        print(f"  {mode}: {log.end_reason}")
    print(f"wrote {out / 'report.md'}, {out / 'metrics.json'}" + (f", {out / 'demo.mp4'}" if video else "")
          + f" in {wall:.0f} s")
    return doc


def _outcome(modes) -> list:
    """What the run shows on the three claims of issue 4, measured (no judgement beyond the numbers)."""
    m, a, h = modes.get("manual", {}), modes.get("assist", {}), modes.get("assist_haptic", {})
    out = []
    if m:
        out.append(f"- manual collides: **{'yes' if m['collisions'] else 'no'}** "
                   f"(min clearance {m['min_clearance_m']:.3f} m)")
    if a and h:
        out.append(f"- assisted modes collide: assist **{'yes' if a['collisions'] else 'no'}**, "
                   f"assist_haptic **{'yes' if h['collisions'] else 'no'}**")
        lower = h["mean_correction"] < a["mean_correction"]
        out.append(f"- corrective effort lower with haptics: **{'yes' if lower else 'no'}** "
                   f"(mean |u_c| {h['mean_correction']:.4f} vs {a['mean_correction']:.4f}; "
                   f"mean |ω_c| {h['mean_abs_omega_c']:.4f} vs {a['mean_abs_omega_c']:.4f} rad/s)")
    return out


def _monte_carlo_lines() -> list:
    from ..sim.metrics import load_shipped_summary, summary_lines

    summary = load_shipped_summary()
    if summary is None:
        return ["(no Monte Carlo summary is shipped with this package)"]
    return summary_lines(summary)


def _write_report(out, sc, logs, modes, figures, video, wall):
    from ..sim import format_table

    iv = logs[0].theta_interval
    xi = logs[0].xf_interval
    lines = [
        "# wheelchair-vs demo",
        "",
        f"User **{sc.user}** (seed {sc.seed}) in a **{sc.width_m:.2f} m** corridor of {sc.length_m:.0f} m; camera "
        f"{sc.image_width}x{sc.image_height} at {sc.fps:.0f} fps, {sc.hfov_deg:.0f}° fov, lens k1 = {sc.distortion[0]}; "
        f"lighting {sc.lighting:g}; "
        f"perception: **{sc.perception}**"
        + (f", line tracking {'on' if sc.tracking else 'off'}" if sc.perception == "pipeline" else "")
        + "; the chair's loop (loop.ChairLoop, SafetySupervisor). "
        "Same user, same jerks, same corridor in every mode.",
        "",
        f"Intervals: x_f [{xi.min:.2f}, {xi.safe_min:.2f}, {xi.safe_max:.2f}, {xi.max:.2f}], θ_m "
        f"[{iv.min:.3f}, {iv.safe_min:.3f}, {iv.safe_max:.3f}, {iv.max:.3f}] rad, θ_m* = {logs[0].theta_star:.3f} rad.",
        "",
        "## Metrics",
        "",
        format_table(modes, markdown=True),
        "",
    ]
    for log in logs:
        lines.append(f"- **{log.mode}**: {log.end_reason}; min clearance {log.min_clearance:.3f} m.")
    lines += ["", "## Outcome against the issue's expectation", ""] + _outcome(modes)
    lines += ["", "## In context: the Monte Carlo over user models (last measured, shipped with the package)", "",
              "This run is one draw. The table is the last measured batch of the same loop over seeded users and "
              "corridors (sim/monte_carlo_summary.json; docs/simulator.md):", ""] + _monte_carlo_lines()
    ms_r = [m["per_run"][0]["ms_render"] for m in modes.values()]
    ms_p = [m["per_run"][0]["ms_perception"] for m in modes.values()]
    lines += ["", f"Mean per frame: render {sum(ms_r) / len(ms_r):.1f} ms, perception + control "
              f"{sum(ms_p) / len(ms_p):.1f} ms (frame period {1000 / sc.fps:.1f} ms)."]
    lines += [
        "",
        "authority = share of frames with both activations h = 0 (manual: assistance off, so 1). "
        "|u_c| mean = mean ‖(u_c, ω_c)‖ of §6.3 (m/s and rad/s mixed, as the paper plots them together). "
        "Forces are those applied on the stick (0 without a haptic device).",
        "",
        "## Top-down map",
        "",
        "![map](map.png)",
        "",
        "## Features with their activation (Figs. 12-13, 17-18)",
        "",
        "![x_f](fig_xf.png)",
        "",
        "![theta_m](fig_theta_m.png)",
        "",
        "## Velocities: user vs sent (Figs. 14, 20)",
        "",
        "![velocities](fig_velocities.png)",
        "",
        "## Force on the joystick (Fig. 19) and corrective velocities (Fig. 21)",
        "",
        "![forces](fig_forces.png)",
        "",
        "![corrections](fig_corrections.png)",
        "",
    ]
    if video:
        lines += ["## Video", "", "[demo.mp4](demo.mp4): camera view with the perception overlay | top-down view, "
                  "the three modes one after the other.", ""]
    lines += [f"Simulated in {wall:.0f} s wall time. Per-frame logs: "
              + ", ".join(f"[log_{lg.mode}.csv](log_{lg.mode}.csv)" for lg in logs) + "."]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def _run(args) -> int:
    run_demo(Path(args.out), user=args.user, width=args.width, length=args.length, seed=args.seed, fps=args.fps,
             oracle=args.oracle, video=not args.no_video, quiet=args.quiet,
             size=args.size, lighting=args.lighting)
    return 0
