"""
Coordination messages <-> the plain payload dicts the protocol checks (protocol version 1).

Every topic's type comes from the topic table (``protocol/topics.py``): the
coordination topics are booby_interfaces messages. :func:`message` builds one from a
payload's fields; :func:`decode` turns a received one back into the dict the checks of
``protocol/checks.py`` take (``v``, ``type`` and the fields; optional fields absent when
unset), so the rules stay testable without rclpy. Mission log entries: ``log_codec.py``.
"""

import functools
import importlib
import math
from typing import Any, Callable, Dict

from .. import ros_protocol as rp
from ..protocol import topics as tt

# payload kind -> the topic (table key) whose type carries it
KIND_TOPIC = {'zones': 'zones', 'roles': 'roles', 'plan': 'plan', 'ready': 'ready',
              'log': 'log', 'decision': 'decision', 'verdict': 'verdicts',
              'detection': 'detections', 'summary': 'summary', 'metrics': 'metrics',
              'uav_status': 'status', 'heartbeat': 'heartbeat', 'log_request': 'log_request',
              'arrival': 'arrival'}


@functools.lru_cache(maxsize=None)
def msg_class(msgtype: str):
    """Return the rclpy class of message type ``pkg/msg/Type`` (imports its package, once)."""
    package, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


def topic_class(key: str):
    """Return the rclpy class of topic ``key`` of the topic table."""
    return msg_class(tt.msg_type(key))


def message(kind: str, **fields):
    """Return the message of a ``kind`` payload with ``fields`` (KeyError: a field is missing)."""
    msg = _ENCODE[kind](topic_class(KIND_TOPIC[kind]), fields)
    msg.v = rp.VERSION
    return msg


def decode(msg, kind: str) -> Dict[str, Any]:
    """
    Return the payload dict of a received ``kind`` message; ProtocolError if it is not one.

    Non-blocking. Checks the version; the semantic checks are the receiver's
    (``protocol/checks.py``).
    """
    if not isinstance(msg, topic_class(KIND_TOPIC[kind])):
        raise rp.ProtocolError(f'a {type(msg).__name__} message is not a {kind} payload')
    if msg.v != rp.VERSION:
        raise rp.ProtocolError(f'payload version {msg.v}, expected {rp.VERSION}')
    data = _DECODE[kind](msg)
    data['v'], data['type'] = rp.VERSION, kind
    return data


# -- board ops and answers ----------------------------------------------------------
def op_message(cls, op) -> Any:
    """Return the Op message of a board op list (``['role', uav, role, zone]``, ...)."""
    name, args = op[0], op[1:]
    if name == 'role':
        return cls(name=name, uav=int(args[0]), role=str(args[1]), zone=int(args[2]))
    if name == 'post':
        return cls(name=name, kind=str(args[0]), uav=int(args[1]), zone=int(args[2]))
    if name == 'take':
        return cls(name=name, request_id=int(args[0]), uav=int(args[1]))
    return cls(name=name, uav=int(args[0]))


def op_list(op) -> list:
    """Return the board op list of an Op message (the inverse of :func:`op_message`)."""
    if op.name == 'role':
        return ['role', op.uav, op.role, op.zone]
    if op.name == 'post':
        return ['post', op.kind, op.uav, op.zone]
    if op.name == 'take':
        return ['take', op.request_id, op.uav]
    return [op.name, op.uav]


def _answer(fields):
    from booby_interfaces.msg import Answer, Op, Status
    status = fields.get('status')
    return Answer(uav=fields['uav'], turn=int(fields['turn']), target=int(fields['target']),
                  ops=[op_message(Op, op) for op in fields['ops']],
                  status=[] if status is None else [Status(role=str(status[0]),
                                                           zone=int(status[1]))],
                  decide_s=float(fields['decide_s']), swap=bool(fields.get('swap', False)))


def _answer_dict(a):
    status = a.status[0] if a.status else None
    return {'uav': a.uav, 'turn': a.turn, 'target': a.target,
            'ops': [op_list(op) for op in a.ops],
            'status': None if status is None else [status.role, status.zone],
            'decide_s': a.decide_s, 'swap': a.swap}


def _decision(cls, f):
    msg = cls(answer=_answer(f))
    msg.ahead = [_answer(item) for item in f.get('ahead') or []]
    return msg


def _decision_dict(msg):
    data = _answer_dict(msg.answer)
    if msg.ahead:
        data['ahead'] = [dict(_answer_dict(a), v=rp.VERSION, type='decision')
                         for a in msg.ahead]
    return data


# -- the small payloads -------------------------------------------------------------
def _nan(value):
    return float('nan') if value is None else float(value)


def _none(value):
    return None if math.isnan(value) else value


def _named(cls, values):
    return [cls(name=str(k), value=_nan(v)) for k, v in (values or {}).items()]


def _metrics(cls, f):
    from booby_interfaces.msg import NamedValue
    return cls(final=bool(f['final']), metrics=_named(NamedValue, f['metrics']),
               bounds=_named(NamedValue, f.get('bounds')),
               bound_ratios=_named(NamedValue, f.get('bound_ratios')),
               defects_found=int(f.get('defects_found', 0)),
               result_file=str(f.get('result_file', '')), rejected=int(f.get('rejected', 0)))


def _metrics_dict(m):
    return {'final': m.final, 'metrics': {v.name: _none(v.value) for v in m.metrics},
            'bounds': {v.name: _none(v.value) for v in m.bounds},
            'bound_ratios': {v.name: _none(v.value) for v in m.bound_ratios},
            'defects_found': m.defects_found, 'result_file': m.result_file,
            'rejected': m.rejected}


def _ready(cls, f):
    return cls(node=f['node'], uav=f.get('uav', ''), checksum=f.get('checksum', ''),
               plan=f.get('plan', ''))


