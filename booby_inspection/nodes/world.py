"""
The ``world`` node: hidden defects, the authoritative record, simulated flight and /clock.

It runs the very same discrete-event loop as the in-process simulator
(:class:`~booby_inspection.core.simulator.Simulator`) in a worker thread, with a
:class:`RemotePolicy` whose ``decide(u, now)`` asks UAV ``u`` over ROS: it appends a
*turn* entry (with the arrival ``u`` just had: cell, sensed defect) to the ordered
mission log, publishes it, and blocks until ``u``'s decision arrives and passes the
checks (schema, turn, reservation, and central_control's verdict for a zone claim).
The accepted decision is appended to the log, so every replica applies the same
facts in the same order. The world never decides for a UAV.

UAV loss: every uav node publishes a heartbeat on ``/booby/<uav>/heartbeat``; a UAV not
heard for ``heartbeat_timeout`` wall seconds (while the others are heard) is lost at
the current sim time (the simulator's ``loss_source``, or ``LOST`` for the UAV whose
turn is open); the simulator's usual path then releases its cell and, after
``loss_detection_delay`` sim seconds, calls ``on_uav_lost``, which becomes a ``lost``
log entry that every replica applies. Log readers that miss entries (or restart) ask
for a replay on ``/booby/log_request``; a UAV that does not answer its turn within
``retry_period`` gets its unacknowledged entries again.
"""

import threading
import time

from geometry_msgs.msg import Point
import numpy as np
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from .common import (check_sender, declare, declare_faults, declare_mission_config,
                     Diagnostics, FaultyPublisher, grid_message, guarded, load_mission_map,
                     make_executor, run_node, steady_clock, wait_acked)
from .. import ros_protocol as rp
from ..core.config import resolve_path
from ..core.energy import EnergyModel
from ..core.policy import FINISH, LOST, Policy, WAIT
from ..core.simulator import Simulator


class MissionAborted(RuntimeError):
    """The ROS mission cannot go on (a UAV did not answer its turn in time, shutdown...)."""


