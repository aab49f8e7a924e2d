"""The simulator's C++ half, re-exported from the compiled core (the one place of ``wheelchair_vs.sim`` that
imports ``_core``): the corridor world, its renderer, chair and camera poses, and the exact features of a pose.

``ground_truth_features`` returns the same ``CorridorFeatures`` the perception does, so measured and true
features compare field by field (``f.x_f - gt.x_f``).
"""
from .._core import (CameraPose, ChairPose, CorridorAxis, CorridorRenderer, CorridorSpec, CorridorWorld,
                     RenderSettings, Turn, Walker, camera_pose, ground_truth_features, ground_truth_features_axis)
from .. import CameraMount

__all__ = [
    "CameraMount", "CameraPose", "ChairPose", "CorridorAxis", "CorridorRenderer", "CorridorSpec", "CorridorWorld",
    "RenderSettings", "Turn", "Walker", "camera_pose", "ground_truth_features", "ground_truth_features_axis",
]
