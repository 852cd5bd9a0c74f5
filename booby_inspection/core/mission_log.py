"""
The mission log's entries: the facts of a mission, in the order they happened (ROS-free).

The driver of the :class:`~.engine.MissionEngine` (the ROS ``world`` node) writes
one entry per fact, numbered by ``seq``; every replica
(:class:`~.replica.MissionReplica`) applies them in that order and so reaches the
same state. Entries are plain JSON-ready dicts:

- ``turn``: UAV ``uav`` must decide at ``t`` (s); ``arrival`` is its own inspection
  just before (``{uav, cell, defect}``) or null; in real time ``epoch`` is the wall clock
  of ``t`` (s). ``then`` (absent: none) lists the waiting UAVs of the same group (the
  driver's: its uav process) whose turns come right after this one, in order, whatever
  this UAV decides (:meth:`~.engine.MissionEngine.asked_next`): their turns will be
  ``seq + 2``, ``seq + 4``... if each is answered, so their process may answer them with
  this one (:mod:`.ahead`). It describes the driver's delivery, not the mission.
- ``decision``: the accepted answer of UAV ``uav`` to its ``turn`` (seq): ``target``
  (a cell, -1 WAIT, -2 FINISH), its board ``ops``, its ``status`` [role, zone] (null
  for a planner without roles, minmax), its own decision time ``decide_s`` (s),
  ``swap`` (a planned battery swap at the depot before the target,
  :meth:`~.policy.Policy.swap_first`; absent in logs older than it: false) and the
  ``flight`` it committed to (a leg, or null). In real time the flight also has
  ``epoch_depart``, the wall clock of ``t_depart`` (s), for the robot to leave on time.
- ``gone``: UAV ``uav`` never answered its turn (lost at ``t``).
- ``lost``: at ``t`` the fleet learns that ``uav`` was lost at ``lost_at`` with
  ``unflown`` m of its leg not flown; ``released`` is the cell it held, or -1.
- ``end``: every cell is inspected at ``t``; ``arrival`` is the last inspection,
  ``lost`` lists [uav, lost_at, unflown] of every loss, ``returns`` [uav, flight] of
  the flights home; ``wall_s`` the wall s the driver took from the start (if it says).

:class:`MissionLog` drives an engine whose decisions come from elsewhere (the uav
nodes) and writes these entries.
"""

import math
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, TYPE_CHECKING

from .engine import Arrival, LossDetected, MissionEngine, MissionOver, Step, Turn
from .flights import Leg
from .planners.booby import LOST as LOST_ROLE
from .policy import LOST

if TYPE_CHECKING:       # annotations only
    from .pipe_map import PipeMap

Entry = Dict[str, Any]
Status = Optional[Tuple[str, int]]      #: a UAV's (role, zone), or None (no roles)
LOST_STATUS = (LOST_ROLE, -1)     # the (role, zone) of a UAV the fleet knows is lost


def arrival_dict(arrival: Optional[Arrival]) -> Optional[Dict[str, Any]]:
    """Return the ``arrival`` field of an entry (None: no arrival)."""
    if arrival is None:
        return None
    return {'uav': int(arrival.uav), 'cell': int(arrival.cell), 'defect': bool(arrival.defect)}


def leg_dict(leg: Optional[Leg], names: Sequence[str], pipe_map: 'PipeMap',
             depot_xy: Sequence[float], capacity: float) -> Optional[Dict[str, Any]]:
    """
    Return the ``flight`` field of a decision for ``leg`` (None: no leg).

    Besides the leg (distance m, energy J, times s, battery J) it names the UAV and
    gives the goal's (x, y) in m (the UAV's pad for the flight home) and the battery
    capacity (J), for the UAV's flight backend and telemetry. The airspace's share: the
    3-D ``path`` ([x, y, z] m: start, swap pad, goal; a crossing layer climbs and
    descends at its ends), the J ``hover``-ed holding before ``t_depart``, and ``pause``
    s landed on the pad at ``path[pause_at]`` (a swap leg's second half waiting); a
    flight backend leaves at ``t_depart`` (mission clock), flies ``path``, and leaves the
    pad ``pause`` s after landing on it.
    """
    if leg is None:
        return None
    if leg.cell >= 0:
        x, y = (float(v) for v in pipe_map.xy[leg.cell])
    elif leg.path:
        x, y = float(leg.path[-1][0]), float(leg.path[-1][1])    # its pad
    else:
        x, y = (float(v) for v in depot_xy)
    return {'uav': names[leg.uav], 'cell': int(leg.cell), 'leg_distance': float(leg.distance),
            'leg_energy': float(leg.energy), 't_depart': float(leg.t_depart),
            't_arrive': float(leg.t_arrive), 'battery': float(leg.battery),
            'capacity': float(capacity), 'via_depot': bool(leg.via_depot),
            'relaunch': bool(leg.relaunch), 'return': bool(leg.home), 'x': x, 'y': y,
            'path': [[float(v) for v in p] for p in leg.path], 'hover': float(leg.hover),
            'pause': float(leg.pause), 'pause_at': int(leg.pause_at)}


