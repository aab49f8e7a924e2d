"""``wheelchair-vs eval-video VIDEO --camera FILE``: how stable the perception is on a sequence.

Runs the perception (``Pipeline.perceive``, as in the chair's loop: the temporal filter runs across frames) on
every frame of VIDEO (a video file OpenCV reads, or a folder of images) and reports:

- jitter: |change| of x_f, of the vanishing point in pixels (u, v, and the distance) and of theta_m between
  consecutive frames that both have the feature (median and 90th percentile), raw and after removing a slow
  trend (each change minus the median change over the --trend-window frames around it: the local rate of the
  motion), so that a turning camera is not counted as jitter;
- validity: the share of frames with the vanishing point, the left boundary, the right boundary, both, and
  the status counts as the pipeline names them;
- time: median and 90th percentile of each stage of ``timings_ms`` and of the total, and tracked vs detected
  frames when the pipeline says which (a ``tracked`` field, or a ``track*`` stage without ``lsd``);
- speed: on one thread (the core's OpenCV and the cv2 module's, as ``bench``), the whole step's median beside
  OpenCV's LSD alone (default parameters, full size) timed on the same frames right after each step, and their
  ratio (issue 13: median <= 3 ms at 640x480 and <= 0.15 of LSD alone, tracking on).

``wheelchair-vs eval-video --simulate --out-video FILE`` renders a sequence with the simulator (a chair
driving down a corridor; distorted lens, sensor noise, exposure drift, motion blur), writes it with
cv2.VideoWriter with its camera YAML (FILE.camera.yaml) and its ground truth (FILE.truth.csv) beside it, and
evaluates the written file, the ground truth's own frame-to-frame changes side by side. docs/eval-video.md.
"""
from __future__ import annotations

import csv
import json
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from . import WIDTH_CHECK_HELP, width_check_of
from ..lsd_baseline import SPEED_TARGETS, speed_ratio

TREND_WINDOW = 9              # window of the local rate removed by the detrended jitter, in [frames] (0.6 s at 15 fps)
SIM_FPS = 15.0                # rate of a simulated sequence, in [Hz] (the simulator's camera)
SIM_WIDTH_M = 1.8             # simulated corridor width, in [m]: the default chair's corridor_width
SIM_EXPOSURE_S = 1.0 / 30.0   # simulated exposure, in [s]: three poses over it are averaged (motion blur)
MIN_RATE_CHANGES = 3          # changes a window needs for its median to be a rate
MOTIONS = ("drive", "static", "pan")
FOURCC = {".avi": "MJPG", ".mp4": "mp4v", ".m4v": "mp4v", ".mov": "mp4v", ".mkv": "MJPG"}


