"""
The ``world`` node: hidden defects, the authoritative record, simulated flight and /clock.

It holds the mission engine (:class:`~booby_inspection.core.engine.MissionEngine`,
the same one the in-process simulator runs), driven through a
:class:`~booby_inspection.core.mission_log.MissionLog` from this node's callbacks
(no thread of its own):
when a UAV must decide, its *turn* entry (with the arrival it just had: cell,
sensed defect) goes out on the ordered mission log; its decision arrives on
``/booby/<uav>/decision``, is checked (schema, turn, a free target, and
central_control's verdict for a zone claim) and taken by the engine, and the
accepted decision with the flight it committed to is the next log entry. Every
replica applies the same entries in the same order. The world never decides for a
UAV, and blocks in a callback only at the very end (at most ``end_ack_timeout`` s, for
the readers to acknowledge the last samples).

UAV loss: every uav node publishes a heartbeat on ``/booby/<uav>/heartbeat``; a UAV
not heard for ``heartbeat_timeout`` wall s (while the others are heard) is lost at
the current sim time, and one that heartbeats but does not answer its turn within
``turn_timeout`` is lost too (a ``gone`` entry); ``loss_detection_delay`` sim s later
the fleet learns of it (a ``lost`` entry). Log readers that miss entries ask for a
replay on ``/booby/log_request``; a UAV that does not answer within ``retry_period``
gets its unacknowledged entries again.
"""

import math
import time

import numpy as np
from rclpy.node import Node

from . import codec
from .diagnostics import Diagnostics, guarded
from .log_fanout import LogFanout
from .parameters import (declare_fleet, declare_mission_config, declare_params, is_real_time,
                         load_mission_map, node_params)
from .runtime import run_node, steady_clock
from .startup import StartGate
from .world_display import WorldDisplay
from .world_intake import FleetIntake
from .world_journal import WorldJournal
from .world_rejoin import FleetRejoin
from .world_wind_down import WindDown
from .. import ros_protocol as rp
from ..core.engine import Idle, MissionEngine, MissionOver, Turn
from ..core.errors import BoobyInputError
from ..core.flights import ReportedFlights
from ..core.liveness import Liveness
from ..core.mission_log import MissionLog
from ..core.mission_setup import mission_defects
from ..core.published_plan import check_ros_planner, has_roles
from ..core.world import WorldRuleError

PARAMS = node_params('world')    # core/param_registry.py


