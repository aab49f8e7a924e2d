"""A video file read with OpenCV; stamps are file time (index / fps), ``realtime`` paces delivery."""
from __future__ import annotations

import os
import time
from typing import Optional

from .frame_source import Frame, FrameSource, SourceError, SourceInfo, _Pacer, _check_image

class VideoFileSource(FrameSource):
    """A video file read with OpenCV. Stamps are the file's presentation times (index / fps)."""

    def __init__(self, path, fps: Optional[float] = None, realtime: bool = False) -> None:
        super().__init__()
        import cv2

        self.path = str(path)
        if not os.path.isfile(self.path):
            raise FileNotFoundError(f"video file not found: {self.path}")
        self._cap = cv2.VideoCapture(self.path)
        if not self._cap.isOpened():
            raise SourceError(f"video file could not be opened: {self.path}")
        file_fps = float(self._cap.get(cv2.CAP_PROP_FPS)) or 0.0
        self.fps = float(fps) if fps else (file_fps if file_fps > 0 else 30.0)
        count = int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT))
        self.info = SourceInfo(kind="video", description=self.path, fps=self.fps,
                               frame_count=count if count > 0 else None)
        self._pacer = _Pacer(self.fps, realtime)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        ok, image = self._cap.read()
        if not ok:
            return None
        index = self._next_index()
        self._pacer.wait(index)
        return Frame(image=_check_image(image, self.path), stamp=index / self.fps, index=index,
                     received=time.monotonic(), path=self.path)

    def close(self) -> None:
        self._cap.release()
