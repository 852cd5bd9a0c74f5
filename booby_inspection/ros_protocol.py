"""
The mission's ROS 2 wire protocol: topic names, QoS profiles and the JSON payload schema.

Coordination messages travel under the ``/booby`` namespace (never on Crazyswarm2's
names), as the types of the topic table (``protocol/topics.py``): booby_interfaces
messages (``nodes/codec.py`` turns them into the payload dicts checked here), or, for
the topics still typed ``std_msgs/String``, small JSON objects. Every payload carries
``v`` (:data:`VERSION`) and ``type``; :func:`decode` checks both and the fields of the
type, and raises :class:`ProtocolError` (one-line message) on anything else. See
``docs/ros_interfaces.md`` for the full list and the determinism protocol.

This module is import-light: rclpy is imported only by :func:`qos`.
"""

import functools
import hashlib
import json
import os

import numpy as np

from .core.planners.booby_board import claims_zone, plain_wait  # noqa: F401 - protocol
from .core.zoning import zoning_from_labels as _zoning_from_labels
from .protocol import topics as tt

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


ROLES = ('primary', 'secondary', 'temporary', 'idle', 'done', 'none')
WAIT, FINISH = -1, -2
ENTRY_KINDS = ('turn', 'decision', 'gone', 'lost', 'end')
NAME_FIELDS = ('node', 'uav')       # fields that hold a node's or a UAV's name

_REQUIRED = {
    'zones': ('map', 'n_cells', 'k', 'labels', 'seed', 'checksum', 'planning_s'),
    'roles': ('version', 'assignment', 'roles'),
    'plan': ('planner', 'params', 'plans', 'swaps', 'checksum'),
    'ready': ('node',),
    'log': ('entries',),
    'decision': ('uav', 'turn', 'target', 'ops', 'status', 'decide_s'),
    'verdict': ('turn', 'uav', 'ok', 'reason'),
    'detection': ('uav', 'cell', 't'),
    'summary': ('result', 'decision_s', 'planning_s'),
    'metrics': ('final', 'metrics'),
    'uav_status': ('uav', 'role', 'zone', 'mode'),
    'heartbeat': ('uav', 'n'),
    'log_request': ('node', 'from'),
    'arrival': ('uav', 'cell', 'wall', 'x', 'y', 'z'),
}


class ProtocolError(ValueError):
    """A payload that is malformed, of the wrong version/type, or refers to impossible things."""


def _plain(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f'{type(obj).__name__} is not JSON serialisable')


def encode(kind, **fields):
    """JSON text of a ``kind`` payload (adds ``v`` and ``type``; numpy values become plain)."""
    encode_check(kind, fields)
    return dumps(dict(v=VERSION, type=kind, **fields))


def encode_check(kind, fields):
    """Raise ValueError unless ``fields`` has every field of a ``kind`` payload (a bug)."""
    if kind not in _REQUIRED:
        raise ValueError(f'unknown payload type {kind!r}')
    missing = [f for f in _REQUIRED[kind] if f not in fields]
    if missing:
        raise ValueError(f'{kind} payload lacks {", ".join(missing)}')


def encode_entry(entry):
    """Return the JSON text of one log entry (a dict), for :func:`encode_log`."""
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


def encode_log(encoded_entries):
    """Return a ``log`` payload of already encoded entries (each encoded once, sent many times)."""
    return f'{{"v":{VERSION},"type":"log","entries":[{",".join(encoded_entries)}]}}'


MAX_LOG_BYTES = 48000   # one log payload: below one UDP datagram (64 KB) of DDS data


def encode_log_chunks(encoded_entries, max_bytes=MAX_LOG_BYTES):
    """
    Return ``log`` payloads of the encoded entries, in order, each about ``max_bytes`` or less.

    A catch-up of thousands of entries is never one multi-megabyte message: a message
    fragmented over many UDP datagrams is repaired as a whole by reliable DDS, and one
    lost fragment holds up everything behind it. An entry longer than ``max_bytes``
    travels alone.
    """
    return [encode_log(encoded_entries[part])
            for part in chunks([len(t) for t in encoded_entries], max_bytes)]


