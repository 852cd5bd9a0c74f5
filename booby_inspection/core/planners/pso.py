"""
PSO baseline: Clerc-style discrete particle swarm on permutations (paper section 5.1).

Parameters (paper Table 5): alpha ~ U(0, 1) drawn per particle and iteration,
beta = 1 - alpha, population = U; the ACO's stop rule (30 iterations without
improvement, at most 1000).

- Position: a permutation of all N network cells (a giant tour), *decoded* into
  U conflict-free sub-vectors by cutting it into U contiguous pieces of about
  equal along-tour length (:func:`.plan_tools.split_balanced`): every cell is in
  exactly one UAV's sequence, and tours stay balanced (short makespan).
- Cost: the total flown distance of the U sequences (m), battery-swap detours
  included (:func:`.plan_tools.tour_length`, the simulator's rule).
- Velocity: a list of transpositions (swaps of positions). ``p - x`` is the
  minimal swap list turning x into p: for each cycle (c0 c1 ... c_{m-1}) of the
  position map q = x^-1 o p (cycles in random order, each from its lowest
  position) the chain swaps (c0 c1), (c1 c2), ..., (c_{m-2} c_{m-1}).
  ``c * v`` keeps the first floor(c |v|) swaps; ``v1 (+) v2`` concatenates.
  Update: v <- alpha (pbest - x) (+) beta (gbest - x), x <- x + v (no inertia term,
  as in Table 5).
- Speed: a prefix of a chain list applied to any array is one gather (a chain of
  r swaps from c0 moves y[c_{t+1}] to c_t for t < r and y[c0] to c_r), so applying
  up to N swaps costs O(N) numpy work, not a Python loop over the swaps; cycles
  come from scipy's connected components.
- Initialisation ``pso.init``: 'nn' (default) seeds particle 0 with the
  nearest-neighbour giant tour from the depot and the others with that tour
  after 1..5 random segment reversals (diverse, but not absurd); 'random' uses
  random permutations, the paper's original (much worse plans).

The best plan is flown by :class:`~..policy.PlanPolicy`, so its detection times
are measured (the paper could not time PSO's detections; flying the plan can).
"""

from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from .flown_split import rebalance
from .plan_tools import (nearest_neighbour_order, OfflinePlanPolicy, plan_lengths, PlanSearch,
                         read_params, SearchParams, split_balanced, StopRule)
from ..arrays import IntArray
from ..errors import ConfigError
from ..param_registry import default
from ..policy import MissionContext

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel
    from ..pipe_map import PipeMap

INITS = ('nn', 'random')


@dataclass
class PsoParams(SearchParams):
    """
    Discrete PSO parameters; defaults are the paper's (Table 5) plus the stop rule.

    :ivar particles: swarm size; 0 means U (the fleet size).
    :ivar init: 'nn' (nearest-neighbour seeded) or 'random' (random permutations).
    :ivar max_iterations: iteration cap.
    :ivar patience: stop after this many iterations without improvement.

    """

    max_iterations: int = default('pso.max_iterations')     # defaults: core/param_registry.py
    patience: int = default('pso.patience')
    balance: str = default('pso.balance')
    particles: int = default('pso.particles')
    init: str = default('pso.init')

    @classmethod
    def from_params(cls, params: Optional[Mapping[str, Any]]) -> 'PsoParams':
        """Read ``pso.*`` keys of a flat parameter dict (missing keys keep the defaults)."""
        return read_params(cls, 'pso', params)

    def validate(self) -> 'PsoParams':
        """Raise ConfigError on impossible values; return self."""
        self._check('pso')
        if self.particles < 0:
            raise ConfigError(f'pso.particles must be >= 0 (0 = U), got {self.particles}')
        if self.init not in INITS:
            raise ConfigError(f'pso.init must be one of {", ".join(INITS)}, got {self.init!r}')
        return self


class SwapVelocity:
    """
    The minimal swap list ``target - x`` (of positions), as chains over the cycles of q.

    :param x: int array (N,), a permutation (the particle's position).
    :param target: int array (N,), a permutation of the same values.
    :param rng: numpy Generator (order of the cycles in the list).

    """

    def __init__(self, x: IntArray, target: IntArray, rng: np.random.Generator) -> None:
        n = x.size
        inv = np.empty(n, dtype=np.int64)
        inv[x] = np.arange(n)
        self.q = inv[target]              # position in x holding target[a]
        moving = np.flatnonzero(self.q != np.arange(n))
        self.n = n
        if moving.size == 0:
            self.size = 0
            return
        graph = csr_matrix((np.ones(moving.size), (moving, self.q[moving])), shape=(n, n))
        n_comp, labels = connected_components(graph, directed=True, connection='weak')
        sizes = np.bincount(labels, minlength=n_comp)
        # Start of each cycle: its lowest position (first occurrence of its label).
        _, first = np.unique(labels, return_index=True)
        cyc = np.flatnonzero(sizes > 1)
        self.labels = labels
        self.order = cyc[rng.permutation(cyc.size)]
        self.start = first
        self.cum = np.cumsum(sizes[self.order] - 1)
        self.size = int(self.cum[-1])

    def apply(self, y: IntArray, coefficient: float) -> IntArray:
        """``y + coefficient * v``: y after the first floor(coefficient |v|) swaps of the list."""
        if self.size == 0:
            return y.copy()
        t = int(np.floor(min(max(coefficient, 0.0), 1.0) * self.size))
        if t <= 0:
            return y.copy()
        n_full = int(np.searchsorted(self.cum, t, side='right'))
        src = np.arange(self.n)
        if n_full:
            full = np.zeros(self.start.size, dtype=bool)
            full[self.order[:n_full]] = True
            sel = full[self.labels]
            src[sel] = self.q[sel]
        r = t - (int(self.cum[n_full - 1]) if n_full else 0)
        if r > 0:
            # Partial chain of r swaps along one cycle, walked from its start.
            c0 = int(self.start[self.order[n_full]])
            q = self.q
            walk = [c0]
            j = c0
            for _ in range(r):
                j = int(q[j])
                walk.append(j)
            chain = np.asarray(walk, dtype=np.int64)
            src[chain[:-1]] = chain[1:]
            src[chain[-1]] = c0
        moved: IntArray = y[src]
        return moved


