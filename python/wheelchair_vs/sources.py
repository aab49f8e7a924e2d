"""Camera sources: one interface, several backends.

Every source yields :class:`Frame` objects (image + capture timestamp) through ``read(timeout)``:

- ``read`` returns the next frame, ``None`` at the end of a finite stream (video file, image folder, rosbag),
  and raises :class:`SourceTimeout` when a live source delivers nothing for ``timeout`` seconds — a camera
  that stops is detected, never waited on forever.
- ``info`` says what the source is and, for live cameras, what was requested and what the driver granted.

Backends: :class:`CaptureSource` (OpenCV capture from a device index or a V4L2 path),
:class:`GStreamerSource` (an OpenCV GStreamer pipeline string), :class:`VideoFileSource`,
:class:`ImageFolderSource` (sorted images at a fixed rate), :class:`RosImageSource` (a ``sensor_msgs/Image``
topic, + ``CameraInfo``) and :class:`RosbagSource`. :func:`open_source` picks one from a string.

ROS is imported lazily, only by the ROS backends: the other sources work on a machine without ROS.
"""
from __future__ import annotations

import os
import queue
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Optional

import numpy as np

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm")
VIDEO_EXTENSIONS = (".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg")


class SourceTimeout(TimeoutError):
    """A live source delivered no frame within its timeout."""


class SourceError(RuntimeError):
    """A source could not be opened or returned an unusable frame."""


@dataclass
class CameraInfoData:
    """The calibration part of a ``sensor_msgs/CameraInfo`` (ROS-free copy)."""

    width: int              # image width, in [px]
    height: int             # image height, in [px]
    K: tuple                # 3x3 intrinsic matrix, row-major, in [px]
    D: tuple                # distortion coefficients (plumb_bob: k1, k2, p1, p2, k3)
    distortion_model: str = "plumb_bob"

    @property
    def fx(self) -> float:
        return float(self.K[0])

    @property
    def fy(self) -> float:
        return float(self.K[4])

    @property
    def cx(self) -> float:
        return float(self.K[2])

    @property
    def cy(self) -> float:
        return float(self.K[5])


@dataclass
class Frame:
    image: np.ndarray                 # HxW uint8 gray or HxWx3 uint8 BGR
    stamp: float                      # capture time, in [s] (source clock: wall, ROS or file time)
    index: int                        # frame number since the source opened
    received: float = 0.0             # wall-clock time the frame reached us, in [s] (for latency)
    camera_info: Optional[CameraInfoData] = None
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


# --------------------------------------------------------------------------------------------------------------
# Live OpenCV captures (device, V4L2 path, GStreamer): a grabber thread so that a stalled driver cannot block us.
# --------------------------------------------------------------------------------------------------------------
class _ThreadedCapture(FrameSource):
    def __init__(self, cap, timeout: float) -> None:
        super().__init__()
        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 s, got {timeout}")
        self.timeout = float(timeout)
        self._cap = cap
        self._frames: "queue.Queue[tuple]" = queue.Queue(maxsize=1)  # latest frame only
        self._stop = threading.Event()
        self._error: Optional[str] = None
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
            item = (image, stamp)
            try:
                self._frames.put_nowait(item)
            except queue.Full:  # drop the stale frame, keep the newest
                try:
                    self._frames.get_nowait()
                except queue.Empty:
                    pass
                self._frames.put_nowait(item)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        wait = self.timeout if timeout is None else float(timeout)
        try:
            image, stamp = self._frames.get(timeout=wait)
        except queue.Empty:
            why = f" ({self._error})" if self._error else ""
            raise SourceTimeout(f"{self.info.description}: no frame within {wait:.3f} s{why}") from None
        image = _check_image(image, self.info.description)
        return Frame(image=image, stamp=stamp, index=self._next_index(), received=time.time())

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        if not self._thread.is_alive():  # never release under a thread still inside read()
            self._cap.release()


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


