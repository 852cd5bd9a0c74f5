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

Everything it records comes from the ordered log (detections are the log's arrivals
that saw a defect; ``/booby/detections`` is only cross-checked), so a metrics node
that is restarted mid-mission loses nothing: on a gap in the log (it joined late, or
a message was lost) it asks the world for a replay on ``/booby/log_request`` and
rebuilds the whole record from sequence 0.
"""

import math
import os
import time

import numpy as np
from rclpy.node import Node
from std_msgs.msg import String

from .common import (buffer_log_entries, declare, declare_mission_config, Diagnostics, guarded,
                     load_mission_map,
                     run_node, steady_clock)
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
        self.retry_period = declare(self, 'retry_period', 1.0,
                                    'wall s a log gap may last before a replay is requested')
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
        self.detections = {}         # cell -> (t, uav), from the log's arrivals
        self.heard = {}              # cell -> (t, uav), from /booby/detections
        self.lost_done = set()
        self.zone_k = None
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
        self.request_pub = self.create_publisher(String, rp.TOPIC_LOG_REQUEST,
                                                 rp.qos('ordered', depth=100))
        self.t_progress = time.monotonic()
        self.t_request = 0.0
        self.create_subscription(String, rp.TOPIC_LOG, self.on_log, rp.qos('ordered'))
        self.create_subscription(String, rp.TOPIC_DETECTIONS, self.on_detection,
                                 rp.qos('ordered'))
        self.create_subscription(String, rp.TOPIC_SUMMARY, self.on_summary, rp.qos('latched'))
        self.create_subscription(String, rp.TOPIC_ZONES, self.on_zones, rp.qos('latched'))
        self.ready_pub.publish(String(data=rp.encode('ready', node='metrics')))
        self.timer = self.create_timer(0.5, self.tick, clock=steady_clock())
        self.gap_timer = self.create_timer(max(0.02, self.retry_period / 2), self.check_gap,
                                           clock=steady_clock())

    def check_gap(self):
        """Steady timer: ask for a replay when the log has a gap (or the end is missing)."""
        now = time.monotonic()
        waiting = self.pending or (self.summary is not None and not self.ended)
        if not waiting or self.result is not None:
            self.t_progress = now
            return
        if now - self.t_progress >= self.retry_period / 2 and now - self.t_request >= \
                self.retry_period:
            self.t_request = now
            self.get_logger().info(f'asking the world to replay the log from {self.next_seq}')
            self.request_pub.publish(String(data=rp.encode(
                'log_request', node='metrics', **{'from': self.next_seq})))

    # -- inputs --------------------------------------------------------------
    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """Planning time of central control (zoning + assignment), s."""
        data = self.diag.decode(msg, 'zones', rp.TOPIC_ZONES)
        if data is not None and isinstance(data['planning_s'], (int, float)):
            self.planning_s = float(data['planning_s'])
        if data is not None and isinstance(data['k'], int) and data['k'] > 0:
            self.zone_k = data['k']

    @guarded(rp.TOPIC_LOG)
    def on_log(self, msg):
        """Ordered log batch: arrivals (cells, times), decisions (times, roles), the end."""
        if self.ended:
            return          # the record is complete: ignore (the world repeats its end)
        data = self.diag.decode(msg, 'log', rp.TOPIC_LOG)
        if data is None:
            return
        if not isinstance(data['entries'], list):
            self.diag.reject('malformed', 'log: entries must be a list')
            return
        if self.t_first is None:
            self.t_first = time.monotonic()
        k = self.zone_k or 10 ** 6
        buffer_log_entries(self, data['entries'], k)
        if self.next_seq in self.pending:
            self.t_progress = time.monotonic()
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
            cell = int(arrival['cell'])
            self.tours[u].cells.append(cell)
            self.tours[u].times.append(t)
            self.makespan = t
            if arrival['defect'] and cell not in self.detections:
                self.detections[cell] = (t, u)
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
        elif kind == 'gone':
            self.decisions += 1          # a turn the lost UAV never answered
        elif kind == 'lost':
            u = int(entry['uav'])
            self.note_lost(u, float(entry['lost_at']), float(entry['unflown']))
            if self.last_status[u] != ('lost', -1):
                self.last_status[u] = ('lost', -1)
                self.tours[u].roles.append([float(entry['t']), 'lost', -1])
        elif kind == 'end':
            self.ended = True
            self.t_end = time.monotonic()
            for u, lost_at, unflown in entry.get('lost') or []:
                self.note_lost(int(u), float(lost_at), float(unflown))   # not yet detected
            for u in range(self.n):
                if not self.finished_uav[u] and self.tours[u].lost_at is None:
                    cells = self.tours[u].cells
                    here = self.map.xy[cells[-1]] if cells else self.depot_xy
                    self.tours[u].return_distance = float(np.hypot(*(here - self.depot_xy)))
            self.try_finish()

    def note_lost(self, u, lost_at, unflown):
        """Record a UAV's loss (once): the unflown part of its leg is not counted."""
        if u in self.lost_done:
            return
        self.lost_done.add(u)
        tour = self.tours[u]
        tour.lost_at = lost_at
        if unflown:
            tour.distance -= unflown
            tour.energy -= self.em.energy(unflown)

    def on_flight(self, u, data):
        """Record a flight report: leg distance and energy, swap trips, the final return."""
        tour = self.tours[u]
        if data.get('return'):
            tour.return_distance = float(data['leg_distance'])
            return
        if data.get('relaunch'):       # a landed UAV re-tasked after a loss
            tour.distance += tour.return_distance
            tour.energy += self.em.energy(tour.return_distance)
            tour.return_distance = 0.0
            tour.waypoints.append(-1)
            tour.swaps += 1
            self.finished_uav[u] = False
        if data.get('via_depot'):
            tour.swaps += 1
            tour.waypoints.append(-1)
        tour.waypoints.append(int(data['cell']))
        tour.distance += float(data['leg_distance'])
        tour.energy += float(data['leg_energy'])

    @guarded(rp.TOPIC_DETECTIONS)
    def on_detection(self, msg):
        """Cross-check a detection event (cell, time, UAV); the record comes from the log."""
        data = self.diag.decode(msg, 'detection', rp.TOPIC_DETECTIONS)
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
        if cell in self.heard:
            self.diag.reject('duplicate', f'second detection of cell {cell}')
            return
        self.heard[cell] = (float(rp._num(data['t'], 't')), u)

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
