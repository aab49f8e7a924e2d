"""Chessboard calibration of the chair's camera (OpenCV), written as a ROS ``camera_info`` YAML.

ROS-free: the board is found with ``cv2.findChessboardCorners`` + ``cv2.cornerSubPix``, the intrinsics and
OpenCV's plumb_bob distortion (k1, k2, p1, p2, k3), or its rational model (k4, k5, k6 too: ROS
``rational_polynomial``, for wide-angle lenses), come from ``cv2.calibrateCamera`` (its fisheye model, ROS
``equidistant``, from ``cv2.fisheye.calibrate``), and the file has the
fields of ``camera_calibration``'s output (``image_width``, ``image_height``, ``camera_name``,
``camera_matrix``, ``distortion_model``, ``distortion_coefficients``, ``rectification_matrix``,
``projection_matrix``), so :meth:`wheelchair_vs.Camera.from_file` and ROS's ``camera_info_manager`` both
read it. ``wheelchair-vs calibrate`` (``commands/calibrate.py``) is the command around it.

Sizes: ``board`` is the count of INNER corners (cols, rows), ``square`` the side of a square in [m].
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

SQUARE_MIN, SQUARE_MAX = 0.005, 0.5   # plausible printed square sizes, in [m]
MIN_VIEWS = 8                          # fewer views than this do not constrain 9 parameters well
RMS_WARN = 1.0                         # reprojection RMS above this is suspect, in [px]
GRID = 3                               # coverage grid: GRID x GRID parts of the image
DETECT_MAX_SIDE = 1024                 # the board is searched on an image downscaled to this, in [px]

__all__ = [
    "Calibration", "Coverage", "View", "board_from_text", "calibrate", "camera_info_yaml", "check_square",
    "coverage", "draw_view", "find_board", "moved_enough", "object_points", "view_params",
]


# --------------------------------------------------------------------------------------------------------------
# Arguments
# --------------------------------------------------------------------------------------------------------------
def board_from_text(text: str) -> tuple[int, int]:
    """``"9x6"`` -> (9, 6): inner corners per row (cols) and per column (rows); ValueError names the value."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX*]\s*(\d+)\s*", str(text))
    if not m:
        raise ValueError(f"--board {text!r}: must be COLSxROWS, the INNER corners of the chessboard "
                         "(a board of 10x7 squares has 9x6 inner corners)")
    cols, rows = int(m.group(1)), int(m.group(2))
    if cols < 3 or rows < 3 or cols > 40 or rows > 40:
        raise ValueError(f"--board {text!r}: each count of inner corners must be between 3 and 40")
    return cols, rows


def check_square(square: float) -> float:
    """The square size in [m], within [SQUARE_MIN, SQUARE_MAX]; ValueError names the value."""
    try:
        s = float(square)
    except (TypeError, ValueError):
        raise ValueError(f"--square {square!r}: must be a number, the side of one square in metres") from None
    if not math.isfinite(s) or s <= 0:
        raise ValueError(f"--square {square!r}: must be > 0, the side of one square in metres")
    if not SQUARE_MIN <= s <= SQUARE_MAX:
        hint = f" ({s:g} mm would be --square {s / 1000:g})" if s > SQUARE_MAX else ""
        raise ValueError(f"--square {square!r}: must be the side of one square in metres, between "
                         f"{SQUARE_MIN:g} and {SQUARE_MAX:g}{hint}")
    return s


# --------------------------------------------------------------------------------------------------------------
# Detection
# --------------------------------------------------------------------------------------------------------------
def object_points(board: tuple[int, int], square: float) -> np.ndarray:
    """The board's inner corners in its own plane (z = 0), row by row, in [m]: (cols*rows, 3) float32."""
    cols, rows = board
    grid = np.zeros((rows * cols, 3), np.float32)
    grid[:, :2] = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * float(square)
    return grid


