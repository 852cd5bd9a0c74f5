"""
Mission log entries (``core.mission_log`` dicts) <-> booby_interfaces/LogEntry messages.

:func:`entry_message` builds the message of one entry (the world, once per entry);
:func:`entry_dict` gives back the very dict the world wrote: the fields of its kind
only, optional ones (``then``, ``epoch``, ``wall_s``) only when set, so a replica
applies the same facts whether they came over DDS or from the journal (JSON lines).
An entry of an unknown kind comes back as ``{seq, kind}`` alone, for
``protocol.checks.check_entry`` to refuse; an end entry whose two lists of flights home
differ in length is a ProtocolError.
"""

from typing import Any, Dict, List, Optional

from booby_interfaces.msg import Arrival, Flight, LogBatch, LogEntry, Loss, Op, Status

from .codec import op_list, op_message
from .. import ros_protocol as rp

_FLIGHT_FLOATS = ('leg_distance', 'leg_energy', 't_depart', 't_arrive', 'battery',
                  'capacity', 'x', 'y')


def _flight(f: dict) -> Flight:
    msg = Flight(uav=str(f.get('uav', '')), cell=int(f['cell']),
                 via_depot=bool(f.get('via_depot')), relaunch=bool(f.get('relaunch')),
                 return_home=bool(f.get('return')))
    for key in _FLIGHT_FLOATS:
        setattr(msg, key, float(f.get(key, 0.0)))
    msg.path = [float(v) for point in f.get('path') or () for v in point]
    msg.hover, msg.pause = float(f.get('hover', 0.0)), float(f.get('pause', 0.0))
    msg.pause_at = int(f.get('pause_at', -1))
    if 'epoch_depart' in f:
        msg.epoch_depart = [float(f['epoch_depart'])]
    return msg


def _flight_dict(m: Flight) -> dict:
    out = {'uav': m.uav, 'cell': m.cell}
    for key in _FLIGHT_FLOATS[:6]:
        out[key] = getattr(m, key)
    out.update(via_depot=m.via_depot, relaunch=m.relaunch, **{'return': m.return_home})
    out['x'], out['y'] = m.x, m.y
    path = list(m.path)
    out['path'] = [path[i:i + 3] for i in range(0, len(path) - len(path) % 3, 3)]
    out.update(hover=m.hover, pause=m.pause, pause_at=m.pause_at)
    if len(m.epoch_depart):
        out['epoch_depart'] = float(m.epoch_depart[0])
    return out


def _arrival(a: Optional[dict]) -> List[Arrival]:
    if not a:
        return []
    return [Arrival(uav=int(a['uav']), cell=int(a['cell']), defect=bool(a['defect']))]


def _arrival_dict(seq: List[Arrival]) -> Optional[dict]:
    if not seq:
        return None
    a = seq[0]
    return {'uav': a.uav, 'cell': a.cell, 'defect': a.defect}


def entry_message(e: Dict[str, Any]) -> LogEntry:
    """Return the LogEntry message of mission log entry ``e`` (a dict with ``seq``)."""
    kind = e['kind']
    m = LogEntry(seq=int(e['seq']), kind=kind)
    if kind != 'end':
        m.uav = int(e['uav'])
    if kind in ('turn', 'end'):
        m.arrival = _arrival(e.get('arrival'))
    if kind != 'decision':
        m.t = float(e['t'])
    if kind == 'turn':
        m.name = str(e.get('name', ''))
        if 'epoch' in e:
            m.has_epoch, m.epoch = True, float(e['epoch'])
        if e.get('then') is not None:
            m.has_then, m.then = True, [int(u) for u in e['then']]
    elif kind == 'decision':
        status = e.get('status')
        m.turn, m.target = int(e['turn']), int(e['target'])
        m.ops = [op_message(Op, op) for op in e['ops']]
        m.status = [] if status is None else [Status(role=str(status[0]), zone=int(status[1]))]
        m.decide_s, m.swap = float(e['decide_s']), bool(e.get('swap', False))
        m.flight = [] if e.get('flight') is None else [_flight(e['flight'])]
    elif kind == 'gone':
        m.turn = int(e['turn'])
    elif kind == 'lost':
        m.lost_at, m.unflown = float(e['lost_at']), float(e['unflown'])
        m.released = int(e.get('released', rp.WAIT))
    elif kind == 'end':
        m.lost = [Loss(uav=int(u), lost_at=float(at), unflown=float(d))
                  for u, at, d in e.get('lost') or []]
        returns = e.get('returns') or []
        m.return_uavs = [int(u) for u, _ in returns]
        m.returns = [_flight(f) for _, f in returns]
        if 'wall_s' in e:
            m.has_wall_s, m.wall_s = True, float(e['wall_s'])
    return m


def entry_dict(m: LogEntry) -> Dict[str, Any]:
    """Return the mission log entry of LogEntry ``m`` (the inverse of :func:`entry_message`)."""
    kind = m.kind
    e: Dict[str, Any] = {'seq': m.seq, 'kind': kind}
    if kind == 'turn':
        e.update(uav=m.uav, name=m.name, t=m.t, arrival=_arrival_dict(m.arrival))
        if m.has_epoch:
            e['epoch'] = m.epoch
        if m.has_then:
            e['then'] = list(m.then)
    elif kind == 'decision':
        status = m.status[0] if m.status else None
        e.update(uav=m.uav, turn=m.turn, target=m.target, ops=[op_list(op) for op in m.ops],
                 status=None if status is None else [status.role, status.zone],
                 decide_s=m.decide_s, swap=m.swap,
                 flight=_flight_dict(m.flight[0]) if m.flight else None)
    elif kind == 'gone':
        e.update(uav=m.uav, turn=m.turn, t=m.t)
    elif kind == 'lost':
        e.update(uav=m.uav, t=m.t, lost_at=m.lost_at, unflown=m.unflown, released=m.released)
    elif kind == 'end':
        e.update(t=m.t, arrival=_arrival_dict(m.arrival),
                 lost=[[x.uav, x.lost_at, x.unflown] for x in m.lost],
                 returns=[[int(u), _flight_dict(f)] for u, f in zip(m.return_uavs, m.returns)])
        if len(m.return_uavs) != len(m.returns):
            raise rp.ProtocolError(f'end entry: {len(m.return_uavs)} UAVs flying home, '
                                   f'{len(m.returns)} flights')
        if m.has_wall_s:
            e['wall_s'] = m.wall_s
    return e


def batch(entries: List[LogEntry]) -> LogBatch:
    """Return the LogBatch message of ``entries`` (in seq order)."""
    return LogBatch(v=rp.VERSION, entries=entries)


def batch_dict(m: LogBatch) -> Dict[str, Any]:
    """Return the ``log`` payload fields of LogBatch ``m``: ``{'entries': [entry dicts]}``."""
    return {'entries': [entry_dict(e) for e in m.entries]}
