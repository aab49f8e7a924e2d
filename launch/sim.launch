<?xml version="1.0"?>
<!-- Software in the loop to watch: the closed-loop simulator as a ROS node (wheelchair_vs_sim) and the real
     assistance node (wheelchair_vs) together. The simulator renders the corridor and publishes camera/image_raw,
     camera/camera_info and the simulated Phantom Omni (phantom/pose, phantom/button); the assistance node drives
     the simulated chair through cmd_vel and pushes the simulated stick through phantom/force_feedback.
       export ROS_PACKAGE_PATH=$PWD/ros:$ROS_PACKAGE_PATH
       roslaunch launch/sim.launch user:=drifting width:=1.8 seed:=3
       rqt_image_view /wheelchair_vs_sim/overlay      (camera + features + top-down view; also /wheelchair_vs/overlay)
     The chair YAML and the calibration of the scenario are written into $(arg workdir) while the launch file is
     read (the <param command=...> below), before either node starts. The same loop, batched and measured:
     "wheelchair-vs evaluate" with its ros flag (python/wheelchair_vs/ros/sil.py). -->
<launch>
  <arg name="user" default="jerky" doc="simulated user: ideal, drifting, tremor, jerky, inattentive"/>
  <arg name="width" default="1.5" doc="corridor width [m] (more than 0.75 for the 0.65 m chair: narrower corridors narrow the activation band)"/>
  <arg name="seed" default="7" doc="scenario seed (the next run uses seed + 1)"/>
  <arg name="length" default="20" doc="corridor length [m]"/>
  <arg name="mode" default="assist_haptic" doc="assist_haptic (the node's force pushes the stick) or assist"/>
  <arg name="repeat" default="true" doc="start over with the next seed at the end of a run"/>
  <arg name="workdir" default="/tmp/wheelchair_vs_sim" doc="where the scenario's chair.yaml and camera.yaml go"/>

  <param name="wheelchair_vs_sim/config_file" type="str"
         command="$(find wheelchair_vs)/nodes/wheelchair_vs_sim_node --write-config $(arg workdir) --user $(arg user) --width $(arg width) --seed $(arg seed) --length $(arg length)"/>

  <node pkg="wheelchair_vs" type="wheelchair_vs_sim_node" name="wheelchair_vs_sim" output="screen" required="true">
    <param name="user" type="str" value="$(arg user)"/>
    <param name="width" type="double" value="$(arg width)"/>
    <param name="seed" type="int" value="$(arg seed)"/>
    <param name="length" type="double" value="$(arg length)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param name="repeat" type="bool" value="$(arg repeat)"/>
    <param name="assistance_node" type="str" value="wheelchair_vs"/>
  </node>

  <!-- the real assistance node, with the simulated chair's YAML (omni device, camera on camera/image_raw) -->
  <node pkg="wheelchair_vs" type="wheelchair_vs_node" name="wheelchair_vs" output="screen" required="true"
        args="--config $(arg workdir)/chair.yaml">
    <param name="config" type="str" value="$(arg workdir)/chair.yaml"/>
    <param name="diagnostics_rate" type="double" value="15"/>
  </node>
</launch>
