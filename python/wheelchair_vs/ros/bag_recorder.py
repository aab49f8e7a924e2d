"""A run's frames as a rosbag (the CSV log's rows as ROS messages, frame_log.py has the columns): what ``run``,
``replay --bag`` and the node's ``~rosbag`` write, and ``replay`` of a bag reads back (ros/bag_source.py).
rosbag and rospy are imported when a recorder is made, so that ``config --check`` can ask :func:`rosbag_missing`
on a machine without ROS."""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional

import numpy as np

from . import topics
from .messages import features_msg, image_to_msg, perception_msg, safety_status, twist


def rosbag_missing() -> str:
    """Why ``rosbag`` cannot be imported, or "" when it can (``config --check`` of ``output.rosbag``)."""
    try:
        import rosbag  # noqa: F401  (only whether it imports)
    except ImportError as exc:
        return str(exc)
    return ""


class BagRecorder:
    """Writes each frame to a rosbag: ``cmd_vel`` (Twist), ``features`` (Float64MultiArray, :data:`FEATURE_FIELDS`),
    ``force`` (Vector3Stamped, the (f_x, f_y) of eq (14)), ``joy_command`` (Vector3Stamped: u_op, ω_op),
    ``safety`` (DiagnosticStatus, :func:`messages.safety_status`: the supervisor's state and reasons on that tick,
    must_stop, the run's disarm count and last stop's reasons, the command sent, the user device's state and its
    reading's age), and the input image on ``camera/image_raw`` when ``images`` is true. All at the frame's
    capture stamp, so that ``replay`` of the bag finds each frame's recorded user command and state
    (ros/bag_source.py). ``perception``, the chair's ``PerceptionParams``, goes once on ``perception``
    (messages.perception_msg: line tracking, the line detector, the boundary hold, the level-camera prior) at
    the first frame's stamp, so that the replay perceives as the chair did."""

    def __init__(self, path, images: bool = False, perception=None) -> None:
        import rosbag

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._bag = rosbag.Bag(str(self.path), "w")
        self.images = images
        self._perception = perception_msg(perception) if perception is not None else None

    def write(self, record: Dict, image: Optional[np.ndarray] = None, stops: int = 0,
              last_stop_reasons: str = "") -> None:
        """One frame's ``record`` (frame_log.COLUMNS); ``stops``, ``last_stop_reasons``: the loop's disarm count
        and the reasons of the last disarm at that tick (ChairLoop.stops, .last_stop_reasons)."""
        from geometry_msgs.msg import Vector3Stamped

        t_stamp, stamp = self._at(record.get("stamp"))
        self._bag.write(topics.BAG_CMD_VEL, twist(record.get("u") or 0.0, record.get("omega") or 0.0), stamp)
        self._bag.write(topics.BAG_FEATURES, features_msg(record), stamp)
        force = Vector3Stamped()
        force.header.stamp = stamp
        force.vector.x = float(record.get("f_x") or 0.0)
        force.vector.y = float(record.get("f_y") or 0.0)
        self._bag.write(topics.BAG_FORCE, force, stamp)
        user = Vector3Stamped()
        user.header.stamp = stamp
        user.vector.x = float(record.get("u_op") or 0.0)
        user.vector.z = float(record.get("omega_op") or 0.0)
        self._bag.write(topics.BAG_USER, user, stamp)
        t = record.get("t")
        self._bag.write(topics.BAG_SAFETY, safety_status(
            "wheelchair_vs: safety", float("nan") if t is None else float(t), str(record.get("safety_state") or ""),
            str(record.get("safety_reasons") or ""), record.get("gate") == "stop", stops, last_stop_reasons,
            float(record.get("u") or 0.0), float(record.get("omega") or 0.0),
            str(record.get("device_state") or ""), float(record.get("joystick_age_s", float("nan")))), stamp)
        if self.images and image is not None:
            self._bag.write(topics.BAG_IMAGE, image_to_msg(image, t_stamp), stamp)  # the same Time as the bag's

    def write_perceived(self, image: Optional[np.ndarray], stamp: Optional[float]) -> None:
        """A frame the chair perceived but never acted on (a newer one replaced it before the next tick): its image
        alone, at its stamp, so that a replay perceives it too (RosbagSource.ticked). Nothing without images."""
        if not self.images or image is None:
            return
        t_stamp, when = self._at(stamp)
        self._bag.write(topics.BAG_IMAGE, image_to_msg(image, t_stamp), when)

    def _at(self, stamp: Optional[float]):
        """(seconds, rospy.Time) of a frame's stamp (at least 1 ms: a bag's times are positive), after writing the
        pending perception settings there if this is the bag's first frame."""
        import rospy

        t_stamp = max(float(stamp or 0.0), 1e-3)
        when = rospy.Time.from_sec(t_stamp)
        if self._perception is not None:
            self._bag.write(topics.BAG_PERCEPTION, self._perception, when)
            self._perception = None
        return t_stamp, when

    def close(self) -> None:
        self._bag.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
