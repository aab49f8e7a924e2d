"""A ``sensor_msgs/Image`` topic (+ ``CameraInfo``), and the image/message conversions (np.frombuffer, no
cv_bridge). ROS is imported inside the functions: the package works without ROS."""
from __future__ import annotations

import queue
import time
from typing import Optional

import numpy as np

from .frame_source import CameraInfoData, Frame, FrameSource, SourceError, SourceInfo, SourceTimeout
from .live import _NewestItem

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
        self._frames = _NewestItem()
        self._subs = [rospy.Subscriber(topic, Image, self._on_image, queue_size=1, buff_size=2 ** 24)]
        if info_topic:
            self._subs.append(rospy.Subscriber(info_topic, CameraInfo, self._on_info, queue_size=1))
        self.info = SourceInfo(kind="ros", description=rospy.resolve_name(topic))

    def _on_info(self, msg) -> None:
        self.camera_info = camera_info_from_msg(msg)

    def _on_image(self, msg) -> None:
        import rospy

        try:
            now = time.monotonic()  # receipt, on the loop's clock; the header stamp travels beside it
            frame = Frame(image=image_from_msg(msg), stamp=_stamp_of(msg, None), index=-1, received=now,
                          camera_info=self.camera_info)
        except Exception as exc:  # a bad message must not kill the subscriber thread
            rospy.logerr_throttle(1.0, f"{self.info.description}: dropped image: {exc}")
            return
        self._frames.put(frame)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        wait = self.timeout if timeout is None else float(timeout)
        try:
            frame = self._frames.take(wait)
        except queue.Empty:
            raise SourceTimeout(f"{self.info.description}: no image within {wait:.3f} s") from None
        frame.index = self._next_index()
        return frame

    def close(self) -> None:
        for sub in self._subs:
            sub.unregister()
