"""``wheelchair-vs bench``: per-stage median and worst times of the perception over fixed inputs on one thread,
with OpenCV's LSD alone on the same frames in the same run, tracked and fully detected frames apart.

Inputs:
  * sequence (default on): a rendered corridor sequence (``corridor_sequence``: the chair driving at 0.6 m/s and
    weaving, ±0.25 rad of heading, up to 0.39 rad/s, through the simulator's barrel lens with sensor noise and
    motion blur), perceived frame after frame as on the chair, so line tracking engages; once with tracking on and
    once with it off, both scored against the renderer's ground truth (VP direction error |atan x_f - atan x_f*|,
    boundary error |θ - θ*|, in degrees). Each pass is run ``--repeat`` times (filter reset) for the timings.
  * stills: the 14 YUD and 2 CMU photographs of ``--data`` (default ../shared/data), each with its own camera;
    without them, synthetic corridor frames. Each still is stepped --repeat times after a reset: the first step is
    a full detection, the next ones track on the same image, tracking on and the width check off (unknown camera
    heights and corridor widths) (a sanity check of tracking on real frames: their features must stay those of
    the detection).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np


def register(subparsers) -> None:
    p = subparsers.add_parser("bench", help="per-stage timings of the pipeline vs OpenCV LSD alone",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=Path("../shared/data"), help="shared data folder")
    p.add_argument("--repeat", type=int, default=5, help="steps per frame (default 5)")
    p.add_argument("--scale", type=float, default=None, help="LSD processing scale (default: the pipeline's)")
    p.add_argument("--k1", type=float, default=-0.05,
                   help="radial distortion given to the cameras so that rectification really remaps, as on the "
                        "chair's lens (default -0.05; 0 keeps the files' undistorted cameras: rectify is a no-op)")
    p.add_argument("--frames", type=int, default=90, help="frames of the rendered sequence (default 90; 0: none)")
    p.add_argument("--no-stills", action="store_true", help="skip the photographs")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON document")
    p.set_defaults(func=run)


def _synthetic_frames(n: int = 8):
    """Gray corridor-like frames drawn with OpenCV (used when the shared photographs are missing)."""
    import cv2

    from .. import Camera

    cam = Camera.from_fov(640, 480, np.radians(85.0))
    frames = []
    rng = np.random.default_rng(3)
    for k in range(n):
        img = np.full((480, 640), 150, np.uint8)
        vu, vv = 320 + rng.uniform(-80, 80), 240 + rng.uniform(-20, 20)
        cv2.fillPoly(img, [np.array([[vu, vv], [0, 480], [640, 480]], np.int32)], 80)
        for a in np.linspace(0.2, 2.9, 14):
            p2 = (int(vu + 700 * np.cos(a)), int(vv + 700 * np.sin(a)))
            cv2.line(img, (int(vu), int(vv)), p2, int(rng.integers(0, 255)), 2)
        for u in range(30, 640, 90):
            cv2.line(img, (u, 100), (u, int(vv + (480 - vv) * 0.4)), 30, 3)
        frames.append((cam, img))
    return frames


def _frames(data: Path):
    import cv2

    from .. import Camera

    out = []
    for sub in ("yud-indoor", "cmu-corridor"):
        gt = data / sub / "ground_truth.json"
        if not gt.is_file():
            continue
        doc = json.loads(gt.read_text())
        cam = Camera.from_dict(doc, source=gt)
        for item in doc["images"]:
            img = cv2.imread(str(data / sub / item["image"]), cv2.IMREAD_COLOR)
            if img is None or img.shape[1] != 640 or img.shape[0] < 480:
                continue
            out.append((cam, np.ascontiguousarray(img[:480])))
    return out


def _stats(values) -> dict:
    v = np.asarray(values, float)
    if v.size == 0:
        return {"n": 0}
    return {"n": int(v.size), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "max": float(np.max(v))}


def _errors(result, truth):
    """VP direction error and the boundaries' errors, in [deg], against the renderer's ground truth."""
    f = result.features
    vp = math.degrees(abs(math.atan(f.x_f) - math.atan(truth.x_f))) if f.valid_vp else None
    bnd = [math.degrees(abs(getattr(f, "theta_" + s) - getattr(truth, "theta_" + s)))
           for s, v in (("l", "valid_left"), ("r", "valid_right")) if getattr(f, v) and getattr(truth, v)]
    return vp, bnd


def _run_sequence(args, perception_kw: dict) -> dict:
    """Perceive the rendered sequence with tracking on and off; timings per stage split by tracked/detected,
    OpenCV's LSD alone on each frame right after it, accuracy on the ground truth."""
    from .. import ControlParams, PerceptionParams, Pipeline
    from ..corridor_sequence import render_sequence
    from ..lsd_baseline import SPEED_TARGETS, LsdBaseline, speed_ratio

    cam, frames = render_sequence(n_frames=args.frames)
    lsd_full = LsdBaseline()
    out = {"frames": len(frames), "source": "rendered corridor sequence (corridor_sequence.render_sequence), "
           f"{cam.width}x{cam.height}, k1 {cam.dist[0]:g}, noise, motion blur, 15 fps"}
    lsd_ms, on_total = [], []
    for mode, tracking in (("tracking_on", True), ("tracking_off", False)):
        pipe = Pipeline(cam, ControlParams.paper_defaults(), PerceptionParams(tracking=tracking, **perception_kw))
        stages = {"tracked": {}, "detected": {}}
        total = []
        acc = {"tracked": ([], []), "detected": ([], [])}
        losses: dict = {}
        n_tracked = 0
        for rep in range(max(1, args.repeat)):
            pipe.reset()
            for k, fr in enumerate(frames):
                res = pipe.perceive(fr.image, fr.t)
                kind = "tracked" if res.tracked else "detected"
                for name, v in res.timings_ms.items():
                    stages[kind].setdefault(name, []).append(v)
                total.append(res.timings_ms["total"])
                if rep == 0:
                    n_tracked += res.tracked
                    losses[res.track_loss] = losses.get(res.track_loss, 0) + 1
                    vp, bnd = _errors(res, fr.truth)
                    if vp is not None:
                        acc[kind][0].append(vp)
                    acc[kind][1].extend(bnd)
                if tracking:
                    lsd_ms.append(lsd_full.time_ms(fr.image))
        if tracking:
            on_total = total
        out[mode] = {
            "total_ms": _stats(total),
            "share_tracked": n_tracked / len(frames),
            "track_loss": losses,
            "stages_ms": {kind: {k: _stats(v) for k, v in st.items()} for kind, st in stages.items() if st},
            "accuracy_deg": {kind: {"vp": _stats(a[0]), "boundary": _stats(a[1])} for kind, a in acc.items() if a[0]},
            "accuracy_all_deg": {"vp": _stats(acc["tracked"][0] + acc["detected"][0]),
                                 "boundary": _stats(acc["tracked"][1] + acc["detected"][1])},
        }
    out["opencv_lsd_alone_ms"] = _stats(lsd_ms)
    out["total_over_lsd_alone"] = speed_ratio(on_total, lsd_ms)
    out["targets"] = SPEED_TARGETS
    return out