class DiscretePso(PlanSearch):
    """The discrete PSO search over one map, depot and fleet (see PlanSearch; call :meth:`run`)."""

    params: PsoParams

    def __init__(self, pipe_map: 'PipeMap', depot_xy: ArrayLike, energy_model: 'EnergyModel',
                 n_uavs: int, params: PsoParams, rng: np.random.Generator,
                 depot: Sequence[int]) -> None:
        super().__init__(pipe_map, depot_xy, energy_model, n_uavs, params, rng, depot)
        self.n_particles = int(params.particles) or self.n_uavs

    def decode(self, x: IntArray) -> List[IntArray]:
        """Return the U per-UAV sequences of permutation ``x`` (balanced contiguous pieces)."""
        return split_balanced(x, self.map.xy, self.depot_xy, self.n_uavs)

    def cost(self, x: IntArray) -> float:
        """Total flown distance (m) of the decoded plan of ``x``, swap detours included."""
        return float(plan_lengths(self.decode(x), self.map.xy, self.depot_xy, self.em).sum())

    def initial_swarm(self) -> IntArray:
        """(P, N) int array of initial positions (see the module docstring)."""
        n, count = self.map.n_cells, self.n_particles
        if self.params.init == 'random':
            return np.stack([self.rng.permutation(n) for _ in range(count)])
        seed = nearest_neighbour_order(self.map, self.depot)
        swarm = [seed]
        for _ in range(1, count):
            x = seed.copy()
            for _ in range(int(self.rng.integers(1, 6))):
                i, j = np.sort(self.rng.integers(0, n, size=2))
                x[i:j + 1] = x[i:j + 1][::-1].copy()
            swarm.append(x)
        return np.stack(swarm)

    def run(self) -> Tuple[List[IntArray], StopRule]:
        """Search until the stop rule; returns (best plan, StopRule)."""
        p = self.params
        rule = StopRule(p.patience, p.max_iterations)
        x = self.initial_swarm()
        costs = np.array([self.cost(xi) for xi in x])
        pbest, pcost = x.copy(), costs.copy()
        g = int(np.argmin(pcost))
        gbest, gcost = pbest[g].copy(), float(pcost[g])
        go = rule.update(costs.min())
        while go:
            for i in range(x.shape[0]):
                alpha = float(self.rng.random())
                to_p = SwapVelocity(x[i], pbest[i], self.rng)
                to_g = SwapVelocity(x[i], gbest, self.rng)
                x[i] = to_g.apply(to_p.apply(x[i], alpha), 1.0 - alpha)
                costs[i] = self.cost(x[i])
            better = costs < pcost
            pbest[better], pcost[better] = x[better], costs[better]
            g = int(np.argmin(pcost))
            if pcost[g] < gcost:
                gbest, gcost = pbest[g].copy(), float(pcost[g])
            go = rule.update(costs.min())
        return self.decode(gbest), rule


class PsoPolicy(OfflinePlanPolicy):
    """
    Discrete PSO baseline (paper section 5.1); flies its best plan via PlanPolicy.

    :param params: flat parameter dict (``pso.*`` keys) or a PsoParams; None = paper values.

    After ``reset``: ``history`` (best cost so far per iteration, m), ``iterations``,
    ``best_cost`` (m) and ``plans``.
    """

    name = 'pso'

    def __init__(self, params: Union[PsoParams, Mapping[str, Any], None] = None) -> None:
        super().__init__()
        self.params = params if isinstance(params, PsoParams) else PsoParams.from_params(params)

    def optimise(self, ctx: MissionContext) -> Tuple[List[IntArray], StopRule]:
        """Run the discrete PSO on ``ctx`` (seeded from ``ctx.rng``)."""
        search = DiscretePso(ctx.map, ctx.depot_xy, ctx.energy, ctx.n_uavs, self.params,
                             ctx.rng, ctx.depot)
        plans, rule = search.run()
        if self.params.balance == 'flown':
            plans = rebalance(plans, ctx.map.xy, ctx.depot_xy, ctx.energy)
        return plans, rule
