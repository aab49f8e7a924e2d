"""A ``sensor_msgs/Image`` topic (+ ``CameraInfo``) as a camera source (``ros:TOPIC``)."""
from __future__ import annotations

import queue
import time
from typing import Optional

from ..camera import Camera
from ..sources.frame_source import Frame, FrameSource, SourceInfo, SourceTimeout
from ..sources.live import _NewestItem
from .messages import stamp_or, camera_info_from_msg, image_from_msg


class RosImageSource(FrameSource):
    """A ``sensor_msgs/Image`` topic (+ ``CameraInfo``). Needs ``rospy.init_node`` done by the caller.

    Stamps are the message header stamps (receive time when the header is zero). Keeps the newest frame only.
    The newest camera_info is ``camera_info`` (a Camera), or, when its values are refused (a zero K, a NaN, a
    wrong size), None and the error naming the value in ``camera_info_error``: whoever needs the calibration
    raises that error.
    """

    def __init__(self, topic: str = "camera/image_raw", info_topic: Optional[str] = "camera/camera_info",
                 timeout: float = 0.3) -> None:
        super().__init__()
        import rospy
        from sensor_msgs.msg import CameraInfo, Image

        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 s, got {timeout}")
        self.timeout = float(timeout)
        self.camera_info: Optional[Camera] = None
        self.camera_info_error: Optional[Exception] = None  # why the newest camera_info was refused
        self._frames = _NewestItem()
        self._subs = [rospy.Subscriber(topic, Image, self._on_image, queue_size=1, buff_size=2 ** 24)]
        if info_topic:
            self._subs.append(rospy.Subscriber(info_topic, CameraInfo, self._on_info, queue_size=1))
        self.info = SourceInfo(kind="ros", description=rospy.resolve_name(topic))

    def _on_info(self, msg) -> None:
        import rospy

        try:
            camera = camera_info_from_msg(msg)
        except Exception as exc:  # a bad message must not kill the subscriber thread
            self.camera_info = None
            self.camera_info_error = exc
            rospy.logerr_throttle(5.0, f"{self.info.description}: camera_info refused: {exc}")
            return
        self.camera_info_error = None
        self.camera_info = camera

    def _on_image(self, msg) -> None:
        import rospy

        try:
            now = time.monotonic()  # receipt, on the loop's clock; the header stamp travels beside it
            frame = Frame(image=image_from_msg(msg), stamp=stamp_or(msg, None), index=-1, received=now,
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
