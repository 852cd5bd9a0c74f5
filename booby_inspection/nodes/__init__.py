"""ROS 2 nodes of the mission: central_control, uav, world, metrics (thin wrappers of the core)."""
