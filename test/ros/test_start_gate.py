"""The world's start gate without DDS: which readies count (a stand-in node, no rclpy context)."""

from types import SimpleNamespace

from booby_inspection import ros_protocol as rp
from booby_inspection.core.zoning import make_zones
from booby_inspection.nodes import codec
from booby_inspection.nodes.diagnostics import Diagnostics
from booby_inspection.nodes.startup import StartGate
from forger import forged_zones
from maps_for_tests import line_map

NAMES = ['cf1', 'cf2']


class Linked:
    """A publisher or subscription whose peers are all matched."""

    def get_subscription_count(self):
        """Return one matched reader."""
        return 5

    def get_publisher_count(self):
        """Return one matched writer."""
        return 1


class StandInNode:
    """What StartGate reads of the world node: names, map, planner, diag, links, a logger."""

    def __init__(self, pipe_map):
        self.names, self.map, self.planner = list(NAMES), pipe_map, 'booby'
        self.fanout = SimpleNamespace(turn_pubs=[Linked() for _ in NAMES], log_pub=Linked())
        self.verdict_sub = Linked()
        self.lines = []
        self.diag = Diagnostics(self, 'world')

    def create_subscription(self, *args):
        """Subscribe nowhere: the test calls the callbacks."""

    def create_publisher(self, *args):
        """Return a publisher that drops what it is given."""
        return SimpleNamespace(publish=lambda msg: None)

    def get_logger(self):
        """Return a logger that keeps the lines."""
        return SimpleNamespace(info=self.lines.append, warning=self.lines.append)

    def get_clock(self):
        """Return a clock at 0 (the diagnostics' stamps)."""
        from builtin_interfaces.msg import Time
        return SimpleNamespace(now=lambda: SimpleNamespace(to_msg=Time))


def central_table(pipe_map):
    """Return central_control's zone table for ``pipe_map`` (as it publishes it)."""
    z = make_zones(pipe_map, 4, 1, 2, 6)
    return codec.message('zones', map=pipe_map.name, n_cells=pipe_map.n_cells, k=z.k,
                         labels=z.labels.tolist(), sizes=z.sizes.tolist(),
                         centroids=z.centroids.tolist(), seed=1,
                         checksum=rp.labels_checksum(z.labels), planning_s=0.1, uavs=NAMES)


def gate_with_uavs_ready():
    """Return a gate (no start delay) with central's table and both UAVs' readies in."""
    pipe_map, _ = line_map(3)
    node = StandInNode(pipe_map)
    gate = StartGate(node, expect_metrics=True, start_delay=0.0, start_timeout=60.0)
    table = central_table(pipe_map)
    gate.on_zones(table)
    checksum = table.checksum
    for name in NAMES:
        gate.on_ready(codec.message('ready', node='uav', uav=name, checksum=checksum))
    gate.on_ready(codec.message('ready', node='central_control'))
    return gate, pipe_map, checksum


def test_metrics_counts_as_ready_only_with_central_controls_zone_table():
    gate, pipe_map, checksum = gate_with_uavs_ready()
    assert gate.poll() is False                           # no ready from metrics yet
    foreign = forged_zones(pipe_map.name, pipe_map.n_cells).checksum
    assert foreign != checksum
    gate.on_ready(codec.message('ready', node='metrics', checksum=foreign))
    assert gate.poll() is False                           # it holds a foreign table
    assert gate.node.diag.counts.get('invalid', 0) == 1
    gate.on_ready(codec.message('ready', node='metrics'))
    assert gate.poll() is False                           # nor one that names no table
    gate.on_ready(codec.message('ready', node='metrics', checksum=checksum))
    assert gate.poll() is True
    gate.on_ready(codec.message('ready', node='metrics', checksum=foreign))
    assert gate.poll() is True                            # a matching ready is not undone


def test_a_start_that_times_out_names_a_metrics_node_with_another_table():
    gate, pipe_map, checksum = gate_with_uavs_ready()
    gate.start_timeout = 0.0
    gate.on_ready(codec.message('ready', node='metrics', checksum='0' * 16))
    why = gate.poll()
    assert isinstance(why, str) and 'metrics (its ready has another zone checksum' in why, why
