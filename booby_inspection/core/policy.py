"""
The one planner interface every planner plugs into (online policies and offline plans).

The simulator calls, for UAV ``u`` (over ROS, each ``uav`` node's replica calls the
same, :mod:`.replica`):

- ``reset(ctx)`` once before t = 0 (initialisation: zoning, plan optimisation...);
- ``decide(u, now)`` whenever ``u`` is idle: it returns the next target network
  cell (which must be free: uninspected and unreserved), ``WAIT`` (ask again at
  the next event), ``FINISH`` (fly back to the depot and land) or ``LOST`` (the UAV
  is gone: it does not answer any more; the simulator treats it as lost at ``now``);
- ``swap_first(u)`` right after ``decide`` chose a cell: True asks for a planned
  battery swap at the depot on the way there (default False: the UAV swaps only
  when it must);
- ``on_inspected(u, cell, defect, now)`` right after ``u`` inspected ``cell``;
- ``status(u)`` for reports: ``(role, zone)`` or None.

Offline planners (ACO, PSO) compute per-UAV cell sequences in ``reset`` and fly
them through :class:`PlanPolicy`, so their plans obey the same world rules and
are scored by the same metrics as the online ones.
"""

from dataclasses import dataclass
from typing import FrozenSet, Iterable, List, Optional, Protocol, Sequence, Set, Tuple, Type, \
    TYPE_CHECKING

import numpy as np

from .arrays import FloatArray

if TYPE_CHECKING:       # annotations only: those modules import this one
    from .config import MissionConfig
    from .energy import EnergyModel
    from .pipe_map import PipeMap
    from .world import World

WAIT = -1
FINISH = -2
LOST = -3    # a decide() result: the UAV is gone (found dead when asked, e.g. over ROS)


@dataclass
class MissionContext:
    """
    What a planner may know: the map, the world record, the depot, the fleet, a seeded rng.

    :ivar map: the PipeMap.
    :ivar world: the World record (inspected/reserved; defects stay hidden).
    :ivar depot: grid (row, col) of the depot.
    :ivar depot_xy: metric (x, y) of the depot (m).
    :ivar energy: the EnergyModel.
    :ivar n_uavs: fleet size U.
    :ivar rng: numpy Generator reserved for the planner (seeded from the mission seed).
    :ivar config: the MissionConfig.
    :ivar fleet: the fleet positions (see :class:`FleetView`).

    """

    map: 'PipeMap'  # noqa: A003
    world: 'World'
    depot: Tuple[int, int]
    depot_xy: FloatArray
    energy: 'EnergyModel'
    n_uavs: int
    rng: np.random.Generator
    config: 'MissionConfig'
    fleet: 'FleetView'


class FleetView:
    """Current positions of the UAVs: a network cell, or the depot (cell -1)."""

    def __init__(self, pipe_map: 'PipeMap', depot: Sequence[int], n_uavs: int) -> None:
        self._map = pipe_map
        self._depot = (int(depot[0]), int(depot[1]))
        self.cell = np.full(n_uavs, -1, dtype=np.int64)

    def grid(self, uav: int) -> Tuple[int, int]:
        """Grid (row, col) of ``uav``'s position."""
        c = self.cell[uav]
        if c < 0:
            return self._depot
        r, col = self._map.cells[c]
        return int(r), int(col)

    def xy(self, uav: int) -> FloatArray:
        """Metric (x, y) of ``uav``'s position (m)."""
        c = self.cell[uav]
        if c < 0:
            return self._map.cell_to_xy(*self._depot)
        here: FloatArray = self._map.xy[c]
        return here


class Planner(Protocol):
    """What the simulator and the replicas call on a planner (see the module docstring)."""

    name: str

    def reset(self, ctx: MissionContext) -> None:
        """Initialise for a mission (called once, before t = 0)."""

    def decide(self, uav: int, now: float) -> int:
        """Return the next target cell for idle ``uav`` at ``now`` (s), WAIT, FINISH or LOST."""

    def swap_first(self, uav: int) -> bool:
        """Whether ``uav`` swaps its battery at the depot before the cell it just chose."""

    def on_inspected(self, uav: int, cell: int, defect: bool, now: float) -> None:
        """Feedback after ``uav`` inspected ``cell`` at ``now`` (s)."""

    def on_uav_lost(self, uav: int, now: float) -> None:
        """Handle the fleet learning at ``now`` (s) that ``uav`` is lost."""

    def status(self, uav: int) -> Optional[Tuple[str, int]]:
        """``(role, zone)`` of ``uav`` for reports, or None."""


