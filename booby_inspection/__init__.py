"""
booby_inspection: multi-UAV pipe-network inspection with the booby heuristic.

`booby_inspection.core` is the ROS-free planner core (maps, defects, zoning, planners,
simulator, metrics); `booby_inspection.nodes` holds the thin rclpy wrappers.
"""

__version__ = '0.1.0'
