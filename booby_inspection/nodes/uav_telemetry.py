"""
What a uav node shows observers: /<uav>/pose, /<uav>/path, /<uav>/battery, its status.

Arrivals are noted on the decision path and published by steady timers off it:
``/<uav>/pose`` (the latest arrival, best effort, at most every ``pose_period`` s; not
published when the robot's own server publishes that topic, as Crazyswarm2 does),
``/<uav>/path`` (every arrival in order, latched, once a second when it grew),
``/<uav>/battery`` (the backend's state of charge) and ``/booby/<uav>/status``
(role, zone, next-location mode; latched JSON, when it changes).
"""

from nav_msgs.msg import Path
from std_msgs.msg import String

from .conversions import battery_message, pose_message
from .runtime import steady_clock
from .. import ros_protocol as rp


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
        self.status_pub = node.create_publisher(String, f'{rp.NS}/{name}/status', latched)
        self.pose_pub = node.create_publisher(type(pose_message(0, 0, 0, 0)), f'/{name}/pose',
                                              tele) if publish_pose else None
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
        node.create_timer(pose_period, self.publish_latest_pose, clock=steady)
        node.create_timer(1.0, self.publish_path, clock=steady)

    def arrived(self, cell, t):
        """Note the arrival at ``cell`` (mission time ``t`` s) for the pose and the path."""
        self.track.append((cell, t))
        self.pose_due = True

    def _pose(self, cell, t):
        x, y = self.node.map.xy[cell]
        return pose_message(x, y, self.altitude, t, rp.FRAME)

    def publish_latest_pose(self):
        """Publish /<uav>/pose at the latest arrival, if there was one since (steady timer)."""
        if self.pose_due and self.pose_pub is not None:
            self.pose_pub.publish(self._pose(*self.track[-1]))
        self.pose_due = False

    def publish_path(self):
        """Publish /<uav>/path if it grew and /<uav>/battery if due (steady 1 s timer)."""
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
            self.status_pub.publish(String(data=rp.encode(
                'uav_status', uav=self.name, role=status[0], zone=status[1], mode=status[2])))
