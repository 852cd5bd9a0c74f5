"""
Shared tools of the offline planners (ACO, PSO): true tour length, splitting, stop rule.

Units: metres (m), seconds (s), joules (J). A *plan* is one sequence of network
cell indices per UAV; every UAV starts at the depot with a full battery and the
plan is flown by :class:`~..policy.PlanPolicy` under the world rules.

:func:`tour_length` reproduces the simulator's flown distance of one sequence,
battery-swap detours included (the rule of :meth:`~..energy.EnergyModel.plan_move`:
before a move, if the energy left after it could not bring the UAV back to the
depot, the UAV flies via the depot and swaps its battery). It is vectorised: the
energy between two swaps is a prefix sum, so the next swap is found with a
search over a short window of the sequence, not a Python step per cell.
"""

from dataclasses import dataclass, fields
from typing import Any, ClassVar, Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, \
    Tuple, Type, TYPE_CHECKING, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import FloatArray, IntArray
from ..config import coerce
from ..errors import ConfigError
from ..policy import MissionContext, PlanPolicy
from ..spatial_index import LiveCellIndex

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel
    from ..pipe_map import PipeMap


class Validated(Protocol):
    """A planner's parameter dataclass: ``validate()`` raises ConfigError or returns it."""

    __dataclass_fields__: ClassVar[Dict[str, Any]]      # a dataclass (as dataclasses.fields)

    def validate(self: 'P') -> 'P':
        """Raise ConfigError on impossible values; return self."""


P = TypeVar('P', bound=Validated)

# The simulator's tolerance in the battery test (EnergyModel.plan_move).
_ENERGY_EPS = 1e-9


def flight_profile(seq_xy: ArrayLike, depot_xy: ArrayLike,
                   energy_model: 'EnergyModel') -> Tuple[float, IntArray]:
    """
    Return the flown distance (m) and swap steps of one UAV flying ``seq_xy`` from the depot.

    :param seq_xy: float array (n, 2): metric centres (m) of the cells, in flight order.
    :param depot_xy: (x, y) of the depot (m).
    :param energy_model: the EnergyModel (speed m/s, rate J/s, capacity J, reserve J, dwell s).

    :returns: ``(distance, swaps)``: the total flown distance (m) without the final
        return to the depot, and the int array of the steps whose leg goes via the depot.

    :raises ConfigError: when a cell lies beyond a full battery's range.

    """
    p = np.asarray(seq_xy, dtype=float).reshape(-1, 2)
    n = p.shape[0]
    if n == 0:
        return 0.0, np.zeros(0, dtype=np.int64)
    em = energy_model
    depot = np.asarray(depot_xy, dtype=float).reshape(2)
    back = np.hypot(p[:, 0] - depot[0], p[:, 1] - depot[1])
    direct = np.empty(n)
    direct[0] = back[0]
    direct[1:] = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    e_back = em.rate * back / em.speed
    dwell = em.rate * em.dwell
    if np.any(2.0 * e_back + dwell + em.reserve > em.capacity + _ENERGY_EPS):
        far = float(back.max())
        raise ConfigError(f'cell at {far:.1f} m from the depot is out of battery range '
                          f'(at most {em.max_radius:.1f} m with {em.capacity:g} J)')
    # S[i]: energy used by steps 0..i when none swaps; A[i] = S[i] + energy home from i.
    s = np.cumsum(em.rate * direct / em.speed + dwell)
    a = s + e_back
    eb_max = float(e_back.max())
    steps: List[int] = []
    thr = em.capacity - em.reserve + _ENERGY_EPS   # swap at i  <=>  A[i] > thr
    start = 0
    while start < n:
        lo = max(start, int(np.searchsorted(s, thr - eb_max, side='right')))
        hi = min(n, int(np.searchsorted(s, thr, side='right')) + 1)
        if lo >= hi:
            if lo >= n:
                break
            hi = min(n, lo + 1)
        window = a[lo:hi] > thr
        if window.any():
            i = lo + int(np.argmax(window))
        else:
            if hi >= n:
                break
            # Not in the window: cannot happen with exact arithmetic; scan on safely.
            rest = np.flatnonzero(a[hi:] > thr)
            if rest.size == 0:
                break
            i = hi + int(rest[0])
        steps.append(i)
        # After a swap at i the energy is capacity - e_back[i] - dwell.
        thr = em.capacity - em.reserve + _ENERGY_EPS + s[i] - e_back[i] - dwell
        start = i + 1
    swaps = np.asarray(steps, dtype=np.int64)
    total = float(direct.sum())
    if swaps.size:
        total += float((back[swaps - 1] + back[swaps] - direct[swaps]).sum())
    return total, swaps


