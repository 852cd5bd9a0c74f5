"""The mission's coordination protocol, ROS-free: the topic table and the message checks."""
