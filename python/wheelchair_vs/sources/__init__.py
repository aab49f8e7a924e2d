"""Camera sources: one interface, several backends.

Every source yields :class:`Frame` objects (image + capture timestamp) through ``read(timeout)``:

- ``read`` returns the next frame, ``None`` at the end of a finite stream (video file, image folder, rosbag),
  and raises :class:`SourceTimeout` when a live source delivers nothing for ``timeout`` seconds — a camera
  that stops is detected, never waited on forever.
- ``info`` says what the source is and, for live cameras, what was requested and what the driver granted.

Backends: :class:`CaptureSource` (OpenCV capture from a device index or a V4L2 path),
:class:`GStreamerSource` (a GStreamer pipeline through PyGObject), :class:`VideoFileSource`,
:class:`ImageFolderSource` (sorted images at a fixed rate), and the two ROS backends of the ``ros`` package:
``ros.image_source.RosImageSource`` (a ``sensor_msgs/Image`` topic, + ``CameraInfo``) and
``ros.bag_source.RosbagSource``. :func:`open_source` picks one from a string.

The ROS backends are imported by :func:`open_source` only when asked for: the other sources work on a machine
without ROS.

One file per backend: :mod:`.frame_source` (the interface), :mod:`.live` (the mailbox of the live sources),
:mod:`.capture`, :mod:`.gstreamer`, :mod:`.video_file`, :mod:`.image_folder`; :func:`open_source` here.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from .capture import CaptureSource
from .frame_source import (IMAGE_EXTENSIONS, VIDEO_EXTENSIONS, Frame, FrameSource, SourceError, SourceInfo,
                           SourceTimeout, read_image_file)
from .gstreamer import (GST_APT_PACKAGES, GST_BGR_TAIL, GST_SINK_NAME, GStreamerSource, gst_modules,  # noqa: F401
                        gstreamer_available, image_from_sample)
from .image_folder import ImageFolderSource
from .live import _NewestItem  # noqa: F401  (tests feed it directly)
from .video_file import VideoFileSource

__all__ = ["IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS", "CaptureSource", "Frame", "FrameSource",
           "GST_APT_PACKAGES", "GStreamerSource", "ImageFolderSource", "SourceError", "SourceInfo", "SourceTimeout",
           "VideoFileSource", "gst_modules", "gstreamer_available", "image_from_sample", "open_source",
           "read_image_file"]


def open_source(spec, fps: Optional[float] = None, width: Optional[int] = None, height: Optional[int] = None,
                timeout: float = 1.0, realtime: bool = False, topic: Optional[str] = None,
                pattern: str = "*", fourcc: Optional[str] = None) -> FrameSource:
    """A source from a string:

    ``0`` / ``/dev/video0`` → :class:`CaptureSource`; a string with ``!`` → :class:`GStreamerSource`;
    ``ros:TOPIC`` → ``ros.image_source.RosImageSource``; a ``.bag`` file → ``ros.bag_source.RosbagSource``;
    a folder → :class:`ImageFolderSource`; any other file → :class:`VideoFileSource`.
    """
    if isinstance(spec, int):
        return CaptureSource(spec, width, height, fps, timeout, fourcc=fourcc)
    spec = str(spec)
    if spec.isdigit() or spec.startswith("/dev/video"):
        return CaptureSource(spec, width, height, fps, timeout, fourcc=fourcc)
    if "!" in spec:
        return GStreamerSource(spec, timeout)
    if spec.startswith("ros:"):
        from ..ros.image_source import RosImageSource

        return RosImageSource(spec[4:] or "camera/image_raw", timeout=timeout)
    path = Path(spec)
    if path.is_dir():
        return ImageFolderSource(path, fps or 15.0, realtime=realtime, pattern=pattern)
    if not path.exists():
        raise FileNotFoundError(f"camera source not found: {spec}")
    if path.suffix.lower() == ".bag":
        from ..ros.bag_source import RosbagSource

        return RosbagSource(path, topic=topic)
    return VideoFileSource(path, fps=fps, realtime=realtime)