class RemotePolicy(Policy):
    """A Policy whose decisions are made by the uav nodes; see the module docstring."""

    name = 'booby'

    def __init__(self, world_node):
        self.node = world_node

    def reset(self, ctx):
        """Keep the context (zones and roles are central_control's and the UAVs' business)."""
        self.ctx = ctx
        self.node.sim_world = ctx.world

    def decide(self, uav, now):
        """Ask UAV ``uav`` for its next target at sim time ``now`` (s); blocks until it answers."""
        return self.node.request_decision(uav, now)

    def on_inspected(self, uav, cell, defect, now):
        """Record the arrival for the UAV's next turn entry (non-blocking)."""
        self.node.note_arrival(uav, cell, defect, now)

    def on_uav_lost(self, uav, now):
        """Tell the fleet of the loss: a ``lost`` log entry every replica applies."""
        self.node.note_lost(uav, now)

    def status(self, uav):
        """Return the (role, zone) the UAV reported with its last decision."""
        return self.node.status[uav]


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
        self.turn_timeout = declare(self, 'turn_timeout', 10.0,
                                    'wall s a UAV may take to answer its turn; a UAV that '
                                    'heartbeats but does not answer is then lost')
        self.start_timeout = declare(self, 'start_timeout', 120.0,
                                     'wall time to wait for every node to be ready (s)')
        self.expect_metrics = declare(self, 'expect_metrics', True,
                                      'wait for the metrics node before starting / ending')
        self.start_delay = declare(self, 'start_delay', 1.0,
                                   'wall time between "every node ready" and the start, so '
                                   'observers (RViz, loggers) discover the publishers (s)')
        self.clock_period = declare(self, 'clock_period', 0.1,
                                    'least wall time between /clock messages (s); 0 = every '
                                    'event (each costs every node ~0.4 ms of CPU)')
        self.log_period = declare(self, 'log_period', 0.2,
                                  'least wall time between /booby/log batches, and between the '
                                  "background batches on every UAV's turn topic (s)")
        self.coverage_every = declare(self, 'coverage_every', 200,
                                      'publish the coverage grid every this many arrivals')
        self.heartbeat_timeout = declare(
            self, 'heartbeat_timeout', 2.0,
            'wall s without a heartbeat after which a UAV is lost (while others are heard)')
        self.retry_period = declare(self, 'retry_period', 1.0,
                                    'wall s without an answer before a turn is sent again')
        self.real_time_factor = declare(
            self, 'real_time_factor', 0.0,
            'sim s per wall s the mission may run at most (0 = as fast as the UAVs answer)')
        self.exit_on_end = declare(self, 'exit_on_end', True, 'end the node after the mission')
        self.end_ack_timeout = declare(
            self, 'end_ack_timeout', 3.0,
            'wall s the node waits at the end for every reader of the coverage, markers, '
            'detections and summary to acknowledge them (a lost sample is sent again)')
        faults = declare_faults(self)
        fleet_file = declare(self, 'fleet_file', 'config/crazyflies.yaml',
                             'crazyflies.yaml-style fleet file (robots: {cf1: ...})')
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else rp.load_fleet(
            resolve_path(fleet_file), self.n)
        self.index = {name: i for i, name in enumerate(self.names)}
        if defect_cells is None:
            from ..core.defects import load_presets, make_scenario
            presets = load_presets(resolve_path(self.config.scenarios_file))
            defect_cells = make_scenario(self.map, self.config.severity, self.config.seed,
                                         presets).defects
        self.defect_cells = np.asarray(defect_cells, dtype=np.int64)
        self.diag = Diagnostics(self, 'world')
        self.em = EnergyModel.from_config(self.config)
        self.depot_xy = self.map.cell_to_xy(*self.config.depot)

        self.log_pub = FaultyPublisher(
            self.create_publisher(String, rp.TOPIC_LOG, rp.qos('ordered')), faults, 'log')
        self.clock_pub = self.create_publisher(Clock, rp.TOPIC_CLOCK, rp.qos('clock'))
        self.det_pub = self.create_publisher(String, rp.TOPIC_DETECTIONS, rp.qos('ordered'))
        self.cov_pub = self.create_publisher(type(grid_message(self.map, np.zeros(1))),
                                             rp.TOPIC_COVERAGE, rp.qos('latched'))
        self.marker_pub = self.create_publisher(MarkerArray, rp.TOPIC_MARKERS,
                                                rp.qos('latched'))
        self.found_cells = []
        self.summary_pub = self.create_publisher(String, rp.TOPIC_SUMMARY, rp.qos('latched'))
        self.turn_pubs = [FaultyPublisher(self.create_publisher(
            String, rp.turn_topic(name), rp.qos('ordered')), faults, f'turn {name}')
            for name in self.names]
        # Decisions and verdicts are taken by the simulation thread itself, on a private
        # node with its own executor, while it waits for an answer (no thread hand-off).
        self.inbox = rclpy.create_node('world_inbox', context=self.context,
                                       use_global_arguments=False,
                                       start_parameter_services=False, enable_rosout=False)
        for u, name in enumerate(self.names):     # each UAV speaks on topics of its own
            self.inbox.create_subscription(String, rp.decision_topic(name),
                                           lambda msg, u=u: self.on_decision(msg, u),
                                           rp.qos('ordered'))
            self.inbox.create_subscription(String, rp.heartbeat_topic(name),
                                           lambda msg, u=u: self.on_heartbeat(msg, u),
                                           rp.qos('telemetry', depth=50))
        self.verdict_sub = self.inbox.create_subscription(String, rp.TOPIC_VERDICTS,
                                                          self.on_verdict, rp.qos('ordered'))
        self.inbox.create_subscription(String, rp.TOPIC_LOG_REQUEST, self.on_log_request,
                                       rp.qos('ordered', depth=100))
        self.inbox_executor = make_executor(self.context)
        self.inbox_executor.add_node(self.inbox)
        self.create_subscription(String, rp.TOPIC_READY, self.on_ready,
                                 rp.qos('latched', depth=max(100, 4 * self.n)))
        self.create_subscription(String, rp.TOPIC_ZONES, self.on_zones, rp.qos('latched'))
        self.create_subscription(String, rp.TOPIC_METRICS, self.on_metrics, rp.qos('latched'))

        self.lock = threading.Lock()
        self.answer = threading.Event()
        self.log = []                # every log entry (JSON text), in sequence order
        self.cursor = [0] * self.n   # per UAV: log entries already sent to it
        self.log_cursor = 0          # entries already published on /booby/log
        self.t_log = 0.0
        self.t_clock = 0.0
        self.expect = None           # (turn seq, uav) awaiting a decision
        self.candidate = None        # decision awaiting central_control's verdict
        self.accepted = None
        self.arrival = None          # the last arrival, for the next turn / end entry
        self.status = [None] * self.n
        self.decide_s = 0.0
        self.t_waiting = 0.0         # wall s spent waiting for the UAVs' answers
        self.n_turns = 0
        self.zones = None
        self.ready = {}
        self.metrics_final = False
        self.n_arrivals = 0
        self.n_found = 0
        self.last_clock = -1.0
        self.result = None
        self.sim_world = None
        self.error = None
        self.finished = False
        self.exit_code = 0
        self.started = None
        self._halt = threading.Event()
        self._t_created = time.monotonic()
        self._t_end = None
        self._t_ready = None
        self._thread = None
        self.spin_paused = False     # run_node does not spin while the simulation runs
        # flight mirror for telemetry (same arithmetic as the simulator's)
        self.energy = np.full(self.n, self.em.capacity)
        self.here = np.tile(self.depot_xy, (self.n, 1))
        self.tour_distance = np.zeros(self.n)
        self.tour_energy = np.zeros(self.n)
        self.inspected = np.zeros(self.map.n_cells, dtype=np.int8)
        self.target = np.full(self.n, -1, dtype=np.int64)
        self.leg = np.zeros((self.n, 3))     # t_depart, t_arrive s, distance m
        self.landed = np.zeros(self.n, dtype=bool)
        self.home_at = np.zeros(self.n)
        self.return_distance = np.zeros(self.n)
        # liveness
        self.last_beat = [None] * self.n   # wall time of each UAV's last heartbeat
        self.suspect = [None] * self.n     # wall time a UAV was first found quiet
        self.t_any_beat = None
        self.dead = set()                  # UAVs found dead (told to the simulator)
        self.lost_info = {}                # uav -> (lost_at s, unflown m)
        self.acked = [0] * self.n          # entries each UAV surely applied
        self.timer = self.create_timer(0.05, self.tick, clock=steady_clock())
        self.get_logger().info(
            f'world: map {self.map.name} ({self.map.n_cells} cells), {self.n} UAVs, '
            f'{self.defect_cells.size} hidden defects ({self.config.severity}, seed '
            f'{self.config.seed}); waiting for the fleet')

    # -- start-up ------------------------------------------------------------
    @guarded(rp.TOPIC_READY)
    def on_ready(self, msg):
        """Note a node's readiness (latched)."""
        data = self.diag.decode(msg, 'ready', '/booby/ready')
        if data is None:
            return
        if data['node'] == 'uav' and data.get('uav') not in self.index:
            self.diag.reject('unknown_uav', f'ready from unknown UAV {data.get("uav")!r}')
            return
        self.ready[data.get('uav') or data['node']] = data

    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """Keep central_control's zone table (latched)."""
        try:
            data = rp.decode(msg.data, 'zones')
            if data['n_cells'] != self.map.n_cells:
                raise rp.ProtocolError(f'zone table for {data["n_cells"]} cells, map has '
                                       f'{self.map.n_cells}')
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'/booby/zones: {exc}')
            return
        self.zones = data

    @guarded(rp.TOPIC_METRICS)
    def on_metrics(self, msg):
        """Note the metrics node's report; the final one lets the world end."""
        data = self.diag.decode(msg, 'metrics', '/booby/metrics')
        if data is None:
            return
        if data['final']:
            self.metrics_final = True

    def _all_ready(self):
        if self.zones is None or any(name not in self.ready for name in self.names):
            return False
        if self.expect_metrics and 'metrics' not in self.ready:
            return False
        bad = [n for n in self.names if self.ready[n].get('checksum') != self.zones['checksum']]
        if bad:
            raise MissionAborted(f'UAVs {bad} built different zones than central_control')
        expected = 1 + (1 if self.expect_metrics else 0)
        if any(p.get_subscription_count() < 1 for p in self.turn_pubs):
            return False
        if self.verdict_sub.get_publisher_count() < 1:    # central_control's verdicts
            return False
        return self.log_pub.get_subscription_count() >= expected

    def tick(self):
        """Steady-clock timer: start the mission when all are ready; end the node after it."""
        if self.finished:
            return
        self.diag.maybe_publish()
        now = time.monotonic()
        if self._thread is None or not self._thread.is_alive():
            for _ in range(20):   # the sim thread is not taking decisions: drain (and reject)
                self.inbox_executor.spin_once(timeout_sec=0)
        if self._thread is None:
            try:
                ready = self._all_ready()
            except MissionAborted as exc:
                self._fail(str(exc))
                return
            if ready and self._t_ready is None:
                self._t_ready = now
                self.get_logger().info('every node is ready; mission starts in '
                                       f'{self.start_delay:g} s')
            if ready and now - self._t_ready >= self.start_delay:
                self.start()
            elif now - self._t_created > self.start_timeout:
                missing = [n for n in self.names + ['metrics'] if n not in self.ready]
                self._fail(f'not every node became ready within {self.start_timeout:g} s '
                           f'(missing: {", ".join(missing) or "zones/subscriptions"})')
            return
        if self._thread.is_alive():
            return
        self.spin_paused = False
        if self.error is not None:
            self._fail(self.error)
            return
        if self._t_end is None:
            self._t_end = now
            self._t_repeat = now
        behind = [u for u in range(self.n) if u not in self.dead and self.acked[u] < len(self.log)]
        if now - self._t_repeat >= self.retry_period and self.log:
            # a lost last message has no later one to reveal the gap: send the end again to
            # the UAVs whose heartbeat has not acknowledged it, and on /booby/log (nodes
            # that have ended ignore it) until the metrics node reports
            self._t_repeat = now
            for u in behind:
                self._resend(u)
            self.log_pub.publish(String(data=rp.encode_log(self.log[-1:])))
            self.log_pub.flush()
        settled = not behind or now - self._t_end > 5.0
        if self.exit_on_end and settled and (self.metrics_final or not self.expect_metrics
                                             or now - self._t_end > 30.0):
            if not self.metrics_final and self.expect_metrics:
                self.get_logger().warning('metrics did not report within 30 s; ending')
            late = wait_acked([self.cov_pub, self.marker_pub, self.det_pub, self.summary_pub],
                              self.end_ack_timeout)
            if late:
                self.get_logger().warning('ending with samples not acknowledged by every '
                                          f'reader on {", ".join(late)}')
            self.finished = True

    def _fail(self, message):
        self.get_logger().error(f'mission aborted: {message}')
        self.error = message
        self.exit_code = 1
        self.finished = True
        self._halt.set()

    def start(self):
        """Start the simulation thread (non-blocking)."""
        self.get_logger().info('mission starts')
        self.started = time.monotonic()
        self.last_beat = [self.started] * self.n
        self.t_any_beat = self.started
        self.publish_coverage()
        self._thread = threading.Thread(target=self._run, name='world-sim', daemon=True)
        self.spin_paused = True
        self._thread.start()

    def _run(self):
        try:
            sim = Simulator(self.map, self.config.depot, self.defect_cells, RemotePolicy(self),
                            self.config, n_uavs=self.n, uav_names=self.names,
                            severity=self.config.severity, loss_source=self.loss_source)
            result = sim.run()
            result.decision_time = self.decide_s
            result.planning_time = float(self.zones.get('planning_s', 0.0))
            with self.lock:
                self._append({'kind': 'end', 't': float(result.makespan),
                              'arrival': self._take_arrival(),
                              'lost': [[u, t, d] for u, (t, d) in sorted(self.lost_info.items())]})
                for u in range(self.n):
                    if u not in self.dead:
                        self._send_turn(u)
                self._flush(force=True)
            self._publish_clock(result.makespan, force=True)
            self.publish_coverage()
            self.result = result
            self.summary_pub.publish(String(data=rp.encode(
                'summary', result=_json_ready(result.to_dict()), decision_s=self.decide_s,
                planning_s=result.planning_time)))
            wall = time.monotonic() - self.started
            lost = ', '.join(f'{self.names[u]} at {t:.1f} s' for u, (t, _)
                             in sorted(self.lost_info.items()))
            self.get_logger().info(
                f'mission complete: {self.map.n_cells} cells inspected by t = '
                f'{result.makespan:.1f} s, {self.n_found} defects found, '
                f'UAVs lost: {lost or "none"}, '
                f'{self.diag.rejected} inputs rejected; {self.n_turns} turns in {wall:.2f} s '
                f'wall, {1e3 * self.t_waiting / max(1, self.n_turns):.3f} ms per turn '
                f'waiting for the UAV (their own decision time '
                f'{1e3 * self.decide_s / max(1, self.n_turns):.3f} ms)')
        except Exception as exc:  # noqa: B902 - reported to the node, which exits non-zero
            if self.error is None:
                self.error = f'{type(exc).__name__}: {exc}'

    # -- the log -------------------------------------------------------------
    def _append(self, entry):
        entry['seq'] = len(self.log)
        self.log.append(rp.encode_entry(entry))
        return entry['seq']

    @staticmethod
    def _publish_entries(pub, entries):
        """Publish encoded log ``entries`` on ``pub`` in datagram-sized payloads (non-blocking)."""
        for text in rp.encode_log_chunks(entries):
            pub.publish(String(data=text))

    def _send_turn(self, uav):
        """Send ``uav`` every log entry it has not had yet (on its turn: ends with it)."""
        if self.cursor[uav] == len(self.log):
            return
        entries = self.log[self.cursor[uav]:]
        self.cursor[uav] = len(self.log)
        self._publish_entries(self.turn_pubs[uav], entries)

    def _flush(self, force=False):
        """Publish the pending entries on /booby/log (batched by ``log_period``)."""
        now = time.monotonic()
        if self.log_cursor < len(self.log) and (force or now - self.t_log >= self.log_period):
            self.t_log = now
            entries = self.log[self.log_cursor:]
            self.log_cursor = len(self.log)
            self._publish_entries(self.log_pub, entries)
            # keep every UAV's replica nearly up to date in the background, so that on
            # its turn it has only the last few entries to apply; not a UAV that is lost
            # or has gone quiet (a killed reader's unreleased buffers would fill the
            # writer's shared-memory segment and starve every other reader)
            for u in range(self.n):
                if self._reachable(u):
                    self._send_turn(u)

    def _publish_clock(self, now, force=False):
        wall = time.monotonic()
        if now != self.last_clock and (force or wall - self.t_clock >= self.clock_period):
            self.last_clock = now
            self.t_clock = wall
            msg = Clock()
            msg.clock.sec = int(now)
            msg.clock.nanosec = int(round((now - int(now)) * 1e9)) % 1000000000
            self.clock_pub.publish(msg)

    def _take_arrival(self):
        arrival, self.arrival = self.arrival, None
        return arrival

    def note_arrival(self, uav, cell, defect, now):
        """Sim thread: UAV ``uav`` inspected ``cell`` at ``now`` (s) and saw ``defect``."""
        self._publish_clock(now)
        self.arrival = {'uav': int(uav), 'cell': int(cell), 'defect': bool(defect)}
        self.inspected[cell] = 100
        self.here[uav] = self.map.xy[cell]
        self.target[uav] = -1
        self.n_arrivals += 1
        if defect:
            self.n_found += 1
            self.found_cells.append(int(cell))
            row, col = (int(v) for v in self.map.cells[cell])
            x, y = (float(v) for v in self.map.xy[cell])
            self.det_pub.publish(String(data=rp.encode(
                'detection', uav=self.names[uav], uav_index=int(uav), cell=int(cell), row=row,
                col=col, x=x, y=y, t=float(now), found=self.n_found,
                total=int(self.defect_cells.size))))
        if self.n_arrivals % max(1, int(self.coverage_every)) == 0:
            self.publish_coverage()

    def publish_coverage(self):
        """Publish the coverage grid (100 inspected, 0 not yet, -1 no pipe) and the markers."""
        self.cov_pub.publish(grid_message(self.map, self.inspected))
        marker = Marker()
        marker.header.frame_id = rp.FRAME
        marker.ns = 'detections'
        marker.type = Marker.SPHERE_LIST
        marker.action = Marker.ADD
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = marker.scale.z = 2 * float(self.map.resolution)
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.77, 0.11, 0.54, 1.0
        for cell in self.found_cells:
            x, y = self.map.xy[cell]
            marker.points.append(Point(x=float(x), y=float(y), z=0.0))
        self.marker_pub.publish(MarkerArray(markers=[marker]))

    def _pace(self, now):
        """Sim thread: with a real_time_factor, wait until wall time catches up with ``now``."""
        if self.real_time_factor <= 0:
            return
        due = self.started + now / self.real_time_factor
        while time.monotonic() < due and not self._halt.is_set():
            self.inbox_executor.spin_once(timeout_sec=min(0.05, max(0.0, due - time.monotonic())))

    def request_decision(self, uav, now):
        """Sim thread: publish ``uav``'s turn and block until its valid decision (or abort)."""
        self._pace(now)
        self._publish_clock(now)
        with self.lock:
            arrival = self.arrival if self.arrival and self.arrival['uav'] == uav else None
            if arrival is not None:
                self.arrival = None
            seq = self._append({'kind': 'turn', 'uav': int(uav), 'name': self.names[uav],
                                't': float(now), 'arrival': arrival})
            self.expect = (seq, uav)
            self.accepted = None
            self.candidate = None
            self.answer.clear()
            self._send_turn(uav)
            nxt = self._next_in_line(uav)
            if nxt >= 0:        # while uav decides, the next decider catches up
                self._send_turn(nxt)
            self._flush()
        t_sent = time.monotonic()
        deadline = t_sent + self.turn_timeout
        t_retry = t_sent + self.retry_period
        spin = min(0.2, max(0.01, self.retry_period))
        while not self.answer.is_set():
            self.inbox_executor.spin_once(timeout_sec=spin)
            if self._halt.is_set() or not rclpy.ok(context=self.context):
                raise MissionAborted('shutdown during the mission')
            wall = time.monotonic()
            if not self.answer.is_set() and self._stale(uav):
                return self._gone(uav, seq, now, 'no heartbeat')
            if wall > deadline and not self.answer.is_set():
                if self.candidate is not None:      # the UAV answered; the judge did not
                    raise MissionAborted(f'central_control did not judge the zone claim of '
                                         f'{self.names[uav]} at turn {seq} within '
                                         f'{self.turn_timeout:g} s')
                if all(u in self.dead or u == uav for u in range(self.n)):
                    raise MissionAborted(f'UAV {self.names[uav]}, the last one, did not '
                                         f'answer turn {seq} within {self.turn_timeout:g} s')
                # alive (heartbeats) but not answering: hung software is as good as lost
                return self._gone(uav, seq, now, f'turn {seq} not answered within '
                                                 f'{self.turn_timeout:g} s')
            if wall >= t_retry:     # the turn or the answer may have been lost: send again
                t_retry = wall + self.retry_period
                with self.lock:
                    self._resend(uav, seq)
                    self.log_pub.flush()
        with self.lock:
            data = self.accepted
            self.expect = None
            if data is None:
                raise MissionAborted('shutdown during the mission')
            self.acked[uav] = seq + 1
            self.t_waiting += time.monotonic() - t_sent
            self.n_turns += 1
            target = int(data['target'])
            self.status[uav] = tuple(data['status'])
            self.decide_s += float(data['decide_s'])
            self._append({'kind': 'decision', 'uav': int(uav), 'turn': seq, 'target': target,
                          'ops': data['ops'], 'status': data['status'],
                          'decide_s': float(data['decide_s']),
                          'flight': self._fly(uav, target, now)})
        return target

    def _next_in_line(self, uav):
        """
        Return the UAV (not ``uav``) whose arrival is the next event as things stand, or -1.

        Sending it the log now, while ``uav`` decides, means its own turn message will
        hold only the few entries after it, instead of everything since the last batch
        (at U = 16, ~30 entries to decode and apply on the critical path).
        """
        flying = self.target >= 0
        flying[uav] = False
        if not flying.any():
            return -1
        arrive = np.where(flying, self.leg[:, 1], np.inf)
        nxt = int(np.argmin(arrive))
        return nxt if self._reachable(nxt) else -1

    # -- UAV loss --------------------------------------------------------------
    def _reachable(self, uav):
        """Whether ``uav`` is neither lost nor quiet for a quarter of the timeout."""
        beat = self.last_beat[uav]
        return uav not in self.dead and (
            beat is None or self.t_any_beat - beat <= self.heartbeat_timeout / 4)

    def _stale(self, uav):
        """
        Whether ``uav`` was not heard for ``heartbeat_timeout`` while others were.

        Only a suspicion that still holds ``heartbeat_timeout / 4`` (wall) after it
        arose counts: the world itself may have been starved, with heartbeats queued
        behind one another, and the inbox is spun in the meantime.
        """
        beat = self.last_beat[uav]
        quiet = (beat is not None and self.t_any_beat is not None
                 and self.t_any_beat - beat > self.heartbeat_timeout)
        if not quiet:
            self.suspect[uav] = None
            return False
        now = time.monotonic()
        if self.suspect[uav] is None:
            self.suspect[uav] = now
        return now - self.suspect[uav] >= self.heartbeat_timeout / 4

    def loss_source(self, clock):
        """Sim thread, before every event: the flying UAVs found dead (lost at ``clock`` s)."""
        if self.t_any_beat is None:
            return ()
        out = []
        for u in range(self.n):
            if u in self.dead or self.landed[u] or not self._stale(u):
                continue
            unflown = 0.0
            t0, t1, dist = (float(v) for v in self.leg[u])
            if self.target[u] >= 0 and t1 > t0:
                unflown = dist * (t1 - clock) / (t1 - t0)    # as the simulator's lose()
            self._declare_dead(u, clock, unflown)
            out.append(u)
        return out

    def _declare_dead(self, uav, t, unflown, reason='no heartbeat'):
        self.dead.add(uav)
        self.lost_info[uav] = (float(t), float(unflown))
        quiet = self.t_any_beat - self.last_beat[uav]
        self.get_logger().warning(f'UAV {self.names[uav]} lost ({reason}; heard {quiet:.2f} s '
                                  f'ago, heartbeat_timeout {self.heartbeat_timeout:g} s); lost '
                                  f'at t = {t:.2f} s')

    def _gone(self, uav, seq, now, reason):
        """Sim thread: the UAV of the open turn is dead or hung: close the turn, answer LOST."""
        with self.lock:
            self.expect = None
            self.candidate = None
            self._declare_dead(uav, now, 0.0, reason)
            self._append({'kind': 'gone', 'uav': int(uav), 'turn': seq, 't': float(now)})
        return LOST

    def note_lost(self, uav, now):
        """Sim thread: the fleet learns that ``uav`` is lost (its cell is released)."""
        with self.lock:
            lost_at, unflown = self.lost_info.get(uav, (float(now), 0.0))
            released = int(self.target[uav])
            self.target[uav] = -1
            self.status[uav] = ('lost', -1)
            self._append({'kind': 'lost', 'uav': int(uav), 't': float(now), 'lost_at': lost_at,
                          'unflown': unflown, 'released': released})
            self._flush()

    def _resend(self, uav, turn=None):
        """
        Send ``uav`` again the entries it has not acknowledged.

        :param uav: the UAV index.
        :param turn: the seq of its open turn, sent again in any case (a repeated turn
            makes the UAV repeat its answer, which may be what was lost).

        """
        start = self.acked[uav] if turn is None else min(self.acked[uav], turn)
        self._publish_entries(self.turn_pubs[uav], self.log[start:self.cursor[uav]])
        self.turn_pubs[uav].flush()

    @guarded('/booby/<uav>/heartbeat')
    def on_heartbeat(self, msg, u):
        """Note that UAV ``u`` (index; its own topic) is alive (wall time)."""
        data = self.diag.decode(msg, 'heartbeat', 'heartbeat')
        if data is None or not check_sender(self.diag, data, self.names[u], 'heartbeat'):
            return
        now = time.monotonic()
        self.t_any_beat = now
        self.last_beat[u] = now
        seq = data.get('seq')     # the UAV applied every entry before this one
        if isinstance(seq, int) and not isinstance(seq, bool) and \
                self.acked[u] < seq <= len(self.log):
            self.acked[u] = seq

    @guarded(rp.TOPIC_LOG_REQUEST)
    def on_log_request(self, msg):
        """Replay the published log from a seq on /booby/log (a reader missed entries)."""
        try:
            data = rp.decode(msg.data, 'log_request')
            start = rp._int(data['from'], 'from')
            if start < 0:
                raise rp.ProtocolError(f'from {start} < 0')
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'log request: {exc}')
            return
        with self.lock:
            entries = self.log[start:self.log_cursor]
            if not entries:
                return
            self._publish_entries(self.log_pub, entries)
            self.log_pub.flush()
        self.diag.notes['replays'] = self.diag.notes.get('replays', 0) + 1
        self.get_logger().info(f'replayed log entries {start}..{start + len(entries) - 1} for '
                               f'{data["node"]!r:.40}')

    def _fly(self, uav, target, now):
        """Mirror of the simulator's flight arithmetic: the flight report of a decision."""
        if target == WAIT:
            return None
        em = self.em
        if target == FINISH:
            if self.landed[uav]:
                return None          # landed already (asked again after a loss)
            dist = float(np.hypot(*(self.here[uav] - self.depot_xy)))
            self.here[uav] = self.depot_xy
            self.landed[uav] = True
            self.home_at[uav] = now + em.flight_time(dist)
            self.return_distance[uav] = dist
            event = {'cell': -1, 'via_depot': False, 'leg_distance': dist, 'leg_energy': 0.0,
                     'return': True, 't_arrive': now + em.flight_time(dist)}
        else:
            relaunch = bool(self.landed[uav])
            if relaunch:        # as the simulator's take_off_again
                self.landed[uav] = False
                now = max(now, float(self.home_at[uav]))
                self.energy[uav] = em.capacity
                self.tour_distance[uav] += self.return_distance[uav]
                self.tour_energy[uav] += em.energy(float(self.return_distance[uav]))
            goal = self.map.xy[target]
            via, dist = em.plan_move(self.here[uav], goal, self.depot_xy, self.energy[uav])
            if via:
                self.energy[uav] = em.capacity - em.energy(float(np.hypot(
                    *(goal - self.depot_xy))))
            else:
                self.energy[uav] -= em.energy(dist)
            leg_energy = em.energy(dist) + em.rate * em.dwell
            self.energy[uav] -= em.rate * em.dwell
            self.tour_distance[uav] += dist
            self.tour_energy[uav] += leg_energy
            event = {'cell': int(target), 'via_depot': bool(via), 'leg_distance': float(dist),
                     'leg_energy': float(leg_energy), 'return': False, 'relaunch': relaunch,
                     't_arrive': now + em.flight_time(dist) + em.dwell}
            self.here[uav] = goal
            self.target[uav] = int(target)
            self.leg[uav] = (now, event['t_arrive'], dist)
        x, y = (float(v) for v in self.here[uav])
        event.update(uav=self.names[uav], t_depart=float(now), x=x, y=y,
                     battery=float(self.energy[uav]), capacity=float(em.capacity),
                     tour_distance=float(self.tour_distance[uav]),
                     tour_energy=float(self.tour_energy[uav]))
        return event

    # -- decisions -----------------------------------------------------------
    @guarded('/booby/<uav>/decision')
    def on_decision(self, msg, uav):
        """Check UAV ``uav``'s decision (its own topic): accept it only for its open turn."""
        data = self.diag.decode(msg, 'decision', 'decision')
        if data is None or not check_sender(self.diag, data, self.names[uav], 'decision'):
            return
        name = data['uav']
        with self.lock:
            expect = self.expect
            if expect is None or expect != (data['turn'], uav) or self.accepted is not None:
                kind = 'duplicate' if expect is None or data['turn'] <= expect[0] else 'stale'
                if expect is not None and data['turn'] > expect[0]:
                    kind = 'future'
                self.diag.reject(kind, f'decision of {name} for turn {data["turn"]!r}, open '
                                 f'turn {expect}')
                return
            try:
                target = rp.check_target(data['target'], self.map.n_cells)
                if target >= 0 and not self.sim_world_free(target):
                    raise rp.ProtocolError(f'target cell {target} is not free '
                                           '(inspected or reserved)')
                ops = rp.check_ops(data['ops'], uav, self.zone_count())
                status = data['status']
                if (not isinstance(status, list) or len(status) != 2
                        or status[0] not in rp.ROLES):
                    raise rp.ProtocolError(f'bad status {status!r}')
                if not isinstance(data['decide_s'], (int, float)):
                    raise rp.ProtocolError('decide_s must be a number')
            except rp.ProtocolError as exc:
                self.diag.reject('invalid', f'decision of {name}: {exc}')
                return
            if any(op[0] == 'role' and op[2] == 'primary' for op in ops):
                self.candidate = data     # a zone claim: central_control arbitrates
                self._flush(force=True)   # it judges after every earlier entry
                return
            self.accepted = data
            self.answer.set()

    def sim_world_free(self, cell):
        """Whether ``cell`` is free in the authoritative record (the sim thread is blocked)."""
        return self.sim_world is not None and self.sim_world.is_free(cell)

    def zone_count(self):
        """Return the number of zones in central_control's table."""
        return int(self.zones['k']) if self.zones else 0

    @guarded(rp.TOPIC_VERDICTS)
    def on_verdict(self, msg):
        """Apply central_control's verdict on a zone claim."""
        data = self.diag.decode(msg, 'verdict', 'verdict')
        if data is None:
            return
        with self.lock:
            cand = self.candidate
            if cand is None or cand['turn'] != data['turn'] or cand['uav'] != data['uav']:
                self.diag.reject('stale', f'verdict for turn {data["turn"]!r} without an open '
                                 'claim')
                return
            self.candidate = None
            if not data['ok']:
                self.diag.reject('claim', f'central_control rejected the claim of '
                                 f'{cand["uav"]} at turn {cand["turn"]}: {data["reason"]}')
                return
            self.accepted = cand
            self.answer.set()

    def destroy_node(self):
        """Stop the simulation thread, then destroy the node."""
        self._halt.set()
        self.answer.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.inbox.destroy_node()
        return super().destroy_node()


def _json_ready(obj):
    import json

    from ..core.result import _clean
    return json.loads(json.dumps(_clean(obj)))


def main(args=None):
    """Run the world node (``ros2 run booby_inspection world``); blocks until it ends."""
    return run_node(WorldNode, args, 'world', __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
