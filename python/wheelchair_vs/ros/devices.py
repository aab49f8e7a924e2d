"""The ROS 1 transports of the input devices (devices.py holds their ROS-free logic and mappings):

- :class:`JoyDevice`: ``sensor_msgs/Joy`` on ``joy`` (the paper's "traditional joystick"), no force;
- :class:`OmniDevice`: a Phantom Omni through its driver (``omni_common``): ``<name>/pose`` and ``<name>/button``
  in, ``<name>/force_feedback`` (omni_msgs/OmniFeedback, generated here from the shipped ``msg/`` files) out.

Both need ``rospy.init_node`` done by the caller.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy

from ..devices import (AxisScaling, InputDevice, OmniMapping, _finite, force_to_device, joy_to_command, log,
                       stylus_to_command)
from . import topics
from .messages import header_stamp


class JoyDevice(InputDevice):
    """``sensor_msgs/Joy`` on ``topic`` (relative, default ``joy``). Needs ``rospy.init_node`` by the caller.

    Joystick drivers publish on change only unless repeating: run ``joy_node`` with ``autorepeat_rate``
    above 1 / timeout, or the stick reads as stale while held still.
    """

    def __init__(self, topic: str = topics.JOY, scaling: Optional[AxisScaling] = None, timeout: float = 0.2,
                 forward_axis: int = 1, turn_axis: int = 0, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(timeout, clock)
        self.scaling = scaling or AxisScaling()
        self.scaling.validate()
        self.forward_axis, self.turn_axis = int(forward_axis), int(turn_axis)
        self._sub = rospy.Subscriber(topic, Joy, self.on_joy, queue_size=1)

    def on_joy(self, msg) -> None:
        stamp = header_stamp(msg)
        try:
            u, omega = joy_to_command(msg.axes, self.scaling, self.forward_axis, self.turn_axis)
        except Exception as exc:  # never let a bad message kill the subscriber, never keep the last deflection
            self._fault(f"joy: {exc}", stamp)
            return
        self._set(u, omega, stamp, tuple(int(b) for b in msg.buttons))

    def close(self) -> None:
        self._sub.unregister()


# --------------------------------------------------------------------------------------------------------------
_MSG_DIR = Path(__file__).resolve().parent / "msg"
_omni_classes: dict = {}


def omni_msg_classes() -> dict:
    """``{"OmniFeedback": cls, "OmniButtonEvent": cls}`` generated with genpy from the shipped ``.msg`` files
    (``wheelchair_vs/msg/omni_msgs``), once per process, into genpy's temporary directory. Their type names
    and MD5 sums match the driver's ``omni_msgs``, so they talk to a real ``omni_common`` node."""
    if _omni_classes:
        return _omni_classes
    import genpy.dynamic
    from geometry_msgs.msg import Vector3

    sep = "\n" + "=" * 80 + "\n"
    for name, deps in (("OmniFeedback", ["MSG: geometry_msgs/Vector3\n" + Vector3._full_text]),
                       ("OmniButtonEvent", [])):
        text = (_MSG_DIR / "omni_msgs" / f"{name}.msg").read_text()
        msg_type = f"omni_msgs/{name}"
        classes = genpy.dynamic.generate_dynamic(msg_type, sep.join([text] + deps))
        _omni_classes[name] = classes[msg_type]
    return _omni_classes


class OmniDevice(InputDevice):
    """A Phantom Omni through its ROS 1 driver, topics under ``name`` (relative, default ``phantom``).

    The pose is the liveness signal (the driver publishes it at its rate, buttons only on change). With
    ``require_button`` the grey button is a dead-man switch: released = neutral.
    """

    has_force = True

    def __init__(self, name: str = topics.OMNI, mapping: Optional[OmniMapping] = None,
                 scaling: Optional[AxisScaling] = None, timeout: float = 0.2, require_button: bool = False,
                 clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(timeout, clock)
        self.mapping = mapping or OmniMapping()
        self.mapping.validate()
        self.scaling = scaling or AxisScaling()
        self.scaling.validate()
        self.require_button = bool(require_button)
        classes = omni_msg_classes()
        self._Feedback = classes["OmniFeedback"]
        self._buttons = (0, 0)
        self.last_force = np.zeros(3)    # last force sent, device frame, in [N]
        self._subs = [rospy.Subscriber(f"{name}/pose", PoseStamped, self.on_pose, queue_size=1),
                      rospy.Subscriber(f"{name}/button", classes["OmniButtonEvent"], self.on_button, queue_size=10)]
        self._pub = rospy.Publisher(f"{name}/force_feedback", self._Feedback, queue_size=1)

    def on_button(self, msg) -> None:
        self._buttons = (int(msg.grey_button), int(msg.white_button))

    def on_pose(self, msg) -> None:
        stamp = header_stamp(msg)
        p = msg.pose.position
        try:
            u, omega = stylus_to_command((p.x, p.y, p.z), self.mapping, self.scaling)
        except Exception as exc:
            self._fault(f"omni: {exc}", stamp)
            return
        # The dead-man switch is the supervisor's rule: the reading says whether it is held.
        self._set(u, omega, stamp, self._buttons, enabled=bool(self._buttons[0]) or not self.require_button)

    def apply_force(self, fx: float, fy: float) -> None:
        if not _finite((fx, fy)):
            log.error("non-finite force (%s, %s) not sent; zero force instead", fx, fy)
        f = force_to_device(fx, fy, self.mapping)
        msg = self._Feedback()
        msg.force.x, msg.force.y, msg.force.z = (float(v) for v in f)
        lock = np.asarray(self.mapping.neutral, float) * self.mapping.position_scale * self.mapping.lock_position_scale
        msg.position.x, msg.position.y, msg.position.z = (float(v) for v in lock)
        self.last_force = f
        self._pub.publish(msg)

    def close(self) -> None:
        try:
            self.apply_force(0.0, 0.0)
        except Exception:  # best effort at shutdown
            pass
        for sub in self._subs:
            sub.unregister()
        self._pub.unregister()
