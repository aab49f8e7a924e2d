"""The simulator as a ROS 1 node, to watch the real assistance node drive the simulated chair (``launch/sim.launch``).

    export ROS_PACKAGE_PATH=$PWD/ros:$ROS_PACKAGE_PATH
    roslaunch launch/sim.launch user:=drifting width:=1.8 seed:=3      # then: rqt_image_view /wheelchair_vs_sim/overlay

It runs one scenario of the closed-loop simulator in real time (``ros.sil.run_ros``: render, publish
``camera/image_raw`` + ``camera/camera_info`` and the simulated stick as the Omni driver on ``phantom/pose`` /
``phantom/button``; drive the simulated chair with the node's ``cmd_vel``; in ``assist_haptic`` the node's
``phantom/force_feedback`` pushes the simulated stick), then starts over (``~repeat``) with the next seed.

Private parameters: ``~user`` (jerky), ``~width`` (1.5 m), ``~seed`` (7), ``~length`` (20 m), ``~mode``
(assist_haptic | assist), ``~repeat`` (true), ``~assistance_node`` (wheelchair_vs: whose ``~features`` are read).
Publishes ``~overlay`` (bgr8: the camera frame with the node's features and command beside a top-down view of
the chair, its footprint and trail), drawn only while someone subscribes.

``--write-config DIR [--user U --width W --seed S --length L]`` (no ROS): writes the chair YAML and the camera
calibration the assistance node must run with for that scenario (``ros.sil.write_chair_yaml``) and prints the
chair YAML's path; ``sim.launch`` runs it from a ``<param command=...>`` so the file exists before the nodes start.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np


def _scenario(user: str, width: float, seed: int, length: float):
    from ..sim.closed_loop import Scenario

    return Scenario(user=str(user), width_m=float(width), seed=int(seed), length_m=float(length))


def write_config(folder, user="jerky", width=1.5, seed=7, length=20.0) -> Path:
    from .sil import write_chair_yaml

    return write_chair_yaml(_scenario(user, width, seed, length), folder)


class _Overlay:
    """Camera frame + the node's features (the core's Overlay) beside a top-down view (sim/topdown.py)."""

    def __init__(self, rospy, world, sc):
        from sensor_msgs.msg import Image

        from .. import Overlay
        from ..sim.closed_loop import make_camera
        from ..sim.topdown import TopDownView

        self.overlay = Overlay(make_camera(sc))
        self.pub = rospy.Publisher("~overlay", Image, queue_size=1)
        self.view = TopDownView(world, width_px=320, height_px=480)
        self.world, self.sc, self.trail = world, sc, []
        self.fov = math.radians(sc.hfov_deg)

    def __call__(self, log, k, image, rec, chair):
        import cv2

        from .. import CameraMount
        from ..sim.core import camera_pose, ChairPose
        from ..status import overlay_extras
        from .messages import image_to_msg

        if k == 0:
            self.trail.clear()
        self.trail.append((chair.x, chair.y))
        if image is None or self.pub.get_num_connections() == 0:
            return
        row = {key: log.rows[key][-1] for key in ("t", "u_op", "omega_op", "u", "omega", "h_xf", "h_thetam",
                                                  "f_x", "f_y", "clearance")}
        state = log.safety_state[-1] if log.safety_state else ""
        cam = self.overlay.draw(image, rec, **overlay_extras(dict(rec, safety_state=state)))
        label = (f"{log.mode} (ROS node)  t = {row['t']:.1f} s\nu_op {row['u_op']:+.2f}  w_op {row['omega_op']:+.2f}\n"
                 f"u    {row['u']:+.2f}  w    {row['omega']:+.2f}\nclearance {row['clearance']:.2f} m\n"
                 f"{log.safety_state[-1] if log.safety_state else ''}")
        p = camera_pose(ChairPose(chair.x, chair.y, chair.yaw), CameraMount())
        top = self.view.draw((chair.x, chair.y, chair.yaw), chair.corners(), self.trail, self.fov,
                             cam_xy=(float(p.position[0]), float(p.position[1])),
                             collided=row["clearance"] <= 0, label=label,
                             h=(np.nan_to_num(row["h_xf"]), np.nan_to_num(row["h_thetam"])),
                             force=(row["f_x"], row["f_y"]), people=self.world.people_at(row["t"]))
        if cam.shape[0] != top.shape[0]:
            cam = cv2.resize(cam, (int(cam.shape[1] * top.shape[0] / cam.shape[0]), top.shape[0]))
        self.pub.publish(image_to_msg(np.hstack([cam, top]), None, "sim"))


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--write-config" in argv:
        p = argparse.ArgumentParser(prog="wheelchair_vs.ros.sim_node --write-config")
        p.add_argument("--write-config", metavar="DIR", required=True)
        p.add_argument("--user", default="jerky")
        p.add_argument("--width", type=float, default=1.5)
        p.add_argument("--seed", type=int, default=7)
        p.add_argument("--length", type=float, default=20.0)
        a, _ = p.parse_known_args(argv)
        sys.stdout.write(str(write_config(a.write_config, a.user, a.width, a.seed, a.length)))
        return 0

    import rospy

    from ..sim.closed_loop import make_world
    from ..sim.metrics import run_metrics
    from .sil import ROS_MODES, SimBridge, _warm_up, make_camera, run_ros

    rospy.init_node("wheelchair_vs_sim", argv=["wheelchair_vs_sim"] + argv)
    user = str(rospy.get_param("~user", "jerky"))
    width = float(rospy.get_param("~width", 1.5))
    seed = int(rospy.get_param("~seed", 7))
    length = float(rospy.get_param("~length", 20.0))
    mode = str(rospy.get_param("~mode", "assist_haptic"))
    repeat = rospy.get_param("~repeat", True)
    repeat = repeat if isinstance(repeat, bool) else str(repeat).lower() in ("true", "1", "yes")
    node_name = str(rospy.get_param("~assistance_node", "wheelchair_vs"))
    if mode not in ROS_MODES:
        rospy.logfatal(f"wheelchair_vs_sim: ~mode {mode!r} must be one of {', '.join(ROS_MODES)}")
        return 2
    bridge = SimBridge("", node_name=node_name)
    while not rospy.is_shutdown():
        sc = _scenario(user, width, seed, length)
        world = make_world(sc)
        overlay = _Overlay(rospy, world, sc)
        bridge.publish_camera_info(make_camera(sc))
        bridge.publish_button(1)
        rospy.loginfo(f"wheelchair_vs_sim: waiting for the assistance node ({node_name}: cmd_vel, ~features)")
        if not bridge.wait_node(1e9, lambda: not rospy.is_shutdown()):
            break
        if not _warm_up(bridge, sc, world, make_camera(sc), lambda: not rospy.is_shutdown(), 60.0,
                        sc.joystick.u_max, sc.joystick.omega_max):
            rospy.logwarn("wheelchair_vs_sim: no features from the assistance node yet; retrying")
            continue
        rospy.loginfo(f"wheelchair_vs_sim: {mode}, user {user}, {width:.2f} m x {length:.0f} m, seed {seed}")
        log = run_ros(sc, mode, bridge, world=world, frame_callback=overlay, stop=rospy.is_shutdown)
        if rospy.is_shutdown():
            break
        m = run_metrics(log)
        rospy.loginfo(f"wheelchair_vs_sim: {log.end_reason}; min clearance {m['min_clearance_m']:.3f} m, "
                      f"authority {m['authority']:.2f}, F peak {m['peak_force_n']:.2f} N; "
                      f"{log.ros_stats.frames_late} late frames, {log.ros_stats.node_stops} node stops")
        overlay.pub.unregister()
        if not repeat:
            break
        seed += 1
        time.sleep(2.0)
    bridge.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
