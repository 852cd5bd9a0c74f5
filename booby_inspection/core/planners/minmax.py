"""
minmax: battery-aware min-max tours over the whole network, adapted online.

Beyond the paper (booby stays as published). Units: m, s, J.

Plan (in ``reset``, well under a mission's time):

1. short closed tours through the depot and every cell (LKH-3 with
   ``minmax.tours`` seeds, :mod:`.giant_tour`), and the nearest-neighbour order
   from the depot (it works outwards, which suits a depot in a corner: the
   battery trips then go out and back instead of along a tour that wanders);
2. for each tour and direction, U contiguous pieces of battery trips minimising
   the longest piece time, every trip's swap planned where it costs least, the
   last trip of a piece left open (:func:`.trip_split.split_trip_pieces`);
3. the tour and direction with the shortest longest piece (then the least
   total) is refined ``minmax.rounds`` times: each trip's cells take the order of
   their own LKH tour through the depot (:func:`.giant_tour.resolve_trips`; a
   trip is a small TSP of its own, which the giant tour's segment does not
   solve), and the tour so changed is split again; the best plan is kept;
4. each UAV flies its closed trips least time per cell first and its open trip
   last, swapping its battery at the depot before each trip (planned swaps,
   :meth:`swap_first`).

Online, like the paper's area-restricted search: when a UAV finds a defect it
first inspects the free cells of its own plan within ``minmax.search_radius``
of it (nearest first, the battery rule swapping when it must; its planned swaps
stay before the same cells, or the next ones left). Off by default (radius 0):
the giant tour already sweeps a defect's neighbours in turn, and on the maps
measured (docs/planners.md) the re-ordering cost more makespan and distance than
it saved in detection time.
When a UAV is lost, every cell no survivor still plans is split again into
balanced pieces (by flown length, from a fresh battery), the longest piece to
the survivor with the least work left, which swaps its battery before it.
"""

from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Set, Tuple, TYPE_CHECKING

import numpy as np

from .flown_split import split_flown
from .giant_tour import giant_order, resolve_trips
from .plan_tools import nearest_neighbour_order, plan_lengths, read_params
from .trip_split import piece_plan, piece_time, split_trip_pieces, TourCosts, Trip
from ..arrays import FloatArray, IntArray
from ..errors import ConfigError
from ..param_registry import default
from ..policy import FINISH, MissionContext, PlanPolicy

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel

#: a tour's split: ((longest, total) piece time m, tour, costs, pieces)
Split = Tuple[Tuple[float, float], IntArray, TourCosts, List[List[Trip]]]


@dataclass
class MinmaxParams:
    """
    minmax parameters (``minmax.*``).

    :ivar tsp_trials: LKH trials for the giant tour (about 0.4 s each per 10,000
        cells, plus a set-up of about 1 s).
    :ivar tours: giant tours tried (LKH seeds); the best plan of all is flown.
    :ivar search_radius: m around a found defect searched first (0: no search).
    :ivar tolerance: relative precision of the min-max split.
    :ivar rounds: times the chosen plan's trips are re-ordered by their own LKH tours
        and the tour split again (about 0.7 s each per 10,000 cells).

    """

    tsp_trials: int = default('minmax.tsp_trials')      # defaults: core/param_registry.py
    tours: int = default('minmax.tours')
    search_radius: float = default('minmax.search_radius')
    tolerance: float = default('minmax.tolerance')
    rounds: int = default('minmax.rounds')

    @classmethod
    def from_params(cls, params: Optional[Mapping[str, Any]]) -> 'MinmaxParams':
        """Read ``minmax.*`` keys of a flat parameter dict (missing keys keep the defaults)."""
        return read_params(cls, 'minmax', params)

    def validate(self) -> 'MinmaxParams':
        """Raise ConfigError on impossible values; return self."""
        if self.tsp_trials < 1:
            raise ConfigError(f'minmax.tsp_trials must be >= 1, got {self.tsp_trials}')
        if self.tours < 1:
            raise ConfigError(f'minmax.tours must be >= 1, got {self.tours}')
        if not self.search_radius >= 0:
            raise ConfigError(f'minmax.search_radius must be >= 0 m, got {self.search_radius}')
        if not 0 < self.tolerance < 1:
            raise ConfigError(f'minmax.tolerance must be in (0, 1), got {self.tolerance}')
        if self.rounds < 0:
            raise ConfigError(f'minmax.rounds must be >= 0, got {self.rounds}')
        return self


def _split(tour: IntArray, xy: FloatArray, depot_xy: FloatArray, em: 'EnergyModel',
           n_uavs: int, tolerance: float, start: Optional[float] = None) -> Split:
    """Return ``((longest, total) piece time m, tour, costs, pieces)`` of one tour's split."""
    costs = TourCosts.of(tour, xy, depot_xy, em)
    pieces = split_trip_pieces(costs, n_uavs, tolerance, start)
    times = [piece_time(costs, p) for p in pieces]
    return (round(max(times), 6), sum(times)), tour, costs, pieces


