"""Evaluation of the perception chain on real photographs (issue 3).

- YUD indoor (``yud-indoor/``): angle in degrees between the detected forward vanishing direction,
  back-projected with the intrinsics, and ``forward_direction_camera`` of ``ground_truth.json``.
- CMU corridor (``cmu-corridor/``): IoU between the floor region bounded by the detected wall/floor
  boundaries and the image bottom and the labelled floor mask, over the rows below the vanishing point.
- YUD more (``yud-more/``): the same angle, split by ``forward_in_frame``. In-frame images measure accuracy;
  out-of-frame ones (facing a wall, looking across) measure integrity: a status other than ``ok``, or ``ok``
  with an error of at most 5 degrees; ``ok`` with a larger error is a confident wrong corridor.
- Halves: the integrity checks and the confidence were tuned on yud-indoor and the TUNING half of yud-more
  (images sorted by name, even positions 0, 2, 4, ...); the odd positions are HELD OUT (``yud_more_half``).

- Any other set (``find_sets``: every folder of ``--data`` holding a ``ground_truth.json``, or ``--data`` itself):
  by what its images are labelled with (``set_kind``): ``forward_direction_camera`` as YUD, ``floor_mask`` as
  CMU. Nothing was tuned on it: its rows are held-out. ``forward_in_frame``, when not given, is whether the
  forward direction projects into the frame.

YUD's camera height and corridor widths are unknown (hand-held photographs), so the width check
(``width_tolerance``) is off for YUD; it is on for CMU and the rendered scenes. Each image is a new sequence
(the temporal filter is reset), and the data are read in place.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from . import ControlParams, PerceptionParams, Pipeline, WheelchairVsError
from .camera import Camera
from .lsd_baseline import LsdBaseline


def _imread(path: Path, flags=None) -> np.ndarray:
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_COLOR if flags is None else flags)
    if img is None:
        raise WheelchairVsError(f"cannot read image {path}")
    return img


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two undirected 3-D directions, in degrees."""
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    return math.degrees(math.acos(min(1.0, abs(float(a @ b)))))


def direction_of_pixel(cam: Camera, u: float, v: float) -> np.ndarray:
    """Back-projected viewing direction of a (rectified) pixel, camera frame (x right, y down, z forward)."""
    d = np.array([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0])
    return d / np.linalg.norm(d)


def _u_at(seg, v: float) -> float:
    (u1, v1), (u2, v2) = seg
    if abs(v2 - v1) < 1e-9:
        return float("nan")
    return u1 + (u2 - u1) * (v - v1) / (v2 - v1)


def floor_mask(shape, vp_px, left, right, floor_end_v=None) -> np.ndarray:
    """Floor region below the vanishing point (and below the detected far end of the floor, when given),
    between the boundary lines (or the image side when one is missing), down to the image bottom."""
    h, w = shape
    mask = np.zeros((h, w), bool)
    if vp_px is None or (left is None and right is None):
        return mask
    v0 = max(0, int(math.floor(vp_px[1])) + 1)
    if floor_end_v is not None:
        v0 = max(v0, int(math.ceil(floor_end_v)))
    cols = np.arange(w)
    for v in range(v0, h):
        lo = _u_at(left, v) if left is not None else -1.0
        hi = _u_at(right, v) if right is not None else float(w)
        if math.isnan(lo) or math.isnan(hi) or hi <= lo:
            continue
        mask[v] = (cols >= lo) & (cols <= hi)
    return mask


def iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else float("nan")


WRONG_DEG = 5.0  # an "ok" direction farther than this from the truth is a confident wrong corridor


VP_SET, FLOOR_SET = "vanishing_point", "floor"
KNOWN_SETS = {"yud-indoor": VP_SET, "yud-more": VP_SET, "cmu-corridor": FLOOR_SET}  # tuned on (in part)


def find_sets(data: Path) -> list[Path]:
    """The sets under ``data``: ``data`` itself when it holds a ground_truth.json, else each folder in it that
    does (name order)."""
    if (data / "ground_truth.json").is_file():
        return [data]
    if not data.is_dir():
        raise WheelchairVsError(f"--data {data} is not a folder")
    return sorted(d for d in data.iterdir() if d.is_dir() and (d / "ground_truth.json").is_file())