def register(subparsers) -> None:
    p = subparsers.add_parser("eval-video", help="stability of the perception on a video or image sequence",
                              description=__doc__)
    p.add_argument("video", metavar="VIDEO", nargs="?", default=None,
                   help="video file (anything cv2.VideoCapture reads) or a folder of images")
    p.add_argument("--camera", metavar="FILE", default=None,
                   help="calibration of the camera at the frames' size (ROS camera_info YAML, OpenCV YAML, JSON "
                        "camera block, ViSP XML); default: the --config's camera.calibration")
    p.add_argument("--hfov", metavar="DEG", type=float, default=None,
                   help="footage without a calibration: assume a pinhole camera of this horizontal field of view at "
                        "the frames' size, principal point at the centre, no distortion (the x_f and theta_m then "
                        "rest on the guess; a lens with visible distortion bends the lines it sees)")
    p.add_argument("--config", metavar="CHAIR.yaml", default=None,
                   help="chair configuration: its mount and corridor width (default: the documented default chair)")
    p.add_argument("--width-check", choices=("on", "off"), default=None, help=WIDTH_CHECK_HELP)
    p.add_argument("--tracking", choices=("on", "off"), default=None,
                   help="line tracking between full detections (default: the --config's camera.tracking, else "
                        "on, as on the chair by default; docs/line-tracking.md)")
    p.add_argument("--no-lsd-baseline", action="store_true",
                   help="do not time OpenCV's LSD alone on each frame (the speed baseline; it costs about 35 ms a "
                        "640x480 frame)")
    p.add_argument("--json", action="store_true", help="one JSON document on stdout instead of the text report")
    p.add_argument("--csv", metavar="FILE", type=Path, default=None, help="per-frame rows to FILE")
    p.add_argument("--overlay", metavar="DIR", type=Path, default=None,
                   help="write the pipeline's overlay of every --overlay-every-th frame to DIR/frame_NNNNNN.png")
    p.add_argument("--overlay-every", metavar="N", type=int, default=10, help="overlay period (default 10)")
    p.add_argument("--max-frames", metavar="N", type=int, default=None, help="stop after N frames")
    p.add_argument("--fps", type=float, default=None,
                   help="frame rate of an image folder (default 15) or override of the video's")
    p.add_argument("--pattern", default="*", help="file-name pattern of an image folder (default *)")
    p.add_argument("--trend-window", metavar="K", type=int, default=TREND_WINDOW,
                   help=f"frames over which the median change (the motion's local rate) is taken before the "
                        f"detrended jitter (default {TREND_WINDOW})")
    p.add_argument("--truth", metavar="CSV", type=Path, default=None,
                   help="ground truth per frame (the FILE.truth.csv of --simulate): its jitter and the errors")
    sim = p.add_argument_group("simulated sequence (no footage needed)")
    sim.add_argument("--simulate", action="store_true", help="render a sequence, write it, evaluate it")
    sim.add_argument("--out-video", metavar="FILE", type=Path, default=None,
                     help="the video to write (.avi: MJPG, .mp4: mp4v); FILE.camera.yaml and FILE.truth.csv beside it")
    sim.add_argument("--out-frames", metavar="DIR", type=Path, default=None,
                     help="also write the rendered frames, lossless, as DIR/frame_NNNNNN.png")
    sim.add_argument("--frames", type=int, default=90, help="frames to render (default 90: 6 s at 15 fps)")
    sim.add_argument("--motion", choices=MOTIONS, default="drive",
                     help="drive: 0.5 m/s down the corridor weaving +-0.15 m (default); static: standing still; "
                          "pan: standing, turning at 0.1 rad/s between -0.2 and +0.2 rad")
    sim.add_argument("--walkers", type=int, default=1, help="people walking ahead (default 1)")
    sim.add_argument("--seed", type=int, default=7, help="corridor decoration and sensor noise seed (default 7)")
    p.set_defaults(func=run)


# --------------------------------------------------------------------------------------------------------------
def run(args) -> int:
    from .. import Camera, WheelchairVsError

    if args.overlay_every < 1:
        raise WheelchairVsError(f"--overlay-every = {args.overlay_every}: expected an integer >= 1")
    if args.max_frames is not None and args.max_frames < 1:
        raise WheelchairVsError(f"--max-frames = {args.max_frames}: expected an integer >= 1")
    if args.trend_window < 1:
        raise WheelchairVsError(f"--trend-window = {args.trend_window}: expected an integer >= 1 frames")
    if args.simulate:
        for given, name in ((args.video, "VIDEO"), (args.camera, "--camera"), (args.config, "--config"),
                            (args.truth, "--truth"), (args.hfov, "--hfov")):
            if given is not None:
                raise WheelchairVsError(f"{name} is not used with --simulate (it writes the video, its camera YAML "
                                        "and its ground truth: re-run without --simulate to evaluate other files)")
        if args.out_video is None:
            raise WheelchairVsError("--simulate needs --out-video FILE (e.g. sim.avi or sim.mp4)")
        if args.frames < 2:
            raise WheelchairVsError(f"--frames = {args.frames}: expected an integer >= 2")
        args.camera, args.truth = simulate_sequence(args.out_video, args.frames, args.motion, args.seed,
                                                    args.walkers, args.out_frames)
        args.video = str(args.out_video)
        print(f"eval-video: rendered {args.frames} frames ({args.motion}) -> {args.out_video}, camera "
              f"{args.camera}, ground truth {args.truth}; re-run: wheelchair-vs eval-video {args.out_video} "
              f"--camera {args.camera} --truth {args.truth}", file=sys.stderr)
    elif args.video is None:
        raise WheelchairVsError("give VIDEO (a video file or a folder of images), or --simulate --out-video FILE")
    if args.hfov is not None:
        if args.camera is not None:
            raise WheelchairVsError("--hfov assumes a camera: give it or --camera FILE, not both")
        Camera.check_hfov(args.hfov)
    report, rows = evaluate(args)
    if args.csv is not None:
        write_csv(args.csv, rows)
    if args.json:
        json.dump(report, sys.stdout, indent=1)
        print()
    else:
        print_report(report)
    return 0


