"""The world's start gate: every node ready, central_control's zones in, every link matched."""

import time


from . import codec
from .diagnostics import check_zones_message, guarded
from .. import ros_protocol as rp


class StartGate:
    """
    Decides when the world may start the mission; non-blocking.

    It reads the latched ``/booby/ready`` (every UAV with the zone checksum it built,
    central_control, metrics with that of the zone table it holds) and
    ``/booby/zones``; :meth:`poll` says *start* once all are in, every turn topic and
    the log have their readers and the verdicts a writer, and ``start_delay`` s passed
    (observers discover the publishers); it says why not once ``start_timeout`` s
    passed without that.

    Anyone on the domain can publish a ``ready``: a UAV counts as ready when one of
    the ready payloads heard for it carries central_control's checksum (and, with a
    plan, minmax, the plan's checksum the zone table names as ``plan``), the metrics
    node when its ready carries the checksum of the zone table it holds. One with
    another checksum is suspect (forged, or a node that holds other zones): it is
    rejected and waited out, and named if the start times out. A zone table of
    another planner than the world's is refused.

    :param node: the world node (it has ``diag``, ``map``, ``names``, ``fanout``,
        ``verdict_sub``).
    :param expect_metrics: whether the metrics node must be ready too.
    :param start_delay: wall s between "all ready" and the start.
    :param start_timeout: wall s to wait for all to be ready.

    """

    def __init__(self, node, expect_metrics, start_delay, start_timeout):
        self.node = node
        self.expect_metrics = expect_metrics
        self.start_delay = float(start_delay)
        self.start_timeout = float(start_timeout)
        self.zones = None            # central_control's zone table (payload)
        self.ready = {}              # node or UAV name -> its ready payload (a matching one)
        self.suspect = {}            # UAV name -> zone checksums of readies not matching
        self._t_created = time.monotonic()
        self._t_ready = None
        node.create_subscription(codec.topic_class('ready'), rp.TOPIC_READY, self.on_ready,
                                 rp.qos('latched', depth=max(100, 4 * len(node.names))))
        node.create_subscription(codec.topic_class('zones'), rp.TOPIC_ZONES, self.on_zones,
                                 rp.qos('latched', depth=rp.LATCHED_READER_DEPTH))

    @property
    def diag(self):
        """Return the world's Diagnostics (for :func:`guarded`)."""
        return self.node.diag

    @guarded(rp.TOPIC_READY)
    def on_ready(self, msg):
        """Note a node's readiness (latched)."""
        data = self.diag.decode(msg, 'ready', rp.TOPIC_READY)
        if data is None:
            return
        if data['node'] == 'uav' and data.get('uav') not in self.node.names:
            self.diag.reject('unknown_uav', f'ready from unknown UAV {data.get("uav")!r:.40}')
            return
        name = data.get('uav') or data['node']
        if name in self.ready and self.zones is not None and self.matches(self.ready[name]):
            if not self.matches(data) and name in self._expected():
                self._suspect(name, data)
            return          # a ready that matches counts: a later one cannot undo it
        self.ready[name] = data

    @guarded(rp.TOPIC_ZONES)
    def on_zones(self, msg):
        """Keep central_control's zone table (latched); the first valid one counts."""
        zones = check_zones_message(self.diag, msg, self.node.map, self.zones)
        if zones is not None and self.zones is None and \
                zones.get('planner', 'booby') != self.node.planner:
            self.diag.reject('invalid', f'{rp.TOPIC_ZONES}: a zone table of planner '
                             f'{zones.get("planner")!r:.20}, this world flies '
                             f'{self.node.planner}')
            return
        self.zones = zones

    def matches(self, ready):
        """Whether a ``ready`` names central_control's zones (a UAV's: and its plan)."""
        if ready.get('node') == 'metrics':
            return ready.get('checksum') == self.zones['checksum']
        return (ready.get('checksum') == self.zones['checksum']
                and ready.get('plan') == self.zones.get('plan_checksum'))

    def _expected(self):
        """Return the names whose ready must match central_control's zones."""
        return self.node.names + ['metrics'] * bool(self.expect_metrics)

    def links_up(self):
        """Whether every UAV reads its turn topic, the log has its readers, verdicts a writer."""
        fanout = self.node.fanout
        return (all(p.get_subscription_count() >= 1 for p in fanout.turn_pubs)
                and self.node.verdict_sub.get_publisher_count() >= 1
                and fanout.log_pub.get_subscription_count() >= 1 + int(self.expect_metrics))

    def _suspect(self, name, data):
        checksums = self.suspect.setdefault(name, set())
        if data.get('checksum') not in checksums and len(checksums) < 10:
            checksums.add(data.get('checksum'))
            self.diag.reject('invalid', f'ready for {name} with zone checksum '
                             f'{data.get("checksum")!r:.24}, not that of central_control')

    def _all_in(self):
        names = self._expected()
        if self.zones is None or any(name not in self.ready for name in names):
            return False
        for n in names:
            if not self.matches(self.ready[n]):
                self._suspect(n, self.ready[n])
        if any(not self.matches(self.ready[n]) for n in names):
            return False    # waited out: the real one may come (nodes publish it again)
        return self.links_up()

    def poll(self):
        """Return True to start now, False to wait, or a message saying why the start failed."""
        now = time.monotonic()
        ready = self._all_in()
        if ready and self._t_ready is None:
            self._t_ready = now
            self.node.get_logger().info('every node is ready; mission starts in '
                                        f'{self.start_delay:g} s')
        if ready and now - self._t_ready >= self.start_delay:
            return True
        if now - self._t_created > self.start_timeout:
            missing = [n for n in self.node.names + ['metrics'] if n not in self.ready]
            if self.zones is not None:
                missing += [f'{n} (its ready has another zone checksum than central_control'
                            ': forged, or it built other zones)' for n in self._expected()
                            if n in self.ready and n in self.suspect
                            and not self.matches(self.ready[n])]
            return (f'not every node became ready within {self.start_timeout:g} s (missing: '
                    f'{", ".join(missing) or "zones/subscriptions"})')
        return False