def plan_minmax(ctx: MissionContext, params: MinmaxParams) -> Tuple[List[IntArray],
                                                                    List[Set[int]]]:
    """
    Return one cell sequence per UAV for mission context ``ctx``, and its planned swaps.

    ``swaps[u]``: the positions of sequence ``u`` before which UAV ``u`` swaps its
    battery at the depot. Blocks for seconds (LKH's tours; each split takes ~0.1 s).
    """
    pipe_map, em, u = ctx.map, ctx.energy, ctx.n_uavs
    xy, depot_xy = pipe_map.xy, ctx.depot_xy
    seeds = ctx.rng.integers(1, 2 ** 31 - 1, size=params.tours)
    orders = [giant_order(pipe_map, ctx.depot, depot_xy, params.tsp_trials, int(s))
              for s in seeds]
    tours = [o for order in orders for o in (order, order[::-1].copy())]
    tours.append(nearest_neighbour_order(pipe_map, ctx.depot))
    best: Optional[Split] = None
    for tour in tours:      # each split starts from the best bound so far (fewer attempts)
        found = _split(tour, xy, depot_xy, em, u, params.tolerance, best and best[0][0])
        best = found if best is None else min(best, found, key=lambda f: f[0])
    assert best is not None, 'tours holds the nearest-neighbour order at least'
    for r in range(params.rounds):
        _, tour, _, pieces = best
        spans = [(i, j, k == len(p) - 1) for p in pieces for k, (i, j) in enumerate(p)]
        tour = resolve_trips(tour, xy, depot_xy, spans, params.tsp_trials,
                             int(seeds[0]) + 7919 * (r + 1))
        best = min(best, _split(tour, xy, depot_xy, em, u, params.tolerance, best[0][0]),
                   key=lambda f: f[0])
    _, tour, costs, pieces = best
    flown = [piece_plan(tour, costs, p) for p in pieces]
    return [seq for seq, _ in flown], [at for _, at in flown]


class MinmaxPolicy(PlanPolicy):
    """The ``minmax`` planner: see the module docstring; ``params`` as for the registry."""

    name = 'minmax'

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        super().__init__([])
        self.params = MinmaxParams.from_params(params)
        self.searches = 0       # defects searched around (the ARS re-orderings)

    def reset(self, ctx: MissionContext) -> None:
        """Plan the tours (seeded from ``ctx.rng``), then fly them."""
        plans, swaps = plan_minmax(ctx, self.params)
        self.plans = [list(map(int, p)) for p in plans]
        super().reset(ctx)
        self.swaps = swaps
        self.searches = 0

    def decide(self, uav: int, now: float) -> int:
        """
        Return the next planned cell that is still free.

        The cell at the current position is the one last chosen (or a fresh plan's
        first); a planned swap on a cell walked past (no longer free) moves to the
        cell chosen instead.
        """
        plan, world, swaps = self.plans[uav], self.ctx.world, self.swaps[uav]
        start = i = self._next[uav]
        while i < len(plan) and not world.is_free(plan[i]):
            i += 1
        if i < len(plan) and any(start < p < i for p in swaps):
            swaps.difference_update(range(start + 1, i))
            swaps.add(i)
        self._next[uav] = i
        return plan[i] if i < len(plan) else FINISH

    def on_inspected(self, uav: int, cell: int, defect: bool, now: float) -> None:
        """After a defect: put the free cells within the search radius first in the plan."""
        radius = self.params.search_radius
        if not defect or radius <= 0 or uav in self._lost:
            return
        pipe_map, world = self.ctx.map, self.ctx.world
        near = pipe_map.tree.query_ball_point(pipe_map.xy[cell], radius + 1e-9)
        plan = self.plans[uav]
        pending = plan[self._next[uav]:]
        mine = set(pending)
        near = [c for c in near if c != cell and c in mine and world.is_free(c)]
        if not near:
            return
        d = np.hypot(*(pipe_map.xy[near] - pipe_map.xy[cell]).T)
        first = [near[k] for k in np.argsort(d, kind='stable')]
        taken = set(first)
        rest = [c for c in pending if c not in taken]
        # a planned swap stays before the same cell, or the next one left when it was taken
        at = self._next[uav]
        swapped: Set[int] = set()
        for p in sorted(s - at for s in self.swaps[uav] if s > at):
            later = next((c for c in pending[p:] if c not in taken), None)
            if later is not None:
                swapped.add(later)
        self.plans[uav] = first + rest
        self._next[uav] = 0
        self.swaps[uav] = {len(first) + k for k, c in enumerate(rest) if c in swapped}
        self.searches += 1

    def on_uav_lost(self, uav: int, now: float) -> None:
        """Re-balance: split every cell no survivor plans among the survivors."""
        self._lost.add(uav)
        world = self.ctx.world
        alive = [v for v in range(len(self.plans)) if v not in self._lost]
        planned = np.zeros(world.inspected.size, dtype=bool)
        for v in alive:
            planned[self.plans[v][self._next[v]:]] = True
        order = [c for c in self.plans[uav][self._next[uav]:] if not planned[c]]
        seen = set(order)
        order += [int(c) for c in np.flatnonzero(~world.inspected & ~planned) if c not in seen]
        left = [c for c in order if world.is_free(c)]
        self.plans[uav], self._next[uav], self.swaps[uav] = [], 0, set()
        if not left or not alive:
            return
        em, xy, depot_xy = self.ctx.energy, self.ctx.map.xy, self.ctx.depot_xy
        pieces = split_flown(np.asarray(left, dtype=np.int64), xy, depot_xy, em, len(alive),
                             self.params.tolerance, reverse=True)
        pending = [self.plans[v][self._next[v]:] for v in alive]
        load = plan_lengths(pending, xy, depot_xy, em)
        size = plan_lengths(pieces, xy, depot_xy, em)
        for piece, v in zip(np.argsort(-size), np.asarray(alive)[np.argsort(load)]):
            now_at, rest = self._next[v], self.plans[v][self._next[v]:]
            self.swaps[v] = {p - now_at for p in self.swaps[v] if p >= now_at}
            if rest and len(pieces[piece]):
                self.swaps[v].add(len(rest))      # the piece was cut from a fresh battery
            self.plans[v] = rest + list(map(int, pieces[piece]))
            self._next[v] = 0
