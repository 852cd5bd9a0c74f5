"""
A real-time mission's separation, measured from the robots' own ``/<cf>/pose``.

The metrics node of a real-time mission (``flight_backend: crazyswarm``) keeps every
robot's poses, stamped by the robots' server, and at the end measures their closest
approach and conflicts (:func:`~..core.pose_separation.trace_separation`, Crazyswarm2's
ellipsoid rule). This is what the robots did, not what the plan said: it sees a robot
that drifted off its leg, and a pair that crashed (their poses stop where they met).
The figures go into the result file under ``metrics`` -> ``separation_from_poses``
(:data:`~..core.pose_separation.RESULT_KEY`).
"""

import json

from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data

from ..core.pose_separation import RESULT_KEY, trace_separation


class PoseWatch:
    """
    Every robot's ``/<cf>/pose`` (best effort: either reliability of the server matches).

    :param node: the node to subscribe on.
    :param names: the robots.
    :param radii: x, y, z ellipsoid radii (m).
    :param threshold: the conflict's scaled distance.

    """

    def __init__(self, node, names, radii, threshold):
        self.radii, self.threshold = tuple(radii), float(threshold)
        self.traces = {name: ([], []) for name in names}
        for name in names:
            node.create_subscription(PoseStamped, f'/{name}/pose',
                                     lambda msg, n=name: self.on_pose(n, msg),
                                     qos_profile_sensor_data)

    def on_pose(self, name, msg):
        """Keep one pose (its stamp, s; its position, m)."""
        times, poses = self.traces[name]
        at = msg.pose.position
        times.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        poses.append((at.x, at.y, at.z))

    def separation(self):
        """Return what the poses show: the dict of ``trace_separation``, with its source."""
        out = trace_separation(self.traces, self.radii, self.threshold)
        out['source'] = '/<cf>/pose'
        return out


def add_to_result_file(path, separation):
    """Write ``separation`` into the result JSON at ``path`` (blocks on file I/O)."""
    with open(path, encoding='utf-8') as f:
        data = json.load(f)
    data.setdefault('metrics', {})[RESULT_KEY] = separation
    with open(path, 'w', encoding='utf-8') as f:
        json.dump(data, f, indent=1)
