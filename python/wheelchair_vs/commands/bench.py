"""``wheelchair-vs bench``: per-stage median and worst times of the pipeline step over a fixed set of
640x480 frames on one thread, with OpenCV's LSD alone on the same frames in the same run.

Frames: the 14 YUD and 2 CMU photographs of ``--data`` (default ../shared/data), each with its own
camera; without them, synthetic corridor frames. Each frame is stepped --repeat times (filter reset).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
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


def run(args) -> int:
    import cv2

    from .. import Camera, ControlParams, PerceptionParams, Pipeline, _core

    _core.set_num_threads(1)
    cv2.setNumThreads(1)
    frames = _frames(args.data)
    source = f"{len(frames)} photographs from {args.data}"
    if not frames:
        frames = _synthetic_frames()
        source = f"{len(frames)} synthetic frames ({args.data} not found)"
    perception = PerceptionParams(processing_scale=args.scale) if args.scale is not None else PerceptionParams()
    if args.k1 != 0.0:
        frames = [(Camera(c.width, c.height, c.fx, c.fy, c.cx, c.cy, [args.k1, 0.0, 0.0, 0.0, 0.0]), img)
                  for c, img in frames]
    pipes = {}
    stages: dict[str, list[float]] = {}
    lsd_full = _core.LineSegmentDetector(processing_scale=1.0)  # OpenCV's LSD, default parameters
    lsd_ms = []
    for cam, img in frames:
        key = (cam.fx, cam.cx, cam.cy)
        if key not in pipes:
            pipes[key] = Pipeline(cam, ControlParams.paper_defaults(), perception)
        pipe = pipes[key]
        gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
        for _ in range(args.repeat):
            pipe.reset()
            res = pipe.step(img, t=0.0, u_op=0.3, omega_op=0.0)
            for k, v in res.timings_ms.items():
                stages.setdefault(k, []).append(v)
            t0 = time.perf_counter()
            lsd_full.detect(gray)
            lsd_ms.append((time.perf_counter() - t0) * 1e3)
    table = {k: {"median_ms": float(np.median(v)), "worst_ms": float(np.max(v))} for k, v in stages.items()}
    table["opencv_lsd_alone"] = {"median_ms": float(np.median(lsd_ms)), "worst_ms": float(np.max(lsd_ms))}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    summary = {
        "frames": source, "steps": len(stages.get("total", [])), "threads": 1,
        "processing_scale": perception.processing_scale, "load_average_1min": load, "k1": args.k1,
        "stages": table,
        "total_over_lsd_alone": table["total"]["median_ms"] / table["opencv_lsd_alone"]["median_ms"],
        "target_total_median_ms": 11.0,
    }
    if args.json:
        json.dump(summary, sys.stdout, indent=1)
        print()
        return 0
    print(f"bench: {source}, {summary['steps']} steps, 1 thread, LSD at scale {perception.processing_scale:g}, "
          f"k1 {args.k1:g} ({'remap' if args.k1 else 'no remap'}), load average {load:.2f}")
    print(f"  {'stage':<18} {'median ms':>10} {'worst ms':>10}")
    for k, v in table.items():
        print(f"  {k:<18} {v['median_ms']:10.2f} {v['worst_ms']:10.2f}")
    print(f"  whole step / LSD alone: {summary['total_over_lsd_alone']:.2f} "
          f"(target: whole step <= 11 ms median; LSD alone is ~20 ms on an idle core here)")
    return 0
