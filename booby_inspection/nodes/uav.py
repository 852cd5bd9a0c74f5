"""
The ``uav`` node: one UAV's own booby agent, a replica of the mission, its telemetry.

One node per UAV (``uav_name`` from the fleet file; its index = its order there), in a
process of its own or with other UAVs' nodes in one process (``-p uav_names:=[cf1, cf2]``,
:mod:`.uav_group`).
The process applies the ordered mission log once for all its UAVs
(:class:`~.process_log.ProcessLog`: one
:class:`~booby_inspection.core.replica.MissionReplica`, built from central_control's
zone table and initial assignment (and, for minmax, its plan on ``/booby/plan``),
whose deciders are the process's UAVs); the
entries that concern this UAV are handed to this node's own thread. On its own turn
its agent decides on that replica, and the node publishes the decision
(its board ops, target, status and planned swap) on ``/booby/<uav>/decision`` (and, if it claims
a zone, on ``/booby/<uav>/claim`` for central_control). A repeated entry of its open
turn (the world's retry) makes it send the same decision again. A turn a process mate
answered ahead for it (a plain WAIT, :mod:`booby_inspection.core.ahead`) is taken as its
decision without deciding again and not sent (the world has it), unless the world asks
for that turn as any. It publishes its
telemetry (:mod:`.uav_telemetry`) and a heartbeat on ``/booby/<uav>/heartbeat`` every
``heartbeat_period`` s from a watchdog thread, its own or, in a process of several
UAVs, the process's (the world's loss detection). Its timers wake it only when due:
``tick`` every :data:`TICK_IDLE` s, every :data:`TICK_DUE` s from its replica to its
ready and during its end; pose and path after an arrival. It starts no parameter services.

It flies through a :class:`~.flight_backend.FlightBackend`. With ``flight_backend:
sim`` the world simulates the legs. With ``crazyswarm`` a
:class:`~.crazyswarm_backend.CrazyswarmBackend` flies the robot through crazyflie_server
in real time, and the node reports each arrival (the robot's pose at the goal) on
``/booby/<uav>/arrival``, again every ``report_period`` s until the world's next entry
shows it. A go_to that does not arrive in time, or a measured battery that no longer
holds the flight home plus the reserve and ``battery_margin``, brings the robot home
(or down) and takes this UAV out of the mission (it stops heartbeating: the fleet covers
for it). On its way out, also on Ctrl-C or a mission abort, the node lands its robot
(emergency stop only if landing fails).
"""

from collections import deque
import dataclasses
import time

from rclpy.node import Node

from . import codec
from .diagnostics import Diagnostics, guarded, Watchdog
from .latched import LatchedSamples
from .parameters import (declare_fleet, declare_mission_config, declare_param,
                         declare_params, get, is_real_time, load_mission_map, node_params,
                         robot_pads)
from .process_log import ProcessLog, Wake
from .runtime import run_node, steady_clock, wait_acked
from .uav_flight import make_backend
from .uav_telemetry import UavTelemetry
from .. import ros_protocol as rp
from ..core.energy import EnergyModel
from ..core.errors import ConfigError
from ..core.replica import ReplicaError

TICK_DUE = 0.05     # wall s between ticks while the readiness or the end is due
TICK_IDLE = 1.0     # wall s between ticks otherwise (the diagnostics' period)

PARAMS = node_params('uav')    # core/param_registry.py