def _open(video: str, fps, pattern):
    """The frame source of VIDEO (sources.py's readers): an image folder or a video file."""
    from .. import WheelchairVsError
    from ..sources import ImageFolderSource, SourceError, VideoFileSource

    path = Path(video)
    if path.is_dir():
        try:
            return ImageFolderSource(path, fps or 15.0, pattern=pattern)
        except SourceError as exc:
            raise WheelchairVsError(f"{exc} (expected image files in the folder)") from None
    if not path.exists():
        raise WheelchairVsError(f"{path}: no such file or folder (expected a video file or a folder of images)")
    try:
        return VideoFileSource(path, fps=fps)
    except SourceError:
        raise WheelchairVsError(f"{path}: not a video OpenCV can open (expected a video file such as .mp4 or "
                                ".avi, or a folder of images)") from None


def _pipeline(args, size=None):
    """(Pipeline, the calibration's name, tracking on?); with --hfov the camera is assumed at ``size``
    (the first frame's width, height). The width check as width_check_of(args) says."""
    from .. import Camera, Pipeline, WheelchairVsError
    from ..config import default_control_params, load_config

    hfov = getattr(args, "hfov", None)
    control, perception, camera_file = default_control_params(), None, args.camera
    if args.config:
        cfg = load_config(args.config)
        control, perception = cfg.control_params(), cfg.perception_params()
        if camera_file is None and cfg.camera.calibration:
            camera_file = cfg.path(cfg.camera.calibration)
    if camera_file is None and hfov is None:
        raise WheelchairVsError("no calibration: give --camera FILE (or a --config with camera.calibration), or "
                                "--hfov DEG to assume one")
    from .. import PerceptionParams

    perception = perception if perception is not None else PerceptionParams()
    if getattr(args, "tracking", None) is not None:
        perception.tracking = args.tracking == "on"
    if not width_check_of(args)[0]:
        perception.width_tolerance = 0.0  # corridor_check.hpp: 0 turns the width check off
    if hfov is not None and args.camera is None:
        camera, camera_file = Camera.assumed(size[0], size[1], hfov)
    else:
        camera = Camera.from_file(camera_file)
    return Pipeline(camera, control, perception), str(camera_file), bool(perception.tracking)


def tracking_of(result):
    """``(indicator, tracked)``: what says whether the pipeline tracked this frame's lines instead of detecting
    them, and its answer; ``(None, False)`` when the result carries no such indicator. A ``tracked`` field of the
    result or of its features wins; else a ``track*`` stage in ``timings_ms`` without an ``lsd`` stage."""
    for obj, name in ((result, "result.tracked"), (getattr(result, "features", None), "features.tracked")):
        value = getattr(obj, "tracked", None)
        if value is not None:
            return name, bool(value)
    stages = dict(getattr(result, "timings_ms", {}) or {})
    track = [k for k in stages if str(k).startswith("track")]
    if track:
        return f"timings_ms['{track[0]}'] without 'lsd'", "lsd" not in stages
    return None, False


def _num(v) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def frame_row(index: int, t: float, path, result) -> dict:
    """One frame's figures (what the CSV holds)."""
    f = result.features
    vp = f.vp_px
    indicator, tracked = tracking_of(result)
    return {"frame": index, "t": t, "path": path, "status": str(result.status),
            "valid_vp": bool(f.valid_vp), "valid_left": bool(f.valid_left), "valid_right": bool(f.valid_right),
            "valid": bool(f.valid), "x_f": _num(f.x_f), "y_f": _num(f.y_f),
            "vp_u": math.nan if vp is None else _num(vp[0]), "vp_v": math.nan if vp is None else _num(vp[1]),
            "theta_m": _num(f.theta_m), "confidence": _num(f.confidence), "width_m": _num(f.width_m),
            "tracking_indicator": indicator, "tracked": tracked,
            "timings_ms": {str(k): _num(v) for k, v in dict(result.timings_ms).items()}}


