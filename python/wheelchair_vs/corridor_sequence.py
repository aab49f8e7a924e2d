"""A rendered corridor sequence with ground truth, for timing and checking the line tracking (issue 13).

The chair drives down a straight corridor at ``speed`` [m/s] and weaves: its heading is
ψ(t) = ``yaw_amplitude`` sin(2π t / ``turn_period``) [rad], so it turns at up to
ω = 2π ``yaw_amplitude`` / ``turn_period`` [rad/s] (0.39 rad/s by default); positions integrate the unicycle
at the frame rate. Frames
come from the simulator's renderer (``CorridorRenderer``) through the simulated lens (barrel distortion
k1 = -0.25, k2 = 0.07, as the simulator's scenarios), with sensor noise and, while turning faster than
0.3 rad/s, motion blur (two poses over a 20 ms exposure). Ground truth: ``ground_truth_features`` of each pose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import Camera, CameraMount, CorridorFeatures
from .sim.core import (camera_pose, ChairPose, CorridorRenderer, CorridorSpec, CorridorWorld, ground_truth_features,
                       RenderSettings, Walker)
__all__ = ["SequenceFrame", "sequence_camera", "render_sequence"]


@dataclass
class SequenceFrame:
    t: float             # capture time, in [s]
    image: np.ndarray    # HxW uint8 gray, distorted as the camera says
    truth: CorridorFeatures  # ground_truth_features: x_f, y_f, theta_l, theta_r, theta_m, valid_* ...
    pose: object         # the ChairPose


def sequence_camera(width: int = 640, height: int = 480, hfov_deg: float = 85.0,
                    distortion=(-0.25, 0.07, 0.0, 0.0, 0.0)):
    """The simulator's chair camera: centred principal point, square pixels, a barrel lens."""
    f = width / (2.0 * math.tan(math.radians(hfov_deg) / 2.0))
    return Camera(width, height, f, f, width / 2.0, height / 2.0, list(distortion))


def render_sequence(n_frames: int = 90, fps: float = 15.0, speed: float = 0.6, yaw_amplitude: float = 0.25,
                    turn_period: float = 4.0, seed: int = 5, walkers: int = 0, noise_sigma: float = 2.0,
                    camera=None, start_y: float = 0.1, blank_frames=()) -> tuple:
    """(camera, [SequenceFrame]) of the chair weaving down a 1.5 m corridor. ``blank_frames``: indices whose
    image is replaced by a uniform grey frame (a cut: no corridor in view)."""
    cam = camera if camera is not None else sequence_camera()
    people = [Walker(6.0 + 2.0 * k, 0.3 - 0.4 * k, 0.6, 0.1, 0.5, 1.75, 0.25) for k in range(walkers)]
    world = CorridorWorld(CorridorSpec(width=1.5, length=25.0, seed=seed, walkers=people))
    renderer = CorridorRenderer(cam)
    mount = CameraMount()
    x, y = 0.0, start_y
    w = 2.0 * math.pi / turn_period
    dt = 1.0 / fps
    exposure = 0.02
    frames = []
    for k in range(n_frames):
        t = k * dt
        yaw = yaw_amplitude * math.sin(w * t)
        omega = yaw_amplitude * w * math.cos(w * t)
        chair = ChairPose(x, y, yaw)
        pose = camera_pose(chair, mount)
        poses = [pose]
        if abs(omega) > 0.3:
            start = ChairPose(x - speed * exposure * math.cos(yaw), y - speed * exposure * math.sin(yaw),
                                    yaw - omega * exposure)
            poses = [camera_pose(start, mount), pose]
        settings = RenderSettings(noise_sigma=noise_sigma, noise_seed=seed * 7919 + k)
        if k in blank_frames:
            image = np.full((cam.height, cam.width), 128, np.uint8)
        else:
            image = renderer.render(world, poses, t, settings)
        frames.append(SequenceFrame(t, image, ground_truth_features(cam, pose, world), chair))
        mid = yaw_amplitude * math.sin(w * (t + 0.5 * dt))  # midpoint heading over the frame
        x += speed * math.cos(mid) * dt
        y += speed * math.sin(mid) * dt
    return cam, frames