def _gray(image: np.ndarray) -> np.ndarray:
    import cv2

    if image.ndim == 2:
        return image
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def find_board(image: np.ndarray, board: tuple[int, int]) -> Optional[np.ndarray]:
    """The inner corners (cols*rows, 1, 2) float32 in image pixels, refined to sub-pixel, or None.

    Large images are searched downscaled (at most DETECT_MAX_SIDE px), the corners refined at full size."""
    import cv2

    gray = _gray(image)
    h, w = gray.shape[:2]
    scale = min(1.0, DETECT_MAX_SIDE / max(h, w))
    small = gray if scale == 1.0 else cv2.resize(gray, (round(w * scale), round(h * scale)),
                                                 interpolation=cv2.INTER_AREA)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK
    found, corners = cv2.findChessboardCorners(small, board, flags=flags)
    if not found or corners is None or len(corners) != board[0] * board[1]:
        return None
    corners = corners.astype(np.float32) / np.float32(scale)
    # Search window: under half the smallest corner spacing, so the refinement cannot jump to a neighbour.
    cols, rows = board
    grid = corners.reshape(rows, cols, 2)
    spacing = min(np.linalg.norm(np.diff(grid, axis=1), axis=2).min(),
                  np.linalg.norm(np.diff(grid, axis=0), axis=2).min())
    win = int(max(2, min(11, spacing / 2 - 1)))
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 0.01)
    return cv2.cornerSubPix(gray, corners, (win, win), (-1, -1), criteria)


@dataclass
class View:
    """One image in which the whole board was found."""

    name: str                 # file or frame the view came from
    corners: np.ndarray       # (N, 1, 2) float32, image pixels
    error: float = math.nan   # RMS reprojection error of this view after calibration, in [px]
    tilt_deg: float = math.nan      # angle between the board's normal and the optical axis, in [deg]
    distance: float = math.nan      # board centre to the camera, in [m]

    @property
    def outline_area(self) -> float:
        """Area of the convex hull of the corners, in [px^2]."""
        import cv2

        hull = cv2.convexHull(self.corners.reshape(-1, 2))
        return float(cv2.contourArea(hull))


def view_params(corners: np.ndarray, board: tuple[int, int], size: tuple[int, int]) -> np.ndarray:
    """What makes views different, as ROS camera_calibration measures it: the board's centre x and y (fractions
    of the image width and height), its size (sqrt of its outline's area over the image area) and its skew
    (how far from 90 deg the angles of its outer quadrilateral are: 0 square-on, 1 at 30 deg off)."""
    import cv2

    w, h = size
    cols, rows = board
    pts = corners.reshape(rows, cols, 2).astype(float)
    quad = [pts[0, 0], pts[0, -1], pts[-1, -1], pts[-1, 0]]
    skew = 0.0
    for i in range(4):
        a, b, c = quad[i - 1], quad[i], quad[(i + 1) % 4]
        u, v = a - b, c - b
        cosang = float(np.dot(u, v) / max(1e-9, np.linalg.norm(u) * np.linalg.norm(v)))
        skew = max(skew, abs(math.pi / 2 - math.acos(max(-1.0, min(1.0, cosang)))))
    area = float(cv2.contourArea(np.array(quad, np.float32)))
    centre = pts.reshape(-1, 2).mean(axis=0)
    return np.array([centre[0] / w, centre[1] / h, math.sqrt(max(0.0, area) / (w * h)),
                     min(1.0, skew / math.radians(30))])


def moved_enough(corners: np.ndarray, taken: Sequence[View], board: tuple[int, int], size: tuple[int, int],
                 min_move: float) -> bool:
    """True when the board differs from every view already taken by at least ``min_move`` in the sum of the
    absolute differences of :func:`view_params` (centre x, y, size, skew): a new position, scale or tilt, not
    the same view again."""
    p = view_params(corners, board, size)
    return all(np.abs(p - view_params(v.corners, board, size)).sum() >= min_move for v in taken)


# --------------------------------------------------------------------------------------------------------------
# Coverage
# --------------------------------------------------------------------------------------------------------------
_CELL_NAMES = [["top-left", "top", "top-right"], ["left", "centre", "right"],
               ["bottom-left", "bottom", "bottom-right"]]


@dataclass
class Coverage:
    counts: np.ndarray              # (GRID, GRID) corners seen in each part of the image (row = image row)
    area_min: float                 # smallest / largest board outline over the image area, fraction
    area_max: float
    tilt_min: float = math.nan      # board tilt range over the views, in [deg] (after calibration)
    tilt_max: float = math.nan
    warnings: list = field(default_factory=list)

    min_count: int = 1              # a part is covered with at least this many corners

    @property
    def cells_covered(self) -> int:
        return int((self.counts >= self.min_count).sum())

    def grid_text(self) -> str:
        return "\n".join("  " + " ".join(f"{int(c):6d}" for c in row) for row in self.counts)

    def summary(self) -> str:
        text = (f"coverage: {self.cells_covered}/{GRID * GRID} parts of the image covered; board size "
                f"{100 * self.area_min:.0f}-{100 * self.area_max:.0f} % of the image")
        if math.isfinite(self.tilt_min):
            text += f"; tilt {self.tilt_min:.0f}-{self.tilt_max:.0f} deg"
        return text


