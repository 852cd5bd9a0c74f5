"""
The mission's ROS 2 wire protocol: topic names, QoS profiles, and what the checks need.

Coordination messages travel under the ``/booby`` namespace (never on Crazyswarm2's
names) as the booby_interfaces types of the topic table (``protocol/topics.py``);
``nodes/codec.py`` turns them into plain payload dicts, checked by the validators of
``protocol/checks.py`` (re-exported here) before anything acts on them. Every message
carries ``v`` (:data:`VERSION`). JSON stays for files and free-form fields: the journal's
log entries (:func:`encode_entry`), the minmax plan's params, the world's result.
See ``docs/ros_interfaces.md`` for the full list and the determinism protocol.

This module is import-light: rclpy is imported only by :func:`qos`.
"""

import functools
import hashlib
import json
import os

import numpy as np

from .core.planners.booby_board import claims_zone, plain_wait  # noqa: F401 - protocol
from .protocol import topics as tt
from .protocol.checks import (  # noqa: F401 - the protocol's checks, used as rp.check_*
    check_arrival, check_assignment, check_cell, check_decide_s, check_decision,
    check_detection, check_entry, check_flight, check_log_request, check_ops, check_plan,
    check_status, check_swap, check_target, check_zones, ENTRY_KINDS, FINISH, labels_checksum,
    ProtocolError, ROLES, WAIT, zoning_from_labels)

try:    # 3-5x faster JSON where installed (pip installs it); the standard library otherwise
    import orjson
except ImportError:     # pragma: no cover - a ROS install without python3-orjson
    orjson = None

VERSION = 1
NS = tt.NS

# Topic names (absolute), from the topic table (protocol/topics.py: types, QoS, owners).
TOPIC_ZONE_MAP = tt.name('zone_map')
TOPIC_ZONES = tt.name('zones')
TOPIC_ROLES = tt.name('roles')
TOPIC_PLAN = tt.name('plan')
TOPIC_READY = tt.name('ready')
TOPIC_LOG = tt.name('log')
TOPIC_VERDICTS = tt.name('verdicts')
TOPIC_DETECTIONS = tt.name('detections')
TOPIC_COVERAGE = tt.name('coverage')
TOPIC_MARKERS = tt.name('markers')
TOPIC_SUMMARY = tt.name('summary')
TOPIC_METRICS = tt.name('metrics')
TOPIC_LOG_REQUEST = tt.name('log_request')
TOPIC_CLOCK = tt.name('clock')
TOPIC_DIAGNOSTICS = tt.name('diagnostics')
FRAME = 'world'
TOPIC_TF = tt.name('tf')                   # tf2_msgs/TFMessage: world -> each robot
TOPIC_TF_STATIC = tt.name('tf_static')     # tf2_msgs/TFMessage: world -> map
FRAME_MAP = 'map'                          # the nav2 map's frame, identity under world
# Each node's last log line: the messages it published per topic (recording/audit.py).
PUBLISHED_PREFIX = 'published per topic: '


def turn_topic(uav_name):
    """Return ``/booby/<uav>/turn``, the topic of a UAV's log entries up to its turn."""
    return tt.name('turn', uav_name)


# What a UAV says travels on topics of its own, so the topic names the sender: under
# SROS2 each UAV may publish only on its own (a payload naming another UAV is refused).
def decision_topic(uav_name):
    """Return ``/booby/<uav>/decision``: uav -> world, its answers to its turns (JSON)."""
    return tt.name('decision', uav_name)


def claim_topic(uav_name):
    """Return ``/booby/<uav>/claim``: uav -> central_control, decisions claiming a zone."""
    return tt.name('claim', uav_name)


def arrival_topic(uav_name):
    """Return ``/booby/<uav>/arrival``: uav -> world, its robot's arrivals (real time, JSON)."""
    return tt.name('arrival', uav_name)


def heartbeat_topic(uav_name):
    """Return ``/booby/<uav>/heartbeat``: uav -> world, liveness (JSON)."""
    return tt.name('heartbeat', uav_name)


#: one log payload: below one UDP datagram (64 KB) of DDS data
MAX_LOG_BYTES = 48000


def _plain(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f'{type(obj).__name__} is not JSON serialisable')


def encode_entry(entry):
    """Return the JSON text of one log entry (a dict): the journal's line, and its size."""
    return dumps(entry)


def dumps(obj):
    """Compact JSON text of ``obj`` (numpy values become plain; NaN/inf are not expected)."""
    if orjson is not None:
        return orjson.dumps(obj, default=_plain, option=orjson.OPT_NON_STR_KEYS).decode()
    return json.dumps(obj, default=_plain, separators=(',', ':'))