class WorldNode(Node):
    """
    Simulated world; dependencies may be injected (else read from parameters).

    :param config: MissionConfig (default: the node's parameters).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param defect_cells: hidden defect cells (default: ``make_scenario`` of severity/seed).
    :param uav_names: fleet names (default: the first U robots of ``fleet_file``).

    """

    def __init__(self, config=None, pipe_map=None, defect_cells=None, uav_names=None,
                 **kwargs):
        super().__init__('world', **kwargs)
        self.config = config or declare_mission_config(self)
        self.p = p = declare_params(self, PARAMS)
        self.planner = check_ros_planner(p.planner)     # the label of the result
        self.roles = has_roles(self.planner)            # booby's statuses; minmax has none
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else declare_fleet(self, self.n)
        if defect_cells is None:
            defect_cells = mission_defects(self.map, self.config)
        self.defect_cells = np.asarray(defect_cells, dtype=np.int64)
        self.diag = Diagnostics(self, 'world')
        self.liveness = Liveness(self.n, p.heartbeat_timeout)
        self.fanout = LogFanout(self, self.names, p.log_period)
        self.gate = StartGate(self, p.expect_metrics, p.start_delay, p.start_timeout)
        self.realtime = is_real_time(p.flight_backend)    # reported flights, wall clock
        flights = ReportedFlights(self.config.speed, p.speed_tolerance,
                                  p.arrival_tolerance) if self.realtime else None
        self.engine = MissionEngine(self.map, self.config.depot, self.defect_cells, self.config,
                                    n_uavs=self.n, uav_names=self.names, flights=flights,
                                    loss_source=self.loss_source)
        # turn entries name the UAVs of the same uav process asked next (their heartbeats
        # say which): that process may answer them with the open turn (core/ahead.py)
        self.mission = MissionLog(self.engine, roles=self.roles,
                                  group=self.fanout.process.__getitem__)
        self.journal = WorldJournal(self, p.journal, p.resume, p.journal_fsync_period)

        self.display = WorldDisplay(self, self.names, self.defect_cells.size, p.clock_period,
                                    p.coverage_every, publish_clock=not self.realtime)
        self.intake = FleetIntake(self, arrivals=self.realtime)
        self.verdict_sub = self.intake.verdict_sub
        self.create_subscription(codec.topic_class('metrics'), rp.TOPIC_METRICS, self.on_metrics,
                                 rp.qos('latched'))

        self.metrics_final = False
        self.started = None          # wall time of the start (monotonic)
        self.t0_wall = None          # the same, epoch s: real-time arrivals are stamped so
        self.open = None             # the open turn: (seq, uav, wall sent, deadline, retry at)
        self.candidate = None        # a zone claim awaiting central_control's verdict
        self.t_waiting = 0.0         # wall s spent waiting for the UAVs' answers
        self.n_turns = 0
        self.n_ahead = 0             # of them, answered ahead (core/ahead.py)
        self.result = None
        self.error = None
        self.finished = False
        self.exit_code = 0
        self._wake = None            # one-shot timer of a paced (real_time_factor) mission
        self.wind_down = None        # after the end: WindDown
        self.timer = self.create_timer(0.05, self.tick, clock=steady_clock())
        self.rejoin = None           # a restarted world waiting for its fleet: FleetRejoin
        if self.journal.restored:
            self.rejoin = FleetRejoin(self)
            self.get_logger().warning(
                f'world restarted: {len(self.mission.entries)} log entries restored from '
                f'{self.journal.path}, mission time {self.engine.clock:.1f} s; waiting for '
                'the fleet to be heard')
            return
        self.get_logger().info(
            f'world: map {self.map.name} ({self.map.n_cells} cells), {self.n} UAVs, '
            f'{self.defect_cells.size} hidden defects ({self.config.severity}, seed '
            f'{self.config.seed}); waiting for the fleet')

    @guarded(rp.TOPIC_METRICS)
    def on_metrics(self, msg):
        """Note the metrics node's report; the final one lets the world end."""
        data = self.diag.decode(msg, 'metrics', rp.TOPIC_METRICS)
        if data is not None and data['final']:
            self.metrics_final = True

    def tick(self):
        """Steady 50 ms timer: start when all are ready; watch the open turn; end the node."""
        if self.finished:
            return
        try:
            self.diag.maybe_publish()
            now = time.monotonic()
            if self.started is None and self.rejoin is not None:
                if self.rejoin.poll(now):
                    self.resume()
            elif self.started is None:
                verdict = self.gate.poll()
                if verdict is True:
                    self.start()
                elif verdict:
                    self._fail(verdict)
            elif self.open is not None:
                self._watch_turn(now)
            elif self.mission.over:
                if self.wind_down is None:
                    self.wind_down = WindDown(self, now)
                self.finished = self.wind_down.step(now)
            elif self._wake is not None or self.realtime:
                self._overdue()
                self.advance()      # waiting for time or reports: a loss is found meanwhile
                self.fanout.flush(self.liveness.reachable)   # the log goes on meanwhile too
        except Exception as exc:  # noqa: B902 - a bug of ours: abort cleanly, do not hang
            self._fail(f'{type(exc).__name__}: {exc}')

    def start(self):
        """Start the mission: every UAV's first turn (non-blocking)."""
        self._set_start(time.time())
        self.journal.started(self.t0_wall)
        self.get_logger().info('mission starts')
        if self.realtime:
            self.get_logger().info(f'real time: t = 0 is wall clock {self.t0_wall:.3f} s')
        self.liveness.start(self.started)
        self.display.coverage(self.engine.world)
        self.advance()

    def _set_start(self, t0_wall):
        self.t0_wall = float(t0_wall)       # epoch s of t = 0; monotonic: the same instant
        self.started = time.monotonic() - (time.time() - self.t0_wall)
        self.mission.elapsed = lambda: time.monotonic() - self.started
        if self.realtime:
            self.mission.epoch = self.t0_wall

    def resume(self):
        """Go on with the mission restored from the journal (a restarted world)."""
        self._set_start(self.journal.t0_wall)
        self.rejoin = None
        self.liveness.start(time.monotonic())    # nobody is lost because the world was away
        self.liveness.dead.update(u for u in range(self.n) if not self.engine.alive[u])
        self.n_turns = sum(e['kind'] == 'decision' for e in self.mission.entries)
        self.get_logger().info('the fleet is heard: the mission goes on')
        self._publish_entries()
        self.display.coverage(self.engine.world)
        if self.mission.open_turn is not None:
            seq, uav = self.mission.open_turn
            if self._open_turn(Turn(uav, self.engine.clock)):
                self.advance()
        elif self.mission.over:
            self._end(self.engine.over)
        else:
            self.advance()

    def on_exit(self):
        """Before the node ends: the journal to the disk."""
        self.journal.close()

    def _fail(self, message):
        self.get_logger().error(f'mission aborted: {message}')
        self.error = message
        self.exit_code = 1
        self.finished = True

    # -- the mission ---------------------------------------------------------
    def advance(self):
        """Step the engine until a UAV must decide (its turn goes out), a pause, or the end."""
        while self.open is None and not self.finished and not self.mission.over:
            if not self._advance():
                return

    def _advance(self):
        """Step once; returns whether the turn it opened was answered ahead (step again)."""
        horizon = math.inf
        if self.realtime:
            horizon = time.monotonic() - self.started   # the mission clock: s since the start
        elif self.p.real_time_factor > 0:
            horizon = (time.monotonic() - self.started) * self.p.real_time_factor
        try:
            step = self.mission.advance(horizon)
        except Exception as exc:  # noqa: B902 - the engine refused: the mission cannot go on
            self._fail(f'{type(exc).__name__}: {exc}')
            return False
        self._publish_entries()
        if isinstance(step, Turn):
            return self._open_turn(step)
        elif isinstance(step, Idle) and not self.realtime:    # (real time: the tick polls)
            if self.p.real_time_factor > 0:
                self._pace(step.until)
            else:
                self._fail('the engine waits for flight reports, which this world never gets')
        elif isinstance(step, MissionOver):
            self._end(step)
        return False

    def _publish_entries(self):
        """Hand the entries written since the last call to the fan-out."""
        first = len(self.fanout)
        new = self.mission.entries[first:]
        texts = [rp.encode_entry(entry) for entry in new]      # encoded once, for both
        self.journal.entries(texts, first)          # on disk before it is published
        for entry, text in zip(new, texts):
            self.fanout.append(entry, text)
            if entry.get('arrival'):
                self.display.arrived(entry['arrival'], entry['t'], self.engine.world)

    def _open_turn(self, step):
        now = time.monotonic()
        seq = self.mission.open_turn[0]
        self.open = (seq, step.uav, now, now + self.p.turn_timeout, now + self.p.retry_period)
        self.candidate = None
        self.display.clock(step.time)
        try:
            answer = self.intake.take_ahead(seq, step.uav)
        except Exception as exc:  # noqa: B902 - a check of ours failed: the turn goes out
            self.intake.ahead = {}
            self.diag.handler_error(f'answer ahead for {self.names[step.uav]} at turn {seq}',
                                    exc)
            answer = None
        if answer is not None:      # answered with a mate's turn: no round trip
            return self._accept(step.uav, answer, ahead=True)
        self.fanout.send_turn(step.uav)
        nxt = self.engine.upcoming(exclude=step.uav)
        if nxt >= 0 and self.liveness.reachable(nxt):
            self.fanout.send_turn(nxt)      # while it decides, the next decider catches up
        self.fanout.flush(self.liveness.reachable)
        return False

    def _pace(self, until):
        """With a real_time_factor: advance again once the wall clock reaches sim ``until`` s."""
        if self._wake is not None:
            self.destroy_timer(self._wake)
        delay = max(0.001, self.started + until / self.p.real_time_factor - time.monotonic())

        def wake():
            self.destroy_timer(self._wake)
            self._wake = None
            self.advance()
        self._wake = self.create_timer(delay, wake, clock=steady_clock())

    def accept(self, uav, data):
        """Take the open turn's checked decision, then go on; an engine refusal ends it."""
        if self._accept(uav, data):
            self.advance()

    def _accept(self, uav, data, ahead=False):
        """Take the open turn's checked decision (``ahead``: a mate's answer ahead)."""
        seq, _, t_sent = self.open[:3]
        try:
            self.mission.decide(uav, int(data['target']), data['ops'], data['status'],
                                float(data['decide_s']), data.get('swap', False))
        except (WorldRuleError, BoobyInputError) as exc:   # as the in-process run would
            self.open = self.candidate = None
            self._fail(f'the engine refused the decision of {self.names[uav]} at turn {seq}: '
                       f'{exc}')
            return False
        if not ahead:
            self.fanout.ack(uav, seq + 1)
            self.intake.hold_ahead(seq, data)
        self.t_waiting += time.monotonic() - t_sent
        self.n_turns += 1
        self.n_ahead += ahead
        self.open = self.candidate = None
        self._publish_entries()
        if self.realtime:        # its robot flies now: the go_to is in this entry
            self.fanout.send_turn(uav)
        return True

    def _watch_turn(self, now):
        seq, uav, _, deadline, retry_at = self.open
        if self.liveness.stale(uav, now):
            self._gone(uav, 'no heartbeat')
        elif now > deadline:
            if self.candidate is not None:      # the UAV answered; the judge did not
                self._fail(f'central_control did not judge the zone claim of '
                           f'{self.names[uav]} at turn {seq} within {self.p.turn_timeout:g} s')
            elif sum(self.engine.alive) <= 1:         # the last UAV: nobody could cover
                self._fail(f'UAV {self.names[uav]}, the last one, did not answer turn {seq} '
                           f'within {self.p.turn_timeout:g} s')
            else:   # alive (heartbeats) but not answering: hung software is as good as lost
                self._gone(uav, f'turn {seq} not answered within {self.p.turn_timeout:g} s')
        elif now >= retry_at:      # the turn or the answer may have been lost: send again
            self.open = self.open[:4] + (now + self.p.retry_period,)
            self.fanout.resend(uav, seq)

    def _gone(self, uav, reason):
        """Close the open turn unanswered: its UAV is dead or hung."""
        self.intake.ahead = {}
        self._declare_dead(uav, reason)
        self.mission.gone(uav)
        self._close_turn()

    def _overdue(self):
        """Real time: a UAV whose leg is long overdue (no valid report) is lost."""
        if not self.realtime or self.mission.over:
            return
        for u in self.engine.overdue(time.monotonic() - self.started, 2.0,
                                     self.p.arrival_timeout):
            self._log_loss(u, f'no valid arrival report within 2 x its leg + '
                              f'{self.p.arrival_timeout:g} s')
            self.liveness.dead.add(u)
            self.engine.lose(u)

    def _close_turn(self):
        """Publish the closed turn's entry; go on to the next turn."""
        self.open = self.candidate = None
        self._publish_entries()
        self.advance()

    def loss_source(self, clock):
        """Engine, before every event: the flying UAVs found dead (lost at ``clock`` s)."""
        lost = self.liveness.lost_now([u for u in range(self.n) if not self.engine.done[u]],
                                      time.monotonic())
        for u in lost:
            self._log_loss(u, 'no heartbeat')
            self.journal.loss(u)
        for u in self.journal.due():       # found by the world before its restart
            self._log_loss(u, 'no heartbeat, before the restart')
            self.liveness.dead.add(u)
            lost.append(u)
        return lost

    def _declare_dead(self, uav, reason):
        self.liveness.dead.add(uav)
        self._log_loss(uav, reason)

    def _log_loss(self, uav, reason):
        self.get_logger().warning(
            f'UAV {self.names[uav]} lost ({reason}; heard {self.liveness.quiet_for(uav):.2f} s '
            f'ago, heartbeat_timeout {self.liveness.timeout:g} s); lost at t = '
            f'{self.engine.clock:.2f} s')

    def _end(self, over):
        result = self.engine.result(
            self.planner, severity=self.config.severity, decision_time=self.mission.decide_s,
            planning_time=float((self.gate.zones or {}).get('planning_s', 0.0)),
            wall_time=time.monotonic() - self.started)
        for u in range(self.n):
            if u not in self.liveness.dead:
                self.fanout.send_turn(u)
        self.fanout.flush(self.liveness.reachable, force=True)
        self.display.clock(over.time, force=True)
        self.display.coverage(self.engine.world)
        self.result = result
        self.display.summary(result, self.n_turns, self.t_waiting, self.diag.rejected,
                             self.n_ahead)


def main(args=None):
    """Run the world node (``ros2 run booby_inspection world``); blocks until it ends."""
    return run_node(WorldNode, args, 'world', __doc__, PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