def tour_length(seq_xy: ArrayLike, depot_xy: ArrayLike, energy_model: 'EnergyModel') -> float:
    """
    Distance (m) the simulator flies for one UAV's sequence, battery-swap detours included.

    The final flight back to the depot is not included (as in the tour metrics).
    """
    return flight_profile(seq_xy, depot_xy, energy_model)[0]


def plan_lengths(plans: Sequence[ArrayLike], xy: FloatArray, depot_xy: ArrayLike,
                 energy_model: 'EnergyModel') -> FloatArray:
    """Float array (U,): the true flown length (m) of each UAV's sequence of ``plans``."""
    return np.array([tour_length(xy[np.asarray(p, dtype=np.int64)], depot_xy, energy_model)
                     for p in plans], dtype=float)


def split_balanced(order: ArrayLike, xy: FloatArray, depot_xy: ArrayLike,
                   n_parts: int) -> List[IntArray]:
    """
    Cut a giant tour into ``n_parts`` contiguous pieces of about equal along-tour length.

    The along-tour length counts the legs between consecutive cells of ``order``
    plus, for the first cell, the leg from the depot; cut points are where the
    cumulative length crosses k / n_parts of the total. Every cell lands in
    exactly one piece (pieces may be empty when there are fewer cells than parts).

    :returns: list of ``n_parts`` int arrays (network cell indices).

    """
    cells = np.asarray(order, dtype=np.int64)
    n = cells.size
    if n == 0:
        return [cells.copy() for _ in range(n_parts)]
    p = xy[cells]
    legs = np.empty(n)
    legs[0] = np.hypot(*(p[0] - np.asarray(depot_xy, dtype=float)))
    legs[1:] = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    cum = np.cumsum(legs)
    targets = cum[-1] * np.arange(1, n_parts) / n_parts
    cuts = np.searchsorted(cum, targets, side='left')
    cuts = np.maximum.accumulate(np.clip(cuts, 0, n))
    return np.split(cells, cuts)


def nearest_neighbour_order(pipe_map: 'PipeMap', depot: Sequence[int]) -> IntArray:
    """
    Return a giant tour (int array N): from the depot, always the nearest cell not yet taken.

    Uses the live-cell spatial index, so each step is a cheap exact nearest query.
    """
    n = pipe_map.n_cells
    index = LiveCellIndex(np.arange(n), pipe_map.cells[:, 0], pipe_map.cells[:, 1])
    out = np.empty(n, dtype=np.int64)
    row, col = int(depot[0]), int(depot[1])
    cells = pipe_map.cells.tolist()
    for t in range(n):
        c = index.nearest(row, col)
        out[t] = c
        index.discard(c)
        row, col = cells[c]
    return out


class StopRule:
    """
    The paper's termination: ``patience`` iterations without improvement, or ``max_iterations``.

    Call :meth:`update` once per iteration with that iteration's best cost (m);
    it returns True while the search should go on. ``history`` holds the best
    cost so far after each iteration, ``iteration_best`` each iteration's own best.
    """

    def __init__(self, patience: int, max_iterations: int) -> None:
        self.patience = int(patience)
        self.max_iterations = int(max_iterations)
        self.best = float('inf')
        self.history: List[float] = []
        self.iteration_best: List[float] = []
        self.last_improvement = -1

    def update(self, cost: float) -> bool:
        """Record one iteration's best ``cost``; True when another iteration should run."""
        cost = float(cost)
        it = len(self.history)
        self.iteration_best.append(cost)
        if cost < self.best * (1.0 - 1e-12):
            self.best = cost
            self.last_improvement = it
        self.history.append(self.best)
        done = len(self.history)
        stale = done - 1 - self.last_improvement
        return done < self.max_iterations and stale < self.patience

    @property
    def iterations(self) -> int:
        """Return the number of iterations run so far."""
        return len(self.history)


def read_params(cls: Type[P], prefix: str, params: Optional[Mapping[str, Any]]) -> P:
    """
    Build dataclass ``cls`` from flat ROS parameters ``'<prefix>.<field>'`` (others ignored).

    :raises ConfigError: for a value of the wrong type.

    """
    given = params or {}
    values: Dict[str, Any] = {}
    for f in fields(cls):
        key = f'{prefix}.{f.name}'
        if key not in given:
            continue
        values[f.name] = coerce(given[key], f.default, key, 'planner parameter')
    return cls(**values).validate()


