"""``wheelchair-vs detect (--camera FILE | --hfov DEG) [--json] [--overlay DIR] IMAGE...``: the corridor
features of single photographs (each image on its own: the temporal filter is reset between them)."""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from . import WIDTH_CHECK_HELP


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "detect", help="vanishing point and wall/floor boundaries of images",
        description="Runs rectification and feature extraction (paper §4) on each IMAGE. With --json, prints "
                    "one JSON object per image: image, vp_px [u, v] or null, left_boundary / right_boundary "
                    "[[x1, y1], [x2, y2]] (input-image pixels) or null, x_f, theta_m (rad), width_m or null, "
                    "status ('ok', 'no_vanishing_point', 'no_boundary', 'not_a_corridor', 'inconsistent_width'; "
                    "all but 'ok' mean the features are not valid), message (why), confidence (in [0, 1], "
                    "calibrated: higher means a lower error; 0 when not valid), frame_rival (the best other "
                    "Manhattan frame's vote over the winner's, 0 when no other frame has votes, null when no "
                    "horizon vote was made; above max_rival_ratio the scene is refused as ambiguous), ms.")
    p.add_argument("images", metavar="IMAGE", nargs="+", help="image files (the camera's size)")
    cam = p.add_mutually_exclusive_group(required=True)
    cam.add_argument("--camera", metavar="FILE",
                     help="calibration: ROS camera_info YAML, OpenCV YAML, JSON camera block or ViSP XML")
    cam.add_argument("--hfov", metavar="DEG", type=float,
                     help="images nobody calibrated: assume a pinhole of this horizontal field of view at each "
                          "image's size, principal point at the centre, no distortion (x_f and theta_m then rest on "
                          "the guess)")
    p.add_argument("--config", metavar="CHAIR.yaml", default=None,
                   help="chair configuration: its mount (h, w, l, level camera) and control parameters (default: "
                        "the documented default chair, 0.65 m wide, margins from its footprint)")
    p.add_argument("--width-check", choices=("on", "off"), default=None, help=WIDTH_CHECK_HELP)
    p.add_argument("--json", action="store_true", help="one JSON object per image on stdout")
    p.add_argument("--overlay", metavar="DIR", type=Path, default=None, help="write <image>_overlay.png here")
    p.set_defaults(func=run)


def _num(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def result_json(path: str, res, ms: float) -> dict:
    f = res.features
    return {
        "image": path,
        "vp_px": None if f.vp_px is None else [float(f.vp_px[0]), float(f.vp_px[1])],
        "left_boundary": f.left_boundary,
        "right_boundary": f.right_boundary,
        "x_f": _num(f.x_f),
        "theta_m": _num(f.theta_m),
        "width_m": _num(f.width_m),
        "status": str(res.status),
        "message": str(res.message),
        "confidence": float(f.confidence),
        # The best other Manhattan frame's vote over the winner's (0: no other frame has votes; None: no horizon
        # vote was made); above the perception's max_rival_ratio the scene is refused as ambiguous
        # (docs/perception-integrity.md).
        "frame_rival": _num(f.frame_rival),
        "ms": ms,
    }


def run(args) -> int:
    import cv2

    from .. import Camera, PerceptionParams, Pipeline, WheelchairVsError
    from . import width_check_of
    from ..sources import SourceError, read_image_file

    from ..config import default_control_params, load_config

    cfg = load_config(args.config) if args.config else None

    check, why = width_check_of(args)
    if not args.json:
        print(f"wheelchair-vs detect: width check {why}", file=sys.stderr)

    def pipeline(cam):
        perception = cfg.perception_params() if cfg is not None else PerceptionParams()
        if not check:
            perception.width_tolerance = 0.0  # corridor_check.hpp: 0 turns the width check off
        return Pipeline(cam, cfg.control_params() if cfg is not None else default_control_params(), perception)

    if args.hfov is not None:
        Camera.check_hfov(args.hfov)
        pipes = {}  # (width, height) -> the Pipeline of the camera assumed at that size
    else:
        pipe = pipeline(Camera.from_file(args.camera))
    if args.overlay is not None:
        args.overlay.mkdir(parents=True, exist_ok=True)
    failures = 0
    used: set = set()
    for path in args.images:
        try:
            img = read_image_file(path)  # a truncated or corrupt file is an error for that image, not features
            if args.hfov is not None:
                size = (img.shape[1], img.shape[0])
                if size not in pipes:
                    cam, said = Camera.assumed(size[0], size[1], args.hfov)
                    print(f"wheelchair-vs detect: camera {said}", file=sys.stderr)
                    pipes[size] = pipeline(cam)
                pipe = pipes[size]
            pipe.reset()
            t0 = time.perf_counter()
            res = pipe.perceive(img, t=0.0)  # features only: detect prints no command
            ms = (time.perf_counter() - t0) * 1e3
        except SourceError as exc:
            print(f"wheelchair-vs detect: error: {exc}", file=sys.stderr)
            failures += 1
            continue
        except WheelchairVsError as exc:
            print(f"wheelchair-vs detect: error: {path}: {exc}", file=sys.stderr)
            failures += 1
            continue
        out = result_json(path, res, ms)
        if args.json:
            print(json.dumps(out), flush=True)
        else:
            f = res.features
            vp = "none" if f.vp_px is None else f"({f.vp_px[0]:.1f}, {f.vp_px[1]:.1f}) px"
            sides = "+".join(s for s, ok in (("left", f.valid_left), ("right", f.valid_right)) if ok) or "none"
            print(f"{path}: vp {vp}, x_f {f.x_f:.4f}, theta_m {f.theta_m:.4f} rad, boundaries {sides}, "
                  f"width {'-' if out['width_m'] is None else format(out['width_m'], '.2f') + ' m'}, "
                  f"confidence {f.confidence:.2f}, "
                  f"frame rival {'-' if out['frame_rival'] is None else format(out['frame_rival'], '.2f')}, "
                  f"{res.status}, {ms:.1f} ms")
        if args.overlay is not None:
            cv2.imwrite(str(args.overlay / _overlay_name(Path(path), used)), pipe.overlay(img, res))
    return 2 if failures else 0


def _overlay_name(path: Path, used: set) -> str:
    """``STEM_overlay.png``; when another image of this run had the same stem (a/img.jpg, b/img.jpg), the parent
    folder's name and then a counter are added, so no overlay overwrites another."""
    name = f"{path.stem}_overlay.png"
    if name in used:
        name = f"{path.parent.name}_{path.stem}_overlay.png"
    k = 2
    base = name[:-len(".png")]
    while name in used:
        name = f"{base}_{k}.png"
        k += 1
    used.add(name)
    return name
