"""
A foreign node on a mission's domain (run as its own process by test_ros_forgery.py).

Until it is stopped, it floods ``/booby/zones`` with tables that decode but are invalid,
forges a ready for cf1 with a wrong checksum and a valid role table that is not
central_control's; once it hears the log, it also publishes a valid one-zone table
with a planner time of 12,345 s. Usage: ``python test/forger.py MAP_NAME N_CELLS ROLES_JSON``
(the role table's fields as JSON).
"""

import json
import signal
import sys

from booby_inspection import ros_protocol as rp
from booby_inspection.nodes import codec
import rclpy
from rclpy.signals import SignalHandlerOptions

FORGED_PLANNING_S = 12345.0


def forged_zones(name, n_cells, planning_s=FORGED_PLANNING_S):
    """Return a valid zone table (one zone) that is not central_control's."""
    labels = [0] * n_cells
    return codec.message('zones', map=name, n_cells=n_cells, k=1, labels=labels,
                         sizes=[n_cells], centroids=[[0.0, 0.0]], seed=1,
                         checksum=rp.labels_checksum(labels), planning_s=planning_s,
                         uavs=['cf1'])


def malformed_zones(n_cells, i):
    """Return a zone table that decodes but is not valid (cell count, or a label, impossible)."""
    labels = [[-7], [2 ** 31 - 1]][i % 2] * n_cells
    return codec.message('zones', map='x', n_cells=[-1, n_cells][i % 2], k=1, labels=labels,
                         sizes=[], centroids=[], seed=1, checksum='0' * 16,
                         planning_s=FORGED_PLANNING_S, uavs=[])


class Forger:
    """The foreign node's publishers and its 5 ms timer (non-blocking)."""

    def __init__(self, node, map_name, n_cells, roles):
        latched = rp.qos('latched')
        self.zones = node.create_publisher(codec.topic_class('zones'), rp.TOPIC_ZONES, latched)
        self.ready = node.create_publisher(codec.topic_class('ready'), rp.TOPIC_READY, latched)
        self.roles_pub = node.create_publisher(codec.topic_class('roles'), rp.TOPIC_ROLES,
                                               latched)
        self.roles = codec.message('roles', **json.loads(roles))
        self.map_name, self.n_cells = map_name, n_cells
        self.ticks, self.log_seen = 0, []
        node.create_subscription(codec.topic_class('log'), rp.TOPIC_LOG, self.log_seen.append,
                                 rp.qos('ordered'))
        self.roles_pub.publish(self.roles)
        node.create_timer(0.005, self.vandalise)

    def vandalise(self):
        """Timer: the floods; after the start, a valid table that is not central's too."""
        self.ticks += 1
        for i in range(30):
            self.zones.publish(malformed_zones(self.n_cells, self.ticks + i))
        self.roles_pub.publish(self.roles)
        self.ready.publish(codec.message('ready', node='uav', uav='cf1', checksum='f' * 16))
        if self.log_seen:
            self.zones.publish(forged_zones(self.map_name, self.n_cells))


def main():
    """Run the forger until SIGINT (its 5 ms timer wakes the wait, so it is seen at once)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)    # even if started ignoring it
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)    # SIGINT: KeyboardInterrupt
    node = rclpy.create_node('intruder')
    Forger(node, sys.argv[1], int(sys.argv[2]), sys.argv[3])
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass    # raised in this thread, between or in callbacks: none runs on a dead context
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
