"""Live sources: a thread of theirs delivers into a newest-frame mailbox, so that a stalled driver cannot
block the loop (the base of :mod:`.capture` and :mod:`.gstreamer`)."""
from __future__ import annotations

import queue
import threading
import time
from typing import Optional

from .frame_source import Frame, FrameSource, SourceTimeout, _check_image

class _NewestItem:
    """A one-item mailbox between a producer thread and ``take``: a newer item replaces an unread one."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._item = None
        self._ended = False
        self.dropped = 0  # items replaced before they were read

    def put(self, item) -> None:
        with self._cond:
            if self._item is not None:
                self.dropped += 1
            self._item = item
            self._cond.notify_all()

    def end(self) -> None:
        """No more items: ``take`` returns the last unread item, then None at once."""
        with self._cond:
            self._ended = True
            self._cond.notify_all()

    def take(self, timeout: float):
        """The newest item; None once ended and empty; :class:`queue.Empty` after ``timeout`` [s] of neither."""
        with self._cond:
            if not self._cond.wait_for(lambda: self._item is not None or self._ended, timeout):
                raise queue.Empty
            item, self._item = self._item, None
            return item


class _GrabberSource(FrameSource):
    """A live source whose own thread puts ``(image, stamp)`` into ``self._frames`` (newest only) and sets
    ``self._error`` when it stops; ``read`` takes the newest, None once the mailbox ended (end of stream)."""

    def __init__(self, timeout: float) -> None:
        super().__init__()
        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 s, got {timeout}")
        self.timeout = float(timeout)
        self._frames = _NewestItem()
        self._error: Optional[str] = None

    @property
    def dropped(self) -> int:
        """Frames that a newer one replaced before ``read`` took them."""
        return self._frames.dropped

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        wait = self.timeout if timeout is None else float(timeout)
        try:
            item = self._frames.take(wait)
        except queue.Empty:
            why = f" ({self._error})" if self._error else ""
            raise SourceTimeout(f"{self.info.description}: no frame within {wait:.3f} s{why}") from None
        if item is None:  # end of stream
            return None
        image, stamp = item
        return Frame(image=_check_image(image, self.info.description), stamp=stamp, index=self._next_index(),
                     received=time.monotonic())


class _ThreadedCapture(_GrabberSource):
    """OpenCV capture read by a grabber thread."""

    def __init__(self, cap, timeout: float) -> None:
        super().__init__(timeout)
        self._cap = cap
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._grab_loop, name="wvs-capture", daemon=True)
        self._thread.start()

    def _grab_loop(self) -> None:
        while not self._stop.is_set():
            ok, image = self._cap.read()
            stamp = time.time()
            if not ok or image is None:
                # End of a file-like stream or a dead device: stop delivering; read() reports the timeout.
                self._error = "capture returned no frame"
                return
            self._frames.put((image, stamp))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        if not self._thread.is_alive():  # never release under a thread still inside read()
            self._cap.release()
