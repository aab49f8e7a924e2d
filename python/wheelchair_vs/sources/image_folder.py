"""A folder of images, sorted, at a fixed rate; an unreadable image is a SourceError for that image."""
from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

from .frame_source import IMAGE_EXTENSIONS, Frame, FrameSource, SourceError, SourceInfo, _Pacer, read_image_file


class ImageFolderSource(FrameSource):
    """The images of a folder in sorted file-name order, at a fixed rate (stamp = index / fps)."""

    def __init__(self, folder, fps: float = 15.0, realtime: bool = False, grayscale: bool = False,
                 pattern: str = "*") -> None:
        super().__init__()
        if fps <= 0:
            raise ValueError(f"fps must be > 0, got {fps}")
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise FileNotFoundError(f"image folder not found: {self.folder}")
        self.files = sorted(p for p in self.folder.glob(pattern)
                            if p.is_file() and p.suffix.lower() in IMAGE_EXTENSIONS)
        if not self.files:
            raise SourceError(f"no images ({pattern}, {', '.join(IMAGE_EXTENSIONS)}) in {self.folder}")
        self.fps = float(fps)
        self.grayscale = grayscale
        self.info = SourceInfo(kind="folder", description=str(self.folder), fps=self.fps,
                               frame_count=len(self.files))
        self._pacer = _Pacer(self.fps, realtime)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        """The next image; an unreadable or truncated file raises SourceError (read_image_file) and the next
        call goes on with the file after it, so a caller may count it and continue."""
        if self._index >= len(self.files):
            return None
        index = self._next_index()
        path = self.files[index]
        image = read_image_file(path, grayscale=self.grayscale)
        self._pacer.wait(index)
        return Frame(image=image, stamp=index / self.fps, index=index, received=time.monotonic(), path=str(path))
