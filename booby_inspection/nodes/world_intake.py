"""
What the UAVs tell the world node, checked before the world acts on it.

Each UAV speaks on topics of its own (``/booby/<uav>/decision``, ``/heartbeat``,
``/arrival``), so the topic names the sender and a payload naming another UAV is
refused as impersonation. A decision counts only for the UAV's open turn, with a
free target and valid ops (a zone claim waits for central_control's verdict on
``/booby/claim_verdicts``); the one exception, answers ahead: a plain WAIT may carry
plain WAITs for the UAVs of its process its turn entry names in ``then``, each taken at
that UAV's own turn with the same checks; a heartbeat feeds the liveness rule and acknowledges log
entries; an arrival report (real-time flights) goes to the engine, which checks it
against the leg. Everything else is rejected and counted in /diagnostics.
"""

import time

from . import codec
from .diagnostics import check_sender, guarded
from .. import ros_protocol as rp
from ..core.flights import FlightReportError


class FleetIntake:
    """
    The world's subscriptions to the fleet; non-blocking.

    :param world: the world node: it has ``names``, ``map``, ``diag``, ``engine``,
        ``liveness``, ``fanout``, ``gate``, ``open`` (the open turn: seq, uav, ...),
        ``candidate`` (a claim awaiting its verdict), ``accept(uav, data)`` and
        ``advance()``.
    :param arrivals: subscribe to the UAVs' arrival reports (real-time flights).

    """

    def __init__(self, world, arrivals=False):
        self.world = world
        self.last_report = {}           # uav -> (cell, wall) of its last accepted report
        self.ahead = {}                 # turn seq -> (uav, payload): answers ahead held
        for u, name in enumerate(world.names):
            world.create_subscription(codec.topic_class('decision'), rp.decision_topic(name),
                                      lambda msg, u=u: self.on_decision(msg, u),
                                      rp.qos('ordered'))
            world.create_subscription(codec.topic_class('heartbeat'), rp.heartbeat_topic(name),
                                      lambda msg, u=u: self.on_heartbeat(msg, u),
                                      rp.qos('telemetry', depth=50))
            if arrivals:
                world.create_subscription(codec.topic_class('arrival'), rp.arrival_topic(name),
                                          lambda msg, u=u: self.on_arrival(msg, u),
                                          rp.qos('ordered'))
        self.verdict_sub = world.create_subscription(codec.topic_class('verdicts'),
                                                     rp.TOPIC_VERDICTS, self.on_verdict,
                                                     rp.qos('ordered'))

    @property
    def diag(self):
        """Return the world's Diagnostics (for :func:`guarded`)."""
        return self.world.diag

    def zone_count(self):
        """Return the number of zones in central_control's table (0 before it is in)."""
        zones = self.world.gate.zones
        return int(zones['k']) if zones else 0

    @guarded('/booby/<uav>/decision')
    def on_decision(self, msg, uav):
        """Check UAV ``uav``'s decision (its own topic): accept it only for its open turn."""
        world = self.world
        data = self.diag.decode(msg, 'decision', 'decision')
        if data is None or not check_sender(self.diag, data, world.names[uav], 'decision'):
            return
        name, turn = data['uav'], data['turn']
        expect = None if world.open is None else world.open[:2]
        if expect != (turn, uav) or world.candidate is not None:
            kind = 'duplicate' if expect is None or not isinstance(turn, int) or \
                turn <= expect[0] else 'future'
            self.diag.reject(kind, f'decision of {name} for turn {turn!r}, open turn {expect}')
            return
        if not self._valid(data, uav, 'decision'):
            return
        if rp.claims_zone(data['ops']):
            world.candidate = data    # a zone claim: central_control arbitrates
            world.fanout.flush(world.liveness.reachable, force=True)  # after every entry
            return
        world.accept(uav, data)

    def _valid(self, data, uav, what, ahead=False):
        """Whether decision ``data`` of UAV ``uav`` may be taken now (else it is rejected)."""
        world = self.world
        try:
            rp.check_decision(data, uav, world.map.n_cells, self.zone_count())
            if not world.roles and (data['ops'] or data['status'] is not None):
                raise rp.ProtocolError(f'{world.planner} has no roles: ops must be empty and '
                                       'status null')
            if world.roles and data['status'] is None:
                raise rp.ProtocolError(f'{world.planner} decisions need a status')
            if data['target'] >= 0 and not world.engine.world.is_free(data['target']):
                raise rp.ProtocolError(f'target cell {data["target"]} is not free')
            if ahead and (not rp.plain_wait(data['target'], data['ops']) or 'ahead' in data):
                raise rp.ProtocolError('an answer ahead must be a WAIT without a zone claim')
        except rp.ProtocolError as exc:
            self.diag.reject('invalid', f'{what} of {data["uav"]:.40}: {exc}')
            return False
        return True

    # -- answers ahead (core/ahead.py): the mates asked next, answered with a WAIT ------
    def hold_ahead(self, seq: int, data: dict) -> None:
        """Keep the answers ahead that came with the accepted decision of turn ``seq``."""
        self.ahead = {}
        items = data.get('ahead')
        if not items:
            return
        then = self.world.mission.entries[seq].get('then') or []
        if not isinstance(items, list) or len(items) > len(then) or \
                not rp.plain_wait(data['target'], data['ops']):
            self.diag.reject('invalid', f'answers ahead of {data["uav"]} at turn {seq}: not a '
                             'WAIT, or not for the UAVs its turn named')
            return
        for i, (uav, item) in enumerate(zip(then, items), 1):
            self.ahead[seq + 2 * i] = (uav, item)

    def take_ahead(self, seq: int, uav: int):
        """
        Return the checked answer ahead to turn ``seq`` of ``uav``, or None: ask the UAV.

        Only for a UAV the world hears (``Liveness.reachable``): the answers of a quiet or
        lost one's mates are not taken, its turn goes out and the loss rules apply.
        """
        held = self.ahead.pop(seq, None)
        if held is None or held[0] != uav or not self.world.liveness.reachable(uav):
            self.ahead = {}
            return None
        item = held[1]
        name = self.world.names[uav]
        if not check_sender(self.diag, item, name, 'answer ahead'):
            self.ahead = {}
            return None
        if item.get('turn') != seq:
            self.diag.reject('invalid', f'answer ahead of {name} for turn {item.get("turn")!r:.20}'
                             f', its turn is {seq}')
            item = None
        if item is None or not self._valid(item, uav, 'answer ahead', ahead=True):
            self.ahead = {}
            return None
        return item

    @guarded(rp.TOPIC_VERDICTS)
    def on_verdict(self, msg):
        """Apply central_control's verdict on a zone claim."""
        world = self.world
        data = self.diag.decode(msg, 'verdict', 'verdict')
        if data is None:
            return
        cand = world.candidate
        if cand is None or cand['turn'] != data['turn'] or cand['uav'] != data['uav']:
            self.diag.reject('stale', f'verdict for turn {data["turn"]!r} without an open claim')
            return
        world.candidate = None
        if not data['ok']:
            self.diag.reject('claim', f'central_control rejected the claim of {cand["uav"]} at '
                             f'turn {cand["turn"]}: {data["reason"]}')
            return
        world.accept(world.open[1], cand)

    @guarded('/booby/<uav>/heartbeat')
    def on_heartbeat(self, msg, u):
        """Note that UAV ``u`` (its own topic) is alive; ``seq`` acknowledges, in ``log``."""
        data = self.diag.decode(msg, 'heartbeat', 'heartbeat')
        if data is None or not check_sender(self.diag, data, self.world.names[u], 'heartbeat'):
            return
        self.world.liveness.beat(u, time.monotonic())
        self.world.fanout.ack(u, data.get('seq'), data.get('log'))

    @guarded('/booby/<uav>/arrival')
    def on_arrival(self, msg, u):
        """Hand UAV ``u``'s arrival report (its robot's pose at the goal) to the engine."""
        world = self.world
        data = self.diag.decode(msg, 'arrival', 'arrival')
        if data is None or not check_sender(self.diag, data, world.names[u], 'arrival'):
            return
        if world.t0_wall is None:
            self.diag.reject('early', f'arrival of {data["uav"]} before the mission started')
            return
        try:
            cell, wall, x, y = rp.check_arrival(data, world.map.n_cells)
            if self.last_report.get(u) == (cell, wall):
                self.diag.reject('duplicate', f'arrival of {data["uav"]} at {cell} again')
                return
            world.engine.report_arrival(u, cell, wall - world.t0_wall, (x, y))
        except (rp.ProtocolError, FlightReportError) as exc:
            self.diag.reject('invalid', f'arrival of {data["uav"]:.40}: {exc}')
            return
        self.last_report[u] = (cell, wall)
        world.advance()
