"""The ROS 1 topic names of the chair, in one place (ROS-free: names only, no rospy).

Relative names resolve in the node's namespace (``ROS_NAMESPACE``, or ``roslaunch``'s ``ns``), so that several
chairs share one master; a launch file remaps them to a chair's own topics.

    in   IMAGE (sensor_msgs/Image), CAMERA_INFO (sensor_msgs/CameraInfo), JOY (sensor_msgs/Joy), the Omni
         driver's OMNI + "/pose" (geometry_msgs/PoseStamped) and OMNI + "/button", ODOM (nav_msgs/Odometry)
    out  CMD_VEL (geometry_msgs/Twist), OMNI + "/force_feedback", the node's private FEATURES, SAFETY and OVERLAY, and
         DIAGNOSTICS (diagnostic_msgs/DiagnosticArray, global as ROS's aggregator expects)
"""
from __future__ import annotations

IMAGE = "camera/image_raw"
CAMERA_INFO = "camera/camera_info"
JOY = "joy"
OMNI = "phantom"                 # the Phantom Omni ROS driver's name: OMNI/pose, OMNI/button, OMNI/force_feedback
ODOM = "odom"
CMD_VEL = "cmd_vel"
FEATURES = "~features"           # std_msgs/Float64MultiArray, frame_log.FEATURE_FIELDS
SAFETY = "~safety"               # diagnostic_msgs/DiagnosticStatus, one per control tick (messages.safety_status)
OVERLAY = "~overlay"             # sensor_msgs/Image, the perception overlay
DIAGNOSTICS = "/diagnostics"

# The topics of a rosbag written by a run (ros.bag_recorder.BagRecorder), relative to the bag.
BAG_CMD_VEL = CMD_VEL
BAG_FEATURES = "features"
BAG_FORCE = "force"
BAG_USER = "joy_command"
BAG_SAFETY = "safety"            # diagnostic_msgs/DiagnosticStatus of the frame's tick (messages.safety_status)
BAG_PERCEPTION = "perception"    # diagnostic_msgs/DiagnosticStatus, once: the chair's perception settings
BAG_IMAGE = IMAGE


def omni(name: str = OMNI) -> dict:
    """The Omni driver's topics under ``name``: pose, button, force_feedback."""
    return {"pose": f"{name}/pose", "button": f"{name}/button", "force_feedback": f"{name}/force_feedback"}