def evaluate(args):
    """``(report, rows)``: runs the pipeline over args.video and summarizes."""
    import cv2
    from tqdm import tqdm

    from .. import WheelchairVsError
    from ..sources import ImageFolderSource, SourceError
    from . import output_folder

    from .. import set_num_threads
    from ..lsd_baseline import LsdBaseline

    # One thread, as bench: the speed target is a one-thread figure (the core's OpenCV is Debian's, the cv2
    # module's another build: both are set).
    set_num_threads(1)
    cv2.setNumThreads(1)
    # With --hfov the camera is assumed at the first frame's size: the pipeline is made then.
    pipe, camera_file, tracking = (None, None, None) if getattr(args, "hfov", None) is not None else _pipeline(args)
    cam = None if pipe is None else pipe.camera
    lsd_alone = None if getattr(args, "no_lsd_baseline", False) else LsdBaseline()
    source = _open(args.video, args.fps, args.pattern)
    truth = read_truth(args.truth) if args.truth is not None else None
    if args.overlay is not None:
        output_folder(args.overlay, "--overlay")
    announced = source.info.frame_count
    total = announced if args.max_frames is None else min(announced or args.max_frames, args.max_frames)
    rows, skipped, errors, overlays = [], [], [], 0
    bar = tqdm(total=total, unit="frame", desc="eval-video", file=sys.stderr, disable=not sys.stderr.isatty())
    try:
        while args.max_frames is None or len(rows) + len(errors) < args.max_frames:
            try:
                frame = source.read()
            except SourceError as exc:  # an unreadable image of a folder: counted, skipped (as replay does)
                if not isinstance(source, ImageFolderSource):
                    raise
                skipped.append(str(exc))
                bar.update(1)
                continue
            if frame is None:
                break
            h, w = frame.image.shape[:2]
            if pipe is None:
                pipe, camera_file, tracking = _pipeline(args, (w, h))
                cam = pipe.camera
            if (w, h) != (cam.width, cam.height):
                raise WheelchairVsError(
                    f"{frame.path or args.video}: frames are {w}x{h}, the calibration {camera_file} is for "
                    f"{cam.width}x{cam.height} (expected the calibration of this camera at this resolution)")
            t0 = time.perf_counter()
            try:
                result = pipe.perceive(frame.image, frame.stamp)
            except WheelchairVsError as exc:  # one frame the pipeline refuses: counted, the sequence goes on
                errors.append(f"frame {frame.index}: {exc}")
                bar.update(1)
                continue
            wall_ms = (time.perf_counter() - t0) * 1e3
            row = frame_row(frame.index, frame.stamp, frame.path, result)
            row["wall_ms"] = wall_ms
            if lsd_alone is not None:  # the baseline: OpenCV's LSD alone on the same frame, right after the step
                row["lsd_alone_ms"] = lsd_alone.time_ms(frame.image)
            if truth is not None:
                row.update(truth.get(frame.index, {}))
            rows.append(row)
            if args.overlay is not None and frame.index % args.overlay_every == 0:
                cv2.imwrite(str(args.overlay / f"frame_{frame.index:06d}.png"), pipe.overlay(frame.image, result))
                overlays += 1
            bar.update(1)
    finally:
        bar.close()
        source.close()
    read = len(rows) + len(errors)
    if read == 0:
        why = f" ({len(skipped)} unreadable, first: {skipped[0]})" if skipped else ""
        raise WheelchairVsError(f"{args.video}: no frame could be decoded{why} (expected a video or images)")
    stopped_early = args.max_frames is not None and read >= args.max_frames
    if (source.info.kind == "video" and announced and not stopped_early
            and read < announced - max(1, announced // 100)):
        raise WheelchairVsError(f"{args.video}: decoded {read} of the {announced} frames its header announces: the "
                                f"file looks truncated (expected all of them; --max-frames {read} evaluates the "
                                "readable part)")
    report = summarize(rows, trend_window=args.trend_window, errors=errors)
    report["speed"].update(threads=1, tracking=tracking)  # what this run set (above) and perceived with
    report["width_check"] = dict(zip(("on", "why"), width_check_of(args)))
    report["source"] = {"video": str(args.video), "kind": source.info.kind, "camera": camera_file,
                        "width": cam.width, "height": cam.height, "fps": source.info.fps,
                        "frames_announced": announced, "frames_read": read, "unreadable_skipped": len(skipped),
                        "first_unreadable": skipped[0] if skipped else None,
                        "overlays": None if args.overlay is None else {"dir": str(args.overlay), "written": overlays,
                                                                       "every": args.overlay_every}}
    return {"source": report.pop("source"), **report}, rows


# --------------------------------------------------------------------------------------------------------------
def _stats(values) -> dict:
    a = np.asarray(values, float)
    if a.size == 0:
        return {"median": None, "p90": None}
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90))}


