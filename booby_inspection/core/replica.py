"""
A node's replica of the mission, kept in step by applying the mission log (ROS-free).

Every ROS node but the world keeps one :class:`MissionReplica` and applies the
log's entries (:mod:`.mission_log`) in ``seq`` order, so all reach the same state:

- the world record (inspected and reserved cells; what a cell held is learnt from
  the log) and the fleet's positions, which the booby agents read;
- with a zoning, the booby board and agents (:class:`~.planners.booby.BoobyTeam`),
  set up from central control's initial assignment; with a published plan instead
  (:mod:`.published_plan`, minmax), the whole plan policy
  (:class:`~.plan_team.PlanTeam`), whose choices for the UAVs that do not decide
  here are followed and checked; a uav node runs the agents of its own UAVs
  (``deciders``, one or several) and answers their turns with :meth:`decide`;
- with ``record=True``, a :class:`~.record.MissionRecord` (the metrics node).
"""

from dataclasses import dataclass
import time
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, TYPE_CHECKING, Union

import numpy as np

from .ahead import AheadAnswers
from .energy import EnergyModel
from .mission_log import Entry, leg_from_dict, LOST_STATUS
from .plan_team import PlanTeam
from .planners.booby import BoobyParams, BoobyTeam
from .planners.booby_board import Checkpoint, MissionBoard
from .policy import FINISH, FleetView, MissionContext
from .record import MissionRecord
from .separation import planning_energy, SeparationModel
from .simulator import planner_rng
from .world import World
from .zoning import Zoning

if TYPE_CHECKING:       # annotations only
    from .config import MissionConfig
    from .pipe_map import PipeMap
    from .result import MissionResult


NO_ROLES = ('none', -1)      # the (role, zone) shown for a planner without roles


class ReplicaError(RuntimeError):
    """A log entry this replica cannot apply: it has diverged from the world."""


def mission_context(pipe_map: 'PipeMap', config: 'MissionConfig', n_uavs: int) -> MissionContext:
    """
    Return a planner's MissionContext of a mission, as the engine gives it in-process.

    A fresh world and fleet (nothing inspected, every UAV at the depot); the rng is the
    planner's stream of ``config.seed`` (:func:`~.simulator.planner_rng`).
    """
    from .pads import mission_pads
    depot = (int(config.depot[0]), int(config.depot[1]))
    depot_xy = pipe_map.cell_to_xy(*depot)
    offset = float(np.max(np.hypot(*(mission_pads(pipe_map, depot_xy, int(n_uavs), config)
                                     - depot_xy).T)))
    return MissionContext(map=pipe_map, world=World(pipe_map, np.zeros(pipe_map.n_cells,
                                                                       dtype=bool)),
                          depot=depot, depot_xy=pipe_map.cell_to_xy(*depot),
                          energy=planning_energy(config, offset), n_uavs=int(n_uavs),
                          rng=planner_rng(config.seed), config=config,
                          fleet=FleetView(pipe_map, depot, int(n_uavs)))


@dataclass
class Decision:
    """
    A decider's answer to its turn.

    :ivar uav: the UAV index.
    :ivar turn: the seq of its turn entry.
    :ivar target: a free cell, WAIT (-1) or FINISH (-2).
    :ivar ops: the board operations the decision made, in order.
    :ivar status: its (role, zone) after deciding (None: a planner without roles).
    :ivar decide_s: wall s it took (the turn's arrival and the decision).
    :ivar swap: a planned battery swap at the depot on the way to ``target``.

    """

    uav: int
    turn: int
    target: int
    ops: List[List[Any]]
    status: Optional[Tuple[str, int]]
    decide_s: float
    swap: bool = False

    def fields(self) -> Dict[str, Any]:
        """Return the fields of its ``decision`` payload, but the UAV's name."""
        return {'turn': self.turn, 'target': self.target, 'ops': self.ops,
                'status': None if self.status is None else list(self.status),
                'decide_s': self.decide_s, 'swap': self.swap}


