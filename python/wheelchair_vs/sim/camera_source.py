"""The simulated chair camera as a camera source (``sources.FrameSource``): the same interface as a real camera,
so the simulator feeds the chair's loop (``loop.ChairLoop``) the way ``run`` and the ROS node do.

``read()`` renders the view from the chair's pose at the simulated time (``CorridorRenderer``: motion blur
while turning, exposure drift, noise) and returns a ``Frame`` stamped with its capture time and received at
the same instant on the simulated clock. Without rendering (oracle runs) the frame has no image.
"""
from __future__ import annotations

import math
import time
from typing import Optional

from .. import CameraMount
from .core import camera_pose, ChairPose, CorridorRenderer, ground_truth_features, RenderSettings
from ..sources import Frame, FrameSource, SourceInfo

__all__ = ["SimCameraSource"]


class SimCameraSource(FrameSource):
    def __init__(self, world, camera, scenario, chair, clock, render: bool = True) -> None:
        super().__init__()
        self.world, self.camera, self.sc, self.chair, self.clock = world, camera, scenario, chair, clock
        self.mount = CameraMount()
        self.renderer = CorridorRenderer(camera) if render else None
        self.info = SourceInfo(kind="sim", description="simulated corridor camera", fps=scenario.fps,
                               granted={"width": camera.width, "height": camera.height, "fps": scenario.fps})
        self.last_render_ms = math.nan

    def pose(self):
        c = self.chair
        return camera_pose(ChairPose(c.x, c.y, c.yaw), self.mount)

    def ground_truth(self):
        """The true features of the current pose (ground_truth_features: a CorridorFeatures)."""
        return ground_truth_features(self.camera, self.pose(), self.world)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        t = self.clock()
        k = self._next_index()
        image = None
        self.last_render_ms = math.nan
        if self.renderer is not None:
            sc, chair = self.sc, self.chair
            t0 = time.perf_counter()
            pose = self.pose()
            poses = [pose]
            if abs(chair.omega) > sc.motion_blur_turn_rad_s:
                # the pose at the start of the exposure, from the current velocities
                x0 = chair.x - chair.u * sc.exposure_s * math.cos(chair.yaw)
                y0 = chair.y - chair.u * sc.exposure_s * math.sin(chair.yaw)
                start = ChairPose(x0, y0, chair.yaw - chair.omega * sc.exposure_s)
                poses = [camera_pose(start, self.mount), pose]
            exposure = 1.0 + sc.exposure_drift * math.sin(2 * math.pi * t / sc.exposure_period_s)
            settings = RenderSettings(exposure=exposure, noise_sigma=sc.noise_sigma,
                                            noise_seed=sc.seed * 7919 + k, shading_step=sc.render_step)
            image = self.renderer.render(self.world, poses, t, settings)
            self.last_render_ms = (time.perf_counter() - t0) * 1e3
        return Frame(image=image, stamp=t, index=k, received=t)
