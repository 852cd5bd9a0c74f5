"""
The stepped mission engine (ROS-free): who must decide now, their decision, the next event.

The engine holds one mission's state: the world record (exactly-once, reservations,
hidden defects), the fleet's positions, batteries and legs, the event queue and the
:class:`~.record.MissionRecord`. It never decides for a UAV and never blocks. A
driver steps it::

    while True:
        step = engine.step()
        if isinstance(step, Turn):          # step.uav must decide at step.time
            engine.decide(step.uav, choice, status)
        elif isinstance(step, LossDetected): # the fleet learns of a loss
            engine.record_status(step.uav, status)
        elif isinstance(step, Idle):        # reported flights: wait for a report
            ...
        else:                               # MissionOver
            break

Events, as the paper's assumptions have them: all UAVs start
at the depot at t = 0 and decide in index order; the next event is the earliest
arrival (ties: lowest UAV index); on an arrival the UAV inspects its cell and
decides again, then every UAV that said WAIT is asked again, in index order. A
loss (a failure-schedule entry, a ``loss_source`` report, or a ``LOST`` answer)
stops the UAV dead; ``loss_detection_delay`` s later the fleet learns of it (its
reserved cell is released) and every waiting or landed UAV is asked again. The
mission ends when every network cell is inspected; each UAV still out then flies
home (reported apart, not counted in the tours).

Flights come from a :class:`~.flights.FlightModel`: simulated (arrival known when
the leg starts) or reported from outside with :meth:`MissionEngine.report_arrival`
and checked. The battery rule of :mod:`.energy` plans every leg in both.

Each UAV takes off, swaps batteries and lands at its own pad (:mod:`.pads`); the
airspace (:mod:`.airspace`) holds every leg's swept volume, so a committed leg may
leave later than its decision (``t_depart``, hovering in place meanwhile, that energy
charged) or cross at a higher layer: no two airborne UAVs come inside each other's
ellipsoid (:mod:`.separation`; ``separation: false`` turns it off).

``step`` with simulated flights and no horizon takes about 10 us per event.
"""

from collections import deque
from dataclasses import dataclass
import heapq
import math
from typing import Callable, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from .airspace import Airspace
from .energy import EnergyModel
from .flight_plan import plan_flight
from .flights import FlightModel, Leg, SimulatedFlights
from .pads import check_pads, mission_pads
from .policy import FINISH, FleetView, LOST, MissionContext, WAIT
from .record import MissionRecord
from .separation import planning_energy, SeparationModel
from .world import World, WorldRuleError


class SimulationStuck(RuntimeError):
    """Every UAV waits, none flies, and cells remain: a planner that cannot finish."""


class EngineError(RuntimeError):
    """The engine was driven out of order (a decision nobody was asked for, ...)."""


@dataclass(slots=True)
class Arrival:
    """UAV ``uav`` inspected ``cell`` at ``time`` (s); ``defect``: what it saw."""

    uav: int
    cell: int
    defect: bool
    time: float


@dataclass(slots=True)
class Turn:
    """UAV ``uav`` must decide at ``time`` (s); ``arrival``: its own inspection just now."""

    uav: int
    time: float
    arrival: Optional[Arrival] = None


@dataclass(slots=True)
class LossDetected:
    """At ``time`` (s) the fleet learns that ``uav`` is lost; ``released``: its cell, or -1."""

    uav: int
    time: float
    released: int


@dataclass(slots=True)
class Idle:
    """Nothing is due up to the horizon; the next known event is at ``until`` (s, inf: none)."""

    until: float


@dataclass(slots=True)
class MissionOver:
    """
    Every cell is inspected at ``time`` (s).

    :ivar arrival: the last inspection (no turn follows it).
    :ivar returns: the flights home of the UAVs still out.

    """

    time: float
    arrival: Optional[Arrival]
    returns: List[Leg]


Step = Union[Turn, LossDetected, Idle, MissionOver]

