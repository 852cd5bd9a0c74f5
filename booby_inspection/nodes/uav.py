"""
The ``uav`` node: one UAV's own booby agent, a replica of the mission board, its telemetry.

One process per UAV (``uav_name`` from the fleet file; its index = its order there).
It builds the same board/zone replica as the in-process BoobyPolicy from
central_control's zone table and role assignment, applies every entry of the
ordered mission log in sequence order (every arrival: ``board.op_inspected``; every
other UAV's accepted decision: its board ops, its reservation), and on its own turn
runs ITS agent: ``on_inspected`` for the arrival, then ``decide``; it publishes its
new board ops and the target on ``/booby/<uav>/decision``. It flies through a
:class:`~.flight_backend.FlightBackend` and publishes ``/<uav>/pose``,
``/<uav>/path``, ``/<uav>/battery`` and ``/booby/<uav>/status``, and a heartbeat on
``/booby/<uav>/heartbeat`` every ``heartbeat_period`` s (the world's loss detection). A
``lost`` log entry about another UAV gives back its cell, requests and zone on this
replica, exactly as ``BoobyPolicy.on_uav_lost`` does in-process. A repeated entry of
its open turn (the world's retry) makes it send the same decision again.
"""

import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import numpy as np
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import BatteryState
from std_msgs.msg import String

from .common import buffer_log_entries, declare, declare_faults, declare_mission_config
from .common import Diagnostics
from .common import FaultyPublisher, guarded, load_mission_map, run_node, steady_clock
from .common import wait_acked, Watchdog
from .flight_backend import SimFlightBackend
from .. import ros_protocol as rp
from ..core.config import resolve_path
from ..core.energy import EnergyModel
from ..core.errors import ConfigError
from ..core.planners.booby import (agent_rng, AgentState, BoobyAgent, BoobyParams,
                                   BoobyShared, IDLE, LOST, PRIMARY)
from ..core.policy import FINISH, FleetView, MissionContext, WAIT
from ..core.simulator import planner_rng
from ..core.world import World


MAX_GAP = 100000    # log entries a replica buffers ahead of a gap (then: fatal)


def build_replica(pipe_map, config, zoning, assignment, n_uavs):
    """
    Build one UAV process's booby state (ctx, shared, agents) as BoobyPolicy.reset does.

    ``assignment`` is central_control's [(uav, role, zone)]. The local World holds no
    defects: what a cell held is learnt from the log.
    """
    depot = tuple(int(v) for v in config.depot)
    world = World(pipe_map, np.zeros(pipe_map.n_cells, dtype=bool))
    ctx = MissionContext(map=pipe_map, world=world, depot=depot,
                         depot_xy=pipe_map.cell_to_xy(*depot),
                         energy=EnergyModel.from_config(config), n_uavs=n_uavs,
                         rng=planner_rng(config.seed), config=config,
                         fleet=FleetView(pipe_map, depot, n_uavs))
    shared = BoobyShared(ctx, zoning, BoobyParams.from_config(config))
    agents = [BoobyAgent(u, shared, agent_rng(config.seed, u)) for u in range(n_uavs)]
    for uav, role, zone in sorted(assignment):
        if role == PRIMARY:
            agents[uav].become_primary(zone)
    for uav, role, zone in sorted(assignment):
        if role != PRIMARY:
            agents[uav].st.role = IDLE
            shared.board.op_role(uav, IDLE, -1)
    return ctx, shared, agents


