"""The source interface: :class:`FrameSource`, :class:`Frame` (with the calibration a source may carry, a
:class:`camera.Camera`), :class:`SourceInfo`, the errors and the checked image-file reader."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Optional

import numpy as np

if TYPE_CHECKING:
    from ..camera import Camera

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm")
VIDEO_EXTENSIONS = (".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg")


class SourceTimeout(TimeoutError):
    """A live source delivered no frame within its timeout."""


class SourceError(RuntimeError):
    """A source could not be opened or returned an unusable frame."""


@dataclass
class Frame:
    image: np.ndarray                 # HxW uint8 gray or HxWx3 uint8 BGR
    stamp: float                      # capture time, in [s] (source clock: wall, ROS or file time)
    index: int                        # frame number since the source opened
    received: float = 0.0             # when the frame reached us, time.monotonic(), in [s] (the loop's clock)
    camera_info: Optional["Camera"] = None  # the source's calibration (a ROS camera_info), when it has one
    path: Optional[str] = None        # file the frame came from, when there is one


@dataclass
class SourceInfo:
    kind: str                                   # "capture", "gstreamer", "video", "folder", "ros", "rosbag"
    description: str                            # device / path / topic
    requested: dict = field(default_factory=dict)  # width, height, fps asked for (live cameras)
    granted: dict = field(default_factory=dict)    # width, height, fps the driver reports
    frame_count: Optional[int] = None           # number of frames for finite sources, when known
    fps: Optional[float] = None                 # nominal rate, in [Hz]

    def summary(self) -> str:
        text = f"{self.kind}: {self.description}"
        if self.requested:
            req = "x".join(str(self.requested.get(k, "?")) for k in ("width", "height"))
            gr = "x".join(str(self.granted.get(k, "?")) for k in ("width", "height"))
            text += (f" (requested {req} @ {self.requested.get('fps', '?')} fps,"
                     f" granted {gr} @ {self.granted.get('fps', '?')} fps)")
        elif self.granted.get("width") and self.granted.get("height"):
            fps = self.granted.get("fps")
            text += f" ({self.granted['width']}x{self.granted['height']} @ {f'{fps:g}' if fps else '?'} fps)"
        elif self.fps:
            text += f" @ {self.fps:g} fps"
        if self.frame_count is not None:
            text += f", {self.frame_count} frames"
        return text


class FrameSource:
    """Base class: ``read(timeout)``, iteration, ``close()``, context manager."""

    default_timeout = 1.0  # in [s]

    def __init__(self) -> None:
        self.info = SourceInfo(kind="?", description="?")
        self._index = 0

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __iter__(self) -> Iterator[Frame]:
        while True:
            frame = self.read()
            if frame is None:
                return
            yield frame

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _next_index(self) -> int:
        i = self._index
        self._index += 1
        return i


def read_image_file(path, grayscale: bool = False) -> np.ndarray:
    """An image file as HxW gray or HxWx3 BGR uint8. A file that is missing, empty, not an image or cut short
    (a JPEG without its end-of-image marker, a PNG without its IEND chunk: OpenCV would decode the part that
    is there and fill the rest with grey, and the perception would find "features" in the grey) raises
    SourceError naming the file and what is wrong."""
    import cv2

    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SourceError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if not data:
        raise SourceError(f"{path}: empty file")
    head = data[:8]
    # In a JPEG's entropy-coded data every 0xFF byte is stuffed (FF 00), so FF D9 in the last 4 KiB is the
    # end-of-image marker (some cameras append a trailer after it).
    if head[:2] == b"\xff\xd8" and b"\xff\xd9" not in data[-4096:]:
        raise SourceError(f"{path}: truncated JPEG (no end-of-image marker FFD9): the file was cut short")
    if head == b"\x89PNG\r\n\x1a\n" and b"IEND" not in data[-16:]:
        raise SourceError(f"{path}: truncated PNG (no IEND chunk): the file was cut short")
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE if grayscale else cv2.IMREAD_COLOR)
    if image is None:
        raise SourceError(f"{path}: not an image OpenCV can decode ({len(data)} bytes)")
    return _check_image(image, str(path))


def _check_image(image, what: str) -> np.ndarray:
    if image is None or not isinstance(image, np.ndarray) or image.size == 0:
        raise SourceError(f"{what}: empty or unreadable image")
    if image.dtype != np.uint8:
        raise SourceError(f"{what}: image dtype {image.dtype}, expected uint8")
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.ndim == 3 and image.shape[2] == 4:
        import cv2

        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    if not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] == 3)):
        raise SourceError(f"{what}: image shape {image.shape}, expected HxW or HxWx3")
    return image




class _Pacer:
    def __init__(self, fps: float, realtime: bool) -> None:
        self.period = 1.0 / fps if fps > 0 else 0.0
        self.realtime = realtime
        self._t0: Optional[float] = None

    def wait(self, index: int) -> None:
        if not self.realtime or self.period <= 0:
            return
        now = time.monotonic()
        if self._t0 is None:
            self._t0 = now
        delay = self._t0 + index * self.period - now
        if delay > 0:
            time.sleep(delay)
