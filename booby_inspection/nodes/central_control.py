"""
The ``central_control`` node: zones, the initial role assignment and zone-claim arbitration.

At start it clusters the map into zones (``core.zoning.make_zones``, the same seed and
parameters as the in-process BoobyPolicy) and computes the initial assignment
(``core.planners.booby.initial_assignment``); it publishes the zone map
(OccupancyGrid, value = zone id), the zone table and the role table (latched JSON).
It keeps a :class:`~booby_inspection.core.replica.MissionReplica` of the mission
(board included) from the ordered log and judges every decision that claims a zone
as primary with ``MissionBoard.check_claim``: the claim passes only if, applied after
every earlier log entry, no zone ends up with two primaries (it answers on
``/booby/claim_verdicts``; the world accepts the claim only on a positive verdict).
A gap in the log (a lost message) or a claim whose turn it has not seen is repaired
by asking the world for a replay (``/booby/log_request``).

With ``planner: minmax`` it also plans the tours once, at start (``minmax.*``
parameters; :func:`~booby_inspection.core.published_plan.make_plan`, seconds of
LKH), and publishes the plan on ``/booby/plan`` (latched JSON) with its checksum in the
zone table; every replica, its own included, flies that plan (no zone claims then).
"""

import time

from rclpy.node import Node

from . import codec
from .conversions import grid_message
from .diagnostics import check_sender, Diagnostics, guarded, Watchdog
from .latched import LatchedSamples
from .log_reader import LogReader
from .parameters import (declare_fleet, declare_mission_config, declare_params,
                         load_mission_map, node_params)
from .runtime import run_node, steady_clock
from .. import ros_protocol as rp
from ..core.planners.booby import initial_assignment, PRIMARY
from ..core.published_plan import check_ros_planner, make_plan, PLANNED
from ..core.replica import MissionReplica, ReplicaError
from ..core.zoning import make_zones

PARAMS = node_params('central_control')    # core/param_registry.py (minmax.* among them)


