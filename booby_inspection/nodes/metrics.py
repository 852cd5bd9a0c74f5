"""
The ``metrics`` node: records detections, per-UAV tours, distances and energy; the metrics.

It rebuilds the mission record from what it hears (the ordered log: arrivals,
decisions with the UAVs' own decision times; the per-UAV flight reports: leg
distances and energy, battery-swap trips; the detection events), computes the
paper's five metrics and the bound ratios with :mod:`~booby_inspection.core.result`,
publishes them on ``/booby/metrics`` (latched JSON; a progress report every second,
then the final one) and writes the result file in the MissionResult JSON schema.
At the end it checks its record against the world's authoritative summary; a
mismatch is logged and counted in /diagnostics.
"""

import math
import os
import time

import numpy as np
from rclpy.node import Node
from std_msgs.msg import String

from .common import (declare, declare_mission_config, Diagnostics, load_mission_map, run_node,
                     steady_clock)
from .. import ros_protocol as rp
from ..core.config import resolve_path
from ..core.energy import EnergyModel
from ..core.result import MissionResult, UavTour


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
        fleet_file = declare(self, 'fleet_file', 'config/crazyflies.yaml',
                             'crazyflies.yaml-style fleet file (robots: {cf1: ...})')
        path = declare(self, 'result_file', 'booby_result.json',
                       "result JSON written at the end ('' = none)")
        self.result_file = path if result_file is None else result_file
        self.exit_on_end = declare(self, 'exit_on_end', True, 'end the node after the mission')
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else rp.load_fleet(
            resolve_path(fleet_file), self.n)
        self.index = {name: i for i, name in enumerate(self.names)}
        self.em = EnergyModel.from_config(self.config)
        self.depot_xy = self.map.cell_to_xy(*self.config.depot)
        self.diag = Diagnostics(self, 'metrics')

        self.tours = [UavTour(name) for name in self.names]
        self.last_status = [None] * self.n
        self.finished_uav = [False] * self.n
        self.detections = {}
        self.decision_s = 0.0
        self.decisions = 0
        self.planning_s = 0.0
        self.makespan = 0.0
        self.next_seq = 0
        self.pending = {}
        self.ended = False
        self.summary = None
        self.result = None
        self.finished = False
        self.exit_code = 0
        self.t_first = None
        self.t_end = None
        self.t_summary = None
        self._turn_time = 0.0

        self.metrics_pub = self.create_publisher(String, rp.TOPIC_METRICS, rp.qos('latched'))
        self.ready_pub = self.create_publisher(String, rp.TOPIC_READY, rp.qos('latched'))
        self.create_subscription(String, rp.TOPIC_LOG, self.on_log, rp.qos('ordered'))
        self.create_subscription(String, rp.TOPIC_DETECTIONS, self.on_detection,
                                 rp.qos('ordered'))
        self.create_subscription(String, rp.TOPIC_SUMMARY, self.on_summary, rp.qos('latched'))
        self.create_subscription(String, rp.TOPIC_ZONES, self.on_zones, rp.qos('latched'))
        self.ready_pub.publish(String(data=rp.encode('ready', node='metrics')))
        self.timer = self.create_timer(0.5, self.tick, clock=steady_clock())

    # -- inputs --------------------------------------------------------------
    def _decode(self, msg, kind, topic):
        try:
            return rp.decode(msg.data, kind)
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'{topic}: {exc}')
            return None

    def on_zones(self, msg):
        """Planning time of central control (zoning + assignment), s."""
        data = self._decode(msg, 'zones', rp.TOPIC_ZONES)
        if data is not None and isinstance(data['planning_s'], (int, float)):
            self.planning_s = float(data['planning_s'])

    def on_log(self, msg):
        """Ordered log batch: arrivals (cells, times), decisions (times, roles), the end."""
        data = self._decode(msg, 'log', rp.TOPIC_LOG)
        if data is None:
            return
        if self.t_first is None:
            self.t_first = time.monotonic()
        for entry in data['entries'] if isinstance(data['entries'], list) else []:
            seq = entry.get('seq') if isinstance(entry, dict) else None
            if not isinstance(seq, int) or seq < self.next_seq or seq in self.pending:
                self.diag.reject('duplicate', f'log entry {seq!r} malformed or seen already')
                continue
            self.pending[seq] = entry
        while self.next_seq in self.pending:
            entry = self.pending.pop(self.next_seq)
            self.next_seq += 1
            try:
                self.apply(entry)
            except (KeyError, TypeError, ValueError, IndexError) as exc:
                self.diag.reject('malformed', f'log entry {entry.get("seq")}: {exc}')

    def apply(self, entry):
        """Record one log entry (same bookkeeping as the in-process simulator)."""
        arrival = entry.get('arrival')
        t = float(entry['t']) if 't' in entry else None
        if arrival:
            u = int(arrival['uav'])
            self.tours[u].cells.append(int(arrival['cell']))
            self.tours[u].times.append(t)
            self.makespan = t
        kind = entry['kind']
        if kind == 'decision':
            u = int(entry['uav'])
            self.decisions += 1
            self.decision_s += float(entry.get('decide_s', 0.0))
            status = (entry['status'][0], int(entry['status'][1]))
            if status != self.last_status[u]:
                self.last_status[u] = status
                self.tours[u].roles.append([self._turn_time, status[0], status[1]])
            if int(entry['target']) == rp.FINISH:
                self.finished_uav[u] = True
            if entry.get('flight'):
                self.on_flight(u, entry['flight'])
        elif kind == 'turn':
            self._turn_time = float(entry['t'])
        elif kind == 'end':
            self.ended = True
            self.t_end = time.monotonic()
            for u in range(self.n):
                if not self.finished_uav[u]:
                    cells = self.tours[u].cells
                    here = self.map.xy[cells[-1]] if cells else self.depot_xy
                    self.tours[u].return_distance = float(np.hypot(*(here - self.depot_xy)))
            self.try_finish()

    def on_flight(self, u, data):
        """Record a flight report: leg distance and energy, swap trips, the final return."""
        tour = self.tours[u]
        if data.get('return'):
            tour.return_distance = float(data['leg_distance'])
            return
        if data.get('via_depot'):
            tour.swaps += 1
            tour.waypoints.append(-1)
        tour.waypoints.append(int(data['cell']))
        tour.distance += float(data['leg_distance'])
        tour.energy += float(data['leg_energy'])

    def on_detection(self, msg):
        """Record a detection event (cell, time, UAV)."""
        data = self._decode(msg, 'detection', rp.TOPIC_DETECTIONS)
        if data is None:
            return
        u = self.index.get(data['uav'])
        try:
            cell = rp.check_cell(data['cell'], self.map.n_cells)
        except rp.ProtocolError as exc:
            self.diag.reject('invalid', f'detection: {exc}')
            return
        if u is None:
            self.diag.reject('unknown_uav', f'detection by unknown UAV {data["uav"]!r}')
            return
        if cell in self.detections:
            self.diag.reject('duplicate', f'second detection of cell {cell}')
            return
        self.detections[cell] = (float(data['t']), u)

    def on_summary(self, msg):
        """Keep the world's authoritative record, to check ours against."""
        data = self._decode(msg, 'summary', rp.TOPIC_SUMMARY)
        if data is not None:
            self.summary = data
            self.t_summary = time.monotonic()
            self.try_finish()

    # -- result --------------------------------------------------------------
    def build_result(self):
        """Build the MissionResult of what this node recorded."""
        defects = []
        for cell in sorted(self.detections):
            t, u = self.detections[cell]
            row, col = (int(v) for v in self.map.cells[cell])
            defects.append({'cell': int(cell), 'row': row, 'col': col, 'time': t, 'uav': u,
                            'depot_distance': float(np.hypot(
                                *(self.map.xy[cell] - self.depot_xy)))})
        wall = (self.t_end or time.monotonic()) - (self.t_first or time.monotonic())
        return MissionResult(
            planner='booby', map_name=self.map.name, n_cells=self.map.n_cells, n_uavs=self.n,
            severity=self.config.severity, seed=int(self.config.seed),
            cell_size=self.map.resolution, speed=self.em.speed,
            depot=[int(v) for v in self.config.depot], defects=defects, tours=self.tours,
            planning_time=self.planning_s, decision_time=self.decision_s,
            decisions=self.decisions, wall_time=wall, makespan=float(self.makespan),
            config=self.config.as_dict())

    def check_against(self, result, summary):
        """Compare our record with the world's; returns a list of differences."""
        ref = summary['result']
        diffs = []
        if len(ref['defects']) != len(result.defects):
            diffs.append(f'{len(result.defects)} detections heard, world has '
                         f'{len(ref["defects"])} defects')
        for mine, theirs in zip(result.tours, ref['tours']):
            for key in ('cells', 'times', 'waypoints', 'swaps'):
                if getattr(mine, key) != theirs[key]:
                    diffs.append(f'{mine.name}: {key} differ')
            for key in ('distance', 'energy', 'return_distance'):
                if not math.isclose(getattr(mine, key), theirs[key], rel_tol=1e-9,
                                    abs_tol=1e-6):
                    diffs.append(f'{mine.name}: {key} {getattr(mine, key)} != {theirs[key]}')
        return diffs

    def try_finish(self, force=False):
        """Once the log ended and the world's summary is in: check, write, publish."""
        if not self.ended or self.summary is None or self.result is not None:
            return
        if not force and len(self.detections) < len(self.summary['result']['defects']):
            return      # detection events still in flight (another topic than the log)
        result = self.build_result()
        for diff in self.check_against(result, self.summary):
            self.diag.reject('record_mismatch', diff)
        self.result = result
        if self.result_file:
            folder = os.path.dirname(os.path.abspath(self.result_file))
            os.makedirs(folder, exist_ok=True)
            result.to_json(self.result_file)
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
        from ..core.result import _clean
        self.metrics_pub.publish(String(data=rp.encode(
            'metrics', final=final, metrics=_clean(result.metrics()),
            bounds=_clean(result.bounds()), bound_ratios=_clean(result.bound_ratios()),
            defects_found=len(self.detections), result_file=self.result_file or '',
            rejected=self.diag.rejected)))

    def tick(self):
        """Steady 0.5 s timer: a progress report while the mission runs."""
        self.diag.maybe_publish()
        if self.t_first is not None and self.result is None:
            self.publish(final=False)
        if self.t_summary is not None and time.monotonic() - self.t_summary > 5.0:
            self.try_finish(force=True)


def main(args=None):
    """Run the metrics node (``ros2 run booby_inspection metrics``); blocks until it ends."""
    return run_node(MetricsNode, args, 'metrics', __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
