"""A camera sequence made from one real photograph by turning the camera about its centre.

A pure rotation of a pinhole camera maps its image by a homography, exactly, whatever the depth of the scene:
a pixel p' of the turned camera (intrinsics K') sees the direction d' = K'^-1 p' in its own frame, which is
d = R d' in the photograph's frame, seen at p ~ K d. So frame k is the photograph resampled at
p = K R_k K'^-1 p' (``cv2.warpPerspective`` with ``WARP_INVERSE_MAP``), and a direction known in the photograph
(its ground-truth forward vanishing direction f) is R_k^T f in frame k. The textures, clutter, contrast and lens
blur are the photograph's; only translation (parallax, a wall coming closer) is missing, so the sequence tests
the vanishing point's tracking on real images, not the boundaries' motion.

The turned camera zooms in by ``zoom`` (K' = K with f' = zoom f, same principal point) so that every frame lies
inside the photograph at the largest angles (no black border, whose straight edges would be lines).

Motion (the chair's camera weaving at 15 fps): pan ψ_k = pan_deg sin(2π t/period_s), tilt φ_k = tilt_deg
sin(2π t/(0.7 period_s)), t = k/fps; R_k = R_y(ψ_k) R_x(φ_k) in the camera frame (x right, y down, z forward).

Camera artifacts (``CameraArtifacts``, optional): what a video camera adds that the exact warp does not, with
the simulator's camera settings (sim/closed_loop.py's SimulationConfig and eval-video --simulate): motion blur
(the frame is the mean of ``sub_poses`` warps at t - exposure_s, ..., t; the truth stays that of the middle
one, as the simulator's), an auto-exposure gain 1 + drift sin(2π t / period), Gaussian sensor noise, and a
lossy codec (each frame JPEG-encoded and decoded: 8x8 blocks and ringing at edges, as a compressed video has).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class StillSequence:
    frames: list          # the images (same size and type as the photograph)
    K: np.ndarray         # 3x3 intrinsics of the turned camera, in [px]
    rotations: list       # R_k (3x3): directions of frame k to the photograph's frame
    fps: float

    def direction(self, k: int, d) -> np.ndarray:
        """A direction of the photograph's camera frame, in frame k's (R_k^T d)."""
        return self.rotations[k].T @ np.asarray(d, float)


@dataclass
class CameraArtifacts:
    exposure_s: float = 1.0 / 30.0   # motion blur: sub_poses poses over the exposure ending at t, in [s]
    sub_poses: int = 3               # 1: no motion blur
    noise_dn: float = 2.0            # Gaussian sensor noise, in [DN] (grey levels)
    exposure_drift: float = 0.15     # auto-exposure gain 1 + drift sin(2π t / exposure_period_s)
    exposure_period_s: float = 9.0
    jpeg_quality: int = 75           # each frame through JPEG at this quality (OpenCV's 0-100); 0: no codec
    seed: int = 0                    # the noise's

    def validate(self) -> None:
        from . import WheelchairVsError

        checks = (("exposure_s", self.exposure_s >= 0), ("sub_poses", self.sub_poses >= 1),
                  ("noise_dn", self.noise_dn >= 0), ("exposure_drift", 0 <= self.exposure_drift < 1),
                  ("exposure_period_s", self.exposure_period_s > 0), ("jpeg_quality", 0 <= self.jpeg_quality <= 100))
        for name, ok in checks:
            value = getattr(self, name)
            if not ok or not math.isfinite(value):
                raise WheelchairVsError(f"camera artifacts: {name} = {value} is out of range")


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_sequence(image: np.ndarray, K, n_frames: int = 30, fps: float = 15.0, pan_deg: float = 2.5,
                      tilt_deg: float = 0.7, period_s: float = 2.0, zoom: float = 1.15,
                      artifacts: CameraArtifacts | None = None) -> StillSequence:
    """The sequence of a camera with intrinsics K (no distortion: rectify first) turning as above; with
    ``artifacts``, blurred, exposed, noisy and compressed as above (the rotations are the middle poses')."""
    import cv2

    from . import WheelchairVsError

    if n_frames < 2:
        raise WheelchairVsError(f"rotation sequence: n_frames = {n_frames} must be >= 2")
    if not (zoom >= 1.0 and math.isfinite(zoom)):
        raise WheelchairVsError(f"rotation sequence: zoom = {zoom} must be >= 1")
    K = np.asarray(K, float)
    Kv = K.copy()
    Kv[0, 0] *= zoom
    Kv[1, 1] *= zoom
    Kv_inv = np.linalg.inv(Kv)
    h, w = image.shape[:2]
    corners = np.array([[0, 0, 1], [w - 1, 0, 1], [0, h - 1, 1], [w - 1, h - 1, 1]], float).T
    if artifacts is not None:
        artifacts.validate()
    rng = np.random.default_rng(artifacts.seed if artifacts is not None else 0)

    def rotation(t: float) -> np.ndarray:
        return _rot_y(math.radians(pan_deg) * math.sin(2 * math.pi * t / period_s)) @ \
            _rot_x(math.radians(tilt_deg) * math.sin(2 * math.pi * t / (0.7 * period_s)))

    def warp(k: int, R: np.ndarray) -> np.ndarray:
        H = K @ R @ Kv_inv  # frame pixel -> photograph pixel
        p = H @ corners
        p = p[:2] / p[2]
        if p.min() < -0.5 or p[0].max() > w - 0.5 or p[1].max() > h - 0.5:
            raise WheelchairVsError(f"rotation sequence: frame {k} leaves the photograph (zoom {zoom} too small "
                                    f"for pan {pan_deg} deg, tilt {tilt_deg} deg)")
        return cv2.warpPerspective(image, H, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                   borderMode=cv2.BORDER_REPLICATE)

    frames, rotations = [], []
    for k in range(n_frames):
        t = k / fps
        if artifacts is None:
            R = rotation(t)
            frames.append(warp(k, R))
            rotations.append(R)
            continue
        n = artifacts.sub_poses
        times = [t - artifacts.exposure_s * (1.0 - j / (n - 1)) for j in range(n)] if n > 1 else [t]
        acc = np.mean([warp(k, rotation(tj)).astype(np.float32) for tj in times], axis=0)
        gain = 1.0 + artifacts.exposure_drift * math.sin(2 * math.pi * t / artifacts.exposure_period_s)
        acc = acc * gain + rng.normal(0.0, artifacts.noise_dn, acc.shape) if artifacts.noise_dn > 0 else acc * gain
        frame = np.clip(np.rint(acc), 0, 255).astype(np.uint8)
        if artifacts.jpeg_quality > 0:
            ok, buf = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, int(artifacts.jpeg_quality)])
            frame = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
        frames.append(frame)
        rotations.append(rotation(times[len(times) // 2]))
    return StillSequence(frames, Kv, rotations, fps)
