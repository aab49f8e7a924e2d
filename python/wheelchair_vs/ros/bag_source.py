"""A rosbag's image topic, in recorded order, with the bag's stamps."""
from __future__ import annotations

import os
import time
from typing import Optional

import numpy as np

from ..camera import Camera
from ..sources.frame_source import Frame, FrameSource, SourceError, SourceInfo, _check_image
from . import topics as bag_topics
from .messages import camera_info_from_msg, image_from_msg, read_perception_msg, read_safety_status, stamp_or


class _Stamped(list):
    """(stamp [s], value) pairs sorted by stamp, with :meth:`at`: the value of the last at or before a stamp."""

    def sort_by_stamp(self) -> None:
        self.sort(key=lambda item: item[0])
        self._stamps = [s for s, _ in self]

    def _last(self, stamp: float, tolerance_s: float) -> int:
        """Index of the last pair at or before ``stamp`` + ``tolerance_s`` (-1 before the first). The tolerance
        absorbs a stamp's round trip through float seconds and rospy.Time's integer nanoseconds (a bag's header
        stamp can come out 1 ns before its bag time); frames are milliseconds apart."""
        import bisect

        return bisect.bisect_right(self._stamps, stamp + tolerance_s) - 1

    def at(self, stamp: float, tolerance_s: float = 1e-6):
        """The value of the last pair at or before ``stamp`` + ``tolerance_s`` (None before the first)."""
        i = self._last(stamp, tolerance_s)
        return self[i][1] if i >= 0 else None

    def has(self, stamp: float, tolerance_s: float = 1e-6) -> bool:
        """Whether a pair lies within ``tolerance_s`` of ``stamp``."""
        i = self._last(stamp, tolerance_s)
        return i >= 0 and self._stamps[i] >= stamp - tolerance_s


class RosbagSource(FrameSource):
    """The images of one topic of a rosbag (``sensor_msgs/Image`` or ``CompressedImage``), in bag order.

    Stamps are the header stamps (bag time when zero). ``joy_topic`` messages (``sensor_msgs/Joy``) are
    collected alongside, so that a replay can use the recorded user command (:meth:`joy_at`). A bag that the
    chair wrote itself (ros/bag_recorder.py: the node's ``~rosbag`` with ``~rosbag_images``, ``run``'s
    ``output.rosbag``) has no Joy but, per frame, the user command the loop got (``joy_command``:
    :meth:`user_at`) and the supervisor's state on that tick (``safety``: :meth:`safety_at`), and, since
    2026-12-23, the chair's perception settings once (``perception``: a dict of messages.PERCEPTION_SETTINGS, None
    when the bag has none).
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
        self.camera_info: Optional[Camera] = None
        self.camera_info_error: Optional[Exception] = None  # why the bag's camera_info was refused
        for name, t in topics.items():
            if t.msg_type == "sensor_msgs/CameraInfo":
                for _, msg, _ in self._bag.read_messages(topics=[name]):
                    try:  # refused only when used as the calibration: a --camera file may replace it
                        self.camera_info = camera_info_from_msg(msg)
                    except Exception as exc:
                        self.camera_info_error = exc
                    break
                break
        self.joy = _Stamped()     # (stamp, axes) of the Joy topic
        self.user = _Stamped()    # (stamp, (u_op [m/s], omega_op [rad/s])) of a chair-written bag's joy_command
        self.safety = _Stamped()  # (stamp, messages.read_safety_status dict) of its safety topic
        for name, kind, into, read in (
                (joy_topic, "sensor_msgs/Joy", self.joy, lambda m, t: (stamp_or(m, t), tuple(m.axes))),
                (bag_topics.BAG_USER, "geometry_msgs/Vector3Stamped", self.user,
                 lambda m, t: (t, (float(m.vector.x), float(m.vector.z)))),
                (bag_topics.BAG_SAFETY, "diagnostic_msgs/DiagnosticStatus", self.safety,
                 lambda m, t: (t, read_safety_status(m)))):
            if name and name in topics and topics[name].msg_type == kind:
                into.extend(read(msg, t.to_sec()) for _, msg, t in self._bag.read_messages(topics=[name]))
            into.sort_by_stamp()
        self.perception: Optional[dict] = None
        if bag_topics.BAG_PERCEPTION in topics:
            for _, msg, _ in self._bag.read_messages(topics=[bag_topics.BAG_PERCEPTION]):
                self.perception = read_perception_msg(msg)
                break
        self._messages = self._bag.read_messages(topics=[topic])

    def joy_at(self, stamp: float) -> Optional[tuple]:
        """The axes of the last recorded Joy message at or before ``stamp`` (None before the first)."""
        return self.joy.at(stamp)

    def user_at(self, stamp: float) -> Optional[tuple]:
        """(u_op, omega_op) the chair's loop had at the last recorded frame at or before ``stamp`` (None before)."""
        return self.user.at(stamp)

    def safety_at(self, stamp: float) -> Optional[dict]:
        """The chair's recorded safety state (state, reasons, must_stop, stops, u, omega, ...) at the last recorded
        frame at or before ``stamp`` (None before the first, or when the bag has none)."""
        return self.safety.at(stamp)

    def ticked(self, stamp: float) -> bool:
        """Whether the chair's loop acted on the frame of this stamp. A chair-written bag has one ``safety`` per
        frame a control tick acted on, and the image alone of a frame it perceived that a newer one replaced
        before the next tick (the node's perception runs beside its 30 Hz timer); such a frame still moved the
        perception's state (the line tracker, the vanishing point's filter), so a replay perceives it and does
        not tick on it. Any other bag: every frame."""
        return not self.safety or self.safety.has(stamp)

    def read(self, timeout: Optional[float] = None) -> Optional[Frame]:
        for _, msg, t in self._messages:
            if hasattr(msg, "format"):  # CompressedImage
                import cv2

                image = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
            else:
                image = image_from_msg(msg)
            return Frame(image=_check_image(image, self.info.description), stamp=stamp_or(msg, t.to_sec()),
                         index=self._next_index(), received=time.monotonic(), camera_info=self.camera_info)
        return None

    def close(self) -> None:
        self._bag.close()