def set_kind(root: Path) -> str:
    """VP_SET when the images are labelled with ``forward_direction_camera``, FLOOR_SET with ``floor_mask``;
    WheelchairVsError naming the folder otherwise (or when its ground_truth.json is not a set's)."""
    gt = root / "ground_truth.json"
    try:
        doc = json.loads(gt.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise WheelchairVsError(f"{gt}: not a readable JSON document ({exc})") from None
    items = doc.get("images") if isinstance(doc, dict) else None
    if not isinstance(doc, dict) or "camera" not in doc or not isinstance(items, list) or not items \
            or not all(isinstance(i, dict) and "image" in i for i in items):
        raise WheelchairVsError(f"{gt}: needs a 'camera' block and a non-empty 'images' list of {{'image': ...}}")
    if all("forward_direction_camera" in i for i in items):
        return VP_SET
    if all("floor_mask" in i for i in items):
        return FLOOR_SET
    raise WheelchairVsError(f"{gt}: every image needs 'forward_direction_camera' (a vanishing-point set) or "
                            "'floor_mask' (a floor set)")


def _pixel_of(cam: Camera, direction) -> Optional[tuple]:
    """The pixel a camera-frame direction projects to through the intrinsics, None behind the camera."""
    d = np.asarray(direction, float)
    if not d[2] > 0:
        return None
    return (float(cam.fx * d[0] / d[2] + cam.cx), float(cam.fy * d[1] / d[2] + cam.cy))


def forward_in_frame(item: dict, cam: Camera) -> bool:
    """``forward_in_frame`` of the image when given, else whether its forward direction lies ahead of the
    camera and projects inside the frame (through the intrinsics; the distortion moves no point across the
    border of a lens that maps the image onto itself)."""
    if "forward_in_frame" in item:
        return bool(item["forward_in_frame"])
    px = _pixel_of(cam, item["forward_direction_camera"])
    return px is not None and 0.0 <= px[0] <= cam.width and 0.0 <= px[1] <= cam.height


def yud_more_half(names) -> dict:
    """name -> "tuning" (even position in name order) or "held-out" (odd position)."""
    return {n: ("tuning" if k % 2 == 0 else "held-out") for k, n in enumerate(sorted(names))}


def yud_perception(perception: Optional[PerceptionParams] = None) -> PerceptionParams:
    """The perception parameters for YUD: the given ones (or the defaults) with the width check off, since
    YUD's camera height and corridor widths are unknown."""
    p = perception if perception is not None else PerceptionParams()
    p.width_tolerance = 0.0
    return p


@dataclass
class YudRow:
    image: str
    error_deg: float
    ms: float
    detected_px: Optional[tuple]
    truth_px: Optional[tuple]  # the set's forward_vp_px, None when it gives none
    status: str = "ok"
    confidence: float = 0.0
    in_frame: bool = True
    half: str = "tuning"
    message: str = ""

    @property
    def wrong_ok(self) -> bool:
        """Status ok with the direction more than WRONG_DEG off."""
        return self.status == "ok" and self.error_deg > WRONG_DEG


@dataclass
class CmuRow:
    image: str
    iou: float          # floor bounded by the boundaries, the image bottom and the detected far end
    iou_no_end: float   # the same without the far end (the dataset README's measure as written)
    left: bool
    right: bool
    floor_end_v: Optional[float]
    ms: float
    status: str = "ok"


@dataclass
class Report:
    yud: list = field(default_factory=list)
    cmu: list = field(default_factory=list)
    peer: list = field(default_factory=list)  # (image, error_deg, ms) of Lu et al. 2017 when installed


def evaluate_yud(root: Path, perception: Optional[PerceptionParams] = None, halves: bool = False,
                 label: str = "tuning") -> list[YudRow]:
    """One row per image (in name order). halves: label the rows with yud_more_half (else all ``label``)."""
    doc = json.loads((root / "ground_truth.json").read_text())
    cam = Camera.from_dict(doc, source=root / "ground_truth.json")
    pipe = Pipeline(cam, ControlParams.paper_defaults(), yud_perception(perception))
    items = sorted(doc["images"], key=lambda i: i["image"])
    half = yud_more_half([i["image"] for i in items]) if halves else {}
    rows = []
    for item in items:
        img = _imread(root / item["image"])
        pipe.reset()
        t0 = time.perf_counter()
        res = pipe.step(img, t=0.0, u_op=0.0, omega_op=0.0)
        ms = (time.perf_counter() - t0) * 1e3
        vp = res.features.measured_vp_px  # also a point the integrity check refused: its error is shown
        truth = item["forward_direction_camera"]
        # The measured direction (x_f, y_f, 1): normalized, undistorted coordinates, so a set whose camera has
        # distortion is scored right too (measured_vp_px is in the lens's own pixels).
        f = res.features
        err = 90.0 if vp is None else angle_deg([f.x_f, f.y_f, 1.0], truth)
        truth_px = tuple(item["forward_vp_px"]) if item.get("forward_vp_px") is not None else _pixel_of(cam, truth)
        rows.append(YudRow(item["image"], err, ms, vp, truth_px, res.status,
                           float(res.features.confidence), forward_in_frame(item, cam),
                           half.get(item["image"], label), res.message))
    return rows


def evaluate_cmu(root: Path, perception: Optional[PerceptionParams] = None, overlay_dir: Optional[Path] = None):
    import cv2

    doc = json.loads((root / "ground_truth.json").read_text())
    cam = Camera.from_dict(doc, source=root / "ground_truth.json")
    pipe = Pipeline(cam, ControlParams.paper_defaults(), perception)
    rows = []
    for item in doc["images"]:
        img = _imread(root / item["image"])
        label = _imread(root / item["floor_mask"], cv2.IMREAD_GRAYSCALE)
        img = np.ascontiguousarray(img[: cam.height])
        truth = label[: cam.height] > 127
        pipe.reset()
        t0 = time.perf_counter()
        res = pipe.step(img, t=0.0)
        ms = (time.perf_counter() - t0) * 1e3
        f = res.features
        vp = f.measured_vp_px  # the floor region whatever the status (the boundary detector's measure)
        det = floor_mask(truth.shape, vp, f.left_boundary, f.right_boundary, f.floor_end_v)
        det_no_end = floor_mask(truth.shape, vp, f.left_boundary, f.right_boundary)
        if vp is not None:
            rows_below = np.zeros_like(truth)
            rows_below[max(0, int(math.floor(vp[1])) + 1):] = True
            score, score_no_end = iou(det, truth & rows_below), iou(det_no_end, truth & rows_below)
        else:
            score = score_no_end = 0.0
        rows.append(CmuRow(item["image"], score, score_no_end, f.valid_left, f.valid_right, f.floor_end_v, ms,
                           res.status))
        if overlay_dir is not None:
            overlay_dir.mkdir(parents=True, exist_ok=True)
            ov = pipe.overlay(img, res)
            cv2.imwrite(str(overlay_dir / (Path(item["image"]).stem + "_overlay.png")), ov)
    return rows


@dataclass
class SequenceFrame:
    image: str          # the photograph the sequence was made from
    frame: int
    tracking: bool      # the pipeline's tracking switch
    tracked: bool       # this frame was tracked (not fully detected)
    valid: bool         # features.valid_vp
    error_deg: float    # detected vs true forward direction of this frame (90 when no point)
    ms: float
    status: str = "ok"  # the pipeline's status (ok: the features the law acts on)
    track_loss: str = ""  # why the frame was not tracked (line_tracker.hpp), with tracking on
    lsd_ms: float = float("nan")  # OpenCV's LSD alone (default parameters, full size) on this frame, when asked
    theta_m: float = float("nan")  # the median line's angle (eq 5) when the frame is ok, in [rad]
    theta_l: float = float("nan")  # the boundaries' normal angles when found (ok or not), in [rad]
    theta_r: float = float("nan")


def photo_sequence(root: Path, item: dict, cam: Camera, n_frames: int = 30, artifacts=None, upscale: float = 1.0,
                   **motion):
    """(sequence, camera of its frames): the photograph ``item`` of a YUD set (an entry of its
    ground_truth.json; ``cam`` the set's camera, which must be undistorted) turned into a rotation sequence
    (still_sequence.rotation_sequence: n_frames, artifacts and motion as there), and the zoomed, distortion-free
    camera its frames are seen through. upscale >= 1: the photograph first resized by this factor (INTER_CUBIC)
    and its camera with it (Camera.resized: cv::resize's pixel centres), as a camera of higher resolution
    would see the scene (a 640x480 photograph at 2: 1280x960 frames)."""
    import cv2

    from .still_sequence import rotation_sequence

    if any(abs(c) > 0 for c in cam.dist):
        raise WheelchairVsError(f"{root}: rotation sequences need an undistorted camera (distortion {cam.dist})")
    if not (math.isfinite(upscale) and 1.0 <= upscale <= 8.0):
        raise WheelchairVsError(f"rotation sequences: upscale = {upscale} must be in [1, 8]")
    img = _imread(root / item["image"])
    h, w = img.shape[:2]
    W, H = int(round(w * upscale)), int(round(h * upscale))
    if (W, H) != (w, h):
        img = cv2.resize(img, (W, H), interpolation=cv2.INTER_CUBIC)
    big = cam.resized(W, H)  # CameraModel::resized, the pipeline's own convention
    K = np.array([[big.fx, 0.0, big.cx], [0.0, big.fy, big.cy], [0.0, 0.0, 1.0]])
    seq = rotation_sequence(img, K, n_frames=n_frames, artifacts=artifacts, **motion)
    kv = seq.K
    return seq, Camera(W, H, kv[0, 0], kv[1, 1], kv[0, 2], kv[1, 2], [0.0] * 5)


def sequence_error_deg(seq, vcam: Camera, k: int, item: dict, vp_px) -> float:
    """Error of frame k's vanishing point ``vp_px`` (rectified [px] of ``vcam``, None: no point, 90) against that
    frame's truth, the photograph's forward direction turned by R_k^T, in [deg]."""
    if vp_px is None:
        return 90.0
    return angle_deg(direction_of_pixel(vcam, *vp_px), seq.direction(k, item["forward_direction_camera"]))


def evaluate_sequences(root: Path, tracking: bool, perception: Optional[PerceptionParams] = None,
                       n_frames: int = 30, in_frame_only: bool = True, out_of_frame_only: bool = False,
                       lsd_baseline: bool = False, artifacts=None, upscale: float = 1.0,
                       **motion) -> list[SequenceFrame]:
    """Each photograph of a YUD set turned into a rotation sequence (still_sequence.py: exact, real textures),
    perceived frame after frame as the chair does (Pipeline.perceive, the temporal filter across frames, a reset
    between photographs), tracking on or off. The error of frame k is against R_k^T f of the photograph's truth.
    in_frame_only / out_of_frame_only: the photographs with the forward point in / out of frame only (neither:
    all); motion: rotation_sequence's pan_deg, tilt_deg, period_s, zoom (e.g. pan_deg=0, tilt_deg=0 for a
    still camera). lsd_baseline: also time OpenCV's LSD alone (default parameters, full size, as ``bench``) on
    each frame, after the pipeline's step (SequenceFrame.lsd_ms). artifacts: a still_sequence.CameraArtifacts
    (motion blur, exposure drift, sensor noise, JPEG) applied to every frame, or None for the exact frames.
    upscale: the photographs resized by this factor first (photo_sequence), a camera of higher resolution."""

    doc = json.loads((root / "ground_truth.json").read_text())
    cam = Camera.from_dict(doc, source=root / "ground_truth.json")
    p = yud_perception(perception if perception is not None else PerceptionParams())
    p.tracking = bool(tracking)
    lsd_full = LsdBaseline() if lsd_baseline else None
    out = []
    for item in sorted(doc["images"], key=lambda i: i["image"]):
        in_frame = forward_in_frame(item, cam)
        if (in_frame_only and not in_frame) or (out_of_frame_only and in_frame):
            continue
        seq, vcam = photo_sequence(root, item, cam, n_frames=n_frames, artifacts=artifacts, upscale=upscale,
                                   **motion)
        pipe = Pipeline(vcam, ControlParams.paper_defaults(), p)
        for k, frame in enumerate(seq.frames):
            t0 = time.perf_counter()
            res = pipe.perceive(frame, k / seq.fps)
            ms = (time.perf_counter() - t0) * 1e3
            f = res.features
            err = sequence_error_deg(seq, vcam, k, item, f.measured_vp_px)
            lsd_ms = lsd_full.time_ms(frame) if lsd_full is not None else float("nan")
            nan = float("nan")
            out.append(SequenceFrame(item["image"], k, bool(tracking), bool(res.tracked), bool(f.valid_vp), err, ms,
                                     res.status, str(res.track_loss) if tracking else "", lsd_ms,
                                     float(f.theta_m) if res.status == "ok" and f.valid else nan,
                                     float(f.theta_l) if f.valid_left else nan,
                                     float(f.theta_r) if f.valid_right else nan))
    return out


def frame_to_frame(frames, boundary_jump_deg: float = 3.0) -> dict:
    """Temporal stability of the features over consecutive frames of the same photograph: |Δθ_m| between two ok
    frames (median, p90, max, in [deg], and how many pairs exceed boundary_jump_deg), and how often a boundary
    found in both frames changed its angle by more than boundary_jump_deg (a full detection picking another of
    the scene's floor-parallel lines: a skirting's top or foot, a carpet's border). A rotation sequence turns
    the camera by at most 0.52 deg a frame, which moves θ_m and the boundaries' normal angles far less than
    that, so what these count is the perception's own jumping. ``theta_m_both_*``: the same |Δθ_m| over the
    pairs where both frames found both boundaries (on photographs of unknown camera height and corridor width a
    one-boundary θ_m comes from assumed ones, so a frame that loses a boundary jumps for that reason alone)."""
    dm, dm_both, changes, pairs = [], [], 0, 0

    def both(f):
        return math.isfinite(f.theta_l) and math.isfinite(f.theta_r)

    for a, b in zip(frames, frames[1:]):
        if a.image != b.image or b.frame != a.frame + 1:
            continue
        if math.isfinite(a.theta_m) and math.isfinite(b.theta_m):
            dm.append(math.degrees(abs(b.theta_m - a.theta_m)))
            if both(a) and both(b):
                dm_both.append(dm[-1])
        for x, y in ((a.theta_l, b.theta_l), (a.theta_r, b.theta_r)):
            if math.isfinite(x) and math.isfinite(y):
                pairs += 1
                changes += math.degrees(abs(y - x)) > boundary_jump_deg
    def jumps(values):
        d = np.asarray(values, float)
        return d, (None if d.size == 0 else {"median": float(np.median(d)), "p90": float(np.percentile(d, 90)),
                                             "max": float(d.max())})

    d, stats = jumps(dm)
    d2, stats2 = jumps(dm_both)
    return {"theta_m_pairs": int(d.size), "theta_m_jump_deg": stats,
            "theta_m_jumps_over": int((d > boundary_jump_deg).sum()),
            "theta_m_both_pairs": int(d2.size), "theta_m_both_jump_deg": stats2,
            "theta_m_both_jumps_over": int((d2 > boundary_jump_deg).sum()), "boundary_pairs": pairs,
            "boundary_changes_over": changes, "threshold_deg": boundary_jump_deg}


def _adapt_peer_to_opencv(module) -> None:
    """lu-vp-detect 1.0.4 expects LSD's OpenCV 4 output shape N x 1 x 4; OpenCV 5 returns N x 4. Give the
    module a cv2 whose LSD answers in the old shape (nothing else changes)."""
    import types

    import cv2

    if getattr(module.cv2, "_wvs_adapted", False):
        return

    class _LSD:
        def __init__(self, inner):
            self._inner = inner

        def detect(self, img):
            out = list(self._inner.detect(img))
            if out[0] is not None:
                out[0] = np.asarray(out[0]).reshape(-1, 1, 4)
            return tuple(out)

    shim = types.SimpleNamespace(**{k: getattr(cv2, k) for k in dir(cv2) if not k.startswith("__")})
    shim.createLineSegmentDetector = lambda *a, **k: _LSD(cv2.createLineSegmentDetector(*a, **k))
    shim._wvs_adapted = True
    module.cv2 = shim


def evaluate_peer_yud(root: Path) -> Optional[list]:
    """Lu et al. 2017 (PyPI lu-vp-detect) on the same images; None when the package is not installed.
    Per image (name, error_deg, ms, forward_error_deg): error_deg is the most lenient matching (closest of its
    three directions to the truth, as in the dataset's README); forward_error_deg is the error of the direction
    the peer would follow, the one of its three closest to the optical axis (it has no status: it always
    answers)."""
    try:
        from lu_vp_detect import VPDetection
        from lu_vp_detect import vp_detection as _lu_module
    except Exception:  # not installed, or its dependencies missing
        return None
    _adapt_peer_to_opencv(_lu_module)
    doc = json.loads((root / "ground_truth.json").read_text())
    c = doc["camera"]
    out = []
    for item in doc["images"]:
        det = VPDetection(length_thresh=30, principal_point=(c["cx"], c["cy"]), focal_length=c["fx"], seed=1337)
        t0 = time.perf_counter()
        det.find_vps(str(root / item["image"]))
        ms = (time.perf_counter() - t0) * 1e3
        truth = np.asarray(item["forward_direction_camera"], float)
        # Its vanishing points in pixels, back-projected with the same intrinsics.
        dirs = [np.array([(u - c["cx"]) / c["fx"], (v - c["cy"]) / c["fy"], 1.0]) for u, v in np.asarray(det.vps_2D)]
        errs = [angle_deg(d, truth) for d in dirs]
        forward = min(range(len(dirs)), key=lambda k: angle_deg(dirs[k], np.array([0.0, 0.0, 1.0])))
        out.append((item["image"], min(errs), ms, errs[forward]))
    return out


@dataclass
class SyntheticRow:
    y_m: float          # chair centre from the corridor centre line, left positive, in [m]
    yaw_rad: float      # heading, left positive, in [rad]
    valid: bool
    x_f_error: float    # |x_f - x_f exact|, normalized
    theta_m_error: float  # |θ_m - θ_m exact|, in [rad]


def evaluate_synthetic(width_m: float = 1.8, ys=(-0.45, -0.25, 0.0, 0.25, 0.45),
                       yaws=(-0.25, -0.1, 0.0, 0.1, 0.25), perception: Optional[PerceptionParams] = None):
    """x_f and θ_m errors against the exact values over a sweep of lateral positions and headings, on
    frames of the simulator's renderer (distorted lens, noise, a person walking ahead; issue 4).
    None when the simulator is not available."""
    try:
        from . import CameraMount
        from .sim.core import camera_pose, ChairPose, CorridorRenderer, ground_truth_features, RenderSettings
        from .sim.closed_loop import Scenario, make_camera, make_world
    except Exception:
        return None
    sc = Scenario(width_m=width_m, length_m=30.0, walkers=1)
    cam = make_camera(sc)
    world = make_world(sc)
    renderer = CorridorRenderer(cam)
    mount = CameraMount()
    params = ControlParams.paper_defaults()
    params.corridor_width = width_m
    pipe = Pipeline(Camera(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy, list(cam.dist)), params, perception)
    rows = []
    for y in ys:
        for yaw in yaws:
            pose = camera_pose(ChairPose(2.0, y, yaw), mount)
            gt = ground_truth_features(cam, pose, world)
            img = renderer.render(world, [pose], 0.0, RenderSettings(noise_seed=7))
            pipe.reset()
            f = pipe.step(img, t=0.0).features
            ok = bool(f.valid) and bool(gt.valid_vp)
            rows.append(SyntheticRow(y, yaw, ok, abs(f.x_f - gt.x_f) if ok else float("nan"),
                                     abs(f.theta_m - gt.theta_m) if ok else float("nan")))
    return rows
