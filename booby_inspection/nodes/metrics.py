"""
The ``metrics`` node: records detections, per-UAV tours, distances and energy; the metrics.

It keeps a :class:`~booby_inspection.core.replica.MissionReplica` with a
:class:`~booby_inspection.core.record.MissionRecord`, fed from the ordered log with
the same calls the mission engine makes on its own record (arrivals, the flights
committed by the decisions with the UAVs' own decision times, losses, the flights
home), so it builds the :class:`~booby_inspection.core.result.MissionResult` with
the in-process code. It publishes the paper's five metrics and the bound ratios on
``/booby/metrics`` (latched JSON; a progress report every 0.5 s, then the final one)
and writes the result file (in a real-time mission with the separation measured from the
robots' poses, :mod:`.pose_watch`). At the end it checks its record against the world's
authoritative summary; a difference is logged and counted in /diagnostics.

Everything it records comes from the ordered log (``/booby/detections`` is only
cross-checked), so a metrics node restarted mid-mission loses nothing: on a gap in
the log (a message was lost, or it joined late) it asks the world on
``/booby/log_request`` for a replay from the first entry it misses; a restarted node
misses them all and rebuilds the whole record from sequence 0.
"""

import os
import time

from rclpy.node import Node

from . import codec
from .conversions import metrics_message
from .diagnostics import check_zones_message, Diagnostics, guarded
from .latched import LatchedSamples
from .log_reader import LogReader
from .parameters import (declare_fleet, declare_mission_config, declare_params,
                         is_real_time, load_mission_map, node_params)
from .pose_watch import add_to_result_file, PoseWatch
from .runtime import run_node, steady_clock
from .. import ros_protocol as rp
from ..core.pose_separation import format_separation, mission_rule
from ..core.published_plan import check_ros_planner, has_roles
from ..core.replica import MissionReplica, ReplicaError
from ..core.result import MissionResult

PARAMS = node_params('metrics')    # core/param_registry.py


