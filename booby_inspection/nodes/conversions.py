"""Pure conversions between the mission's data and standard ROS messages (no node state)."""

import array

import numpy as np


def grid_message(pipe_map, values, stamp=None):
    """
    Build an OccupancyGrid of ``pipe_map`` (frame ``world``), per-cell ``values`` (N,).

    Non-network cells are -1 (unknown). OccupancyGrid rows start at the map origin
    (bottom), so image row r is grid row H-1-r.
    """
    from nav_msgs.msg import OccupancyGrid
    height, width = pipe_map.shape
    grid = np.full((height, width), -1, dtype=np.int8)
    rows, cols = pipe_map.cells[:, 0], pipe_map.cells[:, 1]
    grid[height - 1 - rows, cols] = np.asarray(values, dtype=np.int8)
    msg = OccupancyGrid()
    msg.header.frame_id = 'world'
    if stamp is not None:
        msg.header.stamp = stamp
    msg.info.resolution = float(pipe_map.resolution)
    msg.info.width = int(width)
    msg.info.height = int(height)
    msg.info.origin.position.x = float(pipe_map.origin[0])
    msg.info.origin.position.y = float(pipe_map.origin[1])
    msg.info.origin.orientation.w = 1.0
    msg.data = array.array('b', grid.tobytes())   # far faster than a bytes/list assignment
    return msg


def grid_values(pipe_map, msg):
    """Return the per-network-cell values (N,) of an OccupancyGrid made by :func:`grid_message`."""
    height, width = pipe_map.shape
    grid = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return grid[height - 1 - pipe_map.cells[:, 0], pipe_map.cells[:, 1]]


def stamp(t):
    """Return a builtin_interfaces/Time of ``t`` seconds (sim time)."""
    from rclpy.time import Time
    return Time(nanoseconds=int(round(float(t) * 1e9))).to_msg()


def clock_message(t):
    """Return a rosgraph_msgs/Clock at ``t`` seconds."""
    from rosgraph_msgs.msg import Clock
    msg = Clock()
    msg.clock.sec = int(t)
    msg.clock.nanosec = int(round((t - int(t)) * 1e9)) % 1000000000
    return msg


def coverage_values(world):
    """Return the coverage grid values of a World record: 100 inspected, 0 not yet (int8, N)."""
    return world.inspected.astype(np.int8) * np.int8(100)


def markers_message(pipe_map, cells, frame='world'):
    """Return a MarkerArray: one SPHERE_LIST at the centres (m) of ``cells`` (found defects)."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray
    marker = Marker()
    marker.header.frame_id = frame
    marker.ns = 'detections'
    marker.type = Marker.SPHERE_LIST
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = 2 * float(pipe_map.resolution)
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.77, 0.11, 0.54, 1.0
    for cell in cells:
        x, y = pipe_map.xy[cell]
        marker.points.append(Point(x=float(x), y=float(y), z=0.0))
    return MarkerArray(markers=[marker])


def pose_message(x, y, z, t, frame='world'):
    """Return a geometry_msgs/PoseStamped at (x, y, z) m, stamped ``t`` s, heading +x."""
    from geometry_msgs.msg import PoseStamped
    pose = PoseStamped()
    pose.header.frame_id = frame
    pose.header.stamp = stamp(t)
    pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = \
        float(x), float(y), float(z)
    pose.pose.orientation.w = 1.0
    return pose


def battery_message(fraction, t, frame='world'):
    """Return a sensor_msgs/BatteryState: ``fraction`` (0..1) of the energy left, at ``t`` s."""
    from sensor_msgs.msg import BatteryState
    msg = BatteryState()
    msg.header.frame_id = frame
    msg.header.stamp = stamp(t)
    msg.capacity = float('nan')
    msg.design_capacity = float('nan')
    msg.percentage = float(fraction)
    msg.present = True
    msg.power_supply_status = BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
    return msg


def detection_message(pipe_map, uav: str, uav_index: int, cell: int, t: float, found: int,
                      total: int):
    """
    Return the ``/booby/detections`` message of a defect found at ``cell`` at ``t`` sim s.

    :param found: defects found so far, this one included; ``total``: defects hidden.
    """
    from .codec import message
    row, col = (int(v) for v in pipe_map.cells[cell])
    x, y = (float(v) for v in pipe_map.xy[cell])
    return message('detection', uav=uav, uav_index=int(uav_index), cell=int(cell), row=row,
                   col=col, x=x, y=y, t=float(t), found=int(found), total=int(total))


def summary_message(result):
    """Return the ``/booby/world_summary`` message of a finished MissionResult."""
    from .codec import message
    from .. import ros_protocol as rp
    return message('summary', result=rp.json_ready(result.to_dict()),
                   decision_s=result.decision_time, planning_s=result.planning_time)


def metrics_message(result, final: bool, result_file: str = '', rejected: int = 0):
    """
    Return the ``/booby/metrics`` message of ``result`` (NaN: not defined).

    :param final: the mission is over; ``result_file``: where the result was written
        ('' = nowhere); ``rejected``: inputs the metrics node rejected.
    """
    from .codec import message
    from ..core.result import strict_json
    return message('metrics', final=bool(final), metrics=strict_json(result.metrics()),
                   bounds=strict_json(result.bounds()),
                   bound_ratios=strict_json(result.bound_ratios()),
                   defects_found=len(result.defects), result_file=result_file,
                   rejected=int(rejected))