class MissionReplica:
    """
    A mission replica; see the module docstring.

    :param pipe_map: the PipeMap.
    :param config: the MissionConfig (its depot must be concrete).
    :param n_uavs: fleet size U.
    :param uav_names: the fleet's names (for the record; default cf1..cfU).
    :param zoning: the Zoning, to keep the booby board (None: no board).
    :param assignment: central control's initial [(uav, role, zone)] (with ``zoning``).
    :param plan: central control's checked plan fields (:mod:`.published_plan`): the
        replica then keeps that plan policy instead of a booby board.
    :param deciders: the UAVs whose turns this replica answers.
    :param record: keep a MissionRecord of tours and detections.
    :param roles: the planner has roles (booby): the record notes a lost UAV's role as
        LOST_STATUS; without (minmax) as nothing, as in-process.
    :raises PlanError: if ``plan``'s parameters are not its planner's.

    """

    def __init__(self, pipe_map: 'PipeMap', config: 'MissionConfig', n_uavs: int, *,
                 uav_names: Optional[Sequence[str]] = None, zoning: Optional[Zoning] = None,
                 assignment: Optional[Sequence[Tuple[int, str, int]]] = None,
                 plan: Optional[Mapping[str, Any]] = None, deciders: Sequence[int] = (),
                 record: bool = False, roles: bool = True) -> None:
        self.map = pipe_map
        self.roles = bool(roles)
        self.config = config
        self.n = int(n_uavs)
        self.ctx = mission_context(pipe_map, config, self.n)
        self.world, self.fleet, depot = self.ctx.world, self.ctx.fleet, self.ctx.depot
        self.deciders = frozenset(int(u) for u in deciders)
        self.clock = 0.0                # s, the time of the last entry that has one
        self.team: Union[PlanTeam, BoobyTeam, None] = None
        if plan is not None:
            from .published_plan import restore_policy
            self.team = PlanTeam(restore_policy(self.ctx, plan), self.deciders,
                                 lambda: self.clock)
        elif zoning is not None:
            if assignment is None:
                raise TypeError('a replica with a zoning needs the initial assignment')
            self.team = BoobyTeam(self.ctx, zoning, BoobyParams.from_config(config),
                                  assignment, self.deciders)
        names = list(uav_names) if uav_names else [f'cf{i + 1}' for i in range(self.n)]
        self.record = None
        if record:      # flown energy, the pads and the separation as the engine's record
            from .pads import mission_pads
            pads = mission_pads(pipe_map, self.ctx.depot_xy, self.n, config)
            self.record = MissionRecord(pipe_map, depot, EnergyModel.from_config(config), names,
                                        pads, SeparationModel.from_config(config))
        self.decide_s = 0.0             # s, the UAVs' own decision time (decision entries)
        self.last_turn = (-1, -1)       # (seq, uav) of the last turn entry
        self.turn_time = 0.0            # s, its time
        self.ended = False
        # decider -> (turn seq, board log mark, wall t0)
        self._open: Dict[int, Tuple[int, int, float]] = {}
        # decider -> (turn seq, target, swap) not yet in the log
        self._decided: Dict[int, Tuple[int, int, bool]] = {}
        # decider -> its board before its open turn (several deciders)
        self._checkpoint: Dict[int, Checkpoint] = {}
        self.ahead = AheadAnswers(self)  # turns of its deciders answered ahead (booby)

    @property
    def booby(self) -> Optional[BoobyTeam]:
        """Return the booby team (None without a zoning, or with a plan)."""
        return self.team if isinstance(self.team, BoobyTeam) else None

    @property
    def board(self) -> Optional[MissionBoard]:
        """Return the booby MissionBoard (None without a zoning, or with a plan)."""
        return self.team.board if self.team is not None else None

    def _team(self) -> Union[PlanTeam, BoobyTeam]:
        """Return the planner's team; ReplicaError if this replica keeps none."""
        if self.team is None:
            raise ReplicaError('this replica keeps no planner (neither a zoning nor a plan)')
        return self.team

    def apply(self, entry: Entry) -> bool:
        """
        Apply one log entry (the next in ``seq`` order).

        :returns: whether the fleet's roles may have changed (a decision with a role
            op, or a loss).
        :raises ReplicaError: if the entry contradicts this replica (or cannot be applied:
            the replica may then be partly updated, and has diverged).

        """
        try:
            return self._apply(entry)
        except ReplicaError:
            raise
        except (KeyError, TypeError, ValueError, IndexError, RuntimeError) as exc:
            raise ReplicaError(f'{entry.get("kind")} entry {entry.get("seq")}: '
                               f'{type(exc).__name__}: {exc}') from None

    def _apply(self, entry: Entry) -> bool:
        kind = entry['kind']
        if 't' in entry:
            self.clock = float(entry['t'])
        answered = self.ahead.follow(entry)     # a foreseen turn keeps its answer
        if not answered:
            self._undo_point(kind, entry.get('uav'))
        if kind == 'turn':      # the turn is known even if its arrival cannot be applied
            uav = int(entry['uav'])
            self.last_turn = (int(entry['seq']), uav)
            self.turn_time = float(entry['t'])
            if uav in self.deciders and not answered:
                self._open[uav] = (int(entry['seq']), len(self.board.log) if self.board else 0,
                                   time.perf_counter())
        arrival = entry.get('arrival')
        if arrival:
            self._arrive(int(arrival['uav']), int(arrival['cell']), bool(arrival['defect']),
                         float(entry['t']))
        if kind == 'decision':
            return self._decision(entry)
        if kind == 'gone':
            uav = int(entry['uav'])
            self._open.pop(uav, None)
            if self._decided.pop(uav, None) is not None and isinstance(self.team, PlanTeam):
                self.team.unanswered(uav)       # its choice was never taken
            if self.record is not None:
                self.record.decisions += 1     # the turn the lost UAV never answered
        elif kind == 'lost':
            self._lost(entry)
            return True
        elif kind == 'end':
            self._end(entry)
        return False

    def _undo_point(self, kind: str, uav: Optional[int]) -> None:
        """
        Keep, or go back to, a decider's board from before its turn (several deciders).

        A decider's agent posts board ops from its turn's arrival on; with other deciders
        sharing this board, a decision the world never took (the UAV was given up on:
        ``gone`` or ``lost`` next) must not stay on it. Taken before the turn entry's
        arrival; dropped when its decision is in the log.
        """
        if self.board is None or len(self.deciders) < 2 or uav not in self.deciders:
            return
        if kind == 'turn':
            self._checkpoint[uav] = self.board.checkpoint()
        elif kind == 'decision':
            self._checkpoint.pop(uav, None)
        elif kind in ('gone', 'lost') and uav in self._checkpoint:
            self.board.restore(self._checkpoint.pop(uav))    # its decision never counted

    def decide(self, uav: int) -> Decision:
        """
        Answer decider ``uav``'s open turn (its arrival was applied with the turn entry).

        :raises ReplicaError: if ``uav`` has no open turn here, or its agent cannot decide
            on this replica (it has diverged).

        """
        if uav not in self._open:
            raise ReplicaError(f'UAV {uav} has no open turn in this replica')
        turn, mark, t0 = self._open.pop(uav)
        team = self._team()
        ops: List[List[Any]] = []
        try:
            if isinstance(team, PlanTeam):      # a plan policy
                target, swap = team.decide(uav)
            else:
                target, swap = int(team.decide(uav)), False
                ops = [list(op) for op in team.board.log[mark:] if op[0] != 'inspected']
        except (KeyError, TypeError, ValueError, IndexError, RuntimeError) as exc:
            raise ReplicaError(f'UAV {uav} cannot decide on this replica: '
                               f'{type(exc).__name__}: {exc}') from None
        self._decided[uav] = (turn, target, swap)
        return Decision(uav, turn, target, ops, team.status(uav), time.perf_counter() - t0, swap)

    def answer_ahead(self, mates: Sequence[int], after: int) -> List[Decision]:
        """
        Answer the turns the world will open next for deciders ``mates`` (:mod:`.ahead`).

        :param mates: a prefix of the ``then`` of turn entry ``after``, just answered WAIT.
        :returns: their Decisions (WAITs), in order; they count as taken at their turns.
        :raises ReplicaError: if an agent cannot decide on this replica (it has diverged).
        """
        return self.ahead.answer(mates, after)

    def answered(self, uav: int, turn: int) -> bool:
        """Whether decider ``uav``'s turn ``turn`` is answered here, not yet in the log."""
        return self._decided.get(uav, (None,))[0] == turn

    def status(self, uav: int) -> Tuple[str, int]:
        """Return ``uav``'s (role, zone) as its agent here knows it (NO_ROLES: no roles)."""
        return self._team().status(uav) or NO_ROLES

    def mode(self, uav: int) -> str:
        """Return decider ``uav``'s next-location mode, 'ars' or 'default'."""
        return self._team().mode(uav)

    # -- entries -------------------------------------------------------------
    def _arrive(self, uav: int, cell: int, defect: bool, t: float) -> None:
        self.fleet.cell[uav] = cell
        self.world.inspect(cell, uav, t)
        if self.team is not None:
            self.team.on_inspected(uav, cell, defect)
        if self.record is not None:
            self.record.arrived(uav, cell, t, defect)

    def _decision(self, entry: Entry) -> bool:
        uav, target = int(entry['uav']), int(entry['target'])
        ops, swap = entry['ops'], bool(entry.get('swap', False))
        broken: List[str] = []
        team = self.team
        if uav in self.deciders:
            if self._decided.pop(uav, None) != (entry['turn'], target, swap):
                raise ReplicaError(f'the log holds a decision of UAV {uav} for turn '
                                   f'{entry["turn"]} that this replica did not take')
            if isinstance(team, PlanTeam):
                team.taken(uav)
        elif isinstance(team, PlanTeam):
            reason = team.follow(uav, target, swap)
            if reason:
                broken.append(reason)
        elif team is not None:
            for op in ops:
                try:
                    team.board.apply(tuple(op))
                except (ValueError, KeyError, IndexError, TypeError) as exc:
                    broken.append(f'{op}: {exc}')
        if target >= 0:
            self.world.reserve(target, uav)
            self.fleet.cell[uav] = target
        elif target == FINISH:
            self.fleet.cell[uav] = -1
        if self.record is not None:
            self.record.decisions += 1
            self.record.status(uav, self.turn_time, entry['status'])
            if entry.get('flight'):
                self.record.flew(uav, leg_from_dict(uav, entry['flight']))
        self.decide_s += float(entry['decide_s'])
        if broken:
            raise ReplicaError(f'accepted decision {entry["seq"]} breaks the '
                               f'{"board" if self.board is not None else "plan"}: '
                               f'{"; ".join(broken)}')
        return any(op[0] == 'role' for op in ops)

    def _lost(self, entry: Entry) -> None:
        uav, t = int(entry['uav']), float(entry['t'])
        cell = int(entry.get('released', -1))
        if cell >= 0 and self.world.reserved_by[cell] == uav:
            self.world.release(cell, uav)
        self._open.pop(uav, None)
        self._decided.pop(uav, None)
        if self.team is not None:
            self.team.uav_lost(uav)
        if self.record is not None:
            self.record.lost(uav, float(entry['lost_at']), float(entry['unflown']))
            self.record.status(uav, t, LOST_STATUS if self.roles else None)

    def _end(self, entry: Entry) -> None:
        self.ended = True
        if self.record is None:
            return
        for uav, lost_at, unflown in entry.get('lost') or []:
            self.record.lost(int(uav), float(lost_at), float(unflown))   # not yet detected
        for uav, flight in entry.get('returns') or []:
            self.record.flew(int(uav), leg_from_dict(int(uav), flight))

    def result(self, planner: str, *, planning_time: float = 0.0, wall_time: float = 0.0,
               severity: Optional[str] = None) -> 'MissionResult':
        """
        Return the MissionResult of the record (the defects found).

        :raises ReplicaError: if this replica keeps no record (``record=False``).
        """
        if self.record is None:
            raise ReplicaError('this replica keeps no record (record=False)')
        return self.record.result(planner=planner, config=self.config,
                                  severity=self.config.severity if severity is None
                                  else severity, planning_time=planning_time,
                                  decision_time=self.decide_s, wall_time=wall_time)
