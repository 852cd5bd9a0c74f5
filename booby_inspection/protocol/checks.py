"""
The semantic checks of the coordination messages: one validator per message, ROS-free.

The data is plain: the dicts that ``nodes/codec.py`` makes of received booby_interfaces
messages, so every field already has its type (an ``int32`` is an int, a ``float64`` a
float, a sequence a list, optional fields None or absent). What a type cannot say is
checked here: ranges (a cell on the map, a UAV index in the fleet, a finite time), known
names (roles, op names, entry kinds) and cross-field rules (a primary needs a zone, a
swap needs a target cell, an op acts only for the deciding UAV, a zone table's checksum
is that of its labels). Each check returns the checked value or raises
:class:`ProtocolError` with a one-line message; none blocks.
"""

import hashlib
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..core.policy import FINISH, WAIT
from ..core.zoning import zoning_from_labels as _zoning_from_labels

if TYPE_CHECKING:       # annotations only
    from ..core.pipe_map import PipeMap
    from ..core.zoning import Zoning

ROLES = ('primary', 'secondary', 'temporary', 'idle', 'done', 'none')
ENTRY_KINDS = ('turn', 'decision', 'gone', 'lost', 'end')
MAX_T = 1e12        # s: a sim or wall time beyond this is not one of a mission


class ProtocolError(ValueError):
    """A payload that is malformed, of the wrong version/type, or refers to impossible things."""


def _finite(value: float, what: str) -> float:
    if not math.isfinite(value):
        raise ProtocolError(f'{what} must be a finite number, got {value!r:.40}')
    return value


def _uav(value: int, n_uavs: int, what: str = 'uav') -> int:
    if not 0 <= value < n_uavs:
        raise ProtocolError(f'{what} {value} is not a UAV index (0..{n_uavs - 1})')
    return value


def check_cell(cell: int, n_cells: int, what: str = 'cell') -> int:
    """Return ``cell`` if it is in 0..n_cells-1, else raise ProtocolError."""
    if not 0 <= cell < n_cells:
        raise ProtocolError(f'{what} {cell} is off the map (0..{n_cells - 1})')
    return cell


def check_target(target: int, n_cells: int) -> int:
    """Check a decision target: a network cell, WAIT (-1) or FINISH (-2)."""
    return target if target in (WAIT, FINISH) else check_cell(target, n_cells, 'target cell')


def check_ops(ops: List[list], uav: int, k: int) -> List[tuple]:
    """
    Check the board ops of UAV ``uav`` (index) in a decision; return them as tuples.

    Allowed (see :class:`~..core.planners.booby_board.MissionBoard`): ``role`` (its own,
    a known role, zone -1..k-1, a primary needs a zone), ``post`` (its own request of kind
    join/temp in a zone 0..k-1), ``take`` (a request id >= 0, by itself), ``withdraw``
    (its own). ``inspected`` never comes from a UAV: every replica derives it from the log.
    """
    out = []
    for op in ops:
        name = op[0]
        if name == 'role':
            _, who, role, zone = op
            if role not in ROLES or not -1 <= zone < k or (role == 'primary' and zone < 0):
                raise ProtocolError(f'impossible role op {op!r}')
        elif name == 'post':
            _, kind, who, zone = op
            if kind not in ('join', 'temp') or not 0 <= zone < k:
                raise ProtocolError(f'impossible post op {op!r}')
        elif name == 'take':
            _, rid, who = op
            if rid < 0:
                raise ProtocolError(f'impossible take op {op!r}')
        elif name == 'withdraw':
            who = op[1]
        else:
            raise ProtocolError(f'op {name!r:.40} is not allowed')
        if who != uav:
            raise ProtocolError(f'op {op!r} acts for UAV {who}, not the deciding UAV {uav}')
        out.append(tuple(op))
    return out


def check_status(status: Optional[Sequence[Any]]) -> Any:
    """Check a decision's ``status``: [role, zone] with a known role, or None; returns it."""
    if status is not None and status[0] not in ROLES:
        raise ProtocolError(f'bad status {status!r:.40}')
    return status


