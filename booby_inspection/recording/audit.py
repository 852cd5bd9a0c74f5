"""
A recorded mission audited: the bag's messages per topic against what the nodes published.

Every node logs ``published per topic: {JSON}`` when it ends (``nodes/runtime.py``);
:func:`compare` sums those lines over ``OUT/logs`` and checks the bag against them.
No ROS import (the bag is read with ``rosbags``).
"""

import glob
import json
import os
from typing import Dict, List, Tuple

from .bag import bag_counts, read_messages
from .topics import mission_topics
from ..ros_protocol import PUBLISHED_PREFIX      # the nodes' line (nodes/runtime.py)


# Published from a node's own start (a uav's heartbeats, every node's diagnostics): the
# bag lacks those sent before the recorder had matched the new node (no DDS reader gets a
# volatile sample published before it matched; `ros2 bag record` is no different), so
# these are checked by their own message numbers: none missing from the first recorded on.
NUMBERED = ('/heartbeat', '/diagnostics')


def published_counts(out: str) -> Tuple[Dict[str, int], List[str]]:
    """
    Return what the nodes of mission folder ``out`` published, from their logs.

    Every line ``published per topic: {JSON}`` of every node log counts (a restarted
    node appends its own run's line to the same log).

    :returns: (topic -> messages published, the logs with no such line: a node killed
        by a signal, or a process that does not count, such as the lander).
    """
    counts, unaudited = {}, []
    for path in sorted(glob.glob(os.path.join(out, 'logs', '*.log'))):
        if os.path.basename(path) == 'recorder.log':
            continue
        with open(path, encoding='utf-8', errors='replace') as f:
            lines = [line for line in f if line.startswith(PUBLISHED_PREFIX)]
        if not lines:
            unaudited.append(os.path.basename(path))
        for line in lines:
            for topic, n in json.loads(line[len(PUBLISHED_PREFIX):]).items():
                counts[topic] = counts.get(topic, 0) + n
    counts.pop('/parameter_events', None)       # rclpy's own, not a mission topic
    return counts, unaudited


def numbers(bag):
    """Return (topic, sender) -> the message numbers recorded (heartbeat ``n``, diagnostics)."""
    found = {}
    for topic, _, msg in read_messages(bag, None):
        if topic.endswith('/heartbeat'):
            found.setdefault((topic, topic), []).append(int(msg.n))
        elif topic == '/diagnostics':
            values = {v.key: v.value for v in msg.status[0].values}
            found.setdefault((topic, msg.status[0].hardware_id), []).append(
                int(values['message']))
    return found


def compare(out: str, bag: str) -> List[str]:
    """
    Return a list of differences between the bag and what the nodes of ``out`` published.

    Every topic must have exactly as many messages as were published; a NUMBERED topic
    may lack only its first messages (before the recorder matched that node); a latched
    topic (its writers keep only their last sample, ``ros_protocol.qos('latched')``) may
    lack a sample that the next one replaced before it was delivered (DDS keep-last
    semantics, the same for every reader), never the last.
    """
    (published, unaudited), recorded = published_counts(out), bag_counts(bag)
    names = [t.split('/')[2] for t in published if t.endswith('/heartbeat')]
    kinds = {t: kind for t, (_, kind) in mission_topics(names).items()}
    problems = [f'{log}: no published-counts line (killed?), its topics are not audited'
                for log in unaudited]
    for topic in sorted(set(published) | {t for t, n in recorded.items() if n}):
        p, r = published.get(topic, 0), recorded.get(topic, 0)
        if kinds.get(topic) == 'latched':
            if not 1 <= r <= p:
                problems.append(f'{topic} (latched): published {p}, recorded {r}')
        elif p != r and not topic.endswith(NUMBERED):
            problems.append(f'{topic}: published {p}, recorded {r}')
    last = {}
    for (topic, sender), seen in numbers(bag).items():
        if seen != list(range(seen[0], seen[0] + len(seen))):
            problems.append(f'{topic} of {sender}: numbers {seen} have gaps')
        last[topic] = last.get(topic, 0) + seen[-1]
    for topic in published:
        if topic.endswith(NUMBERED) and last.get(topic, 0) != published[topic]:
            problems.append(f'{topic}: the last recorded numbers add up to {last.get(topic)}, '
                            f'{published[topic]} were published')
    return problems
