"""``wheelchair-vs ros``: the ROS 1 node (see wheelchair_vs.ros.node for topics and parameters)."""
from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "ros", help="run the ROS 1 node (camera/image_raw + joy or phantom/* in, cmd_vel out)",
        description="The assistance as a ROS 1 node on the one frame loop (loop.ChairLoop, the core's "
                    "SafetySupervisor between the law and the chair). Subscribes camera/image_raw (+ "
                    "camera/camera_info) and joy (or phantom/pose + phantom/button); publishes cmd_vel on every "
                    "control tick (~control_rate, 30 Hz), phantom/force_feedback, ~features, /diagnostics, "
                    "~overlay. Extra arguments are ROS remappings and private parameters, after the options "
                    "(--camera cam.yaml cmd_vel:=/chair/cmd_vel _max_u:=0.6). A parameter that would loosen "
                    "safety (_safety:=false, _allow_neutral_motion:=true, _device_timeout above 0.2 s, "
                    "_camera_timeout above 0.3 s, _max_u above 0.8 m/s, _max_omega above 1 rad/s) is refused: "
                    "exit code 2, the reason on stderr.")
    p.add_argument("--camera", metavar="FILE", default=None,
                   help="calibration file (ROS camera_info YAML, OpenCV YAML, JSON camera block); "
                        "default: ~camera_file, else the camera_info topic")
    p.add_argument("--device", choices=("joy", "omni"), default=None,
                   help="joystick: joy (sensor_msgs/Joy, default) or omni (Phantom Omni driver)")
    p.add_argument("--config", metavar="CHAIR.yaml", default=None,
                   help="chair configuration for the control parameters (wheelchair-vs config --example)")
    p.add_argument("ros_args", nargs="*", metavar="NAME:=VALUE", help="ROS remappings and _param:=value")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..ros import node  # rospy is imported only here

    return node.main(camera_file=args.camera, device=args.device, config_file=args.config,
                         argv=["wheelchair_vs"] + list(args.ros_args))
