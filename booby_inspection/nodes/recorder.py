"""
The ``recorder`` node: records the mission's topics into a rosbag2 bag and/or serves them live.

Subscribes to every documented mission topic (``recording.topics``: ``/booby/*``,
``/<uav>/pose|path|battery``, ``/diagnostics``, ``/clock``) of the fleet, and to any
other mission topic it discovers in the graph (``get_topic_names_and_types`` every
``discovery_period`` s), with ``raw=True`` so the serialized messages go to the sinks
untouched: a bag (``bag``: rosbag2 in MCAP storage, ``ros2 bag info`` and Foxglove
open it) and/or a Foxglove WebSocket server on 127.0.0.1 (``foxglove_port``). Each
subscription matches its publishers' QoS class: transient-local for the latched topics
(a reader joining late still gets their last sample), best effort for telemetry,
reliable for the rest, all with deep queues. Messages are stamped with the node's clock
when they arrive (sim time under ``use_sim_time``, like ``ros2 bag record
--use-sim-time``). On SIGINT it takes what is still queued, then closes the bag and
logs the count of messages recorded per topic::

    ros2 run booby_inspection recorder --ros-args --params-file config/mission.yaml
        -p use_sim_time:=true -p bag:=mission_bag -p foxglove_port:=8765
"""

import json
import time

from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .codec import msg_class
from .parameters import declare_fleet, declare_mission_config, declare_params, node_params
from .runtime import run_node, steady_clock
from ..recording import topics as mt

READY_LINE = 'recorder ready: '          # the runner waits for this line in the log
COUNTS_LINE = 'recorded per topic: '
DEPTH = 5000        # reader queue: as deep as the mission's deepest writers (rp.qos 'ordered')
PARAMS = node_params('recorder')    # core/param_registry.py


def reader_qos(kind: str) -> QoSProfile:
    """Return the recorder's QoS for a topic whose publishers use QoS class ``kind``."""
    best_effort = kind == 'telemetry'
    return QoSProfile(
        depth=DEPTH, history=HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if kind == 'latched'
        else DurabilityPolicy.VOLATILE)


class RecorderNode(Node):
    """
    Record the mission's topics; sinks may be injected (else built from the parameters).

    :param sinks: objects with ``add_topic(topic, type, kind)``, ``write(topic, data,
        stamp_ns)`` and ``close()`` (:class:`~..recording.bag.BagWriter`,
        :class:`~..recording.live.FoxgloveLive`).
    :param uav_names: the fleet (default: the first U robots of ``fleet_file``).

    """

    def __init__(self, sinks=None, uav_names=None, **kwargs):
        super().__init__('recorder', **kwargs)
        config = declare_mission_config(self)
        p = declare_params(self, PARAMS)
        self.drain_time, self.drain_limit = p.drain_time, p.drain_limit
        if sinks is None and not p.bag and p.foxglove_port < 0:
            from ..core.errors import ConfigError
            raise ConfigError('recorder: nothing to do; give bag:=DIR and/or foxglove_port:=PORT')
        names = list(uav_names) if uav_names else declare_fleet(self, int(config.uavs))
        self.sinks = list(sinks) if sinks is not None else self._make_sinks(p)
        self.received = {}
        self.lost = {}              # topic -> messages DDS reports lost before they were read
        self.t_last = time.monotonic()
        self._subs = {}
        self._skipped = set()       # discovered topics of a type that cannot be recorded
        for topic, (msgtype, kind) in mt.mission_topics(names).items():
            try:
                self.subscribe(topic, msgtype, kind)
            except ImportError as exc:      # /tf without the tf2_msgs types built
                self._skipped.add(topic)
                self.get_logger().warning(f'not recording {topic} ({msgtype}): {exc}')
        self.create_timer(p.discovery_period, self.discover, clock=steady_clock())
        where = [f'bag {s.path}' for s in self.sinks if hasattr(s, 'path')] + \
            [f'Foxglove ws://127.0.0.1:{s.port}' for s in self.sinks if hasattr(s, 'port')]
        self.get_logger().info(f'{READY_LINE}{len(self._subs)} topics; {", ".join(where)}')

    def _make_sinks(self, p):
        sinks = []
        if p.bag:
            from ..recording.bag import BagWriter
            sinks.append(BagWriter(p.bag))
        if p.foxglove_port >= 0:
            from ..recording.live import FoxgloveLive
            sinks.append(FoxgloveLive(p.foxglove_port))
        return sinks

    def subscribe(self, topic: str, msgtype: str, kind: str) -> None:
        """Subscribe to ``topic`` (rosbag2 type ``msgtype``) raw, with the QoS for ``kind``."""
        if topic in self._subs:
            return
        cls = msg_class(msgtype)
        for sink in self.sinks:
            sink.add_topic(topic, msgtype, kind)
        self.received[topic] = 0

        def callback(data, topic=topic):
            stamp = self.get_clock().now().nanoseconds
            self.received[topic] += 1
            self.t_last = time.monotonic()
            for sink in self.sinks:
                sink.write(topic, data, stamp)

        def lost(info, topic=topic):
            self.lost[topic] = int(info.total_count)
        try:
            events = SubscriptionEventCallbacks(message_lost=lost)
            self._subs[topic] = self.create_subscription(
                cls, topic, callback, reader_qos(kind), raw=True, event_callbacks=events)
        except UnsupportedEventTypeError:        # an RMW without the message-lost event
            self._subs[topic] = self.create_subscription(cls, topic, callback,
                                                         reader_qos(kind), raw=True)

    def discover(self):
        """Subscribe to mission topics in the graph that are not recorded yet (steady timer)."""
        known = dict.fromkeys(list(self._subs) + list(self._skipped))
        for topic, (msgtype, kind) in mt.discovered(self.get_topic_names_and_types(),
                                                    known).items():
            try:
                self.subscribe(topic, msgtype, kind)
            except Exception as exc:  # noqa: B902 - a type this host or rosbags lacks
                self._skipped.add(topic)
                self.get_logger().warning(f'not recording {topic} ({msgtype}): '
                                          f'{type(exc).__name__}: {exc}')
                continue
            self.get_logger().info(f'recording {topic} ({msgtype}), found in the graph')

    def drain(self, executor):
        """
        Take what is still queued (blocks at most ``drain_limit`` s).

        Ends when ``drain_time`` s pass without a message, or ``drain_limit`` s after it
        began, whichever comes first.
        """
        self.t_last = start = time.monotonic()
        while time.monotonic() - self.t_last < self.drain_time and \
                time.monotonic() - start < self.drain_limit:
            executor.spin_once(timeout_sec=0.05)

    def on_exit(self):
        """Close the sinks (the bag's metadata.yaml is written now) and log the counts."""
        for sink in self.sinks:
            sink.close()
        import resource
        counts = {t: n for t, n in sorted(self.received.items()) if n}
        use = resource.getrusage(resource.RUSAGE_SELF)
        self.get_logger().info(f'{sum(counts.values())} messages recorded; the recorder took '
                               f'{use.ru_utime + use.ru_stime:.2f} s of CPU')
        if self.lost:
            self.get_logger().warning(f'DDS reported messages lost before the recorder read '
                                      f'them: {json.dumps(dict(sorted(self.lost.items())))}')
        self.get_logger().info(COUNTS_LINE + json.dumps(counts))


def main(args=None):
    """Console script ``recorder``: record until SIGINT (blocks)."""
    return run_node(RecorderNode, args, exe='recorder', doc=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