class Policy:
    """Base class of planners (a :class:`Planner`); see the module docstring for the calls."""

    name = 'policy'
    ctx: MissionContext

    def reset(self, ctx: MissionContext) -> None:
        """Initialise for a mission (called once, before t = 0)."""
        self.ctx = ctx

    def decide(self, uav: int, now: float) -> int:
        """Return the next target cell for idle ``uav`` at time ``now`` (s), or WAIT / FINISH."""
        raise NotImplementedError

    def swap_first(self, uav: int) -> bool:
        """Whether ``uav`` swaps its battery at the depot before the cell it just chose."""
        return False

    def on_inspected(self, uav: int, cell: int, defect: bool, now: float) -> None:
        """Feedback after ``uav`` inspected ``cell`` at ``now`` (s); ``defect`` is what it saw."""

    def on_uav_lost(self, uav: int, now: float) -> None:
        """
        Handle the fleet learning at ``now`` (s) that ``uav`` is lost.

        The simulator has already released the UAV's reserved cell; planners give
        back whatever else the UAV held (roles, zones, requests, planned cells).
        """

    def status(self, uav: int) -> Optional[Tuple[str, int]]:
        """``(role, zone)`` of ``uav`` for reports, or None when the planner has no roles."""
        return None


class PlanPolicy(Policy):
    """
    Fly fixed per-UAV cell sequences (an offline plan) under the world rules.

    Cells already inspected are skipped; a cell reserved by another UAV makes the
    UAV wait. With a partition of the network (each cell in one sequence) neither
    happens, and the flight is exactly the plan. ``swaps[u]`` (default empty): the
    positions of ``plans[u]`` before which UAV ``u`` makes a planned battery swap.
    """

    name = 'plan'

    def __init__(self, plans: Sequence[Sequence[int]]):
        self.plans: List[List[int]] = [list(map(int, p)) for p in plans]
        self._next = [0] * len(self.plans)
        self.swaps: List[Set[int]] = [set() for _ in self.plans]

    def reset(self, ctx: MissionContext) -> None:
        """Check the plan has one sequence per UAV."""
        super().reset(ctx)
        if len(self.plans) != ctx.n_uavs:
            raise ValueError(f'plan has {len(self.plans)} sequences for {ctx.n_uavs} UAVs')
        self._next = [0] * len(self.plans)
        self._lost: Set[int] = set()
        if len(self.swaps) != len(self.plans):
            self.swaps = [set() for _ in self.plans]

    def swap_first(self, uav: int) -> bool:
        """Return True when the next position of ``uav``'s plan has a planned swap."""
        return self._next[uav] in self.swaps[uav]

    def restore(self, ctx: MissionContext, plans: Sequence[Sequence[int]],
                swaps: Sequence[Iterable[int]]) -> None:
        """
        Fly a plan made elsewhere (central control's): the state of ``reset``, no planning.

        A replica of the mission (:mod:`.plan_team`) rebuilds the policy this way from
        the published plan, so its state equals that of the policy that planned.
        """
        self.plans = [list(map(int, p)) for p in plans]
        PlanPolicy.reset(self, ctx)
        self.swaps = [set(map(int, s)) for s in swaps]

    def uav_state(self, uav: int) -> Tuple[int, FrozenSet[int]]:
        """Return what ``decide(uav)`` may change (to undo a decision the fleet never took)."""
        return self._next[uav], frozenset(self.swaps[uav])

    def set_uav_state(self, uav: int, state: Tuple[int, FrozenSet[int]]) -> None:
        """Put back a state of :meth:`uav_state`."""
        self._next[uav], swaps = state
        self.swaps[uav] = set(swaps)

    def on_uav_lost(self, uav: int, now: float) -> None:
        """
        Repair the plan: hand the lost UAV's unvisited cells to a survivor.

        The survivor with the fewest cells left takes them, appended in their
        planned order (a fixed plan has no better notion of who is near).
        """
        left = [c for c in self.plans[uav][self._next[uav]:] if not self.ctx.world.inspected[c]]
        self.plans[uav] = []
        self._next[uav] = 0
        self.swaps[uav] = set()
        self._lost.add(uav)
        alive = [u for u in range(len(self.plans)) if u not in self._lost]
        if left and alive:
            heir = min(alive, key=lambda u: (len(self.plans[u]) - self._next[u], u))
            self.plans[heir].extend(left)

    def decide(self, uav: int, now: float) -> int:
        """Return the next unvisited cell of this UAV's sequence."""
        plan = self.plans[uav]
        world = self.ctx.world
        while self._next[uav] < len(plan) and world.inspected[plan[self._next[uav]]]:
            self._next[uav] += 1
        if self._next[uav] >= len(plan):
            return FINISH
        cell = plan[self._next[uav]]
        return cell if world.is_free(cell) else WAIT


if TYPE_CHECKING:       # mypy checks that every Policy offers the Planner protocol
    _POLICY_IS_A_PLANNER: Type[Planner] = Policy
