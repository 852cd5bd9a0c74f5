"""What the world node shows observers: /clock, detections, coverage, markers, the summary."""

import math
import time

from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import MarkerArray

from . import codec
from .conversions import (clock_message, coverage_values, detection_message, grid_message,
                          markers_message, summary_message)
from .runtime import wait_acked
from .tf_frames import publish_static_map_frame
from .. import ros_protocol as rp


PROGRESS_PERIOD = 2.0     # wall s between progress lines in the log


def progress_line(inspected, n_cells, t):
    """Return the log line ``mission`` reads its progress from (cells of N, sim ``t`` s)."""
    return f'progress: {inspected} of {n_cells} cells inspected, t = {t:.1f} s'


class WorldDisplay:
    """
    The world's observer-facing publishers; non-blocking but :meth:`wait_acked`.

    :param node: the world node.
    :param names: the fleet's names.
    :param n_defects: hidden defects (the detections' ``total``).
    :param clock_period: least wall s between /clock messages (0: every event).
    :param coverage_every: publish the coverage grid every this many arrivals.
    :param publish_clock: publish /clock (not on a real-time mission: wall clock).

    """

    def __init__(self, node, names, n_defects, clock_period, coverage_every,
                 publish_clock=True):
        self.map = node.map
        self.logger = node.get_logger()
        self.names = names
        self.n_defects = int(n_defects)
        self.clock_period = float(clock_period)
        self.coverage_every = int(coverage_every)
        self.clock_pub = node.create_publisher(Clock, rp.TOPIC_CLOCK, rp.qos('clock')) \
            if publish_clock else None
        self.det_pub = node.create_publisher(codec.topic_class('detections'), rp.TOPIC_DETECTIONS,
                                             rp.qos('ordered'))
        self.cov_pub = node.create_publisher(type(grid_message(self.map, [0])),
                                             rp.TOPIC_COVERAGE, rp.qos('latched'))
        self.marker_pub = node.create_publisher(MarkerArray, rp.TOPIC_MARKERS, rp.qos('latched'))
        self.summary_pub = node.create_publisher(codec.topic_class('summary'), rp.TOPIC_SUMMARY,
                                                 rp.qos('latched'))
        self.map_frame_pub = publish_static_map_frame(node)     # /tf_static world -> map
        self.found_cells = []
        self.n_arrivals = 0
        self._t_progress = time.monotonic()
        self._t_clock = -math.inf
        self._last_clock = -1.0

    def clock(self, now, force=False):
        """Publish /clock at sim time ``now`` (s), at most every ``clock_period`` wall s."""
        wall = time.monotonic()
        if self.clock_pub is None:
            return
        if now != self._last_clock and (force or wall - self._t_clock >= self.clock_period):
            self._last_clock = now
            self._t_clock = wall
            self.clock_pub.publish(clock_message(now))

    def arrived(self, arrival, t, world):
        """Show a logged ``arrival`` at ``t`` s: /clock, a detection, the coverage now and then."""
        self.clock(t)
        self.n_arrivals += 1
        if arrival['defect']:
            cell = int(arrival['cell'])
            self.found_cells.append(cell)
            self.det_pub.publish(detection_message(
                self.map, self.names[arrival['uav']], arrival['uav'], cell, t,
                len(self.found_cells), self.n_defects))
        if self.n_arrivals % self.coverage_every == 0:
            self.coverage(world)
        wall = time.monotonic()
        if wall - self._t_progress >= PROGRESS_PERIOD:
            self._t_progress = wall
            self.logger.info(progress_line(self.map.n_cells - world.n_uninspected,
                                           self.map.n_cells, t))

    def coverage(self, world):
        """Publish the coverage grid (100 inspected, 0 not yet, -1 no pipe) and the markers."""
        self.cov_pub.publish(grid_message(self.map, coverage_values(world)))
        self.marker_pub.publish(markers_message(self.map, self.found_cells))

    def summary(self, result, n_turns, t_waiting, rejected, n_ahead=0):
        """
        Publish the authoritative MissionResult (latched, for metrics' check) and log it.

        :param n_turns: turns answered; ``t_waiting``: wall s the world waited for them.
        :param rejected: inputs the world rejected.
        :param n_ahead: of the turns, those answered ahead with a process mate's (a
            restarted world counts those since its restart: the journal does not say).

        """
        self.summary_pub.publish(summary_message(result))
        lost = [f'{t.name} at {t.lost_at:.1f} s' for t in result.tours if t.lost_at is not None]
        per_turn = 1e3 / max(1, n_turns)
        self.logger.info(
            f'mission complete: {self.map.n_cells} cells inspected by t = '
            f'{result.makespan:.1f} s, {len(self.found_cells)} defects found, UAVs lost: '
            f'{", ".join(lost) or "none"}, {rejected} inputs rejected; {n_turns} turns in '
            f'{result.wall_time:.2f} s wall ({n_ahead} of them answered ahead with a process '
            f"mate's), {per_turn * t_waiting:.3f} ms per turn waiting "
            f'for the UAV (its own {per_turn * result.decision_time:.3f} ms)')

    def wait_acked(self, timeout_s):
        """Block up to ``timeout_s`` until every reader has the last samples; return the late."""
        return wait_acked([self.cov_pub, self.marker_pub, self.det_pub, self.summary_pub],
                          timeout_s)