def gstreamer_available() -> bool:
    """True when the installed OpenCV was built with GStreamer."""
    import cv2

    for line in cv2.getBuildInformation().splitlines():
        if "GStreamer" in line:
            return "YES" in line
    return False


class GStreamerSource(_ThreadedCapture):
    """An OpenCV GStreamer pipeline ending in ``appsink`` (e.g. ``v4l2src ! videoconvert ! appsink``)."""

    def __init__(self, pipeline: str, timeout: float = 1.0) -> None:
        import cv2

        if not gstreamer_available():
            raise SourceError("GStreamer pipeline given but this OpenCV build has no GStreamer support "
                              "(cv2.getBuildInformation(): GStreamer NO); use Debian's python3-opencv or a "
                              "device index / V4L2 path")
        cap = cv2.VideoCapture(pipeline, cv2.CAP_GSTREAMER)
        if not cap.isOpened():
            raise SourceError(f"GStreamer pipeline could not be opened: {pipeline}")
        super().__init__(cap, timeout)
        self.info = SourceInfo(kind="gstreamer", description=pipeline,
                               granted={"width": int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)),
                                        "height": int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)),
                                        "fps": float(cap.get(cv2.CAP_PROP_FPS))})


# --------------------------------------------------------------------------------------------------------------
# Finite sources: files. Timestamps are file time (frame index / fps); ``realtime`` paces delivery to the clock.
# --------------------------------------------------------------------------------------------------------------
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
                     received=time.time(), path=self.path)

    def close(self) -> None:
        self._cap.release()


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
        import cv2

        if self._index >= len(self.files):
            return None
        index = self._next_index()
        path = self.files[index]
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE if self.grayscale else cv2.IMREAD_COLOR)
        if image is None:
            raise SourceError(f"{path}: could not be read as an image")
        self._pacer.wait(index)
        return Frame(image=_check_image(image, str(path)), stamp=index / self.fps, index=index,
                     received=time.time(), path=str(path))


# --------------------------------------------------------------------------------------------------------------
# ROS image conversion (np.frombuffer, no cv_bridge).
# --------------------------------------------------------------------------------------------------------------
_ENCODINGS = {  # encoding -> (channels, dtype)
    "mono8": (1, np.uint8), "8UC1": (1, np.uint8), "bgr8": (3, np.uint8), "rgb8": (3, np.uint8),
    "8UC3": (3, np.uint8), "bgra8": (4, np.uint8), "rgba8": (4, np.uint8), "8UC4": (4, np.uint8),
    "mono16": (1, np.uint16), "16UC1": (1, np.uint16),
}


def image_from_msg(msg) -> np.ndarray:
    """``sensor_msgs/Image`` → HxW uint8 gray or HxWx3 uint8 BGR (a copy owned by numpy)."""
    enc = msg.encoding
    if enc not in _ENCODINGS:
        raise SourceError(f"unsupported image encoding {enc!r} (supported: {', '.join(_ENCODINGS)})")
    channels, dtype = _ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    itemsize = np.dtype(dtype).itemsize
    if h <= 0 or w <= 0 or step < w * channels * itemsize or len(msg.data) < h * step:
        raise SourceError(f"inconsistent image message: {w}x{h}, step {step}, {len(msg.data)} bytes, {enc}")
    rows = np.frombuffer(msg.data, np.uint8, count=h * step).reshape(h, step)
    pixels = rows[:, : w * channels * itemsize]
    if itemsize > 1:
        big = bool(msg.is_bigendian)
        pixels = pixels.copy().view(np.dtype(dtype).newbyteorder(">" if big else "<")).reshape(h, w)
        return (pixels >> 8).astype(np.uint8)
    image = pixels.reshape(h, w, channels) if channels > 1 else pixels.reshape(h, w)
    if enc == "rgb8":
        image = image[:, :, ::-1]
    elif enc in ("bgra8", "8UC4"):
        image = image[:, :, :3]
    elif enc == "rgba8":
        image = image[:, :, 2::-1]
    return np.ascontiguousarray(image)