def _ready_dict(m):
    data = {'node': m.node}
    data.update({k: getattr(m, k) for k in ('uav', 'checksum', 'plan') if getattr(m, k)})
    return data


def _heartbeat(cls, f):
    seq = f.get('seq')
    return cls(uav=f['uav'], n=int(f['n']), seq=-1 if seq is None else int(seq),
               log=str(f.get('log') or ''))


def _heartbeat_dict(m):
    return {'uav': m.uav, 'n': m.n, 'seq': None if m.seq < 0 else m.seq, 'log': m.log or None}


def _fields(names):
    """Return the (encode, decode) pair of a message whose fields are the payload's."""
    def encode(cls, f):
        types = cls.get_fields_and_field_types()
        return cls(**{k: _CAST.get(types[k], int)(f[k]) for k in names})

    def to_dict(m):
        return {k: getattr(m, k) for k in names}
    return encode, to_dict


def _zones(cls, f):
    centroids = [float(v) for pair in f.get('centroids', []) for v in pair]
    return cls(map=str(f['map']), n_cells=int(f['n_cells']), k=int(f['k']),
               labels=[int(v) for v in f['labels']], sizes=[int(v) for v in f.get('sizes', [])],
               centroids=centroids, seed=int(f['seed']), checksum=str(f['checksum']),
               assignment_checksum=str(f.get('assignment_checksum', '')),
               planning_s=float(f['planning_s']), uavs=[str(u) for u in f.get('uavs', [])],
               planner=str(f.get('planner', '')), plan_checksum=str(f.get('plan_checksum', '')))


def _zones_dict(m):
    c = list(m.centroids)
    data = {'map': m.map, 'n_cells': m.n_cells, 'k': m.k, 'labels': list(m.labels),
            'sizes': list(m.sizes), 'centroids': [c[i:i + 2] for i in range(0, len(c), 2)],
            'seed': m.seed, 'checksum': m.checksum, 'planning_s': m.planning_s,
            'uavs': list(m.uavs)}
    data.update({k: getattr(m, k) for k in ('assignment_checksum', 'planner', 'plan_checksum')
                 if getattr(m, k)})
    return data


def _roles(cls, f):
    from booby_interfaces.msg import RoleAssignment as Item
    return cls(version=int(f['version']),
               assignment=[Item(uav=str(n), role=str(r), zone=int(z))
                           for n, r, z in f['assignment']],
               roles=[Item(uav=str(n), role=str(rz[0]), zone=int(rz[1]))
                      for n, rz in f['roles'].items()],
               primary_of=[int(p) for p in f.get('primary_of', [])])


def _roles_dict(m):
    return {'version': m.version, 'assignment': [[a.uav, a.role, a.zone] for a in m.assignment],
            'roles': {a.uav: [a.role, a.zone] for a in m.roles},
            'primary_of': list(m.primary_of)}


def _plan(cls, f):
    from booby_interfaces.msg import PlanTour
    return cls(planner=str(f['planner']), params_json=rp.dumps(f['params']),
               plans=[PlanTour(cells=[int(c) for c in cells], swaps=[int(s) for s in swaps])
                      for cells, swaps in zip(f['plans'], f['swaps'])],
               checksum=str(f['checksum']))


def _json(text, what):
    """Return the parsed JSON ``text`` of a free-form field; ProtocolError if it is not JSON."""
    try:
        return rp.loads(text)
    except (TypeError, ValueError) as exc:
        raise rp.ProtocolError(f'{what} is not JSON ({exc})') from None


def _plan_dict(m):
    return {'planner': m.planner, 'params': _json(m.params_json, 'plan params'),
            'plans': [list(t.cells) for t in m.plans], 'swaps': [list(t.swaps) for t in m.plans],
            'checksum': m.checksum}


def _summary(cls, f):
    return cls(result_json=rp.dumps(f['result']), decision_s=float(f['decision_s']),
               planning_s=float(f['planning_s']))


def _summary_dict(m):
    return {'result': _json(m.result_json, 'summary result'), 'decision_s': m.decision_s,
            'planning_s': m.planning_s}


def _log(cls, f):
    from .log_codec import entry_message
    return cls(entries=[e if not isinstance(e, dict) else entry_message(e)
                        for e in f['entries']])


def _log_dict(m):
    from .log_codec import batch_dict
    return batch_dict(m)


_CAST = {'double': float, 'float': float, 'boolean': bool, 'string': str}
_PLAIN = {
    'verdict': ('turn', 'uav', 'ok', 'reason'),
    'arrival': ('uav', 'cell', 'wall', 'x', 'y', 'z'),
    'detection': ('uav', 'uav_index', 'cell', 'row', 'col', 'x', 'y', 't', 'found', 'total'),
    'uav_status': ('uav', 'role', 'zone', 'mode'),
}
_ENCODE: Dict[str, Callable] = {
    'log': _log, 'zones': _zones, 'roles': _roles, 'plan': _plan, 'summary': _summary,
    'decision': _decision, 'metrics': _metrics, 'ready': _ready, 'heartbeat': _heartbeat,
    'log_request': lambda cls, f: cls(node=f['node'], from_seq=int(f['from']))}
_DECODE: Dict[str, Callable] = {
    'log': _log_dict, 'zones': _zones_dict, 'roles': _roles_dict, 'plan': _plan_dict,
    'summary': _summary_dict,
    'decision': _decision_dict, 'metrics': _metrics_dict, 'ready': _ready_dict,
    'heartbeat': _heartbeat_dict,
    'log_request': lambda m: {'node': m.node, 'from': m.from_seq}}
for _kind, _names in _PLAIN.items():
    _ENCODE[_kind], _DECODE[_kind] = _fields(_names)
