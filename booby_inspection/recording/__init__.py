"""
Recording missions: rosbag2 bags in MCAP storage, live Foxglove views, replay animations.

The modules here never import rclpy at import time: :mod:`.topics` (which topics a
mission publishes, their types and QoS), :mod:`.bag` (writing and reading rosbag2 bags
with the pure-Python ``rosbags`` library), :mod:`.synth` (the topics of an in-process
mission, rebuilt from its MissionResult; needs the ROS message packages) and
:mod:`.replay` (the animation). The rclpy side is ``nodes/recorder.py``.
"""