def chunks(sizes, max_bytes=MAX_LOG_BYTES):
    """
    Return slices that cut items of ``sizes`` (bytes) into runs of about ``max_bytes`` or less.

    In order; an item longer than ``max_bytes`` makes a run alone.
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


def decode(text, kind=None):
    """
    Parse and schema-check a payload; returns the dict. Raises ProtocolError (non-blocking).

    :param text: the JSON text (a std_msgs/String ``data``).
    :param kind: the expected ``type``, or a tuple of accepted types, or None for any known type.

    """
    try:
        data = loads(text)
    except (TypeError, ValueError) as exc:
        raise ProtocolError(f'malformed JSON payload ({exc})') from None
    if not isinstance(data, dict):
        raise ProtocolError('payload is not a JSON object')
    if data.get('v') != VERSION:
        raise ProtocolError(f'payload version {data.get("v")!r}, expected {VERSION}')
    got = data.get('type')
    kinds = (kind,) if isinstance(kind, str) else kind
    if got not in _REQUIRED or (kinds is not None and got not in kinds):
        raise ProtocolError(f'unexpected payload type {got!r}'
                            + (f' (expected {"/".join(kinds)})' if kinds else ''))
    return check_fields(data, got)


def check_fields(data, kind):
    """
    Check that the parsed ``kind`` payload ``data`` has its fields, names as strings.

    :func:`decode` does this for every message; call it for a payload nested in another
    (the answers ahead in a decision). Returns ``data``; raises ProtocolError.
    """
    if not isinstance(data, dict):
        raise ProtocolError(f'a {kind} payload must be a JSON object, got {data!r:.40}')
    missing = [f for f in _REQUIRED[kind] if f not in data]
    if missing:
        raise ProtocolError(f'{kind} payload lacks {", ".join(missing)}')
    for name in NAME_FIELDS:        # names key tables: a list or a dict there is not one
        if name in data and not isinstance(data[name], str):
            raise ProtocolError(f'{kind} payload: {name} must be a name (a string), '
                                f'got {data[name]!r:.40}')
    return data


def _int(value, what):
    if type(value) is not int:      # JSON integers only: not bool, not float
        raise ProtocolError(f'{what} must be an integer, got {value!r:.40}')
    return value


def check_cell(cell, n_cells, what='cell'):
    """Return ``cell`` as an int in 0..n_cells-1, else raise ProtocolError."""
    cell = _int(cell, what)
    if not 0 <= cell < n_cells:
        raise ProtocolError(f'{what} {cell} is off the map (0..{n_cells - 1})')
    return cell


def check_target(target, n_cells):
    """Check a decision target: a network cell, WAIT (-1) or FINISH (-2)."""
    target = _int(target, 'target')
    if target in (WAIT, FINISH):
        return target
    return check_cell(target, n_cells, 'target cell')


def check_ops(ops, uav, k):
    """
    Validate the board ops of UAV ``uav`` (index) in a decision; returns them as tuples.

    Allowed (see :class:`~.core.planners.booby_board.MissionBoard`): ``role`` (its own,
    a known role, zone -1..k-1, a primary needs a zone), ``post`` (its own request of kind
    join/temp in a zone), ``take`` (a request id, by itself), ``withdraw`` (its own).
    ``inspected`` never comes from a UAV: every replica derives it from the log.
    """
    if not isinstance(ops, list):
        raise ProtocolError('ops must be a list')
    out = []
    for op in ops:
        if not isinstance(op, list) or not op or not isinstance(op[0], str):
            raise ProtocolError(f'malformed op {op!r}')
        name, args = op[0], op[1:]
        if name == 'role' and len(args) == 3:
            who, role, zone = _int(args[0], 'role uav'), args[1], _int(args[2], 'role zone')
            if role not in ROLES or not -1 <= zone < k or (role == 'primary' and zone < 0):
                raise ProtocolError(f'impossible role op {op!r}')
        elif name == 'post' and len(args) == 3:
            kind, who, zone = args[0], _int(args[1], 'post primary'), _int(args[2], 'post zone')
            if kind not in ('join', 'temp') or not 0 <= zone < k:
                raise ProtocolError(f'impossible post op {op!r}')
        elif name == 'take' and len(args) == 2:
            if _int(args[0], 'request id') < 0:
                raise ProtocolError(f'impossible take op {op!r}')
            who = _int(args[1], 'take uav')
        elif name == 'withdraw' and len(args) == 1:
            who = _int(args[0], 'withdraw primary')
        else:
            raise ProtocolError(f'op {name!r} with {len(args)} arguments is not allowed')
        if who != uav:
            raise ProtocolError(f'op {op!r} acts for UAV {who}, not the deciding UAV {uav}')
        out.append(tuple(op))
    return out


def _num(value, what):
    kind = type(value)
    if (kind is not float and kind is not int) or value - value != 0:   # NaN/inf: not 0
        raise ProtocolError(f'{what} must be a finite number, got {value!r:.40}')
    return value


def _uav(value, n_uavs, what='uav'):
    value = _int(value, what)
    if not 0 <= value < n_uavs:
        raise ProtocolError(f'{what} {value} is not a UAV index (0..{n_uavs - 1})')
    return value


def check_entry(entry, n_uavs, n_cells, k):
    """
    Schema-check one log entry before a replica buffers it; returns it, else ProtocolError.

    :param entry: the decoded entry (a dict with ``seq`` and ``kind``).
    :param n_uavs: fleet size (UAV indices 0..n_uavs-1).
    :param n_cells: network cells of the map.
    :param k: zones (for the ops of a decision).

    """
    if not isinstance(entry, dict):
        raise ProtocolError('log entry is not an object')
    seq = _int(entry.get('seq'), 'seq')
    if seq < 0:
        raise ProtocolError(f'negative seq {seq}')
    kind = entry.get('kind')
    if kind not in ENTRY_KINDS:
        raise ProtocolError(f'unknown log entry kind {kind!r:.40}')
    arrival = entry.get('arrival')
    if arrival is not None:
        if not isinstance(arrival, dict) or not isinstance(arrival.get('defect'), bool):
            raise ProtocolError('malformed arrival')
        _uav(arrival.get('uav'), n_uavs, 'arrival uav')
        check_cell(arrival.get('cell'), n_cells, 'arrival cell')
    if kind != 'decision' and (not 0 <= _num(entry.get('t'), 't') < 1e12):
        raise ProtocolError('t out of range')
    if kind == 'end':
        for item in entry.get('lost') or []:
            if not isinstance(item, list) or len(item) != 3:
                raise ProtocolError('malformed lost list')
            _uav(item[0], n_uavs)
            _num(item[1], 'lost_at')
            _num(item[2], 'unflown')
        for item in entry.get('returns') or []:
            if not isinstance(item, list) or len(item) != 2:
                raise ProtocolError('malformed returns list')
            _uav(item[0], n_uavs)
            check_flight(item[1], n_cells)
        return entry
    uav = _uav(entry.get('uav'), n_uavs)
    if kind == 'turn' and entry.get('then') is not None:
        then = entry['then']
        if not isinstance(then, list) or len(then) >= n_uavs:
            raise ProtocolError('then must be a list of other UAVs')
        for u in then:
            _uav(u, n_uavs, 'then uav')
    if kind == 'lost':
        _num(entry.get('lost_at'), 'lost_at')
        _num(entry.get('unflown'), 'unflown')
        check_target(entry.get('released', WAIT), n_cells)
    elif kind == 'gone':
        _int(entry.get('turn'), 'turn')
    elif kind == 'decision':
        _int(entry.get('turn'), 'turn')
        check_target(entry.get('target'), n_cells)
        check_ops(entry.get('ops'), uav, k)
        check_status(entry.get('status'))
        check_decide_s(entry.get('decide_s'))
        check_swap(entry.get('swap', False), entry.get('target'))
        if entry.get('flight') is not None:
            check_flight(entry['flight'], n_cells)
    return entry


def check_decision(data, uav, n_cells, k):
    """
    Check a decoded ``decision`` of UAV index ``uav``: turn, target, ops, status, decide_s.

    ``swap`` may be absent (false).

    :returns: the payload with its ``ops`` as checked tuples.
    :raises ProtocolError: if any field is impossible.

    """
    _int(data['turn'], 'turn')
    check_target(data['target'], n_cells)
    data['ops'] = check_ops(data['ops'], uav, k)
    check_status(data['status'])
    check_decide_s(data['decide_s'])
    check_swap(data.get('swap', False), data['target'])
    return data


def check_swap(swap, target):
    """Check a decision's ``swap``: a bool, true only with a target cell; returns it."""
    if not isinstance(swap, bool):
        raise ProtocolError(f'swap must be true or false, got {swap!r:.20}')
    if swap and not (type(target) is int and target >= 0):
        raise ProtocolError('a planned swap needs a target cell')
    return swap