class CentralControlNode(Node):
    """
    Central control; dependencies may be injected (else read from parameters).

    :param config: MissionConfig (default: the node's parameters).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param uav_names: fleet names (default: the first U robots of ``fleet_file``).

    """

    def __init__(self, config=None, pipe_map=None, uav_names=None, **kwargs):
        super().__init__('central_control', **kwargs)
        self.config = config or declare_mission_config(self)
        p = declare_params(self, PARAMS)
        self.exit_on_end, self.retry_period = p.exit_on_end, p.retry_period
        self.planner = check_ros_planner(p.planner)
        self.map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.n = int(self.config.uavs)
        self.names = list(uav_names) if uav_names else declare_fleet(self, self.n)
        self.diag = Diagnostics(self, 'central_control')
        cfg = self.config
        t0 = time.perf_counter()
        self.zoning = make_zones(self.map, cfg.zones_k, cfg.seed, cfg.zones_n_init,
                                 cfg.zones_k_max)
        self.assignment = initial_assignment(self.zoning, self.n, cfg.seed)
        self.planning_s = time.perf_counter() - t0
        self.plan = None             # the published plan's fields (minmax)
        if self.planner in PLANNED:  # its planning time is the mission's (as in-process)
            t0 = time.perf_counter()
            self.plan = make_plan(self.map, cfg, self.n, self.planner, {
                name: value for name, value in vars(p).items()
                if name.startswith(self.planner + '.')})
            self.planning_s = time.perf_counter() - t0
        self.replica = MissionReplica(self.map, cfg, self.n, uav_names=self.names,
                                      zoning=self.zoning, assignment=self.assignment,
                                      plan=self.plan)
        self.board = self.replica.board
        self.reader = LogReader(self.diag, self.n, self.map.n_cells, self.zoning.k,
                                name='central_control')
        self.roles_version = 0
        self.claims = {}             # turn seq -> (uav, ops, payload) awaiting judgement
        self.finished = False
        self.exit_code = 0
        self.claims_judged = 0

        latched = rp.qos('latched')
        self.map_pub = self.create_publisher(type(grid_message(self.map, [0])),
                                             rp.TOPIC_ZONE_MAP, latched)
        self.zones_pub = self.create_publisher(codec.topic_class('zones'), rp.TOPIC_ZONES, latched)
        self.roles_pub = self.create_publisher(codec.topic_class('roles'), rp.TOPIC_ROLES, latched)
        self.plan_pub = self.create_publisher(codec.topic_class('plan'), rp.TOPIC_PLAN, latched)
        self.ready_pub = self.create_publisher(codec.topic_class('ready'), rp.TOPIC_READY, latched)
        self.verdict_pub = self.create_publisher(codec.topic_class('verdicts'), rp.TOPIC_VERDICTS,
                                                 rp.qos('ordered'))
        self.request_pub = self.create_publisher(codec.topic_class('log_request'),
                                                 rp.TOPIC_LOG_REQUEST,
                                                 rp.qos('ordered', depth=100))
        self.t_heard = time.monotonic()
        self.latched = LatchedSamples(self)     # again until the log begins
        self.create_subscription(codec.topic_class('log'), rp.TOPIC_LOG, self.on_log,
                                 rp.qos('ordered'))
        for u, name in enumerate(self.names):     # each UAV claims on a topic of its own
            self.create_subscription(codec.topic_class('claim'), rp.claim_topic(name),
                                     lambda msg, u=u: self.on_decision(msg, u),
                                     rp.qos('ordered'))
        if self.plan is not None:   # before the zone table that names it
            self.latched.publish(self.plan_pub, codec.message('plan', **self.plan))
        self.publish_zones()
        self.publish_roles()
        self.latched.publish(self.ready_pub, codec.message('ready', node='central_control'))
        steady = steady_clock()
        self.diag_timer = self.create_timer(1.0, self.diag.publish, clock=steady)
        self.watchdog = Watchdog(self, 1.0)     # logs the stack of a stuck callback
        self.gap_timer = self.create_timer(max(0.02, self.retry_period / 2), self.check_gap,
                                           clock=steady)
        if self.plan is not None:
            self.get_logger().info(
                f'central_control: {self.planner} plan of {self.n} tours over '
                f'{self.map.n_cells} cells in {self.planning_s:.2f} s (checksum '
                f'{self.plan["checksum"]}), published on {rp.TOPIC_PLAN}')
            return
        self.get_logger().info(
            f'central_control: {self.zoning.k} zones on {self.map.n_cells} cells in '
            f'{self.planning_s:.2f} s; primaries '
            + ', '.join(f'{self.names[u]}->z{z}' for u, r, z in self.assignment if r == PRIMARY))

    def publish_zones(self):
        """Publish the zone map (OccupancyGrid) and the zone table (latched JSON)."""
        self.map_pub.publish(grid_message(self.map, self.zoning.labels))
        z = self.zoning
        plan = {} if self.plan is None else {'plan_checksum': self.plan['checksum']}
        self.latched.publish(self.zones_pub, codec.message(
            'zones', map=self.map.name, n_cells=self.map.n_cells, k=z.k,
            labels=z.labels.tolist(), sizes=z.sizes.tolist(), centroids=z.centroids.tolist(),
            seed=int(self.config.seed), checksum=rp.labels_checksum(z.labels),
            assignment_checksum=rp.assignment_checksum(self.assignment_table()),
            planning_s=self.planning_s, uavs=self.names, planner=self.planner, **plan))

    def assignment_table(self):
        """Return the initial assignment as published: [[name, role, zone], ...]."""
        return [[self.names[u], r, int(z)] for u, r, z in self.assignment]

    def publish_roles(self):
        """Publish the initial assignment and the current role table (latched JSON, versioned)."""
        self.roles_version += 1
        board = self.board      # None: a planner without roles (minmax)
        roles = {name: [board.role[i], int(board.zone_of_uav[i])] if board else
                 list(self.replica.status(i)) for i, name in enumerate(self.names)}
        self.latched.publish(self.roles_pub, codec.message(
            'roles', version=self.roles_version, roles=roles,
            assignment=self.assignment_table(),
            primary_of=[int(p) for p in board.primary_of] if board else []))

    # -- the log -------------------------------------------------------------
    def check_gap(self):
        """Steady timer: ask for a replay when the log has had a gap for ``retry_period``."""
        idle = time.monotonic() - self.t_heard >= 2 * self.retry_period   # the end lost?
        waiting = self.reader.gap or any(t >= self.reader.next_seq for t in self.claims) or idle
        request = self.reader.replay_request(waiting and not self.finished, self.retry_period)
        if request is not None:
            self.request_pub.publish(request)

    @guarded(rp.TOPIC_LOG)
    def on_log(self, msg):
        """Ordered log batch: apply entries in sequence order (buffering early ones)."""
        if self.finished:
            return          # the mission is over: ignore (the world repeats its end)
        self.t_heard = time.monotonic()
        if self.reader.add(msg, rp.TOPIC_LOG) is None:
            return
        try:
            for entry in self.reader.take():
                self.apply(entry)
        finally:
            self.judge_claims()     # a claim waiting on these entries is judged in any case

    def apply(self, entry):
        """Apply one log entry to the replica; republish the roles when they changed."""
        self.latched.stop()         # the mission has started
        try:
            changed = self.replica.apply(entry)
        except ReplicaError as exc:
            self.diag.reject('violation', f'accepted log entry {entry["seq"]} breaks the '
                             f'replica: {exc}')
            changed = True
        if changed:
            self.publish_roles()
        kind = entry['kind']
        if kind == 'lost':
            self.get_logger().warning(f'{self.names[entry["uav"]]} lost at t = '
                                      f'{float(entry["lost_at"]):.2f} s: its zone and '
                                      'requests are given back')
        elif kind == 'end':
            self.get_logger().info(f'mission ended; {self.claims_judged} zone claims judged, '
                                   f'{self.diag.rejected} inputs rejected')
            self.diag.publish()
            if self.exit_on_end:
                self.finished = True

    # -- zone claims ---------------------------------------------------------
    @guarded('/booby/<uav>/claim')
    def on_decision(self, msg, uav):
        """Queue the zone claims (if any) of UAV ``uav``'s decision (its own topic)."""
        try:
            data = codec.decode(msg, 'decision')
            if not check_sender(self.diag, data, self.names[uav], 'claim'):
                return
            rp.check_decision(data, uav, self.map.n_cells, self.zoning.k)
            ops, turn = data['ops'], data['turn']
        except rp.ProtocolError as exc:
            self.diag.reject('invalid', f'decision: {exc}')
            return
        if not rp.claims_zone(ops):
            return
        if self.board is None:
            self.diag.reject('invalid', f'zone claim of {data["uav"]}: {self.planner} has no '
                             'zones to claim')
            return
        if turn < self.replica.last_turn[0] or turn in self.claims:
            self.diag.reject('stale', f'claim of {data["uav"]} for old turn {turn}')
            return
        self.queue_claim(turn, uav, ops, data)

    def queue_claim(self, turn, uav, ops, data):
        """Queue UAV ``uav``'s zone claim of turn ``turn`` (checked); judge what is due."""
        self.claims[turn] = (uav, ops, data)
        self.judge_claims()

    def judge_claims(self):
        """Judge the claims whose turn entry the replica has applied."""
        for turn in sorted(self.claims):
            if turn >= self.reader.next_seq:
                break
            uav, ops, data = self.claims.pop(turn)
            if (turn, uav) != self.replica.last_turn:
                self.diag.reject('stale', f'claim of {data["uav"]} for turn {turn}, which is '
                                 f'not its open turn {self.replica.last_turn}')
                continue
            reason = self.board.check_claim(ops)
            self.claims_judged += 1
            if reason:
                self.diag.reject('claim', f'claim of {data["uav"]} at turn {turn}: {reason}')
            self.verdict_pub.publish(codec.message(
                'verdict', turn=turn, uav=data['uav'], ok=not reason, reason=reason))


def main(args=None):
    """Run central_control (``ros2 run booby_inspection central_control``); blocks."""
    return run_node(CentralControlNode, args, 'central_control', __doc__, PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
