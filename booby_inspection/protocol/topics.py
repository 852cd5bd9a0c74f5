"""
The mission's topics: one table of every topic's name, type, QoS class, owner and payload.

The nodes create their publishers and subscriptions from it (``nodes/codec.py`` resolves
the type names to rclpy classes) and the recorder and the bags take their topic lists
from it (``recording/topics.py``). Types are named as strings (``pkg/msg/Type``), so
this module stays ROS-free. Per-UAV topics hold ``{uav}`` in their name.

QoS classes (``ros_protocol.qos``): ``latched`` (reliable, transient-local, depth 1),
``ordered`` (reliable, volatile, deep), ``telemetry`` (best effort, depth 10),
``clock`` (reliable, depth 10), ``default`` (rclpy's: reliable, volatile, depth 10).
"""

from dataclasses import dataclass
from typing import Dict, Iterable, Tuple

NS = '/booby'
PKG = 'booby_interfaces/msg/'

STRING = 'std_msgs/msg/String'
GRID = 'nav_msgs/msg/OccupancyGrid'
POSE = 'geometry_msgs/msg/PoseStamped'
PATH = 'nav_msgs/msg/Path'
BATTERY = 'sensor_msgs/msg/BatteryState'
MARKERS = 'visualization_msgs/msg/MarkerArray'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
CLOCK = 'rosgraph_msgs/msg/Clock'
TF = 'tf2_msgs/msg/TFMessage'


@dataclass(frozen=True)
class Topic:
    """
    One topic of the mission.

    :param key: short name used in code (``'decision'``).
    :param name: the absolute topic name; ``{uav}`` stands for a UAV's name.
    :param msgtype: the message type, ``pkg/msg/Type``.
    :param qos: the QoS class of its publishers.
    :param owner: who publishes it.
    :param carries: what it carries, for users.

    """

    key: str
    name: str
    msgtype: str
    qos: str
    owner: str
    carries: str

    @property
    def per_uav(self) -> bool:
        """Whether there is one such topic per UAV."""
        return '{uav}' in self.name

    def of(self, uav: str = '') -> str:
        """Return the topic's name (for UAV ``uav`` if it is a per-UAV topic)."""
        return self.name.format(uav=uav) if self.per_uav else self.name


TABLE: Tuple[Topic, ...] = (
    Topic('clock', '/clock', CLOCK, 'clock', 'world', 'sim time'),
    Topic('zone_map', NS + '/zone_map', GRID, 'latched', 'central_control',
          'zone id of every cell (frame world, -1 no pipe)'),
    Topic('zones', NS + '/zones', PKG + 'Zones', 'latched', 'central_control', 'the zone table'),
    Topic('roles', NS + '/roles', PKG + 'Roles', 'latched', 'central_control',
          'the initial assignment and the role table'),
    Topic('plan', NS + '/plan', PKG + 'Plan', 'latched', 'central_control', 'the minmax plan'),
    Topic('ready', NS + '/ready', PKG + 'Ready', 'latched',
          'central_control, uav, metrics', 'node readiness (the start gate)'),
    Topic('log', NS + '/log', PKG + 'LogBatch', 'ordered', 'world',
          'batches of the mission log'),
    Topic('verdicts', NS + '/claim_verdicts', PKG + 'Verdict', 'ordered', 'central_control',
          'verdicts on zone claims'),
    Topic('detections', NS + '/detections', PKG + 'Detection', 'ordered', 'world',
          'defects found'),
    Topic('coverage', NS + '/coverage', GRID, 'latched', 'world',
          'cells inspected (100), not yet (0), no pipe (-1)'),
    Topic('markers', NS + '/detection_markers', MARKERS, 'latched', 'world',
          'the defects found, one SPHERE_LIST'),
    Topic('summary', NS + '/world_summary', PKG + 'Summary', 'latched', 'world',
          'the authoritative mission record'),
    Topic('metrics', NS + '/metrics', PKG + 'Metrics', 'latched', 'metrics',
          'the metrics and bound ratios'),
    Topic('log_request', NS + '/log_request', PKG + 'LogRequest', 'ordered',
          'uav processes, metrics, central_control', 'replay the log from a seq'),
    Topic('diagnostics', '/diagnostics', DIAGNOSTICS, 'default', 'every node',
          'rejected inputs per reason'),
    Topic('tf', '/tf', TF, 'ordered', 'crazyflie_server (real time), uav (simulated)',
          "world -> each robot's frame, at the pose rate (tf2's QoS: reliable, volatile, 100)"),
    Topic('tf_static', '/tf_static', TF, 'latched', 'world', 'world -> map (identity)'),
    Topic('turn', NS + '/{uav}/turn', PKG + 'LogBatch', 'ordered', 'world',
          'the log entries a UAV has not had yet, on its turn'),
    Topic('decision', NS + '/{uav}/decision', PKG + 'Decision', 'ordered', 'uav',
          'its answer to its turn, with answers ahead'),
    Topic('claim', NS + '/{uav}/claim', PKG + 'Decision', 'ordered', 'uav',
          'its decisions that claim a zone'),
    Topic('arrival', NS + '/{uav}/arrival', PKG + 'ArrivalReport', 'ordered', 'uav',
          "its robot's arrivals (real time)"),
    Topic('heartbeat', NS + '/{uav}/heartbeat', PKG + 'Heartbeat', 'telemetry', 'uav',
          'liveness and log acknowledgement'),
    Topic('status', NS + '/{uav}/status', PKG + 'UavStatus', 'latched', 'uav',
          'its role, zone and mode'),
    Topic('pose', '/{uav}/pose', POSE, 'telemetry', 'uav', 'its latest arrival'),
    Topic('path', '/{uav}/path', PATH, 'latched', 'uav', 'every arrival in order'),
    Topic('battery', '/{uav}/battery', BATTERY, 'telemetry', 'uav', 'its battery'),
)

BY_KEY: Dict[str, Topic] = {t.key: t for t in TABLE}


def topic(key: str) -> Topic:
    """Return the table row of ``key`` (KeyError if there is none)."""
    return BY_KEY[key]


def name(key: str, uav: str = '') -> str:
    """Return the name of topic ``key`` (of UAV ``uav`` for a per-UAV topic)."""
    return BY_KEY[key].of(uav)


def msg_type(key: str) -> str:
    """Return the message type (``pkg/msg/Type``) of topic ``key``."""
    return BY_KEY[key].msgtype


def mission_topics(names: Iterable[str]) -> Dict[str, Tuple[str, str]]:
    """Return every topic of a mission flown by UAVs ``names``: topic -> (type, QoS class)."""
    out = global_topics()
    for uav in names:
        out.update(uav_topics(uav))
    return out


def uav_topics(uav: str) -> Dict[str, Tuple[str, str]]:
    """Return the topics of UAV ``uav``: topic -> (type, QoS class)."""
    return {t.of(uav): (t.msgtype, t.qos) for t in TABLE if t.per_uav}


def global_topics() -> Dict[str, Tuple[str, str]]:
    """Return the topics that are not per UAV: topic -> (type, QoS class)."""
    return {t.name: (t.msgtype, t.qos) for t in TABLE if not t.per_uav}


def custom_types() -> Tuple[str, ...]:
    """Return the project's own message types the table names (booby_interfaces)."""
    return tuple(sorted({t.msgtype for t in TABLE if t.msgtype.startswith(PKG)}))
