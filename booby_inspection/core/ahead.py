"""
Turns a replica answers ahead of their entries: one round trip for a run of waiting UAVs (no ROS).

After every arrival the engine asks every waiting UAV again, in index order
(:mod:`.engine`); in a large fleet most turns are these, and most are answered WAIT
(default map, U = 64: 111,783 of 123,160 decisions). When a turn entry names in
``then`` the UAVs of the same uav process asked right after it
(:meth:`~.engine.MissionEngine.asked_next`), that process may answer their turns
together with the open one, in one message: each is decided on the replica exactly as
it will be at its own turn, because every turn before it in the run is this process's
own and is answered WAIT, which changes nothing the next decision reads but the board
ops of its agent (on this replica's board already).

Rules (:class:`AheadAnswers`):

- a run goes on while the answers are plain WAITs (no zone claim: central control
  judges those first); the first other answer is undone at once (its agent and the
  board as they were) and that UAV decides at its own turn;
- while a run is pending, every entry must be the one foreseen: the decision of the
  turn before, then the foreseen UAV's turn at ``seq + 2`` with no arrival. Anything
  else (a ``gone``, another UAV's turn) undoes every answer not reached yet, agents and
  board, and those UAVs decide at their own turns;
- a foreseen turn entry is not opened again: its answer stands (the world takes it
  from the run, or asks for it again and gets the same answer).
"""

import time
from typing import Any, Dict, List, Sequence, Tuple, TYPE_CHECKING

from .planners.booby_board import plain_wait

if TYPE_CHECKING:       # annotations only: replica.py imports this module
    from .planners.booby import AgentState, BoobyTeam
    from .replica import Decision, MissionReplica


class AheadAnswers:
    """
    The turns of one :class:`~.replica.MissionReplica`'s deciders answered ahead.

    Part of the replica (it reads and writes the replica's open turns, its decisions not
    yet in the log and its board checkpoints); booby only (a shared board, several
    deciders). Non-blocking.
    """

    def __init__(self, replica: 'MissionReplica') -> None:
        self.replica = replica
        # uav -> (its turn seq, agent state)
        self.pending: Dict[int, Tuple[int, Tuple['AgentState', Any]]] = {}

    def _team(self) -> 'BoobyTeam':
        """Return the replica's booby team (answers ahead are booby's: :meth:`can_answer`)."""
        team = self.replica.booby
        assert team is not None, 'only a booby replica answers ahead'
        return team

    def answer(self, mates: Sequence[int], after: int) -> List['Decision']:
        """
        Answer the turns of ``mates``, foreseen at seq ``after + 2``, ``after + 4``...

        :param mates: the deciders the turn entry ``after`` names in ``then`` (a prefix).
        :param after: the seq of the open turn just answered WAIT.
        :returns: the Decisions, every one a WAIT without a zone claim (may be empty).

        """
        r = self.replica
        out: List['Decision'] = []
        for i, uav in enumerate(mates, 1):
            if not self.can_answer(uav):
                break
            team = self._team()
            turn = after + 2 * i
            self.pending[uav] = (turn, team.agent_state(uav))
            r._checkpoint[uav] = team.board.checkpoint()
            r._open[uav] = (turn, len(team.board.log), time.perf_counter())
            decision = r.decide(uav)
            if not plain_wait(decision.target, decision.ops):
                self._undo([uav])
                break
            out.append(decision)
        return out

    def can_answer(self, uav: int) -> bool:
        """Whether decider ``uav`` may be answered ahead (nothing of it is open here)."""
        r = self.replica
        return (r.board is not None and len(r.deciders) >= 2 and uav in r.deciders
                and uav not in r._open and uav not in r._decided and uav not in self.pending)

    def follow(self, entry: Dict[str, Any]) -> bool:
        """
        Check the next entry against the pending run (before it is applied).

        :returns: whether it is a foreseen turn, answered already (not to be opened).
        """
        if not self.pending:
            return False
        seq, kind = int(entry['seq']), entry['kind']
        turn, uav = min((t, u) for u, (t, _) in self.pending.items())
        if seq < turn - 1 or (seq == turn - 1 and kind == 'decision'):
            return False
        if seq == turn and kind == 'turn' and int(entry['uav']) == uav and \
                not entry.get('arrival'):
            del self.pending[uav]
            return True
        self._undo(list(self.pending))
        return False

    def _undo(self, uavs: Sequence[int]) -> None:
        """Put the agents of ``uavs`` and the board back as they were before their answers."""
        r = self.replica
        team = self._team()
        first = min(uavs, key=lambda u: self.pending[u][0])
        team.board.restore(r._checkpoint[first])
        for uav in uavs:
            _, state = self.pending.pop(uav)
            team.set_agent_state(uav, state)
            for held in (r._checkpoint, r._open, r._decided):
                held.pop(uav, None)
