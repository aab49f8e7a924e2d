<?xml version="1.0"?>
<!-- ROS 1 package manifest so that roslaunch can find the node. Put this folder's parent on ROS_PACKAGE_PATH:
       export ROS_PACKAGE_PATH=$PWD/ros:$ROS_PACKAGE_PATH
     (the Python package itself is installed into .venv by scripts/setup.sh). -->
<package format="2">
  <name>wheelchair_vs</name>
  <version>0.1.0</version>
  <description>Vision-based adaptive assistance and haptic guidance for wheelchair corridor following (ROS 1 node).</description>
  <maintainer email="wheelchair-vs@example.org">wheelchair-vs</maintainer>
  <license>BSD-3-Clause</license>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
</package>
