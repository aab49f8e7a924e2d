"""Every ROS 1 import of the package lives here; the rest of the package works without ROS and imports these
modules only when a ROS feature is asked for (``wheelchair-vs ros``, a ``ros:`` source, a ``.bag``, a Joy or Omni
device, ``evaluate --ros``). This ``__init__`` imports nothing (``topics`` names are ROS-free).

One concept per file: :mod:`.node` (the assistance node) and :mod:`.node_settings` (its parameters),
:mod:`.reconfigure` (live tuning), :mod:`.topics` (the topic names), :mod:`.messages` (message conversions),
:mod:`.master` (the master, this process's node), :mod:`.devices` (the Joy and Omni transports),
:mod:`.image_source` and :mod:`.bag_source` (camera sources), :mod:`.bag_recorder` (a run as a rosbag),
:mod:`.sil` (the simulator against the real node) and :mod:`.sim_node` (the simulator as a node, for roslaunch).
The ROS package for roslaunch (launch files' ``pkg="wheelchair_vs"``) is the repository's top-level ``ros/``.
"""
