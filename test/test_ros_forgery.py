"""A foreign writer on the start-up topics: floods, forged readies, forged zone tables."""

import json

from booby_inspection import ros_protocol as rp
from booby_inspection.core.planners.booby import initial_assignment
from booby_inspection.core.zoning import make_zones
import pytest
import rclpy
from std_msgs.msg import String
from test_ros_nodes import assert_same_mission, mission, reference
from test_ros_robustness import fly

pytestmark = pytest.mark.ros

FORGED_PLANNING_S = 12345.0


def forged_zones(pipe_map, planning_s=FORGED_PLANNING_S):
    """Return a valid zone table (one zone) that is not central_control's."""
    labels = [0] * pipe_map.n_cells
    return rp.encode('zones', map=pipe_map.name, n_cells=pipe_map.n_cells, k=1, labels=labels,
                     sizes=[pipe_map.n_cells], centroids=[[0.0, 0.0]], seed=1,
                     checksum=rp.labels_checksum(labels), planning_s=planning_s, uavs=['cf1'])


def malformed_zones(pipe_map, i):
    """Return a zone table that decodes but is not valid (k = 1, labels not integers, ...)."""
    n_cells = [-1, pipe_map.n_cells][i % 2]
    return json.dumps({'v': rp.VERSION, 'type': 'zones', 'map': 'x', 'n_cells': n_cells,
                       'k': 1, 'labels': ['a'] * pipe_map.n_cells, 'sizes': [], 'centroids': [],
                       'seed': 1, 'checksum': '0' * 16, 'planning_s': FORGED_PLANNING_S,
                       'uavs': []})


def forged_roles(cfg, pipe_map, names):
    """Return a valid role table whose initial assignment is not central_control's."""
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    real = initial_assignment(zoning, len(names), cfg.seed)
    swapped = [[names[len(names) - 1 - u], r, int(z)] for u, r, z in real]   # names reversed
    return rp.encode('roles', version=1, roles={}, assignment=swapped, primary_of=[])


def test_a_foreign_writer_cannot_stop_the_start_or_corrupt_the_record(ros_context):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    intruder = rclpy.create_node('intruder', context=ros_context)
    latched = rp.qos('latched')
    zones_pub = intruder.create_publisher(String, rp.TOPIC_ZONES, latched)
    ready_pub = intruder.create_publisher(String, rp.TOPIC_READY, latched)
    roles_pub = intruder.create_publisher(String, rp.TOPIC_ROLES, latched)
    roles = String(data=forged_roles(cfg, pipe_map, names))
    roles_pub.publish(roles)
    ticks, log_seen = [0], []
    intruder.create_subscription(String, rp.TOPIC_LOG, log_seen.append, rp.qos('ordered'))

    def vandalise():
        ticks[0] += 1
        started = bool(log_seen)        # it listens to the log: the mission has started
        # before the start: a flood of tables that decode but are invalid, a valid role
        # table that is not central's and a ready for cf1 with a wrong checksum; after it:
        # also a valid zone table that is not central's
        roles_pub.publish(roles)
        for i in range(30):
            zones_pub.publish(String(data=malformed_zones(pipe_map, ticks[0] + i)))
        ready_pub.publish(String(data=rp.encode('ready', node='uav', uav='cf1',
                                                checksum='f' * 16)))
        if started:
            zones_pub.publish(String(data=forged_zones(pipe_map)))

    intruder.create_timer(0.005, vandalise)

    world, metrics, nodes = fly(ros_context, cfg, pipe_map, defects, names,
                                extra_nodes=[intruder])
    intruder.destroy_node()
    seen = f'world {world.diag.counts}, metrics {metrics.diag.counts}, error {world.error}'
    assert world.error is None, seen
    assert all(n.finished and n.exit_code == 0 for n in nodes), seen
    assert ticks[0] > 50
    assert_same_mission(metrics.result, ref)
    assert_same_mission(world.result, ref)
    assert metrics.result.planning_time != FORGED_PLANNING_S
    assert metrics.diag.counts.get('malformed', 0) > 100, seen     # the floods, refused
    assert world.diag.counts.get('invalid', 0) >= 1, seen          # the forged ready
    refused = sum(n.diag.counts.get('malformed', 0) for n in nodes if hasattr(n, 'me'))
    assert refused >= 1, seen                                      # the forged roles