def loads(text):
    """Parse JSON text; ValueError/TypeError on anything that is not strict JSON of a str."""
    if not isinstance(text, str):
        raise TypeError(f'JSON text must be a str, not {type(text).__name__}')
    if orjson is not None:
        return orjson.loads(text)
    return json.loads(text)


def json_ready(obj):
    """Return ``obj`` as strict JSON data (NaN -> None, numpy -> Python, tuples -> lists)."""
    from .core.result import strict_json
    return loads(dumps(strict_json(obj)))


def chunks(sizes, max_bytes=MAX_LOG_BYTES):
    """
    Return slices that cut items of ``sizes`` (bytes) into runs of about ``max_bytes`` or less.

    In order; an item longer than ``max_bytes`` makes a run alone. A catch-up of thousands
    of log entries is never one multi-megabyte message: a message fragmented over many UDP
    datagrams is repaired as a whole by reliable DDS, and one lost fragment holds up
    everything behind it.
    """
    out, start, total = [], 0, 0
    for i, size in enumerate(sizes):
        if i > start and total + size > max_bytes:
            out.append(slice(start, i))
            start, total = i, 0
        total += size + 1
    if start < len(sizes):
        out.append(slice(start, len(sizes)))
    return out


def assignment_checksum(assignment):
    """SHA-256 (hex, first 16 chars) of an initial assignment [[name, role, zone], ...]."""
    text = json.dumps([[str(n), str(r), int(z)] for n, r, z in assignment])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load_fleet(path, n_uavs=None):
    """
    Return the UAV names of a crazyflies.yaml-style fleet file (``robots: {cf1: ...}``).

    Robots with ``enabled: false`` are skipped; with ``n_uavs`` the first n are returned.
    Raises ConfigError for a missing/invalid file or too few robots (blocks on file I/O).
    The file is parsed once per process while it is unchanged (a process hosting eight
    UAVs of 64 read it eight times, 0.15 s each with PyYAML's pure-Python parser).
    """
    from .core.errors import ConfigError
    try:
        stat = os.stat(path)
        names = _fleet_names(path, stat.st_mtime_ns, stat.st_size)
    except OSError as exc:
        raise ConfigError(f'cannot read fleet file {path}: {exc.strerror}') from None
    if names is None:
        raise ConfigError(f'fleet file {path} needs a non-empty robots: mapping')
    if n_uavs is not None:
        if n_uavs > len(names):
            raise ConfigError(f'fleet file {path} lists {len(names)} enabled robots, '
                              f'{n_uavs} UAVs requested (simulated fleets of up to 64: '
                              'config/crazyflies_64.yaml)')
        names = names[:n_uavs]
    return list(names)


@functools.lru_cache(maxsize=8)
def _fleet_names(path, mtime_ns, size):
    """Return the enabled robots of fleet file ``path`` (a tuple), None without robots."""
    import yaml
    with open(path, encoding='utf-8') as f:
        doc = yaml.load(f, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader)) or {}
    robots = doc.get('robots') if isinstance(doc, dict) else None
    if not isinstance(robots, dict) or not robots:
        return None
    return tuple(str(name) for name, spec in robots.items()
                 if not isinstance(spec, dict) or spec.get('enabled', True))


#: history depth of a reader of a latched topic with one owner (zones, roles): a burst
#: from a foreign writer does not push the owner's sample out before it is taken
LATCHED_READER_DEPTH = 20


def qos(kind, depth=None):
    """
    Return the QoS profile of a topic class (``depth`` overrides the history depth).

    A reader of a latched topic with several writers (``/booby/ready``) needs a depth of
    at least the number of writers: the topic has one instance, so depth 1 would keep
    only the last writer's sample.

    ``latched``: reliable + transient-local, depth 1 (zones, roles, map, ready, summary).
    ``ordered``: reliable, volatile, deep history (log, decisions, verdicts, events).
    ``telemetry``: best-effort, depth 10 (pose, battery).
    ``clock``: reliable, depth 10 (matches rclpy's best-effort /clock subscription too).
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    profile = _qos(kind, DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
    if depth is not None:
        profile.depth = int(depth)
    return profile


def _qos(kind, DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy):
    if kind == 'latched':
        return QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if kind == 'ordered':
        return QoSProfile(depth=5000, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    if kind == 'telemetry':
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.VOLATILE)
    if kind == 'clock':
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    raise ValueError(f'unknown QoS kind {kind!r}')
