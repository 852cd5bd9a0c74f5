"""
The mission's recorded topics: names, rosbag2 types and the QoS class of their publishers.

The list is the topic table's (``protocol/topics.py``). Per-UAV topics follow from the
fleet's names;
:func:`mission_topics` gives every topic a mission with those UAVs can publish (some,
like ``/booby/<uav>/arrival``, only in a real-time mission). Pure: no ROS import.
"""

from typing import Dict, Iterable, List, Tuple

from ..protocol.topics import (BATTERY, CLOCK, DIAGNOSTICS, global_topics,  # noqa: F401
                               GRID, MARKERS, mission_topics, NS, PATH, POSE, STRING,
                               uav_topics)

_GLOBAL = global_topics()


def is_mission_topic(topic: str) -> bool:
    """Whether ``topic`` belongs to a mission by its name (``/booby/*``, ``/clock``, ...)."""
    if topic in _GLOBAL or topic.startswith(NS + '/'):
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
        uav = parts[1] if parts[0] == NS.strip('/') and len(parts) == 3 else parts[0]
        kind = uav_topics(uav).get(topic, (None, 'ordered'))[1]
        found[topic] = (ros_type(types[0]), kind)
    return found