class MetricsNode(Node):
    """
    Metrics; dependencies may be injected (else read from parameters).

    :param config: MissionConfig (default: the node's parameters).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param uav_names: fleet names (default: the first U robots of ``fleet_file``).
    :param result_file: where to write the result JSON ('' = do not write).

    """

    def __init__(self, config=None, pipe_map=None, uav_names=None, result_file=None,
                 **kwargs):
        super().__init__('metrics', **kwargs)
        self.config = config or declare_mission_config(self)
        p = declare_params(self, PARAMS)
        self.result_file = p.result_file if result_file is None else result_file
        self.exit_on_end, self.retry_period = p.exit_on_end, p.retry_period
        self.planner = check_ros_planner(p.planner)     # the label of the result
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else declare_fleet(self, self.n)
        self.diag = Diagnostics(self, 'metrics')
        # real time: the separation measured from the robots' own poses (nodes/pose_watch.py)
        self.poses = PoseWatch(self, self.names, *mission_rule(self.config)) \
            if is_real_time(p.flight_backend) else None
        self.replica = MissionReplica(self.map, self.config, self.n, uav_names=self.names,
                                      record=True, roles=has_roles(self.planner))
        self.reader = LogReader(self.diag, self.n, self.map.n_cells, name='metrics')
        self.zones = None            # central_control's zone table
        self.heard = {}              # cell -> (t, uav), from /booby/detections
        self.planning_s = 0.0
        self.summary = None
        self.result = None
        self.finished = False
        self.exit_code = 0
        self.t_first = None
        self.t_end = None
        self.world_wall = None       # s the world took from start to end (its end entry)
        self.t_summary = None

        self.metrics_pub = self.create_publisher(codec.topic_class('metrics'), rp.TOPIC_METRICS,
                                                 rp.qos('latched'))
        self.ready_pub = self.create_publisher(codec.topic_class('ready'), rp.TOPIC_READY,
                                               rp.qos('latched'))
        self.request_pub = self.create_publisher(codec.topic_class('log_request'),
                                                 rp.TOPIC_LOG_REQUEST,
                                                 rp.qos('ordered', depth=100))
        self.create_subscription(codec.topic_class('log'), rp.TOPIC_LOG, self.on_log,
                                 rp.qos('ordered'))
        self.create_subscription(codec.topic_class('detections'), rp.TOPIC_DETECTIONS,
                                 self.on_detection,
                                 rp.qos('ordered'))
        self.create_subscription(codec.topic_class('summary'), rp.TOPIC_SUMMARY, self.on_summary,
                                 rp.qos('latched'))
        self.create_subscription(codec.topic_class('zones'), rp.TOPIC_ZONES, self.on_zones,
                                 rp.qos('latched', depth=rp.LATCHED_READER_DEPTH))
        self.latched = LatchedSamples(self)     # its ready (once it has the zones) again
        steady = steady_clock()
        self.timer = self.create_timer(0.5, self.tick, clock=steady)
        self.gap_timer = self.create_timer(max(0.02, self.retry_period / 2), self.check_gap,
                                           clock=steady)

    def check_gap(self):
        """Steady timer: ask for a replay when the log has a gap (or the end is missing)."""
        waiting = self.reader.gap or (self.summary is not None and not self.replica.ended)
        request = self.reader.replay_request(waiting and self.result is None,
                                             self.retry_period / 2)
        if request is not None:
            self.get_logger().info(f'asking the world to replay the log from '
                                   f'{self.reader.next_seq}')
            self.request_pub.publish(request)

    # -- inputs --------------------------------------------------------------
    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """
        Keep central_control's zone table (the first valid one): planning time, zone count.

        The node says it is ready only once it has a table, with that table's checksum:
        the world starts only if it is central_control's. A node holding a foreign
        writer's table (``k`` = 1, say) would reject every log entry naming a higher
        zone, and a replay would never fill that gap.
        """
        first = self.zones is None
        self.zones = check_zones_message(self.diag, msg, self.map, self.zones)
        if self.zones is not None and first:
            self.planning_s = float(self.zones['planning_s'])
            self.reader.zone_k = self.zones['zoning'].k
            self.latched.publish(self.ready_pub, codec.message(
                'ready', node='metrics', checksum=self.zones['checksum']))

    @guarded(rp.TOPIC_LOG)
    def on_log(self, msg):
        """Ordered log batch: record arrivals, decisions, losses and the end in seq order."""
        if self.replica.ended:
            return          # the record is complete: ignore (the world repeats its end)
        if self.t_first is None:
            self.t_first = time.monotonic()
        self.reader.add(msg, rp.TOPIC_LOG)
        for entry in self.reader.take():
            self.latched.stop()     # the mission has started
            try:
                self.replica.apply(entry)
            except ReplicaError as exc:
                self.diag.reject('malformed', f'log entry {entry.get("seq")}: {exc}')
            if self.replica.ended:
                self.t_end = time.monotonic()
                self.world_wall = entry.get('wall_s')   # the world's, whole mission long
                self.try_finish()
                return

    @guarded(rp.TOPIC_DETECTIONS)
    def on_detection(self, msg):
        """Cross-check a detection event (cell, time, UAV); the record comes from the log."""
        data = self.diag.decode(msg, 'detection', rp.TOPIC_DETECTIONS)
        if data is None:
            return
        try:
            cell, t = rp.check_detection(data, self.map.n_cells)
        except rp.ProtocolError as exc:
            self.diag.reject('invalid', f'detection: {exc}')
            return
        if data['uav'] not in self.names:
            self.diag.reject('unknown_uav', f'detection by unknown UAV {data["uav"]!r:.40}')
            return
        if cell in self.heard:
            self.diag.reject('duplicate', f'second detection of cell {cell}')
            return
        self.heard[cell] = (t, self.names.index(data['uav']))

    @guarded(rp.TOPIC_SUMMARY)
    def on_summary(self, msg):
        """Keep the world's authoritative record, to check ours against."""
        data = self.diag.decode(msg, 'summary', rp.TOPIC_SUMMARY)
        if data is not None:
            self.summary = data
            self.t_summary = time.monotonic()
            self.try_finish()

    # -- result --------------------------------------------------------------
    def build_result(self):
        """Return the MissionResult of what this node recorded."""
        wall = (self.t_end or time.monotonic()) - (self.t_first or time.monotonic())
        if isinstance(self.world_wall, (int, float)) and 0.0 <= self.world_wall < 1e9:
            wall = float(self.world_wall)   # also right after a restart of this node
        return self.replica.result(self.planner, planning_time=self.planning_s, wall_time=wall)

    def try_finish(self):
        """Once the log ended and the world's summary is in: check, write, publish."""
        if not self.replica.ended or self.summary is None or self.result is not None:
            return
        result = self.build_result()
        try:
            theirs = MissionResult.from_dict(self.summary['result'])
        except (KeyError, TypeError, ValueError) as exc:
            self.diag.reject('malformed', f'{rp.TOPIC_SUMMARY}: {exc}')
        else:
            for diff in result.differences(theirs):
                self.diag.reject('record_mismatch', diff)
        self.result = result
        if self.result_file:
            folder = os.path.dirname(os.path.abspath(self.result_file))
            os.makedirs(folder, exist_ok=True)
            result.to_json(self.result_file)
            if self.poses is not None:
                separation = self.poses.separation()
                add_to_result_file(self.result_file, separation)
                self.get_logger().info(format_separation(separation))
        self.publish(final=True)
        self.diag.publish()
        self.get_logger().info(
            'metrics: ' + ', '.join(f'{k} {v:.4g}' for k, v in result.metrics().items()
                                    if isinstance(v, float))
            + (f'; written to {self.result_file}' if self.result_file else ''))
        if self.exit_on_end:
            self.finished = True

    def publish(self, final=False):
        """Publish the metrics (latched JSON): progress, or the final ones (non-blocking)."""
        result = self.result if final else self.build_result()
        self.metrics_pub.publish(metrics_message(
            result, final, self.result_file or '', self.diag.rejected))

    def tick(self):
        """Steady 0.5 s timer: a progress report while the mission runs."""
        self.diag.maybe_publish()
        if self.t_first is not None and self.result is None:
            self.publish(final=False)
        if self.t_summary is not None and time.monotonic() - self.t_summary > 5.0:
            self.try_finish()


def main(args=None):
    """Run the metrics node (``ros2 run booby_inspection metrics``); blocks until it ends."""
    return run_node(MetricsNode, args, 'metrics', __doc__, PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