BALANCES = ('flown', 'length')


@dataclass
class SearchParams:
    """
    Stop rule shared by ACO and PSO (paper section 5.1), and how their giant tour is cut.

    ``balance``: 'flown' (default) re-cuts the best giant tour at the end so the
    UAVs' *flown* lengths, battery-swap trips included, are balanced
    (:func:`.flown_split.rebalance`); 'length' keeps the cut by along-tour length.
    """

    max_iterations: int     # defaults: the planner's own (core/param_registry.py)
    patience: int
    balance: str

    def _check(self, prefix: str) -> None:
        if self.balance not in BALANCES:
            raise ConfigError(f'{prefix}.balance must be one of {", ".join(BALANCES)}, '
                              f'got {self.balance!r}')
        if self.max_iterations < 1:
            raise ConfigError(f'{prefix}.max_iterations must be >= 1, got {self.max_iterations}')
        if self.patience < 1:
            raise ConfigError(f'{prefix}.patience must be >= 1, got {self.patience}')


class PlanSearch:
    """
    What an offline search (ACO, PSO) knows of its problem; subclasses add :meth:`run`.

    :param pipe_map: the PipeMap.
    :param depot_xy: metric (x, y) of the depot (m).
    :param energy_model: the EnergyModel.
    :param n_uavs: fleet size U.
    :param params: the planner's parameter dataclass.
    :param rng: numpy Generator.
    :param depot: grid (row, col) of the depot (for nearest-neighbour starts).
    :raises ConfigError: when a full battery cannot serve some cell.

    """

    def __init__(self, pipe_map: 'PipeMap', depot_xy: ArrayLike, energy_model: 'EnergyModel',
                 n_uavs: int, params: Any, rng: np.random.Generator,
                 depot: Sequence[int]) -> None:
        self.map = pipe_map
        self.params = params
        self.rng = rng
        self.em = energy_model
        self.n_uavs = int(n_uavs)
        self.depot = tuple(depot)
        self.depot_xy = np.asarray(depot_xy, dtype=float).reshape(2)
        self.back = check_range(pipe_map.xy, self.depot_xy, energy_model)  # m, cell to depot


class OfflinePlanPolicy(PlanPolicy):
    """
    A planner that optimises per-UAV cell sequences in ``reset`` and then flies them.

    Subclasses implement ``optimise(ctx)`` returning ``(plans, stop_rule)``. After
    ``reset``: ``self.plans`` (the flown plan), ``self.history`` (best cost so far
    per iteration, m), ``self.iterations`` and ``self.best_cost`` (m).
    """

    name = 'offline'

    def __init__(self) -> None:
        super().__init__([])
        self.history: List[float] = []
        self.iteration_best: List[float] = []
        self.iterations = 0
        self.best_cost = float('nan')

    def optimise(self, ctx: MissionContext) -> Tuple[Sequence[Iterable[int]], StopRule]:
        """Return ``(plans, stop_rule)`` for ``ctx`` (a MissionContext)."""
        raise NotImplementedError

    def reset(self, ctx: MissionContext) -> None:
        """Run the optimisation (seeded from ``ctx.rng``), then fly the best plan."""
        plans, rule = self.optimise(ctx)
        self.plans = [list(map(int, p)) for p in plans]
        self.history = list(rule.history)
        self.iteration_best = list(rule.iteration_best)
        self.iterations = rule.iterations
        self.best_cost = rule.best
        super().reset(ctx)


def check_range(xy: FloatArray, depot_xy: FloatArray, energy_model: 'EnergyModel') -> FloatArray:
    """Return the cells' depot distances (m); ConfigError if a battery cannot serve one."""
    back: FloatArray = np.hypot(xy[:, 0] - depot_xy[0], xy[:, 1] - depot_xy[1])
    em = energy_model
    need = 2.0 * em.rate * back / em.speed + em.rate * em.dwell + em.reserve
    if back.size and np.any(need > em.capacity + _ENERGY_EPS):
        raise ConfigError(f'cell at {float(back.max()):.1f} m from the depot is out of battery '
                          f'range (at most {em.max_radius:.1f} m with {em.capacity:g} J)')
    return back