class UavNode(Node):
    """
    One UAV; dependencies may be injected (else read from parameters).

    :param uav_name: its name (default: parameter ``uav_name``).
    :param config: MissionConfig (default: the node's parameters).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param uav_names: fleet names (default: the first U robots of ``fleet_file``).
    :param backend_factory: callable(node, name, home_xy, capacity, on_flight) -> FlightBackend
        (default :class:`SimFlightBackend`).

    """

    def __init__(self, uav_name=None, config=None, pipe_map=None, uav_names=None,
                 backend_factory=None, **kwargs):
        name = uav_name or _name_from_args(kwargs)
        super().__init__(f'uav_{name}' if name else 'uav', **kwargs)
        self.name = declare(self, 'uav_name', name or 'cf1', "this UAV's name in the fleet file")
        self.config = config or declare_mission_config(self)
        fleet_file = declare(self, 'fleet_file', 'config/crazyflies.yaml',
                             'crazyflies.yaml-style fleet file (robots: {cf1: ...})')
        self.altitude = declare(self, 'altitude', 1.0, 'flight altitude above the pipes (m)')
        self.exit_on_end = declare(self, 'exit_on_end', True, 'end the node after the mission')
        self.end_linger = declare(self, 'end_linger', 1.0,
                                  'wall s the node stays after the mission before it ends, so '
                                  'subscribers get the final path, pose and status (then up '
                                  'to as long again until its readers acknowledged them)')
        self.heartbeat_period = declare(self, 'heartbeat_period', 0.2,
                                        'wall s between heartbeats on /booby/<uav>/heartbeat')
        self.exit_at_decision = declare(
            self, 'exit_at_decision', 0,
            'TEST ONLY: go silent and exit (status 17) on this N-th turn instead of '
            'answering it, a deterministic UAV loss (0 = never)')
        self.hang_at_decision = declare(
            self, 'hang_at_decision', 0,
            'TEST ONLY: hang inside the callback of this N-th turn (heartbeats go on), '
            'hung software that the world must find by its turn_timeout (0 = never)')
        self.stall_report = declare(self, 'stall_report', 5.0,
                                    'wall s a callback may run before its stack is logged')
        faults = declare_faults(self)
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else rp.load_fleet(
            resolve_path(fleet_file), self.n)
        if self.name not in self.names:
            raise ConfigError(f'UAV {self.name!r} is not among the first {self.n} robots of '
                              f'the fleet ({", ".join(self.names)})')
        self.me = self.names.index(self.name)
        self.diag = Diagnostics(self, f'uav {self.name}')
        self.depot_xy = self.map.cell_to_xy(*self.config.depot)
        factory = backend_factory or SimFlightBackend
        self.backend = factory(self, self.name, self.depot_xy, self.config.battery_capacity,
                               self.on_flight)

        self.zones = None
        self.roles = None
        self.shared = None
        self.agent = None
        self.next_seq = 0
        self.pending = {}
        self.finished = False
        self.ended_at = None         # wall time of the end entry
        self.exit_code = 0
        self.ready_sent = False
        self.last_status = None
        self.n_decisions = 0
        self.sent = None
        self.sent_msgs = ()
        self.sent_open = False
        self.silent = False
        self.n_beats = 0

        latched = rp.qos('latched')
        tele = rp.qos('telemetry')
        self.decision_pub = FaultyPublisher(self.create_publisher(
            String, rp.decision_topic(self.name), rp.qos('ordered')), faults,
            f'decisions {self.name}')
        self.claim_pub = FaultyPublisher(self.create_publisher(
            String, rp.claim_topic(self.name), rp.qos('ordered')), faults,
            f'claims {self.name}')
        self.beat_pub = self.create_publisher(String, rp.heartbeat_topic(self.name),
                                              rp.qos('telemetry'))
        self.ready_pub = self.create_publisher(String, rp.TOPIC_READY, latched)
        self.status_pub = self.create_publisher(String, f'{rp.NS}/{self.name}/status', latched)
        self.pose_pub = self.create_publisher(PoseStamped, f'/{self.name}/pose', tele)
        self.battery_pub = self.create_publisher(BatteryState, f'/{self.name}/battery', tele)
        self.path_pub = self.create_publisher(Path, f'/{self.name}/path', latched)
        self.path = Path()
        self.path.header.frame_id = rp.FRAME
        self.log_sub = self.create_subscription(String, rp.turn_topic(self.name), self.on_log,
                                                rp.qos('ordered'))
        self.create_subscription(String, rp.TOPIC_ZONES, self.on_zones, latched)
        self.create_subscription(String, rp.TOPIC_ROLES, self.on_roles, latched)
        self.track = []              # (cell, sim t s) of every arrival: the path
        self.n_path = 0              # track items already in self.path
        self.pose_due = False
        self.battery_stamp = None
        self.timer = self.create_timer(0.05, self.tick, clock=steady_clock())
        self.pose_period = declare(self, 'pose_period', 0.1,
                                   'least wall s between /<uav>/pose messages (the latest '
                                   'arrival; /<uav>/path has every one)')
        self.pose_timer = self.create_timer(max(0.01, self.pose_period), self.publish_latest_pose,
                                            clock=steady_clock())
        self.path_timer = self.create_timer(1.0, self.publish_path, clock=steady_clock())
        # heartbeats from a thread of their own: a long callback or a starved executor
        # does not make a live UAV look dead (a hung one is lost by the world's turn_timeout)
        self.watchdog = Watchdog(self, self.heartbeat_period, self.heartbeat,
                                 stall_s=self.stall_report)

    def heartbeat(self):
        """Watchdog thread (and the end entry): tell the world this UAV is alive (non-blocking)."""
        if self.silent:
            return
        self.n_beats += 1
        self.beat_pub.publish(String(data=rp.encode('heartbeat', uav=self.name,
                                                    n=self.n_beats, seq=self.next_seq)))

    # -- start-up ------------------------------------------------------------
    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """central_control's zone table (latched); the first valid one counts."""
        try:
            data = rp.decode(msg.data, 'zones')
            if self.zones is not None:
                if data['checksum'] != self.zones[0]['checksum']:
                    raise rp.ProtocolError('a second, different zone table')
                return
            if data['n_cells'] != self.map.n_cells:
                raise rp.ProtocolError(f'zone table for {data["n_cells"]} cells, map has '
                                       f'{self.map.n_cells}')
            zoning = rp.zoning_from_labels(self.map, data['labels'])
            if rp.labels_checksum(zoning.labels) != data['checksum']:
                raise rp.ProtocolError('zone table checksum does not match its labels')
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'/booby/zones: {exc}')
            return
        self.zones = (data, zoning)
        self.build()

    @guarded(rp.TOPIC_ROLES)
    def on_roles(self, msg):
        """central_control's role table; the initial assignment builds the replica."""
        try:
            data = rp.decode(msg.data, 'roles')
            if self.roles is not None:
                return      # role updates: the replica follows the log instead
            assignment = []
            for name, role, zone in data['assignment']:
                if name not in self.names:
                    raise rp.ProtocolError(f'assignment names unknown UAV {name!r}')
                assignment.append((self.names.index(name), role, int(zone)))
            if sorted(u for u, _, _ in assignment) != list(range(self.n)):
                raise rp.ProtocolError('assignment does not cover the fleet exactly once')
        except (rp.ProtocolError, TypeError, ValueError) as exc:
            self.diag.reject('malformed', f'/booby/roles: {exc}')
            return
        self.roles = assignment
        self.build()

    def build(self):
        """Build the replica once both the zones and the roles are known."""
        if self.shared is not None or self.zones is None or self.roles is None:
            return
        _, zoning = self.zones
        self.ctx, self.shared, agents = build_replica(self.map, self.config, zoning,
                                                      self.roles, self.n)
        self.agent = agents[self.me]
        self.board = self.shared.board
        self.world = self.ctx.world
        self.fleet = self.ctx.fleet
        self.backend.take_off(self.altitude)
        self.publish_status()
        self.get_logger().info(f'{self.name} (UAV {self.me}): replica built, '
                               f'{self.agent.st.role} in zone {self.agent.st.zone}')

    def tick(self):
        """Steady timer: announce readiness once the replica and the DDS links are up."""
        self.diag.maybe_publish()
        if self.ended_at is not None and self.exit_on_end and \
                time.monotonic() - self.ended_at >= self.end_linger:
            late = wait_acked([self.path_pub, self.status_pub], self.end_linger)
            if late:
                self.get_logger().warning('ending with samples not acknowledged by every '
                                          f'reader on {", ".join(late)}')
            self.finished = True
        if self.ready_sent or self.shared is None:
            return
        if (self.log_sub.get_publisher_count() < 1
                or self.decision_pub.get_subscription_count() < 1
                or self.claim_pub.get_subscription_count() < 1):
            return
        self.ready_sent = True
        self.ready_pub.publish(String(data=rp.encode(
            'ready', node='uav', uav=self.name, checksum=self.zones[0]['checksum'])))

    # -- the log -------------------------------------------------------------
    @guarded('turn')
    def on_log(self, msg):
        """Ordered log batch: apply entries in sequence order, buffering early ones."""
        try:
            data = rp.decode(msg.data, 'log')
            if not isinstance(data['entries'], list):
                raise rp.ProtocolError('entries must be a list')
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'log: {exc}')
            return
        if self.silent or self.finished or self.ended_at is not None:
            return          # gone, or the mission is over for this UAV: ignore
        if self.shared is None:
            self.diag.reject('early', 'log entry before the replica was built')
            return
        dups = buffer_log_entries(self, data['entries'], self.zones[1].k, MAX_GAP)
        if dups:
            if self.sent_open and self.sent[0] in dups:
                for pub, msg in self.sent_msgs:    # the world asks again: same answer
                    pub.publish(msg)
        while self.next_seq in self.pending and not self.finished and self.ended_at is None:
            entry = self.pending.pop(self.next_seq)
            try:
                self.apply(entry)
            except (KeyError, TypeError, ValueError, IndexError, RuntimeError) as exc:
                self.get_logger().error(f'log entry {self.next_seq} cannot be applied: {exc}')
                self.exit_code = 1
                self.finished = True
            self.next_seq += 1
        if len(self.pending) > MAX_GAP:
            self.get_logger().error(f'gap in the mission log at seq {self.next_seq}')
            self.exit_code = 1
            self.finished = True

    def arrive(self, uav, cell, defect, t):
        """Every replica: UAV ``uav`` inspected ``cell`` at ``t`` (s) and saw ``defect``."""
        self.fleet.cell[uav] = cell
        self.world.inspect(cell, uav, t)
        self.board.op_inspected(cell, defect)

    def apply(self, entry):
        """Apply one log entry; on this UAV's turn, decide and publish."""
        kind = entry['kind']
        arrival = entry.get('arrival')
        if kind == 'turn':
            uav = int(entry['uav'])
            t0 = time.perf_counter()
            if arrival:
                self.arrive(int(arrival['uav']), int(arrival['cell']), bool(arrival['defect']),
                            float(entry['t']))
            if uav == self.me and self.exit_at_decision and \
                    self.n_decisions + 1 >= self.exit_at_decision:
                self.get_logger().warning(f'{self.name}: exit_at_decision reached at turn '
                                          f'{entry["seq"]}: going silent and exiting')
                self.silent = True
                self.exit_code = 17
                self.finished = True
                return
            if uav == self.me and self.hang_at_decision and \
                    self.n_decisions + 1 >= self.hang_at_decision:
                self.get_logger().warning(f'{self.name}: hang_at_decision reached at turn '
                                          f'{entry["seq"]}: hanging in this callback')
                while True:             # until the runner stops the process (SIGINT)
                    time.sleep(0.05)
            if uav == self.me:
                mark = len(self.board.log)
                if arrival:
                    self.agent.on_inspected(int(arrival['cell']), bool(arrival['defect']))
                target = int(self.agent.decide())
                ops = [list(op) for op in self.board.log[mark:]]
                st = self.agent.st
                decide_s = time.perf_counter() - t0
                self.sent = (entry['seq'], target, ops)
                msg = String(data=rp.encode(
                    'decision', uav=self.name, turn=entry['seq'], target=target, ops=ops,
                    status=[st.role, int(st.zone)], decide_s=decide_s))
                self.decision_pub.publish(msg)
                self.sent_msgs = [(self.decision_pub, msg)]
                if any(op[0] == 'role' and op[2] == PRIMARY for op in ops):
                    self.claim_pub.publish(msg)    # central_control arbitrates zone claims
                    self.sent_msgs.append((self.claim_pub, msg))
                self.sent_open = True
                self.n_decisions += 1
                if arrival:      # telemetry after the decision is on its way
                    self.publish_pose(int(arrival['cell']), float(entry['t']))
                self.publish_status()
        elif kind == 'decision':
            uav = int(entry['uav'])
            target = int(entry['target'])
            if uav != self.me:
                for op in entry['ops']:
                    self.board.apply(tuple(op))
            elif self.sent is None or self.sent[0] != entry['turn']:
                raise RuntimeError(f'the log accepted a decision of {self.name} it did not send')
            else:
                self.sent_open = False
                self.backend.report(entry.get('flight'))
            if target >= 0:
                self.world.reserve(target, uav)
                self.fleet.cell[uav] = target
                if uav == self.me:
                    x, y = (float(v) for v in self.map.xy[target])
                    self.backend.go_to(x, y, self.altitude)
            elif target == FINISH:
                self.fleet.cell[uav] = -1
                if uav == self.me:
                    self.backend.go_to(float(self.depot_xy[0]), float(self.depot_xy[1]),
                                       self.altitude)
                    self.backend.land()
            elif target != WAIT:
                raise ValueError(f'bad target {target}')
        elif kind == 'lost':
            self.on_lost(entry)
        elif kind == 'gone':
            if int(entry['uav']) == self.me:
                self.declared_lost(entry)
        elif kind == 'end':
            if arrival:
                self.arrive(int(arrival['uav']), int(arrival['cell']), bool(arrival['defect']),
                            float(entry['t']))
                if int(arrival['uav']) == self.me:
                    self.publish_pose(int(arrival['cell']), float(entry['t']))
            if self.backend.state().mode != 'landed':   # the final flight home
                self.backend.go_to(float(self.depot_xy[0]), float(self.depot_xy[1]),
                                   self.altitude)
                self.backend.land()
            self.agent.st.role = 'done'
            self.publish_latest_pose()
            self.publish_path()
            self.publish_status()
            self.diag.publish()
            self.get_logger().info(f'{self.name}: mission over after {self.n_decisions} '
                                   'decisions')
            self.next_seq = int(entry['seq']) + 1
            self.heartbeat()        # acknowledges the end to the world
            self.ended_at = time.monotonic()     # tick() ends the node after end_linger

    def on_lost(self, entry):
        """Every replica: the fleet learns that a UAV is lost (BoobyPolicy.on_uav_lost)."""
        uav = int(entry['uav'])
        cell = int(entry.get('released', -1))
        if cell >= 0 and self.world.reserved_by[cell] == uav:
            self.world.release(cell, uav)
        self.board.op_withdraw(uav)
        self.board.op_role(uav, LOST, -1)
        if uav == self.me:
            self.agent.st = AgentState(role=LOST)
            self.declared_lost(entry)

    def declared_lost(self, entry):
        """Leave the mission: the world declared THIS UAV lost (not heard in time)."""
        self.get_logger().error(f'{self.name}: the world declared this UAV lost at t = '
                                f'{float(entry["t"]):.2f} s (heartbeats not heard in time); '
                                'landing and leaving the mission')
        self.backend.land()
        self.silent = True
        self.exit_code = 3
        self.finished = True

    # -- telemetry -----------------------------------------------------------
    def _stamp(self, t):
        return Time(nanoseconds=int(round(t * 1e9))).to_msg()

    def publish_pose(self, cell, t):
        """Note the arrival at ``cell`` (sim time ``t`` s) for /<uav>/pose and /<uav>/path."""
        self.track.append((cell, t))     # published by the timers, off the decision path
        self.pose_due = True

    def _pose(self, cell, t):
        pose = PoseStamped()
        pose.header.frame_id = rp.FRAME
        pose.header.stamp = self._stamp(t)
        x, y = self.map.xy[cell]
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.position.z = float(self.altitude)
        pose.pose.orientation.w = 1.0
        return pose

    def publish_latest_pose(self):
        """Publish /<uav>/pose at the latest arrival, if there was one since (steady timer)."""
        if self.pose_due:
            self.pose_due = False
            self.pose_pub.publish(self._pose(*self.track[-1]))

    def publish_path(self):
        """Publish /<uav>/path if it grew and /<uav>/battery (steady 1 s timer)."""
        self.publish_battery()
        if self.n_path < len(self.track):
            self.path.poses.extend(self._pose(*item) for item in self.track[self.n_path:])
            self.n_path = len(self.track)
            self.path.header.stamp = self.path.poses[-1].header.stamp
            self.path_pub.publish(self.path)

    def on_flight(self, data):
        """Flight report from the backend: /<uav>/battery is due (1 s timer, or a swap)."""
        self.battery_stamp = float(data['t_depart'])
        if data.get('via_depot'):
            self.publish_battery()

    def publish_battery(self):
        """Publish /<uav>/battery (energy fraction left) if a flight changed it."""
        if self.battery_stamp is None:
            return
        msg = BatteryState()
        msg.header.frame_id = rp.FRAME
        msg.header.stamp = self._stamp(self.battery_stamp)
        self.battery_stamp = None
        msg.capacity = float('nan')
        msg.design_capacity = float('nan')
        msg.percentage = float(self.backend.battery())
        msg.present = True
        msg.power_supply_status = BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
        self.battery_pub.publish(msg)

    def publish_status(self):
        """Publish the role/mode status (latched JSON) when it changed."""
        st = self.agent.st
        status = (st.role, int(st.zone), 'ars' if st.ars else 'default')
        if status == self.last_status:
            return
        self.last_status = status
        self.status_pub.publish(String(data=rp.encode(
            'uav_status', uav=self.name, role=status[0], zone=status[1], mode=status[2])))

    def destroy_node(self):
        """Stop the heartbeats, publish the path if it grew since, then destroy the node."""
        self.watchdog.stop()
        try:
            self.publish_path()
        except Exception:  # noqa: B902 - best effort at shutdown
            pass
        return super().destroy_node()


def _name_from_args(kwargs):
    """Return the uav_name given as ``-p uav_name:=...`` on the command line, if any."""
    import sys
    for i, arg in enumerate(sys.argv):
        if arg.startswith('uav_name:='):
            return arg.split(':=', 1)[1]
    return None


def main(args=None):
    """Run one uav node (``ros2 run booby_inspection uav --ros-args -p uav_name:=cf1``)."""
    return run_node(UavNode, args, 'uav', __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