def leg_from_dict(uav: int, data: Dict[str, Any]) -> Leg:
    """Rebuild UAV ``uav``'s Leg from a ``flight`` field made by :func:`leg_dict`."""
    return Leg(int(uav), int(data['cell']), float(data['leg_distance']),
               float(data['leg_energy']), float(data['t_depart']), float(data['t_arrive']),
               float(data['battery']), bool(data.get('via_depot')), bool(data.get('relaunch')),
               bool(data.get('return')),
               path=tuple(tuple(float(v) for v in p) for p in data.get('path') or ()),
               hover=float(data.get('hover', 0.0)), pause=float(data.get('pause', 0.0)),
               pause_at=int(data.get('pause_at', -1)))


def turn_entry(uav: int, name: str, t: float, arrival: Optional[Arrival]) -> Entry:
    """Return a ``turn`` entry (see the module docstring)."""
    return {'kind': 'turn', 'uav': int(uav), 'name': name, 't': float(t),
            'arrival': arrival_dict(arrival)}


def decision_entry(uav: int, turn: int, target: int, ops: Sequence[Sequence[Any]],
                   status: Optional[Sequence[Any]], decide_s: float,
                   flight: Optional[Dict[str, Any]], swap: bool = False) -> Entry:
    """Return a ``decision`` entry (see the module docstring)."""
    return {'kind': 'decision', 'uav': int(uav), 'turn': int(turn), 'target': int(target),
            'ops': [list(op) for op in ops], 'status': _status(status),
            'decide_s': float(decide_s), 'swap': bool(swap), 'flight': flight}


def _status(status: Optional[Sequence[Any]]) -> Optional[List[Any]]:
    return None if status is None else [str(status[0]), int(status[1])]


def gone_entry(uav: int, turn: int, t: float) -> Entry:
    """Return a ``gone`` entry (see the module docstring)."""
    return {'kind': 'gone', 'uav': int(uav), 'turn': int(turn), 't': float(t)}


def lost_entry(uav: int, t: float, lost_at: float, unflown: float, released: int) -> Entry:
    """Return a ``lost`` entry (see the module docstring)."""
    return {'kind': 'lost', 'uav': int(uav), 't': float(t), 'lost_at': float(lost_at),
            'unflown': float(unflown), 'released': int(released)}


def end_entry(t: float, arrival: Optional[Arrival], lost: Sequence[Sequence[float]],
              returns: List[List[Any]]) -> Entry:
    """Return the ``end`` entry (see the module docstring)."""
    return {'kind': 'end', 't': float(t), 'arrival': arrival_dict(arrival),
            'lost': [[int(u), float(at), float(d)] for u, at, d in lost], 'returns': returns}


