"""ROS-free core: numpy, scipy and scikit-learn only; never imports rclpy."""