def check_decide_s(value):
    """Check a decision's own time ``decide_s``: 0..3600 s; returns it."""
    if not 0 <= _num(value, 'decide_s') <= 3600:
        raise ProtocolError(f'decide_s {value!r:.20} is not in 0..3600 s')
    return value


def check_status(status):
    """Check a decision's ``status``: [role, zone] with a known role, or null; returns it."""
    if status is None:      # a planner without roles (minmax)
        return status
    if not isinstance(status, list) or len(status) != 2 or status[0] not in ROLES:
        raise ProtocolError(f'bad status {status!r:.40}')
    _int(status[1], 'status zone')
    return status


def check_flight(flight, n_cells):
    """Check a ``flight`` field (a leg, see ``core.mission_log.leg_dict``); returns it."""
    if not isinstance(flight, dict):
        raise ProtocolError('flight must be an object or null')
    for key in ('leg_distance', 'leg_energy', 't_depart', 't_arrive', 'battery'):
        _num(flight.get(key), f'flight {key}')
    cell = _int(flight.get('cell'), 'flight cell')
    if cell != -1:
        check_cell(cell, n_cells, 'flight cell')
    return flight


def json_ready(obj):
    """Return ``obj`` as strict JSON data (NaN -> None, numpy -> Python, tuples -> lists)."""
    from .core.result import strict_json
    return loads(dumps(strict_json(obj)))