class MissionLog:
    """
    A mission engine whose UAVs decide elsewhere, with every fact written as an entry.

    :meth:`advance` steps the engine until a UAV must decide (a ``turn`` entry), the
    horizon is reached or the mission ends (the ``end`` entry), writing a ``lost``
    entry for each loss the fleet learns of on the way. :meth:`decide` takes the
    answer to the open turn (a ``decision`` entry with the committed flight);
    :meth:`gone` closes it unanswered (the UAV is lost). Non-blocking.

    :param engine: the MissionEngine.
    :param roles: the planner reports (role, zone) statuses (booby): a UAV the fleet
        learns is lost is then recorded as LOST_STATUS; without (minmax) as None, as
        the in-process run records it.
    :param group: callable(uav) -> the group (uav process) of a UAV, or None: turn
        entries then name the group's UAVs asked next (``then``); None: never.
    :ivar entries: every entry so far, ``entries[seq]``.
    :ivar status: each UAV's last reported (role, zone), or None.

    """

    def __init__(self, engine: MissionEngine, roles: bool = True,
                 group: Optional[Callable[[int], Any]] = None) -> None:
        self.engine = engine
        self.roles = bool(roles)
        self.group = group
        # real time: the wall clock of t = 0 (s); turns then carry it
        self.epoch: Optional[float] = None
        # callable: wall s since the start (the end entry carries it)
        self.elapsed: Optional[Callable[[], float]] = None
        self.entries: List[Entry] = []
        self.status: List[Status] = [None] * engine.n
        self.open_turn: Optional[Tuple[int, int]] = None      # (seq, uav) of the open turn
        self.decide_s = 0.0                         # s, the UAVs' own decision time

    def _append(self, entry: Entry) -> Entry:
        entry['seq'] = len(self.entries)
        self.entries.append(entry)
        return entry

    def advance(self, horizon: float = math.inf) -> Step:
        """Step the engine to the next Turn, Idle or MissionOver, writing its entries."""
        engine = self.engine
        if self.open_turn is not None:
            raise RuntimeError(f'turn {self.open_turn[0]} is still open')
        while True:
            step = engine.step(horizon)
            if isinstance(step, LossDetected):
                self.status[step.uav] = LOST_STATUS if self.roles else None
                engine.record_status(step.uav, self.status[step.uav])
                u = step.uav
                lost_at = engine.record.tours[u].lost_at
                assert lost_at is not None, 'a loss the fleet learns of has its time'
                self._append(lost_entry(u, step.time, lost_at, engine.unflown[u],
                                        step.released))
                continue
            if isinstance(step, Turn):
                entry = turn_entry(step.uav, engine.names[step.uav], step.time, step.arrival)
                if self.epoch is not None:
                    entry['epoch'] = self.epoch + step.time     # for wall-clock stamps
                then = self._then(step)
                if then:
                    entry['then'] = then
                seq = self._append(entry)['seq']
                self.open_turn = (seq, step.uav)
            elif isinstance(step, MissionOver) and (
                    not self.entries or self.entries[-1]['kind'] != 'end'):
                lost = [(u, tour.lost_at, engine.unflown[u])
                        for u, tour in enumerate(engine.record.tours) if tour.lost_at is not None]
                entry = end_entry(step.time, step.arrival, lost,
                                  [[leg.uav, self.flight(leg)] for leg in step.returns])
                if self.elapsed is not None:
                    entry['wall_s'] = float(self.elapsed())   # the driver's whole mission
                self._append(entry)
            return step

    def _then(self, step: Turn) -> Optional[List[int]]:
        group = self.group
        if group is None or step.arrival is not None:
            return None
        key = group(step.uav)
        if key is None:
            return None
        return self.engine.asked_next(lambda u: group(u) == key)

    def flight(self, leg: Optional[Leg]) -> Optional[dict]:
        """Return the ``flight`` field of ``leg`` (see :func:`leg_dict`)."""
        engine = self.engine
        out = leg_dict(leg, engine.names, engine.map, engine.depot_xy,
                       engine.energy_model.capacity)
        if out is not None and self.epoch is not None:
            out['epoch_depart'] = self.epoch + out['t_depart']  # real time: its wall clock
        return out

    def decide(self, uav: int, target: int, ops: Sequence[Sequence[Any]],
               status: Optional[Sequence[Any]], decide_s: float, swap: bool = False) -> Entry:
        """
        Take UAV ``uav``'s answer to its open turn; returns the ``decision`` entry.

        :param status: its (role, zone), or None (a planner without roles).
        :param swap: a planned battery swap at the depot on the way to the target cell.
        :raises WorldRuleError: if the target is not free (nothing is written then).

        """
        seq, _ = self._open(uav)
        known: Status = None if status is None else (str(status[0]), int(status[1]))
        leg = self.engine.decide(uav, target, known, bool(swap))
        self.open_turn = None
        self.status[uav] = known
        self.decide_s += float(decide_s)
        return self._append(decision_entry(uav, seq, target, ops, known, decide_s,
                                           self.flight(leg), swap))

    def gone(self, uav: int) -> Entry:
        """Close UAV ``uav``'s open turn unanswered: it is lost now; returns the ``gone`` entry."""
        seq, _ = self._open(uav)
        entry = self._append(gone_entry(uav, seq, self.engine.clock))
        self.engine.decide(uav, LOST, self.status[uav])
        self.open_turn = None
        return entry

    def _open(self, uav: int) -> Tuple[int, int]:
        if self.open_turn is None or self.open_turn[1] != uav:
            raise RuntimeError(f'UAV {uav} has no open turn (open: {self.open_turn})')
        return self.open_turn

    @property
    def over(self) -> bool:
        """Whether the ``end`` entry is written."""
        return self.engine.over is not None
