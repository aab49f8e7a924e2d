"""wheelchair-vs: vision-based adaptive assistance and haptic guidance for wheelchair corridor following.

The C++ core (``wheelchair_vs._core``) holds the features, the control law of the paper (Narayanan et al.,
CVIU 2016) and the perception chain; this package re-exports a curated API over it.
"""
from importlib.metadata import PackageNotFoundError, version as _version

from . import _core
from ._core import AssistanceController, ControlOutput, ControlParams, Interval, WheelchairVsError
from ._core import SafetyOutput, SafetyParams, SafetySupervisor
from ._core import Features, Overlay, PerceptionParams, Pipeline, PipelineResult
from .camera import Camera

try:
    __version__ = _version("wheelchair-vs")
except PackageNotFoundError:  # pragma: no cover - running from a build tree
    __version__ = _core.__version__

__all__ = [
    "AssistanceController",
    "Camera",
    "ControlOutput",
    "ControlParams",
    "Features",
    "Interval",
    "Overlay",
    "PerceptionParams",
    "Pipeline",
    "PipelineResult",
    "SafetyOutput",
    "SafetyParams",
    "SafetySupervisor",
    "WheelchairVsError",
    "__version__",
]