def image_to_msg(image: np.ndarray, stamp: Optional[float] = None, frame_id: str = "camera"):
    """HxW uint8 (mono8) or HxWx3 uint8 BGR (bgr8) → ``sensor_msgs/Image``."""
    import rospy
    from sensor_msgs.msg import Image

    image = np.ascontiguousarray(image)
    if image.dtype != np.uint8 or image.ndim not in (2, 3):
        raise SourceError(f"image_to_msg: expected uint8 HxW or HxWx3, got {image.dtype} {image.shape}")
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(time.time() if stamp is None else stamp)
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding = "mono8" if image.ndim == 2 else "bgr8"
    msg.is_bigendian = 0
    msg.step = int(image.shape[1] * (1 if image.ndim == 2 else image.shape[2]))
    msg.data = image.tobytes()
    return msg


def camera_info_from_msg(msg) -> CameraInfoData:
    return CameraInfoData(width=int(msg.width), height=int(msg.height), K=tuple(float(v) for v in msg.K),
                          D=tuple(float(v) for v in msg.D), distortion_model=msg.distortion_model or "plumb_bob")


def _stamp_of(msg, fallback: float) -> float:
    stamp = msg.header.stamp.to_sec() if getattr(msg, "header", None) is not None else 0.0
    return stamp if stamp > 0 else fallback


class RosImageSource(FrameSource):
    """A ``sensor_msgs/Image`` topic (+ ``CameraInfo``). Needs ``rospy.init_node`` done by the caller.

    Stamps are the message header stamps (receive time when the header is zero). Keeps the newest frame only.
    """

    def __init__(self, topic: str = "camera/image_raw", info_topic: Optional[str] = "camera/camera_info",
                 timeout: float = 0.3) -> None:
        super().__init__()
        import rospy
        from sensor_msgs.msg import CameraInfo, Image

        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 s, got {timeout}")
        self.timeout = float(timeout)
        self.camera_info: Optional[CameraInfoData] = None
        self._frames: "queue.Queue[Frame]" = queue.Queue(maxsize=1)
        self._subs = [rospy.Subscriber(topic, Image, self._on_image, queue_size=1, buff_size=2 ** 24)]
        if info_topic:
            self._subs.append(rospy.Subscriber(info_topic, CameraInfo, self._on_info, queue_size=1))
        self.info = SourceInfo(kind="ros", description=rospy.resolve_name(topic))

    def _on_info(self, msg) -> None:
        self.camera_info = camera_info_from_msg(msg)

    def _on_image(self, msg) -> None:
        import rospy

        try:
            now = time.time()
            frame = Frame(image=image_from_msg(msg), stamp=_stamp_of(msg, now), index=-1, received=now,
                          camera_info=self.camera_info)
        except Exception as exc:  # a bad message must not kill the subscriber thread
            rospy.logerr_throttle(1.0, f"{self.info.description}: dropped image: {exc}")
            return
        try:
            self._frames.put_nowait(frame)
        except queue.Full:
            try:
                self._frames.get_nowait()
            except queue.Empty:
                pass
            self._frames.put_nowait(frame)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        wait = self.timeout if timeout is None else float(timeout)
        try:
            frame = self._frames.get(timeout=wait)
        except queue.Empty:
            raise SourceTimeout(f"{self.info.description}: no image within {wait:.3f} s") from None
        frame.index = self._next_index()
        return frame

    def close(self) -> None:
        for sub in self._subs:
            sub.unregister()