def _local_rate(pair_index: np.ndarray, deltas: np.ndarray, window: int) -> np.ndarray:
    """Per frame-to-frame change, the median of the changes within ``window // 2`` frames of it (the window is
    cut at the ends of the sequence): the local rate of the motion (a turning or weaving camera); NaN where the
    window holds fewer than MIN_RATE_CHANGES changes (a change minus the median of itself and one other says
    nothing)."""
    half = window // 2
    out = np.full_like(deltas, np.nan)
    for j, i in enumerate(pair_index):
        lo, hi = np.searchsorted(pair_index, i - half), np.searchsorted(pair_index, i + half, side="right")
        if hi - lo >= MIN_RATE_CHANGES:
            out[j] = np.median(deltas[lo:hi], axis=0)
    return out


def jitter(index, values, window: int) -> dict:
    """|change| between consecutive frames (index i and i + 1) that both have the value: median and p90, raw and
    detrended (``detrended_*``: each change minus the median of the changes in a ``window``-frame window around
    it, i.e. without the local rate of the motion). ``values``: N, or N x 2 for a point (then the distance)."""
    index = np.asarray(index, int)
    values = np.asarray(values, float)
    pair = np.flatnonzero(np.diff(index) == 1) if index.size >= 2 else np.zeros(0, int)
    if pair.size == 0:
        return {"pairs": 0, "median": None, "p90": None, "detrended_median": None, "detrended_p90": None}
    d = values[pair + 1] - values[pair]
    r = d - _local_rate(index[pair], d, window)

    def size(v):
        return np.abs(v) if v.ndim == 1 else np.hypot(v[:, 0], v[:, 1])

    keep = np.isfinite(r) if r.ndim == 1 else np.isfinite(r).all(axis=1)
    raw, det = _stats(size(d)), _stats(size(r[keep]))
    return {"pairs": int(pair.size), **raw, "detrended_median": det["median"], "detrended_p90": det["p90"]}


JITTER_OF = (  # report name, row keys, the frames that have it
    ("x_f", ("x_f",), "valid_vp"),
    ("vp_u_px", ("vp_u",), "valid_vp"),
    ("vp_v_px", ("vp_v",), "valid_vp"),
    ("vp_px", ("vp_u", "vp_v"), "valid_vp"),
    ("theta_m_rad", ("theta_m",), "valid"),
)


def _jitter_block(rows, prefix: str, window: int) -> dict:
    out = {}
    for name, keys, valid in JITTER_OF:
        have = [r for r in rows if r.get(prefix + valid) and all(math.isfinite(r.get(prefix + k, math.nan))
                                                                 for k in keys)]
        vals = [[r[prefix + k] for k in keys] for r in have]
        out[name] = jitter([r["frame"] for r in have], np.asarray(vals).reshape(len(have), len(keys)).squeeze(-1)
                           if len(keys) == 1 else vals, window)
    return out


def summarize(rows, trend_window: int = TREND_WINDOW, errors=()) -> dict:
    """The report of per-frame rows (:func:`frame_row`): jitter, validity, status counts, time, tracking."""
    n = len(rows)
    report = {
        "frames": n,
        "jitter": {"definition": "|change| between consecutive frames (index i, i+1) that both have the feature; "
                                 f"detrended: each change minus the median change over the {trend_window} frames "
                                 "around it (the local rate of a turning or weaving camera)",
                   "trend_window_frames": trend_window, **_jitter_block(rows, "", trend_window)},
    }

    def share(pred):
        k = sum(1 for r in rows if pred(r))
        return {"frames": k, "share": k / n if n else None}

    report["validity"] = {"vp": share(lambda r: r["valid_vp"]), "left": share(lambda r: r["valid_left"]),
                          "right": share(lambda r: r["valid_right"]),
                          "both": share(lambda r: r["valid_left"] and r["valid_right"]),
                          "features": share(lambda r: r["valid"])}
    report["confidence"] = _stats([r["confidence"] for r in rows if math.isfinite(r["confidence"])])
    status = Counter(r["status"] for r in rows)
    if errors:
        status["error"] += len(errors)
    report["status"] = dict(status.most_common())
    report["errors"] = {"frames": len(errors), "first": errors[0] if errors else None}
    stages: dict = {}
    for r in rows:
        for k, v in r["timings_ms"].items():
            if math.isfinite(v):
                stages.setdefault(k, []).append(v)
    if "total" not in stages and rows:  # a pipeline without it: the sum of its stages
        stages["total"] = [sum(v for v in r["timings_ms"].values() if math.isfinite(v)) for r in rows]
    stages["total"] = stages.pop("total", [])  # last, after the stages in pipeline order
    report["timing_ms"] = {k: {**_stats(v), "frames": len(v)} for k, v in stages.items()}
    report["timing_ms_wall"] = _stats([r["wall_ms"] for r in rows if "wall_ms" in r])
    indicators = sorted({r["tracking_indicator"] for r in rows if r["tracking_indicator"]})
    tracked = [r for r in rows if r["tracked"]]
    detected = [r for r in rows if not r["tracked"]]
    report["tracking"] = {
        "indicator": ", ".join(indicators) if indicators else None,
        "tracked": len(tracked), "detected": len(detected),
        "total_ms_tracked": _stats([r["timings_ms"].get("total", math.nan) for r in tracked]),
        "total_ms_detected": _stats([r["timings_ms"].get("total", math.nan) for r in detected]),
        "note": None if indicators else "the pipeline reports no tracking (no 'tracked' field, no 'track' stage): "
                                        "every frame counted as detected",
    }
    report["speed"] = speed_block(rows)
    if any("gt_x_f" in r for r in rows):
        report["truth"] = _truth_block(rows, trend_window)
    return report