def _print_sequence(seq: dict) -> None:
    on, off, lsd = seq["tracking_on"], seq["tracking_off"], seq["opencv_lsd_alone_ms"]
    print(f"sequence: {seq['frames']} frames of a {seq['source']}")
    print(f"  {'':34} {'median ms':>10} {'p90 ms':>8} {'max ms':>8}")

    def row(name, st):
        print(f"  {name:<34} {st['median']:10.2f} {st['p90']:8.2f} {st['max']:8.2f}")

    row("tracking on, every frame", on["total_ms"])
    for kind in ("tracked", "detected"):
        if kind in on["stages_ms"]:
            st = on["stages_ms"][kind]
            row(f"  {kind} frames (n={st['total']['n']})", st["total"])
            for k, v in st.items():
                if k != "total":
                    row(f"    {k}", v)
    row("tracking off, every frame", off["total_ms"])
    row("OpenCV LSD alone (same frames)", lsd)
    print(f"  tracked: {on['share_tracked']:.0%} of frames; why not: "
          + ", ".join(f"{k} {v}" for k, v in sorted(on["track_loss"].items()) if k != "none"))
    print(f"  whole step, tracking on / LSD alone: {seq['total_over_lsd_alone']:.3f} (targets: median <= 3 ms, "
          "<= 0.15 of LSD alone)")
    print("  accuracy on the ground truth, deg (median / p90 / max):")

    def acc(name, a):
        vp, b = a["vp"], a["boundary"]
        print(f"    {name:<32} VP {vp['median']:.2f} / {vp['p90']:.2f} / {vp['max']:.2f}   boundaries "
              f"{b['median']:.2f} / {b['p90']:.2f} / {b['max']:.2f}  (n {vp['n']}, {b['n']})")

    for kind, a in on["accuracy_deg"].items():
        acc(f"tracking on, {kind} frames", a)
    acc("tracking on, all frames", on["accuracy_all_deg"])
    acc("tracking off (full detection)", off["accuracy_all_deg"])