class RosbagSource(FrameSource):
    """The images of one topic of a rosbag (``sensor_msgs/Image`` or ``CompressedImage``), in bag order.

    Stamps are the header stamps (bag time when zero). ``joy_topic`` messages (``sensor_msgs/Joy``) are
    collected alongside, so that a replay can use the recorded user command (:meth:`joy_at`).
    """

    def __init__(self, path, topic: Optional[str] = None, joy_topic: Optional[str] = "joy") -> None:
        super().__init__()
        import rosbag

        self.path = str(path)
        if not os.path.isfile(self.path):
            raise FileNotFoundError(f"rosbag not found: {self.path}")
        self._bag = rosbag.Bag(self.path, "r")
        topics = self._bag.get_type_and_topic_info().topics
        image_topics = [name for name, t in topics.items()
                        if t.msg_type in ("sensor_msgs/Image", "sensor_msgs/CompressedImage")]
        if topic is None:
            if not image_topics:
                raise SourceError(f"{self.path}: no sensor_msgs/Image topic in the bag")
            preferred = [t for t in image_topics if t.rstrip("/").endswith("image_raw")]
            topic = (preferred or sorted(image_topics))[0]
        elif topic not in topics:
            raise SourceError(f"{self.path}: no topic {topic!r} (image topics: {', '.join(image_topics) or 'none'})")
        self.topic = topic
        count = topics[topic].message_count
        freq = topics[topic].frequency
        self.info = SourceInfo(kind="rosbag", description=f"{self.path}:{topic}", frame_count=count,
                               fps=float(freq) if freq else None)
        self.camera_info: Optional[CameraInfoData] = None
        for name, t in topics.items():
            if t.msg_type == "sensor_msgs/CameraInfo":
                for _, msg, _ in self._bag.read_messages(topics=[name]):
                    self.camera_info = camera_info_from_msg(msg)
                    break
                break
        self.joy: list = []  # (stamp, axes) sorted by stamp
        if joy_topic and joy_topic in topics and topics[joy_topic].msg_type == "sensor_msgs/Joy":
            for _, msg, t in self._bag.read_messages(topics=[joy_topic]):
                self.joy.append((_stamp_of(msg, t.to_sec()), tuple(msg.axes)))
            self.joy.sort(key=lambda item: item[0])
        self._messages = self._bag.read_messages(topics=[topic])

    def joy_at(self, stamp: float) -> Optional[tuple]:
        """The axes of the last recorded Joy message at or before ``stamp`` (None before the first)."""
        import bisect

        i = bisect.bisect_right([s for s, _ in self.joy], stamp) - 1
        return self.joy[i][1] if i >= 0 else None

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        for _, msg, t in self._messages:
            if hasattr(msg, "format"):  # CompressedImage
                import cv2

                image = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
            else:
                image = image_from_msg(msg)
            return Frame(image=_check_image(image, self.info.description), stamp=_stamp_of(msg, t.to_sec()),
                         index=self._next_index(), received=time.time(), camera_info=self.camera_info)
        return None

    def close(self) -> None:
        self._bag.close()


# --------------------------------------------------------------------------------------------------------------
def open_source(spec, fps: Optional[float] = None, width: Optional[int] = None, height: Optional[int] = None,
                timeout: float = 1.0, realtime: bool = False, topic: Optional[str] = None,
                pattern: str = "*", fourcc: Optional[str] = None) -> FrameSource:
    """A source from a string:

    ``0`` / ``/dev/video0`` → :class:`CaptureSource`; a string with ``!`` → :class:`GStreamerSource`;
    ``ros:TOPIC`` → :class:`RosImageSource`; a ``.bag`` file → :class:`RosbagSource`; a folder →
    :class:`ImageFolderSource`; any other file → :class:`VideoFileSource`.
    """
    if isinstance(spec, int):
        return CaptureSource(spec, width, height, fps, timeout, fourcc=fourcc)
    spec = str(spec)
    if spec.isdigit() or spec.startswith("/dev/video"):
        return CaptureSource(spec, width, height, fps, timeout, fourcc=fourcc)
    if "!" in spec:
        return GStreamerSource(spec, timeout)
    if spec.startswith("ros:"):
        return RosImageSource(spec[4:] or "camera/image_raw", timeout=timeout)
    path = Path(spec)
    if path.is_dir():
        return ImageFolderSource(path, fps or 15.0, realtime=realtime, pattern=pattern)
    if not path.exists():
        raise FileNotFoundError(f"camera source not found: {spec}")
    if path.suffix.lower() == ".bag":
        return RosbagSource(path, topic=topic)
    return VideoFileSource(path, fps=fps, realtime=realtime)