_FAIL, _ARRIVE, _DETECT = 0, 1, 2           # event kinds; ties at one time go in this order
_ANY, _WAITING, _RECHECK, _SWEEP = range(4)  # who is asked next (see step())
_SWEEP_STEP = (_SWEEP, -1)


class MissionEngine:
    """
    One mission's state, stepped by a driver; see the module docstring.

    :param pipe_map: the PipeMap.
    :param depot: grid (row, col) of the depot (need not be a network cell).
    :param defect_cells: network indices of the hidden defects.
    :param config: a MissionConfig (energy model, seed, loss detection delay).
    :param n_uavs: fleet size U (default ``config.uavs``).
    :param uav_names: names for the record (default cf1..cfU).
    :param flights: the FlightModel (default :class:`~.flights.SimulatedFlights`).
    :param failures: failure schedule ``{uav: time s}``: the UAV stops dead then.
    :param loss_detection_delay: s from a loss until the fleet learns of it
        (default ``config.loss_detection_delay``).
    :param loss_source: optional callable(now) -> UAV indices found lost at ``now``
        (s, the time of the last event), polled before every event (must be cheap).
    :param pads: (U, 2) pad positions (m), e.g. a fleet file's ``initial_position``
        (:func:`~.pads.fleet_pads`); default :func:`~.pads.layout_pads` around the depot.

    """

    def __init__(self, pipe_map, depot: Sequence[int], defect_cells: Iterable[int], config, *,
                 n_uavs: Optional[int] = None, uav_names: Optional[Sequence[str]] = None,
                 flights: Optional[FlightModel] = None,
                 failures: Optional[Mapping[int, float]] = None,
                 loss_detection_delay: Optional[float] = None,
                 loss_source: Optional[Callable[[float], Iterable[int]]] = None,
                 pads: Optional[Sequence[Sequence[float]]] = None):
        self.map = pipe_map
        self.config = config
        self.depot = (int(depot[0]), int(depot[1]))
        self.depot_xy = pipe_map.cell_to_xy(*self.depot)
        n = self.n = int(n_uavs if n_uavs is not None else config.uavs)
        if n < 1:
            raise ValueError('a mission needs at least one UAV')
        self.names = list(uav_names) if uav_names else [f'cf{i + 1}' for i in range(n)]
        if len(self.names) != n:
            raise ValueError(f'{len(self.names)} UAV names for {n} UAVs')
        mask = np.zeros(pipe_map.n_cells, dtype=bool)
        self.defect_cells = np.asarray(list(defect_cells), dtype=np.int64)
        mask[self.defect_cells] = True
        self.world = World(pipe_map, mask)
        self._n_cells = int(pipe_map.n_cells)
        self.energy_model = em = EnergyModel.from_config(config)
        self.fleet = FleetView(pipe_map, self.depot, n)
        self.flights = flights or SimulatedFlights()
        self.separation = sep = SeparationModel.from_config(config)
        self.pad_xy = (np.asarray(pads, dtype=float).reshape(n, 2) if pads is not None else
                       mission_pads(pipe_map, self.depot_xy, n, config))
        if sep.enabled:
            check_pads(self.pad_xy, sep.planned().clearance_xy, pipe_map.xy, self.names)
        self.airspace = Airspace(sep, n)
        # the battery rule keeps what the airspace may cost on the way to a pad (holds,
        # climbs): separation_reserve s of flight; the planners plan with it
        self._rule = planning_energy(config, share=0.5, columns=1)
        self._planning = planning_energy(config, float(np.max(np.hypot(
            *(self.pad_xy - self.depot_xy).T))))
        self.record = MissionRecord(pipe_map, self.depot, em, self.names, self.pad_xy, sep)
        self.loss_detection_delay = float(
            config.loss_detection_delay if loss_detection_delay is None
            else loss_detection_delay)
        self.loss_source = loss_source
        self.n_events = 0       # events processed so far (a position a restart can find again)
        # Per-UAV state in plain lists: scalar access to numpy arrays costs several
        # times more, and the arithmetic is the same IEEE double arithmetic.
        self.clock = 0.0                             # s, the time of the last event
        self.energy = [float(em.capacity)] * n       # J left in each battery
        self.target = [-1] * n                       # reserved target cell, -1: none
        self.legs: List[Optional[Leg]] = [None] * n  # each UAV's last committed leg
        self.alive = [True] * n
        self.done = [False] * n                      # landed (finished or lost)
        self.unflown = [0.0] * n                     # m of a lost UAV's leg never flown
        self.home_at = [0.0] * n                     # s, when a finished UAV is home
        self.waiting = set()
        self._in_flight = set()                      # reported legs not yet reported
        self._events = []                            # heap of (time s, uav, kind)
        self._queue = deque((_ANY, u) for u in range(n))   # who is asked next
        self._turn = -1              # the UAV whose decision is awaited
        self._over = None
        for u, t in sorted((int(u), float(t)) for u, t in (failures or {}).items()):
            if not 0 <= u < n or not t >= 0:
                raise ValueError(f'failure schedule entry {u}: {t} needs a UAV index in '
                                 f'0..{n - 1} and a time >= 0 s')
            heapq.heappush(self._events, (t, u, _FAIL))

    # -- reads ---------------------------------------------------------------
    def context(self, rng: np.random.Generator) -> MissionContext:
        """Return what a planner may know of this mission (``rng``: the planner's stream)."""
        return MissionContext(map=self.map, world=self.world, depot=self.depot,
                              depot_xy=self.depot_xy, energy=self._planning, n_uavs=self.n,
                              rng=rng, config=self.config, fleet=self.fleet)

    @property
    def over(self) -> Optional[MissionOver]:
        """Return the MissionOver step once the mission ended, else None."""
        return self._over

    @property
    def turn(self) -> int:
        """Return the UAV whose decision is awaited, or -1."""
        return self._turn

    def upcoming(self, exclude: int = -1) -> int:
        """Return the UAV (not ``exclude``) whose arrival is the next known event, or -1."""
        best = None
        for t, u, kind in self._events:
            if kind == _ARRIVE and u != exclude and self.alive[u] and (
                    best is None or (t, u) < best):
                best = (t, u)
        return -1 if best is None else best[1]

    def asked_next(self, same: Callable[[int], bool], limit: int = 256) -> List[int]:
        """
        Return the waiting UAVs whose turns follow the open one, whatever it decides.

        The run of the queue's "ask every waiting UAV" items right after the open turn,
        as long as ``same(uav)`` holds (at most ``limit``): each is asked in this order,
        one turn after the other, if the open turn's UAV answers anything but LOST (a
        decision changes only its own UAV's waiting). Empty when what follows depends on
        the open decision (after an arrival the sweep of the waiting UAVs is still to
        come). Non-blocking; O(length of the run).
        """
        out: List[int] = []
        for kind, u in self._queue:
            if kind == _WAITING and u not in self.waiting:
                continue                # step() skips it
            if kind != _WAITING or u == self._turn or not same(u) or len(out) >= limit:
                break
            out.append(u)
        return out

    # -- stepping ------------------------------------------------------------
    def step(self, horizon: float = math.inf) -> Step:
        """
        Advance to the next thing the driver must handle (non-blocking).

        :param horizon: events later than this (s) are not processed yet (a real-time
            driver passes the mission clock; the default processes everything).
        :raises SimulationStuck: if cells remain but no UAV flies or will fly.
        :raises EngineError: if a turn is still open.

        """
        if self._turn >= 0:
            raise EngineError(f'UAV {self._turn} has not decided yet')
        if self._over is not None:
            return self._over
        while True:
            while self._queue:
                kind, u = self._queue.popleft()
                if kind == _SWEEP:      # then every waiting UAV, in index order
                    if self.waiting:
                        self._queue.extendleft([(_WAITING, w) for w in
                                                sorted(self.waiting, reverse=True)])
                    continue
                if kind == _WAITING and u not in self.waiting:
                    continue
                if kind == _RECHECK and not (self.alive[u] and (u in self.waiting
                                                                or self.done[u])):
                    continue
                self._turn = u
                return Turn(u, self.clock)
            world = self.world
            if world.n_uninspected == 0:
                return self._end(None)
            if self.loss_source is not None:
                for u in sorted({int(v) for v in self.loss_source(self.clock)}):
                    if 0 <= u < self.n and self.alive[u] and not self.done[u]:
                        self._lose(u, self.clock)
            if not self._events:
                if self._in_flight:
                    return self._idle(math.inf, horizon)
                self._stuck()
            if self._events[0][0] > horizon:
                return self._idle(self._events[0][0], horizon)
            now, u, kind = heapq.heappop(self._events)
            self.clock = now
            self.n_events += 1
            if kind == _FAIL:
                if not self.done[u]:    # a UAV already home and landed is not lost
                    self._lose(u, now)
            elif kind == _DETECT:
                return self._detect(u, now)
            elif self.alive[u]:         # the arrival of a UAV lost on the way never happens
                cell = self.target[u]
                self.target[u] = -1
                self.fleet.cell[u] = cell
                defect = world.inspect(cell, u, now)
                self.record.arrived(u, cell, now, defect)
                arrival = Arrival(u, cell, defect, now)
                if world.n_uninspected == 0:
                    return self._end(arrival)
                self._queue.append(_SWEEP_STEP)     # after u, every waiting UAV
                self._turn = u
                return Turn(u, now, arrival)

    def _idle(self, until, horizon):
        # On a real clock nothing happened up to the horizon: the time now is the horizon
        # (a loss found now is lost now, not at the last event).
        if self.flights.real_time and math.isfinite(horizon):
            self.clock = max(self.clock, float(horizon))
        return Idle(until)

    def overdue(self, now: float, factor: float = 2.0, margin: float = 10.0) -> List[int]:
        """
        Return the UAVs of reported legs not reported by ``now`` (s).

        A leg is overdue ``factor`` x its nominal duration + ``margin`` s after it left:
        its report was refused or lost, or the aircraft never got there.
        """
        return sorted(u for u in self._in_flight if now > self.legs[u].t_depart + factor * (
            self.legs[u].t_arrive - self.legs[u].t_depart) + margin)

    def decide(self, uav: int, choice: int, status: Optional[Sequence] = None,
               swap: bool = False) -> Optional[Leg]:
        """
        Take the decision of the UAV whose turn is open (non-blocking).

        :param uav: the UAV (must be the one :meth:`step` asked).
        :param choice: a free network cell, ``WAIT``, ``FINISH`` or ``LOST``.
        :param status: the UAV's (role, zone) after deciding, for the record (None: none).
        :param swap: with a cell, fly via the depot and swap the battery first even if it
            would last (a planned swap; ignored at the depot and for a landed UAV).
        :returns: the committed Leg (a cell, or home for FINISH), or None.
        :raises WorldRuleError: if the cell is not free (or the battery would run empty).
        :raises ConfigError: if the cell is beyond the battery's range from the depot.

        """
        if uav != self._turn:
            raise EngineError(f'UAV {uav} decided, but the open turn is that of UAV {self._turn}')
        now = self.clock
        choice = int(choice)
        plan = None
        if choice >= 0:     # checked before anything changes: a refused decision leaves no trace
            plan = self._plan(uav, choice, swap)
            self.world.reserve(choice, uav)
        elif choice not in (WAIT, FINISH, LOST):
            raise WorldRuleError(f'UAV {uav} answered {choice}, not a cell, WAIT, FINISH or LOST')
        self._turn = -1
        self.record.decisions += 1
        self.record.status(uav, now, status)
        if choice == LOST:
            if self.alive[uav]:
                self._lose(uav, now)
            return None
        if choice == WAIT:
            self.waiting.add(uav)
            return None
        self.waiting.discard(uav)
        if choice == FINISH:
            return None if self.done[uav] else self._finish(uav, now)
        return self._fly(uav, choice, now, plan)

    def _here(self, uav):
        """Return (x, y) m of ``uav``: its cell, or its pad."""
        c = self.fleet.cell[uav]
        return self.pad_xy[uav] if c < 0 else self.map.xy[c]

    def _plan(self, uav, cell, swap=False):
        """
        Return the flight to ``cell`` (changes nothing).

        ``(via pad, distance m, J left, path, t_depart s, J hovered, s paused on the pad,
        the pad's path index)``: the battery rule with the airspace's hold (hovering in
        place, charged; on the pad, free) and climbs (flown, charged).
        """
        if cell >= self._n_cells:
            raise WorldRuleError(f'UAV {uav} chose cell {cell}, which is off the map')
        if not self.world.is_free(cell):
            self.world.reserve(cell, uav)     # raises, saying why
        landed = self.done[uav] or self.fleet.cell[uav] < 0   # on its pad: no hover drain
        start = max(self.clock, self.home_at[uav]) if self.done[uav] else self.clock
        # a landed UAV re-tasked (after a loss) leaves from its pad with a fresh battery
        left = self.energy_model.capacity if self.done[uav] else self.energy[uav]
        swap = bool(swap) and not self.done[uav] and self.fleet.cell[uav] >= 0
        return plan_flight(self.energy_model, self._rule, self.airspace, uav, self._here(uav),
                           self.pad_xy[uav], self.map.xy[cell], start, left, landed, swap)

    def record_status(self, uav: int, status: Optional[Sequence]) -> None:
        """Record ``uav``'s (role, zone) now (after a LossDetected step); None: no roles."""
        self.record.status(uav, self.clock, status)

    def lose(self, uav: int) -> None:
        """``uav`` is found lost now (the engine's clock): it stops dead (non-blocking)."""
        if self.alive[uav] and not self.done[uav]:
            self._lose(uav, self.clock)

    def report_arrival(self, uav: int, cell: int, time: float,
                       position: Optional[Sequence[float]] = None) -> float:
        """
        Take an aircraft's report that ``uav`` reached ``cell`` at ``time`` (s).

        Only with reported flights. A report earlier than an event already processed
        counts at the engine's clock (the record never goes back in time).

        :param position: the reported (x, y) (m), checked against the cell if given.
        :returns: the arrival time recorded (s).
        :raises FlightReportError: if the report does not fit the UAV's leg.

        """
        from .flights import FlightReportError
        leg = self.legs[uav] if 0 <= uav < self.n else None
        if uav not in self._in_flight or leg is None:
            raise FlightReportError(f'UAV {uav} has no reported flight under way')
        if int(cell) != leg.cell:
            raise FlightReportError(f'UAV {uav} reported cell {cell}, but it flies to '
                                    f'{leg.cell}')
        t = max(self.flights.check_report(leg, time, position, self.map.xy[leg.cell]),
                self.clock)
        self._in_flight.discard(uav)
        heapq.heappush(self._events, (t, uav, _ARRIVE))
        return t

    def result(self, planner: str, *, severity: str = '', planning_time: float = 0.0,
               decision_time: float = 0.0, wall_time: float = 0.0):
        """Return the MissionResult of the mission so far (every defect listed)."""
        return self.record.result(planner=planner, config=self.config, severity=severity,
                                  defect_cells=self.defect_cells, planning_time=planning_time,
                                  decision_time=decision_time, wall_time=wall_time)

    # -- events --------------------------------------------------------------
    def _fly(self, uav, cell, now, plan):
        em = self.energy_model
        via_depot, dist, energy, path, leave, hover, pause, pause_at = plan    # _plan()
        relaunch = self.done[uav]
        if relaunch:
            self.done[uav] = False
        self.energy[uav] = energy
        extra = self.airspace.model.extra_s(path, em.speed)    # climbs, take-off, landing
        t_arrive = leave + em.flight_time(dist) + extra + pause + em.dwell
        leg = Leg(uav, cell, dist, em.energy(dist) + em.rate * (em.dwell + extra) + hover, leave,
                  t_arrive, energy, via_depot, relaunch, path=_points(path), hover=hover,
                  pause=pause, pause_at=pause_at)
        self.airspace.commit(uav, path, self.clock, leave, em.speed, pause=pause,
                             pause_at=pause_at)
        self.record.flew(uav, leg)
        self.target[uav] = cell
        self.fleet.cell[uav] = cell     # in flight: known by where it is going
        self.legs[uav] = leg
        arrival = self.flights.arrival(leg)
        if arrival is None:
            self._in_flight.add(uav)
        else:
            heapq.heappush(self._events, (arrival, uav, _ARRIVE))
        return leg

    def _finish(self, uav, now):
        em = self.energy_model
        here, pad = self._here(uav), self.pad_xy[uav]
        path, leave = self.airspace.plan(uav, [here, pad], now, em.speed, home=True)
        dist = float(np.hypot(*(here - pad))) + float(np.abs(np.diff(path[:, 2])).sum())
        hover = 0.0 if self.fleet.cell[uav] < 0 else em.rate * (leave - now)
        extra = self.airspace.model.extra_s(path, em.speed)    # climbs and the landing
        self.home_at[uav] = leave + em.flight_time(dist) + extra
        self.airspace.commit(uav, path, now, leave, em.speed, home=True)
        self.fleet.cell[uav] = -1
        self.done[uav] = True
        self.waiting.discard(uav)
        self.energy[uav] -= hover + em.energy(dist) + em.rate * extra  # left on landing
        if self.energy[uav] < -1e-6:
            raise WorldRuleError(f'UAV {uav} battery would run empty on its way home holding '
                                 f'for the airspace ({hover:.1f} J hovered): raise '
                                 'separation_reserve')
        leg = Leg(uav, -1, dist, 0.0, leave, self.home_at[uav], self.energy[uav], home=True,
                  path=_points(path), hover=hover)
        self.record.flew(uav, leg)
        self.legs[uav] = leg
        return leg

    def _lose(self, uav, now):
        # The UAV stops dead: the unflown part of its leg is not counted.
        self.alive[uav] = False
        self.done[uav] = True
        self.waiting.discard(uav)
        self._in_flight.discard(uav)
        self.airspace.clear(uav)        # it no longer flies
        leg = self.legs[uav]
        unflown = 0.0
        if self.target[uav] >= 0 and leg.t_arrive > leg.t_depart:
            unflown = leg.distance * (leg.t_arrive - now) / (leg.t_arrive - leg.t_depart)
            # lost before it left (a relaunch waits for its flight home) or after its
            # nominal arrival (a reported leg running late): never more than the leg
            unflown = min(leg.distance, max(0.0, unflown))
        self.unflown[uav] = unflown
        self.record.lost(uav, now, unflown)
        heapq.heappush(self._events, (now + self.loss_detection_delay, uav, _DETECT))

    def _detect(self, uav, now):
        # The fleet learns of the loss: the reservation is given back; the waiting and
        # landed UAVs are asked again (they may now have work).
        released = self.target[uav]
        if released >= 0:
            self.world.release(released, uav)
            self.target[uav] = -1
        self._queue.extend((_RECHECK, w) for w in range(self.n))
        return LossDetected(uav, now, released)

    def _end(self, arrival):
        # No flight of a live UAV is pending: each targets an uninspected cell.
        now = self.record.makespan
        returns = [self._finish(u, now) for u in range(self.n) if not self.done[u]]
        self._over = MissionOver(now, arrival, returns)
        return self._over

    def _stuck(self):
        left = self.world.n_uninspected
        if not any(self.alive):
            raise SimulationStuck(f'every UAV was lost with {left} cells uninspected')
        if self.waiting:
            raise SimulationStuck(f'{left} cells left, UAVs {sorted(self.waiting)} wait and '
                                  'none flies')
        raise SimulationStuck(f'every UAV finished with {left} cells uninspected')


def _points(path):
    """Return a 3-D path as a tuple of (x, y, z) float triples (m)."""
    return tuple((float(x), float(y), float(z)) for x, y, z in path)