class UavNode(Node):
    """
    One UAV; dependencies may be injected (else read from parameters).

    :param uav_name: its name (default: parameter ``uav_name``).
    :param config: MissionConfig (default: the node's parameters).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param uav_names: fleet names (default: the first U robots of ``fleet_file``).
    :param backend_factory: callable(node) -> FlightBackend (default: by ``flight_backend``,
        :func:`~.uav_flight.make_backend`).
    :param log: the process's :class:`~.process_log.ProcessLog` it joins (default: one of
        its own, read and applied by this node: a process of one UAV).
    :param watchdogs: the process's :class:`~.diagnostics.WatchdogThread` that heartbeats
        for it (default: a heartbeat thread of its own).

    """

    def __init__(self, uav_name=None, config=None, pipe_map=None, uav_names=None,
                 backend_factory=None, log=None, watchdogs=None, **kwargs):
        name = uav_name or _name_from_args()
        # no parameter services (6 per node, 12 DDS endpoints that every participant of the
        # domain discovers: at U = 64 most of the uav processes' start-up CPU in DDS); its
        # parameters are read at start from the command line and files, as before
        kwargs.setdefault('start_parameter_services', False)
        super().__init__(f'uav_{name}' if name else 'uav', **kwargs)
        self.name = declare_param(self, dataclasses.replace(get('uav_name'),
                                                            default=name or 'cf1'))
        self.config = config or declare_mission_config(self)
        self.p = p = declare_params(self, PARAMS)
        self.altitude = self.config.inspection_altitude
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else declare_fleet(self, self.n)
        if self.name not in self.names:
            raise ConfigError(f'UAV {self.name!r} is not among the first {self.n} robots of '
                              f'the fleet ({", ".join(self.names)})')
        self.me = self.names.index(self.name)
        self.diag = Diagnostics(self, f'uav {self.name}')
        self.depot_xy = self.map.cell_to_xy(*self.config.depot)
        self.energy = EnergyModel.from_config(self.config)
        self.realtime = is_real_time(p.flight_backend)
        if self.realtime:           # its robot stands, swaps and lands on its own pad
            self.depot_xy = robot_pads(self.config, self.map, self.names)[self.name]
        self.flight = None           # the real-time flight duties (crazyswarm), if any
        self.backend = (backend_factory or make_backend)(self)
        self.telemetry = UavTelemetry(self, self.name, self.altitude, p.pose_period,
                                      publish_pose=not self.realtime)
        self.replica = None          # the process's, once built
        self.finished = False
        self.ended_at = None         # wall time of the end entry
        self.exit_code = 0
        self.ready_sent = False
        self.n_decisions = 0
        self.sent = None             # (turn seq, [(publisher, message)]) of the open turn
        self.silent = False
        self.leaving = None          # wall time this UAV left the mission (its robot lingers)
        self.n_beats = 0

        latched, tele = rp.qos('latched'), rp.qos('telemetry')
        self.decision_pub = self.create_publisher(codec.topic_class('decision'),
                                                  rp.decision_topic(self.name), rp.qos('ordered'))
        self.claim_pub = self.create_publisher(codec.topic_class('claim'),
                                               rp.claim_topic(self.name), rp.qos('ordered'))
        self.beat_pub = self.create_publisher(codec.topic_class('heartbeat'),
                                              rp.heartbeat_topic(self.name), tele)
        self.ready_pub = self.create_publisher(codec.topic_class('ready'), rp.TOPIC_READY, latched)
        self.latched = LatchedSamples(self)     # its ready again until the log begins
        self.inbox = deque()         # the process log's events for this UAV, in order
        self.wake = Wake(self, self.on_inbox)
        self.log = log if log is not None else ProcessLog(self, self.diag)
        self.log.join(self)
        steady = steady_clock()
        # tick() at TICK_IDLE s (its diagnostics); at TICK_DUE s only while something is
        # due (the readiness, the end linger, a leaving robot): a waiting node wakes rarely
        self.timer = self.create_timer(TICK_IDLE, self.tick, clock=steady)
        self.due_timer = self.create_timer(TICK_DUE, self.tick, clock=steady)
        self.due_timer.cancel()
        # heartbeats from a thread of their own: a long callback or a starved executor
        # does not make a live UAV look dead (a hung one is lost by the world's turn_timeout)
        self.watchdog = Watchdog(self, p.heartbeat_period, self.heartbeat, stall_s=p.stall_report,
                                 thread=watchdogs)

    def on_exit(self):
        """Before the node ends (also on Ctrl-C): land the robot, emergency stop if that fails."""
        self.silent = True      # while it lands: no heartbeat, no log entry flies it again
        done = self.backend.shutdown()
        if done != 'nothing':
            self.get_logger().warning(f'{self.name}: {done} on the way out')
        if self.flight is not None and self.flight.summary():
            self.get_logger().info(f'{self.name}: {self.flight.summary()}; every leg (ms): '
                                   + ' '.join(f'{1e3 * v:.1f}' for v in self.flight.latencies))

    def heartbeat(self):
        """Watchdog thread (and the end entry): tell the world this UAV is alive (non-blocking)."""
        if self.silent:
            return
        self.n_beats += 1
        self.beat_pub.publish(codec.message('heartbeat', uav=self.name, n=self.n_beats,
                                            seq=self.log.next_seq, log=self.log.name))

    @property
    def zones(self):
        """Return central_control's zone table as the process keeps it (None before)."""
        return self.log.zones

    def post(self, event):
        """Any thread: hand an event of the process log to this node's thread (non-blocking)."""
        self.inbox.append(event)
        try:
            self.wake()
        except Exception:  # noqa: B902 - the node is being destroyed: nothing to do
            pass

    def on_inbox(self):
        """Act on the process log's events, in order (this node's thread)."""
        while self.inbox:
            self.on_event(self.inbox.popleft())

    @guarded('log')
    def on_event(self, event):
        """Act on one event: ``built``, ``entry``, ``again`` (a repeated turn) or ``failed``."""
        what = event[0]
        if what == 'built':
            self.built()
        elif what == 'failed':
            self.get_logger().error(f'{self.name}: {event[1]}')
            self.exit_code = 1
            self.finished = True
        elif self.silent or self.finished or self.ended_at is not None:
            return          # gone, or the mission is over for this UAV: ignore
        elif what == 'again' and self.sent is not None and self.sent[0] == event[1]:
            for pub, answer in self.sent[1]:     # the world asks again: the same answer
                pub.publish(answer)
        elif what == 'entry':
            self.apply(event[1])

    def built(self):
        """Take off, now that the process's replica exists; ready once the links are up."""
        self.replica = self.log.replica
        self.due_timer.reset()      # the readiness is due
        self.backend.take_off(self.altitude)
        self.publish_status()
        role, zone = self.replica.status(self.me)
        self.get_logger().info(f'{self.name} (UAV {self.me}): replica built, {role} in zone '
                               f'{zone}')

    def tick(self):
        """Steady timer: announce readiness once the replica and the DDS links are up; end."""
        self.diag.maybe_publish()
        self.check_end()
        self.check_ready()
        if not self.due():
            self.due_timer.cancel()     # the idle tick goes on

    def due(self):
        """Whether tick() has work before TICK_IDLE: the readiness, the end linger, leaving."""
        if self.finished:
            return False
        return (self.leaving is not None or (self.ended_at is not None and self.p.exit_on_end)
                or (self.replica is not None and not self.ready_sent))

    def check_end(self):
        """End the node once a leaving robot is idle, or after the end linger (tick)."""
        if self.leaving is not None and (self.backend.idle() or time.monotonic()
                                         - self.leaving > self.p.leave_timeout):
            self.finished = True
        if self.ended_at is not None and self.p.exit_on_end and self.backend.idle() and \
                time.monotonic() - self.ended_at >= self.p.end_linger:
            late = wait_acked([self.telemetry.path_pub, self.telemetry.status_pub],
                              self.p.end_linger)
            if late:
                self.get_logger().warning('ending with samples not acknowledged by every '
                                          f'reader on {", ".join(late)}')
            self.finished = True

    def check_ready(self):
        """Announce readiness once the replica and the DDS links are up (tick)."""
        if self.ready_sent or self.replica is None:
            return
        if (not self.log.linked(self.me)
                or self.decision_pub.get_subscription_count() < 1
                or self.claim_pub.get_subscription_count() < 1 or not self.backend.ready()):
            return
        self.ready_sent = True
        plan = self.log.plan
        plan = {'plan': plan['checksum']} if plan else {}
        self.latched.publish(self.ready_pub, codec.message(
            'ready', node='uav', uav=self.name, checksum=self.zones['checksum'], **plan))

    # -- the log -------------------------------------------------------------
    def apply(self, entry):
        """Act on a log entry that concerns this UAV (the process applied it to the replica)."""
        self.latched.stop()         # the mission has started
        kind, uav = entry['kind'], entry.get('uav')
        arrival = entry.get('arrival')
        if arrival and arrival['uav'] == self.me and self.flight is not None:
            self.flight.shown()          # the world took the report
        if kind == 'turn' and uav == self.me:
            self.answer_turn(entry)
        elif kind == 'decision' and uav == self.me:
            self.sent = None
            if self.flight is not None:
                self.flight.decided(entry.get('flight'))
            self.fly(entry.get('flight'))
        elif kind in ('lost', 'gone') and uav == self.me:
            self.declared_lost(entry)
        elif kind == 'end':
            self.end(entry)

    def answer_turn(self, entry):
        """Answer this UAV's turn: its agent decides on the replica; publish the decision."""
        try:
            answer = self.log.decide(self.me, entry['seq'])
        except ReplicaError as exc:
            self.log.fail(f'turn {entry["seq"]} cannot be answered: {exc}')
            return
        if answer is None:
            return          # the world gave up on this turn meanwhile
        decision, ahead, given = answer
        fields = decision.fields()
        if ahead:           # the mates asked next, answered with this turn (one message)
            fields['ahead'] = [dict(d.fields(), uav=self.names[d.uav]) for d in ahead]
        msg = codec.message('decision', uav=self.name, **fields)
        sent = [(self.decision_pub, msg)]
        if rp.claims_zone(decision.ops):
            sent.append((self.claim_pub, msg))     # central_control arbitrates zone claims
        if not given:       # (answered ahead: it went out with a mate's; sent if asked again)
            for pub, out in sent:
                pub.publish(out)
        self.sent = (decision.turn, sent)
        self.n_decisions += 1
        arrival = entry.get('arrival')
        if arrival:      # telemetry after the decision is on its way
            self.telemetry.arrived(int(arrival['cell']), float(entry.get('epoch', entry['t'])))
        self.publish_status()

    def fly(self, flight):
        """Command the aircraft along the leg of this UAV's accepted decision (None: hover)."""
        if flight is None:
            return
        self.backend.report(flight)
        self.telemetry.flight(flight)       # /<uav>/battery is due
        if self.realtime and flight.get('path'):    # the airspace's path, departure, pause
            self.backend.fly_path(flight)
        elif flight['return']:
            self.backend.return_home(self.depot_xy, self.altitude)
        elif flight['via_depot']:
            self.backend.fly_via_depot(float(flight['x']), float(flight['y']), self.altitude)
        else:
            self.backend.go_to(float(flight['x']), float(flight['y']), self.altitude)

    def end(self, entry):
        """End the mission: the flight home, the final telemetry, then the node ends."""
        arrival = entry.get('arrival')
        if arrival and int(arrival['uav']) == self.me:
            self.telemetry.arrived(int(arrival['cell']), float(entry.get('epoch', entry['t'])))
        for uav, flight in entry.get('returns') or []:     # the final flight home
            if uav == self.me:
                self.fly(flight)
        self.telemetry.publish_latest_pose()
        self.telemetry.publish_path()
        self.publish_status(done=True)
        self.diag.publish()
        self.get_logger().info(f'{self.name}: mission over after {self.n_decisions} decisions')
        self.heartbeat()        # acknowledges the end to the world
        self.ended_at = time.monotonic()     # tick() ends the node after end_linger
        self.due_timer.reset()

    @property
    def answers_ahead(self):
        """Whether its process mates may answer its WAITs (core/ahead.py): it is in the mission."""
        return not (self.silent or self.finished or self.ended_at is not None)

    def declared_lost(self, entry):
        """Leave the mission: the world declared THIS UAV lost (not heard in time)."""
        self.backend.land()
        self.go_silent(3, f'the world declared this UAV lost at t = {float(entry["t"]):.2f} s '
                          '(not heard in time); landing and leaving the mission', linger=True)

    def go_silent(self, code, why, linger=False):
        """
        Stop answering and heartbeating; the node ends with exit status ``code``.

        :param linger: end only once the aircraft is idle (home, or down), at most
            ``leave_timeout`` s from now, so that its last command is carried out.

        """
        self.get_logger().error(f'{self.name}: {why}')
        self.silent = True
        self.exit_code = code
        if linger:
            self.leaving = time.monotonic()
            self.due_timer.reset()      # tick() ends it once the robot is idle
        else:
            self.finished = True

    # -- telemetry -----------------------------------------------------------
    def on_flight(self, data):
        """Take the simulated backend's flight report (the telemetry follows fly())."""

    def publish_status(self, done=False):
        """Publish the role/mode status (latched JSON) when it changed."""
        role, zone = self.replica.status(self.me)
        self.telemetry.status('done' if done else role, zone, self.replica.mode(self.me))

    def destroy_node(self):
        """Stop the heartbeats, publish the path if it grew since, then destroy the node."""
        self.watchdog.stop()
        try:
            self.telemetry.publish_path()
        except Exception:  # noqa: B902 - best effort at shutdown
            pass
        return super().destroy_node()


def _name_from_args():
    """Return the uav_name given as ``-p uav_name:=...`` on the command line, if any."""
    import sys
    for arg in sys.argv:
        if arg.startswith('uav_name:='):
            return arg.split(':=', 1)[1]
    return None


def main(args=None, node_class=None):
    """
    Run one uav node (``-p uav_name:=cf1``), or one per UAV of ``-p uav_names:=[cf1, cf2]``.

    ``ros2 run booby_inspection uav --ros-args --params-file config/mission.yaml -p
    uav_name:=cf1``; blocks until the node(s) end, returns the exit status.

    :param node_class: the node class (default :class:`UavNode`; a subclass takes its
        keyword arguments).
    """
    from .runtime import user_error, wants_help
    from .uav_group import names_from_args, run_group
    from ..core.errors import ConfigError
    if wants_help(args, 'uav', __doc__, PARAMS):
        return 0
    try:
        names = names_from_args(args)
    except ConfigError as exc:
        return user_error('uav', exc)
    node_class = node_class or UavNode
    if names is None:
        return run_node(node_class, args, 'uav', __doc__, PARAMS)
    return run_group(names, args, node_class=node_class)


if __name__ == '__main__':
    raise SystemExit(main())
