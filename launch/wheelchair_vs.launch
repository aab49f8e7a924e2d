<?xml version="1.0"?>
<!-- The wheelchair-vs assistance node.
       export ROS_PACKAGE_PATH=$PWD/ros:$ROS_PACKAGE_PATH
       roslaunch launch/wheelchair_vs.launch camera:=$PWD/camera.yaml device:=omni cmd_vel:=/chair/cmd_vel
     In:  camera/image_raw (+ camera/camera_info), joy (device:=joy) or phantom/pose + phantom/button (device:=omni)
     Out: cmd_vel (every control tick), phantom/force_feedback, ~features, /diagnostics, ~overlay
     The node refuses to start (exit 2, required="true" ends the launch) on a parameter that would loosen safety. -->
<launch>
  <arg name="camera" default="" doc="calibration file (ROS camera_info YAML, OpenCV YAML, JSON camera block); empty: the camera_info topic"/>
  <arg name="device" default="" doc="joy (sensor_msgs/Joy) or omni (Phantom Omni driver); empty: the config's, else joy"/>
  <arg name="config" default="" doc="chair YAML (wheelchair-vs config --example): control parameters, calibration, device, speeds; the other args override it"/>
  <arg name="image" default="camera/image_raw"/>
  <arg name="camera_info" default="camera/camera_info"/>
  <arg name="joy" default="joy"/>
  <arg name="cmd_vel" default="cmd_vel"/>
  <arg name="omni_name" default="" doc="namespace of the Omni driver's topics; empty: the config's, else phantom"/>
  <arg name="max_u" default="" doc="forward speed at full stick [m/s], at most 0.8 (larger is refused); empty: the config's, else 0.5"/>
  <arg name="max_omega" default="" doc="turn rate at full stick [rad/s], at most 1.0 (larger is refused); empty: the config's, else 0.8"/>
  <arg name="camera_timeout" default="" doc="no fresh frame for this long: the supervisor stops the chair [s], at most 0.3 (a larger value is refused); empty or 0: 0.3"/>
  <arg name="device_timeout" default="" doc="no joystick/stylus reading for this long: stop [s], at most 0.2 (a larger value is refused); empty: the config's, else 0.2"/>
  <arg name="require_button" default="" doc="omni: the grey button is a dead-man switch (true/false); empty: the config's device.omni.require_button, else false"/>
  <arg name="control_rate" default="30" doc="cmd_vel and force are published at this rate [Hz], at least 10, with or without a new frame"/>
  <arg name="log_csv" default="" doc="per-frame CSV log; empty: none"/>
  <arg name="rosbag" default="" doc="per-frame rosbag; empty: none"/>
  <arg name="start_joy" default="false" doc="also start joy_node (package joy) repeating at 20 Hz"/>

  <node pkg="wheelchair_vs" type="wheelchair_vs_node" name="wheelchair_vs" output="screen" required="true">
    <param name="camera_file" type="str" value="$(arg camera)"/>
    <param name="device" type="str" value="$(arg device)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param name="omni_name" type="str" value="$(arg omni_name)"/>
    <param if="$(eval arg('max_u') != '')" name="max_u" type="double" value="$(arg max_u)"/>
    <param if="$(eval arg('max_omega') != '')" name="max_omega" type="double" value="$(arg max_omega)"/>
    <param if="$(eval arg('camera_timeout') != '')" name="camera_timeout" type="double" value="$(arg camera_timeout)"/>
    <param if="$(eval arg('device_timeout') != '')" name="device_timeout" type="double" value="$(arg device_timeout)"/>
    <param if="$(eval arg('require_button') != '')" name="require_button" type="bool" value="$(arg require_button)"/>
    <param name="control_rate" type="double" value="$(arg control_rate)"/>
    <param name="log_csv" type="str" value="$(arg log_csv)"/>
    <param name="rosbag" type="str" value="$(arg rosbag)"/>
    <remap from="camera/image_raw" to="$(arg image)"/>
    <remap from="camera/camera_info" to="$(arg camera_info)"/>
    <remap from="joy" to="$(arg joy)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>

  <!-- joy_node publishes on change only unless autorepeat_rate is set; the supervisor's 0.2 s joystick timeout
       needs a steady stream (a held stick would read as stale and stop the chair). -->
  <node if="$(arg start_joy)" pkg="joy" type="joy_node" name="joy_node">
    <param name="autorepeat_rate" value="20.0"/>
    <remap from="joy" to="$(arg joy)"/>
  </node>
</launch>
