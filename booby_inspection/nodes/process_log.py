"""
The mission log as the UAV nodes of one process apply it: one reader, one replica.

A uav process (one UAV, or several: :mod:`.uav_group`) reads the ordered mission log
once, from ``/booby/log`` and from each of its UAVs' turn topics ``/booby/<uav>/turn``
(the same entries may come on several of them: de-duplicated by ``seq``), and applies
every entry once to ONE :class:`~booby_inspection.core.replica.MissionReplica` whose
deciders are all its UAVs. What is the same for all of them is kept once (the world
record, the fleet's positions, the booby board); each UAV keeps its own decision state
(its agent, its random stream). A log with a gap is asked again on
``/booby/log_request``.

Threads: the *host* node's executor applies the entries (a process of one UAV: that
UAV's node; several: a node of their own, ``uav_group_<first UAV>``). Each entry that
concerns a member (its turn, its accepted decision, its loss, an arrival it reported,
the end) is handed to that member's own executor thread (:class:`Wake`). At a member's
turn the applying stops until that member has decided, in its thread, on the replica
exactly as it is at its turn (the world keeps one turn open at a time, so nothing else
can come first), or until the log says the member is gone or lost: a member that hangs
stalls only itself. A decision taken but never accepted (the world gave up on the UAV
meanwhile) is undone by the replica (booby: the shared board's checkpoint from before
its turn entry; minmax: the policy's state before its choice).

Answers ahead (:mod:`booby_inspection.core.ahead`): when a member answers a plain WAIT
and its turn entry names in ``then`` mates of this process asked next, the member's
thread answers them too, on the replica, in the same message. Each such answer is
*given* (kept per mate) until the mate's turn entry comes at the foreseen seq; then it is
*ready* (kept per mate and seq) and the applying does not stop there: the mate's thread
takes it as its answer without deciding again and sends nothing (the world has it). If
the world opens that turn as any turn after all (a restarted world, or it refused the
answer), the mate sends the same answer at once. A mate that left the mission
(``UavNode.answers_ahead``) is not answered for.

Not covered: a member that hangs *inside* its agent's decision (it holds the shared
replica's lock) stalls the process's log, and with it the other UAVs of the process.
"""

from itertools import takewhile
import threading


from . import codec
from .diagnostics import check_plan_message, check_zones_message, guarded
from .log_reader import LogReader
from .runtime import steady_clock
from .. import ros_protocol as rp
from ..core.replica import MissionReplica, ReplicaError

MAX_GAP = 100000    # log entries the reader buffers ahead of a gap (further ones: refused)
PATIENCE = 0.5      # wall s a gap may last before a replay is asked (and between two asks)


class Wake:
    """Run ``callback()`` soon in the executor thread that spins ``node``; call from any thread."""

    def __init__(self, node, callback):
        self.callback = callback
        self.timer = node.create_timer(1e-6, self._fire, clock=steady_clock())
        self.timer.cancel()

    def __call__(self):
        """Wake the node's executor (non-blocking)."""
        self.timer.reset()

    def _fire(self):
        self.timer.cancel()         # before the work: a wake meanwhile fires again
        self.callback()


