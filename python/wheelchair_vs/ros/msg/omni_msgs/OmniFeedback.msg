# Force command for the Phantom Omni / Geomagic Touch ROS 1 driver (omni_common), compatible with
# omni_msgs/OmniFeedback. force: in [N], device frame. position: lock position of the driver, device frame.
geometry_msgs/Vector3 force
geometry_msgs/Vector3 position
