"""This process and the ROS master: is the master online, start this process's node (``run``, ``config --check``;
the node's own ``init_node`` is in ``ros.node.main``), resolve a name, shut the node down, publish cmd_vel."""
from __future__ import annotations

import os
import sys
import time

import rosgraph
import rospy
from geometry_msgs.msg import Twist

from .messages import twist


def master_online(wait_s: float = 3.0, out=None) -> bool:
    """True when the ROS master answers within ``wait_s``; else one line on stderr naming roscore and
    ROS_MASTER_URI (rospy.init_node would otherwise retry for ever)."""
    uri = os.environ.get("ROS_MASTER_URI", "http://localhost:11311 (ROS_MASTER_URI unset)")
    deadline = time.monotonic() + wait_s
    while True:
        try:
            if rosgraph.is_master_online():
                return True
        except Exception:
            pass
        if time.monotonic() > deadline:
            print(f"wheelchair-vs: no ROS master at {uri}: start one with 'roscore' (or set ROS_MASTER_URI to "
                  "the running master) and try again", file=out or sys.stderr)
            return False
        time.sleep(0.2)


def init_node(name: str, anonymous: bool = False, disable_signals: bool = False) -> None:
    """``rospy.init_node`` for a process that is not the node (``run``'s cmd_vel, ``config --check``'s probes)."""
    rospy.init_node(name, anonymous=anonymous, disable_signals=disable_signals)


def resolve_name(name: str) -> str:
    return rospy.resolve_name(name)


def is_shutdown() -> bool:
    return rospy.is_shutdown()


def shutdown(reason: str) -> None:
    rospy.signal_shutdown(reason)


def cmd_vel_publisher(topic: str):
    """``publish(u, omega)`` on ``topic`` (geometry_msgs/Twist, queue 1): ``run``'s output to the chair's base."""
    pub = rospy.Publisher(topic, Twist, queue_size=1)
    return lambda u, omega: pub.publish(twist(u, omega))
