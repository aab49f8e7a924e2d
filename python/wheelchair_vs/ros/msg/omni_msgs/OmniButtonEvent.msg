# Button state of the Phantom Omni / Geomagic Touch ROS 1 driver, compatible with omni_msgs/OmniButtonEvent.
int32 grey_button
int32 white_button