def speed_block(rows) -> dict:
    """The whole step (timings_ms total) over every frame against OpenCV's LSD alone on the same frames
    (``lsd_alone_ms``, when timed): medians, p90s and the ratio of the medians."""
    total = [r["timings_ms"].get("total", math.nan) for r in rows]
    total = [v for v in total if math.isfinite(v)]
    lsd = [r["lsd_alone_ms"] for r in rows if math.isfinite(r.get("lsd_alone_ms", math.nan))]
    out = {"total_ms": _stats(total), "opencv_lsd_alone_ms": _stats(lsd), "lsd_frames": len(lsd),
           "total_over_lsd_alone": speed_ratio(total, lsd), "targets": SPEED_TARGETS}
    return out


def _truth_block(rows, window: int) -> dict:
    """The ground truth's own frame-to-frame changes (the motion itself) and the perception's errors."""
    def err(key, gt, valid):
        return _stats([abs(r[key] - r[gt]) for r in rows
                       if r[valid] and math.isfinite(r.get(gt, math.nan)) and math.isfinite(r[key])])

    return {"jitter": _jitter_block(rows, "gt_", window),
            "error": {"x_f": err("x_f", "gt_x_f", "valid_vp"), "vp_u_px": err("vp_u", "gt_vp_u", "valid_vp"),
                      "vp_v_px": err("vp_v", "gt_vp_v", "valid_vp"),
                      "theta_m_rad": err("theta_m", "gt_theta_m", "valid")}}


# --------------------------------------------------------------------------------------------------------------
def write_csv(path: Path, rows) -> None:
    """One row per evaluated frame; a column ms_<stage> per stage of timings_ms seen in the sequence."""
    stages: dict = {}
    for r in rows:
        stages.update(dict.fromkeys(r["timings_ms"]))
    flat = [k for k in (rows[0] if rows else {}) if k != "timings_ms"]
    for r in rows:
        flat += [k for k in r if k != "timings_ms" and k not in flat]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(flat + [f"ms_{k}" for k in stages])
        for r in rows:
            w.writerow([_cell(r.get(k)) for k in flat] + [_cell(r["timings_ms"].get(k)) for k in stages])


def _cell(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, bool):
        return int(v)
    return f"{v:.6g}" if isinstance(v, float) else v


TRUTH_KEYS = ("x_f", "vp_u", "vp_v", "theta_m")


def read_truth(path: Path) -> dict:
    """frame -> {gt_x_f, gt_vp_u, gt_vp_v, gt_theta_m, gt_valid_vp, gt_valid} of a FILE.truth.csv."""
    from .. import WheelchairVsError

    try:
        with Path(path).open(newline="") as fh:
            out = {}
            for row in csv.DictReader(fh):
                vals = {f"gt_{k}": float(row[k]) if row[k] != "" else math.nan for k in TRUTH_KEYS}
                vals["gt_valid_vp"] = row["valid_vp"] == "1"
                vals["gt_valid"] = vals["gt_valid_vp"] and row["valid_left"] == "1" and row["valid_right"] == "1"
                out[int(row["frame"])] = vals
            return out
    except OSError as exc:
        raise WheelchairVsError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except (KeyError, ValueError) as exc:
        raise WheelchairVsError(f"{path}: not a ground-truth CSV of --simulate (expected columns frame, "
                                f"{', '.join(TRUTH_KEYS)}, valid_vp, valid_left, valid_right; {exc})") from None


