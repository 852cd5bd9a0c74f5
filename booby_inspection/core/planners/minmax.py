"""
minmax: battery-aware min-max tours over the whole network, adapted online.

Beyond the paper (booby stays as published). Units: m, s, J.

Plan (in ``reset``, well under a mission's time):

1. short closed tours through the depot and every cell (LKH-3 with
   ``minmax.tours`` seeds, :mod:`.giant_tour`), and the nearest-neighbour order
   from the depot (it works outwards, which suits a depot in a corner: the
   battery trips then go out and back instead of along a tour that wanders);
2. for each tour and direction, cut it into U contiguous pieces minimising
   the longest *flown* piece, battery-swap detours included, a piece being flown
   from either end (:func:`.flown_split.split_flown`);
3. the tour and direction with the shorter longest piece (then the shorter
   total) is kept, and each of its pieces re-flown with its trips turned where
   that makes the swaps cheaper (:func:`.trips.polish_piece`).

Online, like the paper's area-restricted search: when a UAV finds a defect it
first inspects the free cells of its own plan within ``minmax.search_radius``
of it (nearest first). Off by default (radius 0): the giant tour already sweeps
a defect's neighbours in turn, and on the maps measured (docs/planners.md) the
re-ordering cost more makespan and distance than it saved in detection time.
When a UAV is lost, every cell no survivor still plans is split
again into balanced pieces (by flown length), the longest piece to the survivor
with the least work left.
"""

from dataclasses import dataclass
from typing import List

import numpy as np

from .flown_split import split_flown
from .giant_tour import giant_order
from .plan_tools import nearest_neighbour_order, plan_lengths, read_params
from .trips import polish_piece
from ..errors import ConfigError
from ..policy import FINISH, PlanPolicy


@dataclass
class MinmaxParams:
    """
    minmax parameters (``minmax.*``).

    :ivar tsp_trials: LKH trials for the giant tour (about 0.4 s each per 10,000
        cells, plus a set-up of about 1 s).
    :ivar tours: giant tours tried (LKH seeds); the best plan of all is flown.
    :ivar search_radius: m around a found defect searched first (0: no search).
    :ivar tolerance: relative precision of the min-max split.

    """

    tsp_trials: int = 3
    tours: int = 2
    search_radius: float = 0.0
    tolerance: float = 1e-3

    @classmethod
    def from_params(cls, params):
        """Read ``minmax.*`` keys of a flat parameter dict (missing keys keep the defaults)."""
        return read_params(cls, 'minmax', params)

    def validate(self):
        """Raise ConfigError on impossible values; return self."""
        if self.tsp_trials < 1:
            raise ConfigError(f'minmax.tsp_trials must be >= 1, got {self.tsp_trials}')
        if self.tours < 1:
            raise ConfigError(f'minmax.tours must be >= 1, got {self.tours}')
        if not self.search_radius >= 0:
            raise ConfigError(f'minmax.search_radius must be >= 0 m, got {self.search_radius}')
        if not 0 < self.tolerance < 1:
            raise ConfigError(f'minmax.tolerance must be in (0, 1), got {self.tolerance}')
        return self


def plan_minmax(ctx, params: MinmaxParams) -> List[np.ndarray]:
    """Return one cell sequence per UAV for mission context ``ctx`` (blocks for seconds)."""
    pipe_map, em, u = ctx.map, ctx.energy, ctx.n_uavs
    xy, depot_xy = pipe_map.xy, ctx.depot_xy
    seeds = ctx.rng.integers(1, 2 ** 31 - 1, size=params.tours)
    orders = [giant_order(pipe_map, ctx.depot, depot_xy, params.tsp_trials, int(s))
              for s in seeds]
    tours = [o for order in orders for o in (order, order[::-1].copy())]
    tours.append(nearest_neighbour_order(pipe_map, ctx.depot))
    best, best_key = None, None
    for tour in tours:
        pieces = split_flown(tour, xy, depot_xy, em, u, params.tolerance, reverse=True)
        lengths = plan_lengths(pieces, xy, depot_xy, em)
        key = (round(float(lengths.max()), 6), float(lengths.sum()))
        if best_key is None or key < best_key:
            best, best_key = pieces, key
    best = [polish_piece(p, xy, depot_xy, em, em.dwell * em.speed) for p in best]
    return best


class MinmaxPolicy(PlanPolicy):
    """The ``minmax`` planner: see the module docstring; ``params`` as for the registry."""

    name = 'minmax'

    def __init__(self, params=None):
        super().__init__([])
        self.params = MinmaxParams.from_params(params)

    def reset(self, ctx):
        """Plan the tours (seeded from ``ctx.rng``), then fly them."""
        self.plans = [list(map(int, p)) for p in plan_minmax(ctx, self.params)]
        super().reset(ctx)
        self.searches = 0

    def decide(self, uav, now):
        """Return the next planned cell that is still free (others' searches took some)."""
        plan, world = self.plans[uav], self.ctx.world
        i = self._next[uav]
        while i < len(plan) and not world.is_free(plan[i]):
            i += 1
        self._next[uav] = i
        return plan[i] if i < len(plan) else FINISH

    def on_inspected(self, uav, cell, defect, now):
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
        self.plans[uav] = first + [c for c in pending if c not in taken]
        self._next[uav] = 0
        self.searches += 1

    def on_uav_lost(self, uav, now):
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
        self.plans[uav], self._next[uav] = [], 0
        if not left or not alive:
            return
        em, xy, depot_xy = self.ctx.energy, self.ctx.map.xy, self.ctx.depot_xy
        pieces = split_flown(np.asarray(left, dtype=np.int64), xy, depot_xy, em, len(alive),
                             self.params.tolerance, reverse=True)
        pending = [self.plans[v][self._next[v]:] for v in alive]
        load = plan_lengths(pending, xy, depot_xy, em)
        size = plan_lengths(pieces, xy, depot_xy, em)
        for piece, v in zip(np.argsort(-size), np.asarray(alive)[np.argsort(load)]):
            self.plans[v] = self.plans[v][self._next[v]:] + list(map(int, pieces[piece]))
            self._next[v] = 0
