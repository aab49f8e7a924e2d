"""wheelchair-vs: vision-based adaptive assistance and haptic guidance for wheelchair corridor following.

The C++ core (``wheelchair_vs._core``) holds the features, the control law of the paper (Narayanan et al.,
CVIU 2016) and the perception chain; this package re-exports a curated API over it. This file and
``wheelchair_vs.sim.core`` (the simulator's half) are the only modules that import ``_core``: every other module
imports the core's types from here.
"""
from importlib.metadata import PackageNotFoundError, version as _version

from . import _core
from ._core import WheelchairVsError
# The feature vector s and the camera mount, shared by every layer (features.hpp, camera_mount.hpp).
from ._core import CameraMount, Features, line_rho_through, median_line
# The control law (§5) and the safety layer around it.
from ._core import AssistanceController, ControlInput, ControlOutput, ControlParams, Interval
from ._core import continuous_inverse, feature_jacobian, law_corridor_width, law_corridor_width_bounds, theta_star
from ._core import SAFETY_CAPS, SafetyInput, SafetyOutput, SafetyParams, SafetySupervisor
# Perception (§4): one frame in, CorridorFeatures out.
from ._core import CorridorFeatures, LineSegmentDetector, Overlay, PerceptionParams, Pipeline, PipelineResult
from ._core import set_num_threads
from ._core import Camera as _CoreCamera  # the base of camera.Camera, which adds the file readers
from .camera import Camera

try:
    __version__ = _version("wheelchair-vs")
except PackageNotFoundError:  # pragma: no cover - running from a build tree
    __version__ = _core.__version__

__all__ = [
    "AssistanceController",
    "Camera",
    "CameraMount",
    "ControlInput",
    "ControlOutput",
    "ControlParams",
    "CorridorFeatures",
    "Features",
    "Interval",
    "LineSegmentDetector",
    "Overlay",
    "PerceptionParams",
    "Pipeline",
    "PipelineResult",
    "SAFETY_CAPS",
    "SafetyInput",
    "SafetyOutput",
    "SafetyParams",
    "SafetySupervisor",
    "WheelchairVsError",
    "__version__",
    "continuous_inverse",
    "feature_jacobian",
    "law_corridor_width",
    "law_corridor_width_bounds",
    "line_rho_through",
    "median_line",
    "set_num_threads",
    "theta_star",
]