# --------------------------------------------------------------------------------------------------------------
def sim_pose(motion: str, t: float):
    """Chair pose (x, y [m], yaw [rad], left positive) at time t of a simulated motion."""
    if motion == "static":
        return 3.0, 0.1, 0.0
    if motion == "pan":  # triangle wave: 0.1 rad/s, between -0.2 and +0.2 rad, starting at 0 turning left
        phase = (0.1 * t + 0.2) % 0.8
        return 3.0, 0.0, (phase if phase <= 0.4 else 0.8 - phase) - 0.2
    u, amp, period = 0.5, 0.15, 8.0  # drive: forward at u, weaving amp about the centre line, heading along it
    w = 2 * math.pi / period
    return 1.0 + u * t, amp * math.sin(w * t), math.atan2(amp * w * math.cos(w * t), u)


def simulate_sequence(out_video: Path, frames: int, motion: str, seed: int, walkers: int, out_frames=None):
    """Renders the sequence, writes the video (cv2.VideoWriter), ``<video>.camera.yaml`` and
    ``<video>.truth.csv``; returns their paths (camera, truth)."""
    import cv2

    from .. import CameraMount, WheelchairVsError
    from ..sim.core import camera_pose, ChairPose, CorridorRenderer, ground_truth_features, RenderSettings
    from ..camera import camera_info_yaml
    from ..sim.closed_loop import Scenario, make_camera, make_world
    from . import output_folder

    out_video = Path(out_video)
    fourcc = FOURCC.get(out_video.suffix.lower())
    if fourcc is None:
        raise WheelchairVsError(f"--out-video {out_video}: expected a name ending in {', '.join(FOURCC)}")
    duration = frames / SIM_FPS
    sc = Scenario(width_m=SIM_WIDTH_M, length_m=max(20.0, 1.0 + 0.5 * duration + 15.0), walkers=walkers, seed=seed,
                  fps=SIM_FPS)
    cam, world = make_camera(sc), make_world(sc)
    renderer, mount = CorridorRenderer(cam), CameraMount()
    out_video.parent.mkdir(parents=True, exist_ok=True)
    writer = cv2.VideoWriter(str(out_video), cv2.VideoWriter_fourcc(*fourcc), SIM_FPS, (cam.width, cam.height))
    if not writer.isOpened():
        raise WheelchairVsError(f"--out-video {out_video}: cv2.VideoWriter cannot write it ({fourcc})")
    if out_frames is not None:
        output_folder(out_frames, "--out-frames")
    camera_path = out_video.with_name(out_video.name + ".camera.yaml")
    truth_path = out_video.with_name(out_video.name + ".truth.csv")
    camera_path.write_text(camera_info_yaml(cam, camera_name="wheelchair_vs_sim", header=(
        f"the simulator's camera of {out_video.name} (wheelchair-vs eval-video --simulate)",)))
    keys = ("frame", "t", "x", "y", "yaw") + TRUTH_KEYS + ("valid_vp", "valid_left", "valid_right")
    from tqdm import tqdm

    with truth_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for k in tqdm(range(frames), unit="frame", desc="rendering", file=sys.stderr,
                      disable=not sys.stderr.isatty()):
            t = k / SIM_FPS
            # motion blur: three poses over the exposure ending at t; the truth is the middle one
            poses = [camera_pose(ChairPose(*sim_pose(motion, t - s * SIM_EXPOSURE_S)), mount)
                     for s in (1.0, 0.5, 0.0)]
            exposure = 1.0 + sc.exposure_drift * math.sin(2 * math.pi * t / sc.exposure_period_s)
            settings = RenderSettings(exposure=exposure, noise_sigma=sc.noise_sigma,
                                            noise_seed=seed * 7919 + k)
            image = renderer.render(world, poses, t, settings)
            bgr = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
            writer.write(bgr)
            if out_frames is not None:
                cv2.imwrite(str(Path(out_frames) / f"frame_{k:06d}.png"), image)
            gt = ground_truth_features(cam, poses[1], world)
            x, y, yaw = sim_pose(motion, t - 0.5 * SIM_EXPOSURE_S)
            w.writerow([k, f"{t:.6f}", f"{x:.6f}", f"{y:.6f}", f"{yaw:.6f}"]
                       + [f"{getattr(gt, key):.9g}" for key in TRUTH_KEYS]
                       + [int(bool(getattr(gt, key))) for key in ("valid_vp", "valid_left", "valid_right")])
    writer.release()
    return str(camera_path), truth_path


