"""
What a uav node shows observers: /<uav>/pose, /<uav>/path, /<uav>/battery, its status.

Arrivals are noted on the decision path and published by steady one-shot timers off it
(armed by what makes them due, so a UAV without news wakes for none of them):
``/<uav>/pose`` (the latest arrival, best effort, ``pose_period`` s after the first
arrival since the last pose, so at most every ``pose_period`` s; not
published when the robot's own server publishes that topic, as Crazyswarm2 does),
with ``/tf`` world -> ``<uav>`` at the same pose (docs/crazyswarm.md "tf frames"),
``/<uav>/path`` (every arrival in order, latched, 1 s after it grew, so at most once
a second),
``/<uav>/battery`` (the backend's state of charge) and ``/booby/<uav>/status``
(role, zone, next-location mode; latched JSON, when it changes).
"""

from nav_msgs.msg import Path

from . import codec
from .conversions import battery_message, pose_message
from .runtime import steady_clock
from .tf_frames import tf_available, tf_publisher, transforms
from .. import ros_protocol as rp
from ..protocol import topics as tt

PATH_PERIOD = 1.0       # wall s from a grown path (or a due battery) to its message


class UavTelemetry:
    """
    A uav node's telemetry publishers; non-blocking.

    :param node: the uav node (it has ``map``, ``backend``).
    :param name: the UAV's name.
    :param altitude: flight altitude (m), the z of the poses.
    :param pose_period: least wall s between /<uav>/pose messages.
    :param publish_pose: whether to publish /<uav>/pose at all.

    """

    def __init__(self, node, name, altitude, pose_period, publish_pose=True):
        self.node = node
        self.name = name
        self.altitude = float(altitude)
        latched, tele = rp.qos('latched'), rp.qos('telemetry')
        self.status_pub = node.create_publisher(codec.topic_class('status'),
                                                tt.name('status', name), latched)
        self.pose_pub = node.create_publisher(type(pose_message(0, 0, 0, 0)), f'/{name}/pose',
                                              tele) if publish_pose else None
        # /tf world -> this UAV with each pose (tf_frames; only with the tf2_msgs types)
        self.tf_pub = tf_publisher(node) if publish_pose and tf_available() else None
        self.battery_pub = node.create_publisher(type(battery_message(1.0, 0)),
                                                 f'/{name}/battery', tele)
        self.path_pub = node.create_publisher(Path, f'/{name}/path', latched)
        self.path = Path()
        self.path.header.frame_id = rp.FRAME
        self.track = []              # (cell, t s) of every arrival: the path
        self.n_path = 0              # track items already in self.path
        self.pose_due = False
        self.battery_stamp = None
        self.last_status = None
        steady = steady_clock()
        self.pose_timer = node.create_timer(pose_period, self.publish_latest_pose, clock=steady)
        self.path_timer = node.create_timer(PATH_PERIOD, self.publish_path, clock=steady)
        self.pose_timer.cancel()
        self.path_timer.cancel()

    def arrived(self, cell, t):
        """Note the arrival at ``cell`` (mission time ``t`` s) for the pose and the path."""
        self.track.append((cell, t))
        self.pose_due = True
        if self.pose_pub is not None:
            _arm(self.pose_timer)
        _arm(self.path_timer)

    def _pose(self, cell, t):
        x, y = self.node.map.xy[cell]
        return pose_message(x, y, self.altitude, t, rp.FRAME)

    def publish_latest_pose(self):
        """Publish /<uav>/pose at the latest arrival, if there was one since (one-shot timer)."""
        self.pose_timer.cancel()
        if self.pose_due and self.pose_pub is not None:
            pose = self._pose(*self.track[-1])
            self.pose_pub.publish(pose)
            if self.tf_pub is not None:
                at = pose.pose.position
                self.tf_pub.publish(transforms(pose.header.stamp,
                                               [(self.name, at.x, at.y, at.z)]))
        self.pose_due = False

    def publish_path(self):
        """Publish /<uav>/path if it grew and /<uav>/battery if due (one-shot 1 s timer)."""
        self.path_timer.cancel()
        self.publish_battery()
        if self.n_path < len(self.track):
            self.path.poses.extend(self._pose(*item) for item in self.track[self.n_path:])
            self.n_path = len(self.track)
            self.path.header.stamp = self.path.poses[-1].header.stamp
            self.path_pub.publish(self.path)

    def flight(self, data):
        """Note a committed leg (``flight`` field): /<uav>/battery is due; at once on a swap."""
        self.battery_stamp = float(data['t_depart'])
        if data.get('via_depot'):
            self.publish_battery()
        else:
            _arm(self.path_timer)

    def publish_battery(self):
        """Publish /<uav>/battery (the backend's state of charge) if a leg changed it."""
        if self.battery_stamp is not None:
            self.battery_pub.publish(battery_message(self.node.backend.battery(),
                                                     self.battery_stamp, rp.FRAME))
            self.battery_stamp = None

    def status(self, role, zone, mode):
        """Publish ``/booby/<uav>/status`` (latched JSON) when role, zone or mode changed."""
        status = (role, int(zone), mode)
        if status != self.last_status:
            self.last_status = status
            self.status_pub.publish(codec.message(
                'uav_status', uav=self.name, role=status[0], zone=status[1], mode=status[2]))


def _arm(timer):
    """Start one-shot ``timer`` unless it is already running (its period from now)."""
    if timer.is_canceled():
        timer.reset()
