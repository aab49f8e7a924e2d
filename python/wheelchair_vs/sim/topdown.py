"""Top-down view of the corridor, the chair's footprint and its trail, drawn with OpenCV (BGR uint8)."""
from __future__ import annotations

import math

import cv2
import numpy as np

__all__ = ["TopDownView"]


class TopDownView:
    """A window that follows the chair: forward (world x) up, left (world y) to the left."""

    def __init__(self, world, width_px: int = 320, height_px: int = 480, px_per_m: float = 60.0,
                 ahead_m: float = 5.5):
        self.world = world
        self.w, self.h, self.s = width_px, height_px, px_per_m
        self.ahead_m = ahead_m
        self.walls = np.asarray(world.wall_segments(), float)

    def _to_px(self, pts, cx: float) -> np.ndarray:
        pts = np.asarray(pts, float).reshape(-1, 2)
        # window centre: chair x + (ahead - visible/2); y = 0 at the middle of the panel
        top_x = cx + self.ahead_m
        u = self.w / 2 - pts[:, 1] * self.s
        v = (top_x - pts[:, 0]) * self.s
        return np.column_stack((u, v))

    def draw(self, chair_xy_yaw, corners, trail, fov_rad: float, cam_xy=None, collided: bool = False,
             label: str = "", h=(0.0, 0.0), force=(0.0, 0.0), people=()) -> np.ndarray:
        x, y, yaw = chair_xy_yaw
        img = np.full((self.h, self.w, 3), 245, np.uint8)
        # floor
        for seg in self.walls:
            a, b = self._to_px([seg[:2], seg[2:]], x)
            cv2.line(img, tuple(np.round(a).astype(int)), tuple(np.round(b).astype(int)), (40, 40, 40), 3, cv2.LINE_AA)
        for (px, py, pw) in people:
            c = self._to_px([(px, py)], x)[0]
            cv2.circle(img, tuple(np.round(c).astype(int)), max(3, int(0.25 * self.s)), (150, 110, 60), -1, cv2.LINE_AA)
        if len(trail) > 1:
            pts = self._to_px(trail, x).round().astype(np.int32)
            cv2.polylines(img, [pts], False, (200, 120, 0), 2, cv2.LINE_AA)
        if cam_xy is not None:
            c = self._to_px([cam_xy], x)[0]
            for s in (-1, 1):
                d = (cam_xy[0] + 2.0 * math.cos(yaw + s * fov_rad / 2), cam_xy[1] + 2.0 * math.sin(yaw + s * fov_rad / 2))
                e = self._to_px([d], x)[0]
                cv2.line(img, tuple(np.round(c).astype(int)), tuple(np.round(e).astype(int)), (160, 160, 160), 1, cv2.LINE_AA)
        poly = self._to_px(corners, x).round().astype(np.int32)
        colour = (0, 0, 220) if collided else ((0, 140, 255) if max(h) > 0 else (0, 160, 0))
        cv2.fillPoly(img, [poly], colour)
        cv2.polylines(img, [poly], True, (0, 0, 0), 1, cv2.LINE_AA)
        # heading arrow
        c = self._to_px([(x, y)], x)[0]
        e = self._to_px([(x + 0.8 * math.cos(yaw), y + 0.8 * math.sin(yaw))], x)[0]
        cv2.arrowedLine(img, tuple(np.round(c).astype(int)), tuple(np.round(e).astype(int)), (0, 0, 0), 2, cv2.LINE_AA)
        # force on the stick: f_x up, f_y right (force frame)
        base = np.array([self.w - 45, self.h - 45])
        cv2.circle(img, tuple(base), 32, (200, 200, 200), 1, cv2.LINE_AA)
        tip = base + np.array([force[1], -force[0]]) * 12.0
        if np.hypot(*force) > 1e-3:
            cv2.arrowedLine(img, tuple(base), tuple(np.round(tip).astype(int)), (180, 0, 180), 2, cv2.LINE_AA)
        cv2.putText(img, "F", (self.w - 80, self.h - 70), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (90, 90, 90), 1, cv2.LINE_AA)
        y0 = 18
        for line in label.split("\n"):
            cv2.putText(img, line, (6, y0), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
            y0 += 17
        return img