class ProcessLog:
    """
    One process's reader and replica of the mission log; see the module docstring.

    :param host: the node whose executor reads and applies the log.
    :param diag: its Diagnostics (rejected input is counted there).

    Members (UavNode) :meth:`join` before the host spins; each has ``me``, ``name``,
    ``names``, ``map``, ``config`` and ``post(event)``, which runs the event in its
    own thread: ``('built',)``, ``('entry', entry)``, ``('again', seq)``, ``('failed', why)``.
    """

    def __init__(self, host, diag):
        self.host = host
        self.diag = diag
        self.lock = threading.Lock()    # the replica and the turn state below
        self.members = {}               # uav index -> member node
        self.reader = None
        self.replica = None
        self.zones = None               # central_control's zone table (its Zoning in 'zoning')
        self.roles = None
        self.plan = None                # central_control's plan (minmax), if the zones name one
        self.waiting = None             # (uav, seq): a member's turn the applying waits for
        self.then = []                  # the UAVs its turn entry says are asked next
        self.given = {}                 # member -> its Decision answered ahead (turn to come)
        self.ready = {}                 # (member, seq) -> that Decision, its turn entry applied
        self.given_turn = {}            # member -> the seq of that turn (until asked for it)
        self.failed = None
        self.map = self.config = self.names = None
        self.resume = Wake(host, self.pump)
        deep = rp.qos('latched', depth=rp.LATCHED_READER_DEPTH)     # outlasts a burst
        host.create_subscription(codec.topic_class('zones'), rp.TOPIC_ZONES, self.on_zones, deep)
        host.create_subscription(codec.topic_class('roles'), rp.TOPIC_ROLES, self.on_roles, deep)
        host.create_subscription(codec.topic_class('plan'), rp.TOPIC_PLAN, self.on_plan, deep)
        self.log_sub = host.create_subscription(codec.topic_class('log'), rp.TOPIC_LOG,
                                                self.on_log,
                                                rp.qos('ordered'))
        self.turn_subs = {}
        self.request_pub = host.create_publisher(codec.topic_class('log_request'),
                                                 rp.TOPIC_LOG_REQUEST,
                                                 rp.qos('ordered', depth=100))
        host.create_timer(PATIENCE / 2, self.check_gap, clock=steady_clock())

    def join(self, member):
        """Add a member UAV (before the replica is built); subscribe to its turn topic."""
        if self.replica is not None:
            raise RuntimeError(f'{member.name} joins after the replica was built')
        if self.reader is None:
            self.map, self.config, self.names = member.map, member.config, member.names
            self.reader = LogReader(self.diag, len(self.names), self.map.n_cells,
                                    max_gap=MAX_GAP, name=self.host.get_name())
        self.members[member.me] = member
        self.turn_subs[member.me] = self.host.create_subscription(
            codec.topic_class('turn'), rp.turn_topic(member.name),
            lambda msg, u=member.me: self.on_turn(msg, u),
            rp.qos('ordered'))

    @property
    def name(self):
        """Return the name of this process's log (its host node's), in the heartbeats."""
        return self.host.get_name()

    def linked(self, uav):
        """Whether the log and ``uav``'s turn topic each have their publisher (the world)."""
        return (self.log_sub.get_publisher_count() >= 1
                and self.turn_subs[uav].get_publisher_count() >= 1)

    @property
    def next_seq(self):
        """Return the seq of the next entry to apply (every earlier one is applied)."""
        return self.reader.next_seq

    # -- start-up ------------------------------------------------------------
    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """central_control's zone table (latched); the first valid one counts."""
        first = self.zones is None
        self.zones = check_zones_message(self.diag, msg, self.map, self.zones)
        if first and self.zones is not None:
            self.reader.zone_k = self.zones['zoning'].k
            self.build()

    @guarded(rp.TOPIC_ROLES)
    def on_roles(self, msg):
        """central_control's role table; the initial assignment builds the replica."""
        try:
            data = codec.decode(msg, 'roles')
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'{rp.TOPIC_ROLES}: {exc}')
            return
        if self.roles is None:     # role updates: the replica follows the log instead
            self.roles = data
            self.build()

    @guarded(rp.TOPIC_PLAN)
    def on_plan(self, msg):
        """central_control's plan (latched; minmax): the first valid one counts."""
        want = self.zones.get('plan_checksum') if self.zones else None
        self.plan = check_plan_message(self.diag, msg, len(self.names), self.map.n_cells,
                                       self.plan, want)
        self.build()

    def build(self):
        """Build the replica once the zones, the initial assignment and the plan are known."""
        if self.replica is not None or self.zones is None or self.roles is None:
            return
        zoning = self.zones['zoning']
        want_plan = self.zones.get('plan_checksum')
        if want_plan is not None and self.plan is None:
            return
        try:
            assignment = rp.check_assignment(self.roles['assignment'], self.names, zoning.k)
            want = self.zones.get('assignment_checksum')
            if want is not None and rp.assignment_checksum(self.roles['assignment']) != want:
                raise rp.ProtocolError('its initial assignment is not the one the zone table '
                                       'names (forged?)')
        except rp.ProtocolError as exc:     # wait for a valid role table (it comes again)
            self.roles = None
            self.diag.reject('malformed', f'{rp.TOPIC_ROLES}: {exc}')
            return
        if self.plan is not None and self.plan['checksum'] != want_plan:
            self.plan = None                # wait for the plan the zone table names
            self.diag.reject('malformed', f'{rp.TOPIC_PLAN}: not the plan the zone table '
                             'names (forged?)')
            return
        self.replica = MissionReplica(self.map, self.config, len(self.names),
                                      uav_names=self.names, zoning=zoning,
                                      assignment=assignment, plan=self.plan,
                                      deciders=sorted(self.members))
        for member in self.members.values():
            member.post(('built',))

    # -- the log -------------------------------------------------------------
    @guarded('turn')
    def on_turn(self, msg, uav):
        """Take a batch on member ``uav``'s turn topic (its open turn again: answer again)."""
        dups = self._add(msg, 'turn', len(self.members) == 1)   # a group: on several topics
        member = self.members[uav]
        sent = member.sent
        again = sent[0] if dups and sent is not None and sent[0] in dups else None
        if again is not None:
            member.post(('again', again))        # the world asks again: the same answer
        self.pump()
        seq = self.given_turn.pop(uav, None)
        if seq is not None and seq != again and seq == self.reader.last_seq and \
                self.replica.answered(uav, seq):
            member.post(('again', seq))  # a turn answered ahead that the world opened as any
            # (it ends the message, its decision is not in: a restarted world): the answer

    @guarded(rp.TOPIC_LOG)
    def on_log(self, msg):
        """Take a /booby/log batch (its entries come on turn topics too: no duplicate count)."""
        self._add(msg, rp.TOPIC_LOG, False)
        self.pump()

    def _add(self, msg, what, count_dups):
        if self.replica is None:
            self.diag.reject('early', 'log entry before the replica was built')
            return None
        if self.failed is not None:
            return None
        return self.reader.add(msg, what, count_dups=count_dups)

    def check_gap(self):
        """Steady timer: ask for a replay when the log has a gap."""
        self.diag.maybe_publish()
        if self.reader is None or self.failed is not None:
            return
        request = self.reader.replay_request(self.reader.gap, PATIENCE)
        if request is not None:
            self.request_pub.publish(request)

    def pump(self):
        """Apply the entries that are next in order, up to a member's turn (host thread)."""
        if self.replica is None or self.failed is not None:
            return
        with self.lock:
            while True:
                if self.waiting is not None and not self._member_out(*self.waiting):
                    return      # the member decides first (it wakes this up)
                entry = self.reader.pending.get(self.reader.next_seq)
                if entry is None:
                    return
                next(self.reader.take())
                if not self._apply(entry):
                    return

    def _member_out(self, uav, seq):
        """Whether the next entry says waited-for member ``uav`` is gone or lost (no answer)."""
        entry = self.reader.pending.get(self.reader.next_seq)
        if entry is None or entry['kind'] not in ('gone', 'lost') or entry['uav'] != uav:
            return False
        self.waiting = None         # its thread, should it still come, finds no open turn
        return True

    def _apply(self, entry):
        """Apply one entry to the replica (lock held); hand it to the members it concerns."""
        kind, uav = entry['kind'], entry.get('uav')
        try:
            self.replica.apply(entry)
        except ReplicaError as exc:
            self.fail(f'log entry {entry["seq"]} cannot be applied: {exc}')
            return False
        arrival = entry.get('arrival')
        for u, member in self.members.items():
            if kind == 'end' or u == uav or (arrival and arrival['uav'] == u) or \
                    entry['seq'] == 0:
                member.post(('entry', entry))
        if kind == 'turn' and uav in self.members:
            given = self.given.pop(uav, None)
            if given is not None and given.turn == entry['seq'] and \
                    self.replica.answered(uav, given.turn):
                self.ready[uav, given.turn] = given     # answered ahead: the applying goes on
                self.given_turn[uav] = given.turn
            else:
                self.waiting = (uav, entry['seq'])
                self.then = entry.get('then') or []
        return True

    def decide(self, uav, seq):
        """
        Member thread: answer ``uav``'s turn ``seq`` on the replica; None if it is no longer open.

        :returns: (its Decision, the Decisions of the mates answered ahead with it, whether
            the Decision was itself answered ahead: it went out with a mate's), or None.
            Mates are answered ahead (:mod:`~booby_inspection.core.ahead`) when the
            turn entry names them in ``then`` and ``uav`` answers a plain WAIT.
        Blocks while the host applies an entry; the applying goes on after it.
        :raises ReplicaError: if the replica cannot decide (it has diverged).
        """
        try:
            with self.lock:
                if self.failed is not None:
                    return None
                ready = self.ready.pop((uav, seq), None)
                if ready is not None:
                    return ready, [], True
                if self.waiting != (uav, seq):
                    return None
                decision = self.replica.decide(uav)
                self.waiting = None
                ahead = []
                if rp.plain_wait(decision.target, decision.ops):
                    mates = list(takewhile(lambda m: m in self.members and
                                           self.members[m].answers_ahead, self.then))
                    ahead = self.replica.answer_ahead(mates, seq) if mates else []
                    for d in ahead:
                        self.given[d.uav] = d
        finally:
            self.resume()
        return decision, ahead, False

    def fail(self, why):
        """End every member (status 1): the replica diverged (``why``)."""
        self.failed = why
        self.waiting = None
        for member in self.members.values():
            member.post(('failed', why))