def labels_checksum(labels):
    """SHA-256 (hex, first 16 chars) of a zone label array, to check replicas agree."""
    return hashlib.sha256(np.asarray(labels, dtype=np.int32).tobytes()).hexdigest()[:16]


def assignment_checksum(assignment):
    """SHA-256 (hex, first 16 chars) of an initial assignment [[name, role, zone], ...]."""
    text = json.dumps([[str(n), str(r), int(z)] for n, r, z in assignment])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def zoning_from_labels(pipe_map, labels):
    """Return the core Zoning of published zone ``labels``; ProtocolError if they are invalid."""
    if isinstance(labels, list) and all(type(v) is int for v in labels):   # decoded JSON
        if labels and not -2 ** 31 <= min(labels) <= max(labels) < 2 ** 31:
            raise ProtocolError('zone label out of range (a zone id is below the cell count)')
    elif not isinstance(labels, (list, np.ndarray)) or not all(
            isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in labels):
        raise ProtocolError('zone labels must be a list of integers')
    elif not all(-2 ** 31 <= int(v) < 2 ** 31 for v in labels):
        raise ProtocolError('zone label out of range (a zone id is below the cell count)')
    try:
        return _zoning_from_labels(pipe_map, np.asarray(labels, dtype=np.int64))
    except ValueError as exc:
        raise ProtocolError(f'zone table: {exc}') from None


def check_zones(data, pipe_map):
    """
    Check a decoded ``zones`` payload against ``pipe_map``; return its Zoning.

    The cell count must match, ``k`` be a positive integer equal to the labels' zone
    count, ``planning_s`` a finite number >= 0 and the checksum that of the labels.

    :raises ProtocolError: otherwise.

    """
    if data['n_cells'] != pipe_map.n_cells:
        raise ProtocolError(f'zone table for {data["n_cells"]!r:.20} cells, map has '
                            f'{pipe_map.n_cells}')
    if not 0 <= _num(data['planning_s'], 'planning_s') < 1e9:
        raise ProtocolError('planning_s out of range')
    zoning = zoning_from_labels(pipe_map, data['labels'])
    if _int(data['k'], 'k') != zoning.k:
        raise ProtocolError(f'zone table says k = {data["k"]} but its labels have {zoning.k} '
                            'zones')
    if labels_checksum(zoning.labels) != data['checksum']:
        raise ProtocolError('zone table checksum does not match its labels')
    for key in ('assignment_checksum', 'planner', 'plan_checksum'):
        if not isinstance(data.get(key, ''), str):
            raise ProtocolError(f'{key} must be a string')
    return zoning


def check_plan(data, n_uavs, n_cells):
    """
    Check a decoded ``plan`` payload (:mod:`.core.published_plan`) for the fleet and map.

    :returns: the payload.
    :raises ProtocolError: if it is not a plan of ``n_uavs`` UAVs over ``n_cells`` cells
        with its own checksum.
    """
    from .core.published_plan import check_plan as check, PlanError
    try:
        return check(data, n_uavs, n_cells)
    except PlanError as exc:
        raise ProtocolError(str(exc)) from None


def check_assignment(assignment, names, k):
    """
    Check central control's initial ``assignment`` ([[name, role, zone], ...]) for ``k`` zones.

    :returns: [(uav index, role, zone)], covering the fleet ``names`` exactly once; a
        primary holds a zone 0..k-1, a secondary none (-1).
    :raises ProtocolError: otherwise.

    """
    if not isinstance(assignment, list):
        raise ProtocolError('assignment must be a list')
    out = []
    for item in assignment:
        if not isinstance(item, list) or len(item) != 3:
            raise ProtocolError(f'malformed assignment item {item!r:.40}')
        name, role, zone = item
        if name not in names:
            raise ProtocolError(f'assignment names unknown UAV {name!r:.40}')
        if role not in ('primary', 'secondary'):
            raise ProtocolError(f'assignment role {role!r:.40} is not primary or secondary')
        zone = _int(zone, 'assignment zone')
        if not (0 <= zone < k if role == 'primary' else zone == -1):
            raise ProtocolError(f'assignment gives {name} zone {zone} as {role} ({k} zones)')
        out.append((names.index(name), role, zone))
    if sorted(u for u, _, _ in out) != list(range(len(names))):
        raise ProtocolError('assignment does not cover the fleet exactly once')
    return out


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