def coverage(views: Sequence[View], size: tuple[int, int]) -> Coverage:
    """Where the corners fell in a GRID x GRID split of the image, the spread of board size and tilt, and
    warnings when coverage is poor (an empty part of the image, one board size, no tilt)."""
    w, h = size
    counts = np.zeros((GRID, GRID), int)
    areas = []
    for v in views:
        pts = v.corners.reshape(-1, 2)
        col = np.clip((pts[:, 0] * GRID / w).astype(int), 0, GRID - 1)
        row = np.clip((pts[:, 1] * GRID / h).astype(int), 0, GRID - 1)
        np.add.at(counts, (row, col), 1)
        areas.append(v.outline_area / float(w * h))
    # A part is covered once corners of a quarter of a board have fallen in it.
    n_corners = views[0].corners.shape[0] if views else 4
    cov = Coverage(counts=counts, area_min=min(areas) if areas else 0.0, area_max=max(areas) if areas else 0.0,
                   min_count=max(1, n_corners // 4))
    tilts = [v.tilt_deg for v in views if math.isfinite(v.tilt_deg)]
    if tilts:
        cov.tilt_min, cov.tilt_max = min(tilts), max(tilts)
    empty = [_CELL_NAMES[r][c] if GRID == 3 else f"({r},{c})"
             for r in range(GRID) for c in range(GRID) if counts[r, c] < cov.min_count]
    if empty:
        cov.warnings.append(f"few or no corners in the {', '.join(empty)} of the image: hold the board there "
                            "too (the distortion is largest near the edges and corners)")
    if areas and cov.area_max < 0.15:
        cov.warnings.append(f"the board never covers more than {100 * cov.area_max:.0f} % of the image: "
                            "bring it closer for some views")
    if areas and len(areas) >= 2 and cov.area_max < 1.5 * cov.area_min:
        cov.warnings.append("the board is always about the same size: take views nearer and farther")
    if tilts and cov.tilt_max < 20.0:
        cov.warnings.append(f"the board is never tilted more than {cov.tilt_max:.0f} deg: tilt it up to "
                            "30-45 deg left/right and up/down (the focal length needs tilted views)")
    return cov


# --------------------------------------------------------------------------------------------------------------
# Calibration
# --------------------------------------------------------------------------------------------------------------
@dataclass
class Calibration:
    width: int
    height: int
    K: np.ndarray            # 3x3
    D: np.ndarray            # 5: k1, k2, p1, p2, k3; 8 (k4, k5, k6 too) for the rational model; 4 for the fisheye
    P: np.ndarray            # 3x4 projection of the rectified (undistorted) image
    rms: float               # RMS reprojection error over all corners, in [px]
    views: list
    fisheye: bool = False    # OpenCV's fisheye model (cv2.fisheye, ROS equidistant): D = k1-k4

    @property
    def fx(self) -> float:
        return float(self.K[0, 0])

    @property
    def fy(self) -> float:
        return float(self.K[1, 1])

    @property
    def cx(self) -> float:
        return float(self.K[0, 2])

    @property
    def cy(self) -> float:
        return float(self.K[1, 2])


def calibrate(views: Sequence[View], board: tuple[int, int], square: float, size: tuple[int, int],
              k3: bool = False, rational: bool = False, fisheye: bool = False) -> Calibration:
    """``cv2.calibrateCamera`` over the views; fills each view's error, tilt and distance.

    k3=False fixes k3 = 0 (as ROS camera_calibration does by default: enough for a normal lens, and a free
    k3 over few views tends to overfit). rational=True estimates OpenCV's rational model
    (``CALIB_RATIONAL_MODEL``: g = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶), k3 free; ROS
    camera_calibration's ``--k-coefficients 6``): for wide-angle lenses, with views reaching the corners.
    fisheye=True: OpenCV's fisheye model (``cv2.fisheye.calibrate``, θ_d = θ (1 + k1 θ² + ... + k4 θ⁸), skew
    fixed at 0, the extrinsics recomputed each iteration: what ROS camera_calibration does for a fisheye)."""
    import cv2

    if len(views) < 3:
        raise ValueError(f"calibration needs at least 3 views of the board, got {len(views)}")
    obj = object_points(board, square)
    objs = [obj] * len(views)
    imgs = [v.corners for v in views]
    if rational and fisheye:
        raise ValueError("--rational and --fisheye are two lens models: give one")
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-9)
    if fisheye:
        flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
        try:
            rms, K, D, rvecs, tvecs = cv2.fisheye.calibrate(
                [o.reshape(-1, 1, 3).astype(np.float64) for o in objs],
                [np.asarray(i, np.float64).reshape(-1, 1, 2) for i in imgs], size, None, None, flags=flags,
                criteria=criteria)
        except cv2.error as exc:
            raise ValueError(f"the fisheye calibration did not converge ({str(exc).strip().splitlines()[-1]}): "
                             "more views, nearer the image's corners, or without --fisheye") from None
    else:
        flags = cv2.CALIB_RATIONAL_MODEL if rational else (0 if k3 else cv2.CALIB_FIX_K3)
        rms, K, D, rvecs, tvecs = cv2.calibrateCamera(objs, imgs, size, None, None, flags=flags, criteria=criteria)
    n = 4 if fisheye else (8 if rational else 5)
    D = np.asarray(D, float).ravel()
    D = np.concatenate([D, np.zeros(max(0, n - D.size))])[:n]

    def project(r, t):
        if fisheye:
            return cv2.fisheye.projectPoints(obj.reshape(-1, 1, 3).astype(np.float64), r, t, K, D)
        return cv2.projectPoints(obj, r, t, K, D)

    for v, r, t in zip(views, rvecs, tvecs):
        proj, _ = project(r, t)
        v.error = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - v.corners.reshape(-1, 2)) ** 2, axis=1))))
        R, _ = cv2.Rodrigues(r)
        v.tilt_deg = float(np.degrees(np.arccos(min(1.0, abs(R[2, 2])))))
        v.distance = float(np.linalg.norm(R @ obj.mean(axis=0) + np.ravel(t)))
    # As ROS's mono calibrator with alpha = 0: the undistorted image keeps only valid pixels (its fisheye:
    # balance 0).
    if fisheye:
        new_K = cv2.fisheye.estimateNewCameraMatrixForUndistortRectify(K, D, size, np.eye(3), balance=0.0)
    else:
        new_K, _ = cv2.getOptimalNewCameraMatrix(K, D, size, 0.0, size)
    P = np.zeros((3, 4))
    P[:3, :3] = new_K
    return Calibration(width=int(size[0]), height=int(size[1]), K=np.asarray(K, float), D=D, P=P,
                       rms=float(rms), views=list(views), fisheye=bool(fisheye))