def check_decide_s(value: float) -> float:
    """Check a decision's own time ``decide_s``: 0..3600 s; returns it."""
    if not 0 <= _finite(value, 'decide_s') <= 3600:
        raise ProtocolError(f'decide_s {value!r:.20} is not in 0..3600 s')
    return value


def check_swap(swap: bool, target: int) -> bool:
    """Check a decision's ``swap``: true only with a target cell; returns it."""
    if swap and target < 0:
        raise ProtocolError('a planned swap needs a target cell')
    return swap


def check_decision(data: Dict[str, Any], uav: int, n_cells: int, k: int) -> Dict[str, Any]:
    """
    Check a ``decision`` (Decision.answer, or one answer ahead) of UAV index ``uav``.

    :returns: the payload with its ``ops`` as checked tuples.
    :raises ProtocolError: if any field is impossible.

    """
    check_target(data['target'], n_cells)
    data['ops'] = check_ops(data['ops'], uav, k)
    check_status(data['status'])
    check_decide_s(data['decide_s'])
    check_swap(data.get('swap', False), data['target'])
    return data


def check_flight(flight: Mapping[str, Any], n_cells: int) -> Mapping[str, Any]:
    """Check a ``flight`` (a leg, ``core.mission_log.leg_dict``; cell -1: home); returns it."""
    for key in ('leg_distance', 'leg_energy', 't_depart', 't_arrive', 'battery'):
        _finite(flight[key], f'flight {key}')
    if flight['cell'] != -1:
        check_cell(flight['cell'], n_cells, 'flight cell')
    path = flight.get('path') or []
    for point in path:
        if len(point) != 3:
            raise ProtocolError(f'flight path point {point!r} is not [x, y, z]')
        for v in point:
            _finite(v, 'flight path')
    for key in ('hover', 'pause'):
        if key in flight:
            _finite(flight[key], f'flight {key}')
            if flight[key] < 0:
                raise ProtocolError(f'flight {key} {flight[key]} is negative')
    if not -1 <= flight.get('pause_at', -1) < max(len(path), 1):
        raise ProtocolError(f"flight pause_at {flight['pause_at']} is not a point of its path")
    return flight


def check_entry(entry: Dict[str, Any], n_uavs: int, n_cells: int, k: int) -> Dict[str, Any]:
    """
    Check one log entry (LogEntry) before a replica buffers it; returns it, else ProtocolError.

    :param n_uavs: fleet size (UAV indices 0..n_uavs-1).
    :param n_cells: network cells of the map.
    :param k: zones (for the ops of a decision).

    """
    kind = entry['kind']
    if kind not in ENTRY_KINDS:
        raise ProtocolError(f'unknown log entry kind {kind!r:.40}')
    arrival = entry.get('arrival')
    if arrival is not None:
        _uav(arrival['uav'], n_uavs, 'arrival uav')
        check_cell(arrival['cell'], n_cells, 'arrival cell')
    if kind != 'decision' and not 0 <= _finite(entry['t'], 't') < MAX_T:
        raise ProtocolError('t out of range')
    if kind == 'end':
        for uav, lost_at, unflown in entry['lost']:
            _uav(uav, n_uavs)
            _finite(lost_at, 'lost_at')
            _finite(unflown, 'unflown')
        for uav, flight in entry['returns']:
            _uav(uav, n_uavs)
            check_flight(flight, n_cells)
        return entry
    uav = _uav(entry['uav'], n_uavs)
    then = entry.get('then')
    if then is not None:
        if len(then) >= n_uavs:
            raise ProtocolError('then must be a list of other UAVs')
        for u in then:
            _uav(u, n_uavs, 'then uav')
    if kind == 'lost':
        _finite(entry['lost_at'], 'lost_at')
        _finite(entry['unflown'], 'unflown')
        check_target(entry['released'], n_cells)
    elif kind == 'decision':
        check_decision(dict(entry), uav, n_cells, k)
        if entry['flight'] is not None:
            check_flight(entry['flight'], n_cells)
    return entry