# --------------------------------------------------------------------------------------------------------------
def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def print_report(r: dict) -> None:
    s = r["source"]
    fps = f" @ {s['fps']:g} fps" if s["fps"] else ""
    print(f"{s['video']} ({s['kind']}, {s['width']}x{s['height']}{fps}), calibration {s['camera']}")
    if r.get("width_check"):
        print(f"width check: {r['width_check']['why']}")
    print(f"frames: {r['frames']} evaluated, {s['unreadable_skipped']} unreadable skipped"
          + (f" (first: {s['first_unreadable']})" if s["first_unreadable"] else "")
          + (f", {r['errors']['frames']} refused by the pipeline (first: {r['errors']['first']})"
             if r["errors"]["frames"] else ""))
    j = r["jitter"]
    truth = r.get("truth")
    print(f"jitter: |change| between consecutive frames, median / p90; detrended: minus the median change over "
          f"{j['trend_window_frames']} frames" + ("; truth: the same of the ground truth" if truth else ""))
    units = {"x_f": ("x_f", ".4f"), "vp_u_px": ("vp u [px]", ".2f"), "vp_v_px": ("vp v [px]", ".2f"),
             "vp_px": ("vp [px]", ".2f"), "theta_m_rad": ("theta_m [rad]", ".4f")}
    for key, (label, spec) in units.items():
        q = j[key]
        line = (f"  {label:<14} {_fmt(q['median'], spec):>8} / {_fmt(q['p90'], spec):<8}  detrended "
                f"{_fmt(q['detrended_median'], spec):>8} / {_fmt(q['detrended_p90'], spec):<8} ({q['pairs']} pairs)")
        if truth:
            g = truth["jitter"][key]
            line += f"  truth {_fmt(g['median'], spec)} / {_fmt(g['p90'], spec)}"
        print(line)
    if truth:
        e = truth["error"]
        print("error against the ground truth, median / p90: "
              + ", ".join(f"{units[k][0]} {_fmt(e[k]['median'], units[k][1])} / {_fmt(e[k]['p90'], units[k][1])}"
                          for k in ("x_f", "vp_u_px", "vp_v_px", "theta_m_rad")))
    v = r["validity"]
    print("validity: " + ", ".join(f"{name} {v[key]['frames']} ({100 * v[key]['share']:.0f}%)" for key, name in (
        ("vp", "vanishing point"), ("left", "left boundary"), ("right", "right boundary"), ("both", "both"),
        ("features", "x_f and theta_m"))) + f" of {r['frames']} frames")
    print("status: " + ", ".join(f"{k} {n}" for k, n in r["status"].items()))
    print("time [ms], median / p90: " + ", ".join(f"{k} {_fmt(q['median'], '.2f')} / {_fmt(q['p90'], '.2f')}"
                                                  for k, q in r["timing_ms"].items()))
    sp = r["speed"]
    mode = {True: "tracking on", False: "tracking off"}.get(sp.get("tracking"), "")
    threads = f"{sp['threads']} thread" if sp.get("threads") else ""
    line = (f"speed ({', '.join(x for x in (mode, threads) if x)}): whole step median "
            f"{_fmt(sp['total_ms']['median'], '.2f')} ms")
    if sp["lsd_frames"]:
        line += (f"; OpenCV LSD alone on the same {sp['lsd_frames']} frames {_fmt(sp['opencv_lsd_alone_ms']['median'], '.2f')}"
                 f" ms; ratio {_fmt(sp['total_over_lsd_alone'], '.3f')} (targets, tracking on at 640x480: median <= "
                 f"{sp['targets']['total_median_ms']:g} ms, ratio <= {sp['targets']['total_over_lsd_alone']:g})")
    else:
        line += " (LSD alone not timed: --no-lsd-baseline)"
    print(line)
    tr = r["tracking"]
    if tr["indicator"] is None:
        print(f"tracking: {tr['note']} ({tr['detected']})")
    else:
        print(f"tracking ({tr['indicator']}): {tr['tracked']} tracked, total "
              f"{_fmt(tr['total_ms_tracked']['median'], '.2f')} ms median; {tr['detected']} detected, total "
              f"{_fmt(tr['total_ms_detected']['median'], '.2f')} ms median")
    if s["overlays"]:
        print(f"overlays: {s['overlays']['written']} (one frame in {s['overlays']['every']}) in {s['overlays']['dir']}")