def camera_info_yaml(cal: Calibration, camera_name: str = "camera", header: Sequence[str] = ()) -> str:
    """The ROS camera_info YAML (``camera_calibration``'s layout, ``camera.camera_info_yaml``), with ``header``
    lines as # comments."""
    from .camera import Camera, camera_info_yaml as write

    if not re.fullmatch(r"[A-Za-z0-9_./-]+", camera_name):
        raise ValueError(f"--camera-name {camera_name!r}: use letters, digits and _ . / - only")
    k, d = np.asarray(cal.K, float).ravel(), [float(v) for v in np.asarray(cal.D, float).ravel()]
    # The model's own checks only: the command reads the written file back with Camera.from_file, whose
    # plausibility checks then name the file.
    camera = Camera(cal.width, cal.height, k[0], k[4], k[2], k[5], d, cal.fisheye)
    return write(camera, camera_name=camera_name, P=cal.P, header=header)


# --------------------------------------------------------------------------------------------------------------
# Preview
# --------------------------------------------------------------------------------------------------------------
def draw_view(image: np.ndarray, board: tuple[int, int], corners: Optional[np.ndarray],
              taken: Sequence[View] = (), label: str = "") -> np.ndarray:
    """The image with the detected corners (OpenCV's coloured rows), the corners of the views taken so far
    as grey dots, the coverage grid and a label."""
    import cv2

    out = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image[:, :, :3].copy()
    h, w = out.shape[:2]
    for i in range(1, GRID):
        cv2.line(out, (w * i // GRID, 0), (w * i // GRID, h - 1), (255, 255, 0), 1)
        cv2.line(out, (0, h * i // GRID), (w - 1, h * i // GRID), (255, 255, 0), 1)
    for v in taken:
        for x, y in v.corners.reshape(-1, 2):
            cv2.circle(out, (int(round(x)), int(round(y))), 2, (160, 160, 160), -1)
    if corners is not None:
        cv2.drawChessboardCorners(out, board, corners, True)
    if label:
        cv2.putText(out, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 255, 255), 1, cv2.LINE_AA)
    return out
