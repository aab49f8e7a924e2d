"""Test helper: a ray-cast straight corridor for a level camera, with its exact features (the same scene as
cpp/tests/perception_scene.hpp). Corridor frame: X right, Y down, Z along the corridor; floor Y = h, walls
X = -d_left and X = +d_right. yaw > 0 turns the camera to the right."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shared_data import DATA as SHARED_DATA, shared_data  # noqa: F401  (WVS_TEST_DATA, skip or fail)


@dataclass
class Scene:
    h: float = 0.8
    d_left: float = 0.9
    d_right: float = 0.9
    yaw: float = 0.0


def _corridor_to_camera(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return R.T


def project(s: Scene, P):
    c = _corridor_to_camera(s.yaw) @ np.asarray(P, float)
    return c[0] / c[2], c[1] / c[2]


def exact_vp(s: Scene):
    return project(s, [0, 0, 1e9])


def exact_theta(s: Scene, X0: float) -> float:
    a = np.array(project(s, [X0, s.h, 3.0]))
    b = np.array(project(s, [X0, s.h, 30.0]))
    d = a - b
    if d[1] < 0:
        d = -d
    return math.atan2(-d[0], d[1])


def exact_theta_m(s: Scene) -> float:
    tl, tr = math.tan(exact_theta(s, -s.d_left)), math.tan(exact_theta(s, s.d_right))
    return math.atan(0.5 * (tl + tr))  # eq (5)


def render(cam, s: Scene) -> np.ndarray:
    """HxW uint8: floor 70 (stripes 110), walls 175/200 with doors (frames 40), ceiling 235."""
    u, v = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
    rays = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u)], -1)
    R = _corridor_to_camera(s.yaw).T  # camera -> corridor
    r = rays @ R.T
    rx, ry = r[..., 0], r[..., 1]
    inf = np.full(u.shape, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(ry > 1e-9, s.h / ry, inf)
        t_ceil = np.where(ry < -1e-9, (s.h - 2.5) / ry, inf)
        t_left = np.where(rx < -1e-9, -s.d_left / rx, inf)
        t_right = np.where(rx > 1e-9, s.d_right / rx, inf)
    ts = np.stack([t_floor, t_left, t_right, t_ceil])
    surface = np.argmin(ts, 0)
    t = np.min(ts, 0)
    t[~np.isfinite(t)] = 1e6  # a ray along the corridor axis: far away
    P = r * t[..., None]
    img = np.zeros(u.shape, np.uint8)
    floor = surface == 0
    img[floor] = 70
    stripes = floor & (np.mod(np.abs(P[..., 0] + 10.0), 0.6) < 0.04)
    img[stripes] = 110
    for sid, g, off in ((1, 175, 0.0), (2, 200, 2.0)):
        wall = surface == sid
        img[wall] = g
        m = np.mod(P[..., 2] + off + 400.0, 4.0)
        low = P[..., 1] > s.h - 2.0
        img[wall & low & (m > 1.0) & (m < 2.0)] = 120
        img[wall & low & (((m > 0.92) & (m < 1.0)) | ((m > 2.0) & (m < 2.08)))] = 40
    img[surface == 3] = 235
    return img
