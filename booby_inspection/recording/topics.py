"""
The mission's recorded topics: names, rosbag2 types and the QoS class of their publishers.

The list follows docs/ros_interfaces.md. Per-UAV topics follow from the fleet's names;
:func:`mission_topics` gives every topic a mission with those UAVs can publish (some,
like ``/booby/<uav>/arrival``, only in a real-time mission). Pure: no ROS import.
"""

from typing import Dict, Iterable, List, Tuple

from .. import ros_protocol as rp

STRING = 'std_msgs/msg/String'
GRID = 'nav_msgs/msg/OccupancyGrid'
POSE = 'geometry_msgs/msg/PoseStamped'
PATH = 'nav_msgs/msg/Path'
BATTERY = 'sensor_msgs/msg/BatteryState'
MARKERS = 'visualization_msgs/msg/MarkerArray'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
CLOCK = 'rosgraph_msgs/msg/Clock'
TF = 'tf2_msgs/msg/TFMessage'

# topic -> (type, QoS class of its publishers: ros_protocol.qos kinds, 'default' = depth 10)
_GLOBAL = {
    rp.TOPIC_CLOCK: (CLOCK, 'clock'),
    rp.TOPIC_ZONE_MAP: (GRID, 'latched'),
    rp.TOPIC_ZONES: (STRING, 'latched'),
    rp.TOPIC_ROLES: (STRING, 'latched'),
    rp.TOPIC_PLAN: (STRING, 'latched'),
    rp.TOPIC_READY: (STRING, 'latched'),
    rp.TOPIC_LOG: (STRING, 'ordered'),
    rp.TOPIC_VERDICTS: (STRING, 'ordered'),
    rp.TOPIC_DETECTIONS: (STRING, 'ordered'),
    rp.TOPIC_COVERAGE: (GRID, 'latched'),
    rp.TOPIC_MARKERS: (MARKERS, 'latched'),
    rp.TOPIC_SUMMARY: (STRING, 'latched'),
    rp.TOPIC_METRICS: (STRING, 'latched'),
    rp.TOPIC_LOG_REQUEST: (STRING, 'ordered'),
    rp.TOPIC_DIAGNOSTICS: (DIAGNOSTICS, 'default'),
    rp.TOPIC_TF: (TF, 'ordered'),               # tf2's QoS: reliable, volatile, 100
    rp.TOPIC_TF_STATIC: (TF, 'latched'),
}


def uav_topics(name: str) -> Dict[str, Tuple[str, str]]:
    """Return the topics of UAV ``name``: topic -> (type, QoS class)."""
    return {
        rp.turn_topic(name): (STRING, 'ordered'),
        rp.decision_topic(name): (STRING, 'ordered'),
        rp.claim_topic(name): (STRING, 'ordered'),
        rp.arrival_topic(name): (STRING, 'ordered'),
        rp.heartbeat_topic(name): (STRING, 'telemetry'),
        f'{rp.NS}/{name}/status': (STRING, 'latched'),
        f'/{name}/pose': (POSE, 'telemetry'),
        f'/{name}/path': (PATH, 'latched'),
        f'/{name}/battery': (BATTERY, 'telemetry'),
    }


def mission_topics(names: Iterable[str]) -> Dict[str, Tuple[str, str]]:
    """Return every topic of a mission flown by UAVs ``names``: topic -> (type, QoS class)."""
    topics = dict(_GLOBAL)
    for name in names:
        topics.update(uav_topics(name))
    return topics


def is_mission_topic(topic: str) -> bool:
    """Whether ``topic`` belongs to a mission by its name (``/booby/*``, ``/clock``, ...)."""
    if topic in _GLOBAL or topic.startswith(rp.NS + '/'):
        return True
    parts = topic.split('/')
    return len(parts) == 3 and parts[2] in ('pose', 'path', 'battery')


def ros_type(dds_type: str) -> str:
    """Return the rosbag2 type name (``pkg/msg/Type``) of an rclpy type (``pkg/msg/Type``)."""
    parts = dds_type.split('/')
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    return dds_type


def discovered(names_and_types: Iterable[Tuple[str, List[str]]],
               known: Dict[str, Tuple[str, str]]) -> Dict[str, Tuple[str, str]]:
    """
    Return the mission topics of a graph listing that ``known`` lacks: topic -> (type, QoS).

    :param names_and_types: ``node.get_topic_names_and_types()``.
    A topic found this way gets the QoS class of its namesake in :func:`uav_topics`
    (``/booby/<other>/heartbeat`` is telemetry), else ``ordered``.
    """
    found = {}
    for topic, types in names_and_types:
        if topic in known or not types or not is_mission_topic(topic):
            continue
        parts = topic.strip('/').split('/')
        uav = parts[1] if parts[0] == rp.NS.strip('/') and len(parts) == 3 else parts[0]
        kind = uav_topics(uav).get(topic, (None, 'ordered'))[1]
        found[topic] = (ros_type(types[0]), kind)
    return found
