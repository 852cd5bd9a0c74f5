"""
The world's publication of the mission log: on /booby/log, and to each UAV on its turn topic.

Every entry is encoded once. ``/booby/log`` gets them in batches at most every
``log_period`` s (every uav process, central_control, metrics and any observer read
it); each UAV gets, on ``/booby/<uav>/turn``, the entries up to its own turn that it
has not had when the turn is opened: a batch on /booby/log counts as had by every
reachable UAV (its process reads /booby/log), so a turn message holds only the few
entries since the last batch. Payloads stay below one UDP datagram
(``rp.chunks``). A reader that missed entries asks on
``/booby/log_request`` for a replay from a seq; a UAV that does not answer its turn
gets again what it has not acknowledged (:meth:`LogFanout.resend`).
"""

import time

from . import codec
from .diagnostics import guarded
from .log_codec import batch, entry_message
from .. import ros_protocol as rp


class LogFanout:
    """
    The log's publishers and what each reader has had; non-blocking.

    :param node: the world node (it has ``diag``).
    :param names: the fleet's names (UAV index order).
    :param log_period: least wall s between /booby/log batches.

    """

    def __init__(self, node, names, log_period):
        self.log_period = float(log_period)
        batch = codec.topic_class('log')
        self.log_pub = node.create_publisher(batch, rp.TOPIC_LOG, rp.qos('ordered'))
        self.turn_pubs = [node.create_publisher(batch, rp.turn_topic(name), rp.qos('ordered'))
                          for name in names]
        self.encoded = []                  # (LogEntry message, JSON size) of every entry
        self.cursor = [0] * len(names)     # per UAV: entries sent to it (or to its process)
        self.process = [None] * len(names)  # per UAV: the process log it says it is in
        self.acked = [0] * len(names)      # per UAV: entries it surely applied
        self.log_cursor = 0                # entries published on /booby/log
        self._t_log = 0.0
        self.node = node
        node.create_subscription(codec.topic_class('log_request'), rp.TOPIC_LOG_REQUEST,
                                 self.on_log_request,
                                 rp.qos('ordered', depth=100))

    @property
    def diag(self):
        """Return the world's Diagnostics (for :func:`guarded`)."""
        return self.node.diag

    def __len__(self):
        """Return the number of entries."""
        return len(self.encoded)

    def append(self, entry, text):
        """Add one log entry (its ``seq`` is its index) and its JSON ``text`` (its size)."""
        self.encoded.append((entry_message(entry), len(text)))

    @staticmethod
    def _publish(pub, encoded):
        for part in rp.chunks([size for _, size in encoded]):
            pub.publish(batch([msg for msg, _ in encoded[part]]))

    def send_turn(self, uav):
        """
        Send ``uav`` every entry it has not had yet.

        The other UAVs of its process (as their heartbeats say) have them then too: their
        turn messages start after them (a process that misses them anyway asks for a
        replay, or gets them with its turn's retry).
        """
        n = len(self.encoded)
        if self.cursor[uav] < n:
            entries = self.encoded[self.cursor[uav]:]
            self.cursor[uav] = n
            self._publish(self.turn_pubs[uav], entries)
            process = self.process[uav]
            if process is not None:
                for other, theirs in enumerate(self.process):
                    if theirs == process and self.cursor[other] < n:
                        self.cursor[other] = n

    def flush(self, reachable, force=False):
        """
        Publish the pending entries on /booby/log (at most every ``log_period`` s, or now).

        Every UAV for which ``reachable(uav)`` holds has them then (its process reads
        /booby/log; one that misses some asks for a replay, or gets them again with its
        turn's retry): its turn messages start after them. Not one that is lost or quiet.
        """
        now = time.monotonic()
        if self.log_cursor < len(self.encoded) and (force or now - self._t_log >= self.log_period):
            self._t_log = now
            entries = self.encoded[self.log_cursor:]
            self.log_cursor = len(self.encoded)
            self._publish(self.log_pub, entries)
            for uav in range(len(self.cursor)):
                if reachable(uav):
                    self.cursor[uav] = max(self.cursor[uav], self.log_cursor)

    def resend(self, uav, turn=None):
        """Send ``uav`` again what it has not acknowledged (and its open ``turn`` in any case)."""
        start = self.acked[uav] if turn is None else min(self.acked[uav], turn)
        self._publish(self.turn_pubs[uav], self.encoded[start:self.cursor[uav]])

    def ack(self, uav, seq, process=None):
        """``uav`` says it applied every entry before ``seq``, in ``process`` (its heartbeat)."""
        if isinstance(seq, int) and not isinstance(seq, bool) and \
                self.acked[uav] < seq <= len(self.encoded):
            self.acked[uav] = seq
        if isinstance(process, str) and process:
            self.process[uav] = process[:100]

    @guarded(rp.TOPIC_LOG_REQUEST)
    def on_log_request(self, msg):
        """Replay the published log from a seq on /booby/log (a reader missed entries)."""
        try:
            data = codec.decode(msg, 'log_request')
            start = rp.check_log_request(data)
        except rp.ProtocolError as exc:
            self.diag.reject('malformed', f'log request: {exc}')
            return
        entries = self.encoded[start:self.log_cursor]
        if entries:
            self._publish(self.log_pub, entries)
            self.diag.notes['replays'] = self.diag.notes.get('replays', 0) + 1
            self.node.get_logger().info(f'replayed log entries {start}..'
                                        f'{start + len(entries) - 1} for {data["node"]!r:.40}')

    def repeat_last(self):
        """Publish the last entry again on /booby/log (a lost end has no later one to show it)."""
        if self.encoded:
            self._publish(self.log_pub, self.encoded[-1:])

    def behind(self, uavs):
        """Return those of ``uavs`` that have not acknowledged every entry."""
        return [u for u in uavs if self.acked[u] < len(self.encoded)]
