"""OpenCV capture from a device index or a V4L2 path."""
from __future__ import annotations

from typing import Optional

from .frame_source import SourceError, SourceInfo
from .live import _ThreadedCapture

class CaptureSource(_ThreadedCapture):
    """OpenCV capture from a device index (``0``) or a V4L2 path (``/dev/video0``).

    ``width``, ``height``, ``fps`` are requested from the driver; ``info.granted`` holds what it reports back.
    """

    def __init__(self, device, width: Optional[int] = None, height: Optional[int] = None,
                 fps: Optional[float] = None, timeout: float = 1.0, api: Optional[int] = None,
                 fourcc: Optional[str] = None) -> None:
        import cv2

        if isinstance(device, str) and device.isdigit():
            device = int(device)
        if api is None:
            api = cv2.CAP_V4L2 if (isinstance(device, int) or str(device).startswith("/dev/")) else cv2.CAP_ANY
        cap = cv2.VideoCapture(device, api)
        if not cap.isOpened():
            raise SourceError(f"camera {device!r}: could not be opened")
        requested = {}
        if fourcc:  # e.g. "MJPG": many USB cameras reach their highest rates only compressed
            if len(fourcc) != 4:
                raise ValueError(f"fourcc must be 4 characters, got {fourcc!r}")
            cap.set(cv2.CAP_PROP_FOURCC, cv2.VideoWriter_fourcc(*fourcc))
            requested["fourcc"] = fourcc
        if width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, int(width))
            requested["width"] = int(width)
        if height:
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, int(height))
            requested["height"] = int(height)
        if fps:
            cap.set(cv2.CAP_PROP_FPS, float(fps))
            requested["fps"] = float(fps)
        granted = {"width": int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)),
                   "height": int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)),
                   "fps": float(cap.get(cv2.CAP_PROP_FPS))}
        code = int(cap.get(cv2.CAP_PROP_FOURCC))
        if code > 0:
            granted["fourcc"] = "".join(chr((code >> (8 * i)) & 0xFF) for i in range(4))
        super().__init__(cap, timeout)
        self.info = SourceInfo(kind="capture", description=f"camera {device}", requested=requested,
                               granted=granted, fps=granted["fps"] or None)