def labels_checksum(labels: ArrayLike) -> str:
    """SHA-256 (hex, first 16 chars) of a zone label array, to check replicas agree."""
    return hashlib.sha256(np.asarray(labels, dtype=np.int32).tobytes()).hexdigest()[:16]


def zoning_from_labels(pipe_map: 'PipeMap', labels: Sequence[int]) -> 'Zoning':
    """Return the core Zoning of published zone ``labels``; ProtocolError if they are invalid."""
    try:
        return _zoning_from_labels(pipe_map, np.asarray(labels, dtype=np.int64))
    except ValueError as exc:
        raise ProtocolError(f'zone table: {exc}') from None


def check_zones(data: Dict[str, Any], pipe_map: 'PipeMap') -> 'Zoning':
    """
    Check a zone table (Zones) against ``pipe_map``; return its Zoning.

    The cell count must match, ``k`` equal the labels' zone count, ``planning_s`` be
    finite and >= 0 and the checksum be that of the labels.

    :raises ProtocolError: otherwise.

    """
    if data['n_cells'] != pipe_map.n_cells:
        raise ProtocolError(f'zone table for {data["n_cells"]} cells, map has '
                            f'{pipe_map.n_cells}')
    if not 0 <= _finite(data['planning_s'], 'planning_s') < 1e9:
        raise ProtocolError('planning_s out of range')
    zoning = zoning_from_labels(pipe_map, data['labels'])
    if data['k'] != zoning.k:
        raise ProtocolError(f'zone table says k = {data["k"]} but its labels have {zoning.k} '
                            'zones')
    if labels_checksum(zoning.labels) != data['checksum']:
        raise ProtocolError('zone table checksum does not match its labels')
    return zoning


def check_assignment(assignment: List[list], names: Sequence[str], k: int
                     ) -> List[Tuple[int, str, int]]:
    """
    Check a role table's initial ``assignment`` ([[name, role, zone], ...]) for ``k`` zones.

    :returns: [(uav index, role, zone)], covering the fleet ``names`` exactly once; a
        primary holds a zone 0..k-1, a secondary none (-1).
    :raises ProtocolError: otherwise.

    """
    out = []
    for name, role, zone in assignment:
        if name not in names:
            raise ProtocolError(f'assignment names unknown UAV {name!r:.40}')
        if role not in ('primary', 'secondary'):
            raise ProtocolError(f'assignment role {role!r:.40} is not primary or secondary')
        if not (0 <= zone < k if role == 'primary' else zone == -1):
            raise ProtocolError(f'assignment gives {name} zone {zone} as {role} ({k} zones)')
        out.append((list(names).index(name), role, zone))
    if sorted(u for u, _, _ in out) != list(range(len(names))):
        raise ProtocolError('assignment does not cover the fleet exactly once')
    return out


def check_plan(data: Mapping[str, Any], n_uavs: int, n_cells: int) -> Mapping[str, Any]:
    """
    Check a plan (Plan, :mod:`..core.published_plan`) for the fleet and map; return it.

    :raises ProtocolError: if it is not a plan of ``n_uavs`` UAVs over ``n_cells`` cells
        with its own checksum.
    """
    from ..core.published_plan import check_plan as check, PlanError
    try:
        return check(data, n_uavs, n_cells)
    except PlanError as exc:
        raise ProtocolError(str(exc)) from None


def check_arrival(data: Mapping[str, Any], n_cells: int) -> Tuple[int, float, float, float]:
    """Check an arrival report (ArrivalReport); return (cell, wall s, x m, y m)."""
    cell = check_cell(data['cell'], n_cells)
    wall, x, y = (float(_finite(data[k], k)) for k in ('wall', 'x', 'y'))
    return cell, wall, x, y


def check_detection(data: Mapping[str, Any], n_cells: int) -> Tuple[int, float]:
    """Check a detection (Detection); return (cell, t s)."""
    cell = check_cell(data['cell'], n_cells)
    if not 0 <= _finite(data['t'], 't') < MAX_T:
        raise ProtocolError('t out of range')
    return cell, data['t']


def check_log_request(data: Mapping[str, Any]) -> int:
    """Check a replay request (LogRequest); return the seq to replay from."""
    return int(data['from'])