def run(args) -> int:
    import cv2

    from .. import set_num_threads
    set_num_threads(1)
    cv2.setNumThreads(1)
    perception_kw = {"processing_scale": args.scale} if args.scale is not None else {}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    summary = {"threads": 1, "load_average_1min": load}
    if args.frames > 0:
        summary["sequence"] = _run_sequence(args, perception_kw)
    if not args.no_stills:
        summary["stills"] = _run_stills(args, perception_kw)
    summary["load_average_1min_end"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if args.json:
        json.dump(summary, sys.stdout, indent=1)
        print()
        return 0
    print(f"bench: 1 thread, load average {load:.2f} at start, {summary['load_average_1min_end']:.2f} at the end")
    if "sequence" in summary:
        _print_sequence(summary["sequence"])
    if "stills" in summary:
        _print_stills(summary["stills"])
    return 0


def _run_stills(args, perception_kw: dict) -> dict:
    import cv2

    from .. import Camera, ControlParams, PerceptionParams, Pipeline
    from ..lsd_baseline import LsdBaseline, speed_ratio
    frames = _frames(args.data)
    source = f"{len(frames)} photographs from {args.data}"
    if not frames:
        frames = _synthetic_frames()
        source = f"{len(frames)} synthetic frames ({args.data} not found)"
    # Tracking on: the repeats of a still are tracked frames (the point of this part). The width check off: the
    # photographs' camera heights and corridor widths are unknown (as in eval-perception).
    perception = PerceptionParams(tracking=True, **perception_kw)
    perception.width_tolerance = 0.0
    if args.k1 != 0.0:
        frames = [(Camera(c.width, c.height, c.fx, c.fy, c.cx, c.cy, [args.k1, 0.0, 0.0, 0.0, 0.0]), img)
                  for c, img in frames]
    pipes = {}
    stages: dict = {"tracked": {}, "detected": {}}
    lsd_full = LsdBaseline()
    lsd_ms = []
    n_tracked = n_later = 0
    dx, dth = [], []
    for cam, img in frames:
        key = (cam.fx, cam.cx, cam.cy)
        if key not in pipes:
            pipes[key] = Pipeline(cam, ControlParams.paper_defaults(), perception)
        pipe = pipes[key]
        gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
        pipe.reset()
        first = None
        for k in range(args.repeat):
            # The same still again and again, 1/15 s apart: the first step detects, the next ones may track.
            res = pipe.step(img, t=k / 15.0, u_op=0.3, omega_op=0.0)
            kind = "tracked" if res.tracked else "detected"
            for name, v in res.timings_ms.items():
                stages[kind].setdefault(name, []).append(v)
            if k == 0:
                first = res.features
            else:
                n_later += 1
                if res.tracked:
                    n_tracked += 1
                    if first.valid and res.features.valid:
                        dx.append(math.degrees(abs(math.atan(res.features.x_f) - math.atan(first.x_f))))
                        dth.append(math.degrees(abs(res.features.theta_m - first.theta_m)))
            lsd_ms.append(lsd_full.time_ms(gray))
    table = {kind: {k: {"median_ms": float(np.median(v)), "worst_ms": float(np.max(v))} for k, v in st.items()}
             for kind, st in stages.items() if st}
    lsd = {"median_ms": float(np.median(lsd_ms)), "worst_ms": float(np.max(lsd_ms))}
    return {
        "frames": source, "steps": sum(len(st.get("total", [])) for st in stages.values()),
        "processing_scale": perception.processing_scale, "k1": args.k1, "stages": table,
        "opencv_lsd_alone": lsd,
        "detected_total_over_lsd_alone": speed_ratio(stages["detected"]["total"], lsd_ms),
        "repeats_tracked": n_tracked, "repeats": n_later,
        "tracked_vs_detected_deg": {"vp": _stats(dx), "theta_m": _stats(dth)},
    }


def _print_stills(st: dict) -> None:
    print(f"stills: {st['frames']}, {st['steps']} steps, LSD at scale {st['processing_scale']:g}, "
          f"k1 {st['k1']:g} ({'remap' if st['k1'] else 'no remap'}); each still stepped after a reset, then again")
    print(f"  {'stage':<22} {'median ms':>10} {'worst ms':>10}")
    for kind, table in st["stages"].items():
        print(f"  {kind} steps:")
        for k, v in table.items():
            print(f"    {k:<20} {v['median_ms']:10.2f} {v['worst_ms']:10.2f}")
    print(f"    {'OpenCV LSD alone':<20} {st['opencv_lsd_alone']['median_ms']:10.2f} "
          f"{st['opencv_lsd_alone']['worst_ms']:10.2f}")
    print(f"  detected step / LSD alone: {st['detected_total_over_lsd_alone']:.2f}")
    d = st["tracked_vs_detected_deg"]
    if d["vp"]["n"]:
        print(f"  repeats tracked: {st['repeats_tracked']} of {st['repeats']}; tracked vs the still's detection: "
              f"VP max {d['vp']['max']:.2f} deg, theta_m max {d['theta_m']['max']:.2f} deg")
    else:
        print(f"  repeats tracked: {st['repeats_tracked']} of {st['repeats']}")
