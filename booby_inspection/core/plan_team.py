"""
A replica's copy of a plan policy (minmax): every UAV's plan, kept in step by the log (ROS-free).

Every replica holds the whole policy, restored from central control's published
plan (:mod:`.published_plan`), and tells it what the in-process simulator tells it,
in the same order, from the log alone: each arrival (``on_inspected``), each loss
the fleet learns of (``on_uav_lost``: the re-balancing runs in every replica) and
each UAV's choice. A UAV that decides here (a *decider*) chooses with the policy
at its turn; the choice of any other UAV is *followed*: when its logged decision is
applied the policy chooses for it here too, and the choice must be the logged one
(target and planned swap), or this replica has diverged. So every replica's copy of
every UAV's plan state stays the same, checked at every decision, with no shared
memory. A decider's choice the fleet never took (its turn was closed unanswered:
the UAV was lost) is undone, as the in-process twin of that UAV never chose.
"""

from typing import Callable, Dict, FrozenSet, Iterable, Optional, Tuple

from .policy import PlanPolicy


class PlanTeam:
    """
    The plan policy of one replica; see the module docstring. Non-blocking.

    :param policy: the restored :class:`~.policy.PlanPolicy` (its ``ctx`` is the
        replica's: world, fleet).
    :param deciders: the UAVs whose turns this replica answers.
    :param clock: callable returning the mission time (s) of the entry being applied.

    """

    board = None        # no booby board: a plan policy makes no board ops

    def __init__(self, policy: PlanPolicy, deciders: Iterable[int],
                 clock: Callable[[], float]) -> None:
        self.policy = policy
        self.deciders = frozenset(deciders)
        self.clock = clock
        # decider -> its state before its open choice
        self._undo: Dict[int, Tuple[int, FrozenSet[int]]] = {}

    def on_inspected(self, uav: int, cell: int, defect: bool) -> None:
        """Tell the policy of ``uav``'s inspection (every replica, every UAV)."""
        self.policy.on_inspected(uav, cell, defect, self.clock())

    def decide(self, uav: int) -> Tuple[int, bool]:
        """Return ``uav``'s choice now: (target cell, WAIT or FINISH; planned swap first)."""
        self._undo[uav] = self.policy.uav_state(uav)
        target = int(self.policy.decide(uav, self.clock()))
        return target, target >= 0 and bool(self.policy.swap_first(uav))

    def taken(self, uav: int) -> None:
        """Decider ``uav``'s choice is in the log: it stays."""
        self._undo.pop(uav, None)

    def unanswered(self, uav: int) -> None:
        """Decider ``uav``'s turn was closed without its choice: undo the choice, if made."""
        state = self._undo.pop(uav, None)
        if state is not None:
            self.policy.set_uav_state(uav, state)

    def follow(self, uav: int, target: int, swap: bool) -> Optional[str]:
        """
        Choose for non-decider ``uav`` as its logged decision did; return why not, or None.

        On a mismatch the policy keeps its own choice (the replica has diverged).
        """
        mine = self.decide(uav)
        self.taken(uav)
        if mine != (int(target), bool(swap)):
            return (f'the policy here chooses {mine[0]} (swap {mine[1]}) for UAV {uav}, '
                    f'the log holds {target} (swap {bool(swap)})')
        return None

    def uav_lost(self, uav: int) -> None:
        """Re-plan: the fleet learns ``uav`` is lost (every replica alike)."""
        self.unanswered(uav)
        self.policy.on_uav_lost(uav, self.clock())

    def status(self, uav: int) -> Optional[Tuple[str, int]]:
        """Return ``uav``'s (role, zone): None (a plan policy has no roles)."""
        return self.policy.status(uav)

    def mode(self, uav: int) -> str:
        """Return ``uav``'s next-location mode: 'default' (minmax's search is in its plan)."""
        return 'default'
