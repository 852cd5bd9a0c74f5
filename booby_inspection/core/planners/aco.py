"""
ACO baseline: Dorigo's Ant System for the multi-UAV inspection plan (paper section 5.1).

Parameters (paper Table 4): alpha = 1, beta = 5, rho = 0.5, Q = 1, ants = U; stop
after ``patience`` = 30 iterations without improvement or 1000 iterations.

Each ant builds a complete plan: every network cell in exactly one UAV's
sequence, all UAVs starting at the depot with a full battery. Cost = total flown
distance of all UAVs (m), battery-swap detours included (the simulator's rule,
tracked move by move while the ant builds, so it equals
:func:`.plan_tools.tour_length` of each sequence).

Design choices (see docs/planners.md):

- Split of the cells among the U UAVs: the ant's U UAVs extend *concurrently in
  order of tour length*: in each construction round, every UAV whose tour
  (true flown length) is within ``balance_slack`` m of the ant's shortest one
  adds a cell. This is "the UAV with the shortest tour extends next" batched,
  i.e. the order in which the fleet really flies: tours stay balanced (short
  makespan, early detections) and the total distance is what the pheromone
  learns. Two UAVs of one ant choosing the same cell in a round: the lower index
  takes it, the other chooses again in the next round.
- Candidate lists: an ant at cell i chooses among the unvisited of i's
  ``candidates`` (k = 16) nearest cells (k-d tree) with probability
  proportional to tau^alpha * eta^beta, eta = 1 / d; when all are visited it takes the
  nearest unvisited cell (first among the 64 nearest, else an exact vectorised
  search over the ant's unvisited cells). The depot is an extra node with its own
  candidate list, so the first legs are learnt as well.
- Pheromone lives on candidate edges only (an (N + 1, k) array), with
  evaporation tau <- (1 - rho) tau and an Ant System deposit Q / L_a by every ant
  a on each candidate edge it used; tau_0 = ants / L_nn (L_nn: the
  nearest-neighbour plan's cost), the usual Ant System start.
- Speed: the giant-tour construction (the default ``split``) runs its N steps
  of every ant in a compiled loop (:mod:`.aco_kernel`, numba), the same choices
  as the earlier numpy lockstep loop, draw for draw; the 'concurrent' split steps
  all ants and their UAVs in lockstep as numpy arrays, about (max tour length /
  cell size) rounds of O(ants * U * k) vectorised work.

The best plan is flown by :class:`~..policy.PlanPolicy`, so detection times and
energy are measured by the simulator like every other planner's.
"""

from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike

from .aco_kernel import construct_giant_tours
from .flown_split import rebalance
from .plan_tools import (nearest_neighbour_order, OfflinePlanPolicy, plan_lengths, PlanSearch,
                         read_params, SearchParams, split_balanced, StopRule)
from ..arrays import BoolArray, FloatArray, IntArray
from ..errors import ConfigError
from ..param_registry import default
from ..policy import MissionContext

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel
    from ..pipe_map import PipeMap

Plan = List[IntArray]       #: one cell sequence per UAV

_FALLBACK_K = 64
SPLITS = ('giant', 'concurrent')
_ENERGY_EPS = 1e-9


@dataclass
class AcoParams(SearchParams):
    """
    Ant System parameters; defaults are the paper's (Table 4).

    :ivar alpha: pheromone exponent.
    :ivar beta: heuristic (1 / distance) exponent.
    :ivar rho: evaporation rate per iteration, in (0, 1].
    :ivar q: deposit constant Q (m; an ant deposits Q / L, L its cost in m).
    :ivar ants: ants per iteration; 0 means U (the fleet size).
    :ivar candidates: candidate-list size k (nearest cells).
    :ivar balance_slack: tour-length window (m) within which UAVs extend together.
    :ivar max_iterations: iteration cap.
    :ivar patience: stop after this many iterations without improvement.

    """

    max_iterations: int = default('aco.max_iterations')     # defaults: core/param_registry.py
    patience: int = default('aco.patience')
    balance: str = default('aco.balance')
    alpha: float = default('aco.alpha')
    beta: float = default('aco.beta')
    rho: float = default('aco.rho')
    q: float = default('aco.q')
    ants: int = default('aco.ants')
    candidates: int = default('aco.candidates')
    balance_slack: float = default('aco.balance_slack')
    split: str = default('aco.split')

    @classmethod
    def from_params(cls, params: Optional[Mapping[str, Any]]) -> 'AcoParams':
        """Read ``aco.*`` keys of a flat parameter dict (missing keys keep the defaults)."""
        return read_params(cls, 'aco', params)

    def validate(self) -> 'AcoParams':
        """Raise ConfigError on impossible values; return self."""
        self._check('aco')
        checks = [
            (self.alpha >= 0, 'aco.alpha must be >= 0'),
            (self.beta >= 0, 'aco.beta must be >= 0'),
            (0 < self.rho <= 1, 'aco.rho must be in (0, 1]'),
            (self.q > 0, 'aco.q must be > 0'),
            (self.ants >= 0, 'aco.ants must be >= 0 (0 = U)'),
            (self.candidates >= 1, 'aco.candidates must be >= 1'),
            (self.balance_slack >= 0, 'aco.balance_slack must be >= 0 m'),
            (self.split in SPLITS, f'aco.split must be one of {", ".join(SPLITS)}'),
        ]
        for ok, message in checks:
            if not ok:
                raise ConfigError(f'{message}, got {self}')
        return self


class AntSystem(PlanSearch):
    """The Ant System search over one map, depot and fleet (see PlanSearch; call :meth:`run`)."""

    params: AcoParams

    def __init__(self, pipe_map: 'PipeMap', depot_xy: ArrayLike, energy_model: 'EnergyModel',
                 n_uavs: int, params: AcoParams, rng: np.random.Generator,
                 depot: Sequence[int]) -> None:
        super().__init__(pipe_map, depot_xy, energy_model, n_uavs, params, rng, depot)
        self.n_ants = int(params.ants) or self.n_uavs
        xy = pipe_map.xy
        n = pipe_map.n_cells
        self.n = n
        self.xy = np.ascontiguousarray(xy, dtype=float)
        self.xy_ext = np.vstack([xy, self.depot_xy[None, :]])
        self.back_ext = np.append(self.back, 0.0)
        k = max(1, min(int(params.candidates), n - 1)) if n > 1 else 1
        self.k = k
        tree = pipe_map.tree
        # Candidate table (N + 1, k): the cell's k nearest other cells; row N is the depot.
        # Missing neighbours (tiny maps) point at node N, which counts as visited.
        if n > 1:
            d_c, i_c = tree.query(xy, k=k + 1)
            d_c, i_c = d_c[:, 1:].reshape(n, k), i_c[:, 1:].reshape(n, k)
        else:
            d_c, i_c = np.full((1, 1), np.inf), np.full((1, 1), n)
        d_d, i_d = tree.query(self.depot_xy, k=k)
        d_d, i_d = np.asarray(d_d, dtype=float).reshape(1, k), np.asarray(i_d).reshape(1, k)
        self.cand = np.vstack([i_c, i_d]).astype(np.int64)
        dist = np.vstack([d_c, d_d])
        dist = np.where(np.isfinite(dist), np.maximum(dist, 0.25 * pipe_map.resolution), np.inf)
        self.eta_beta = np.where(np.isfinite(dist), (1.0 / dist) ** params.beta, 0.0)
        kf = max(1, min(_FALLBACK_K, n - 1)) if n > 1 else 1
        if n > 1:
            _, i_f = tree.query(xy, k=kf + 1)
            i_f = i_f[:, 1:].reshape(n, kf)
        else:
            i_f = np.full((1, kf), n)
        self.fallback = np.vstack([i_f, np.full((1, kf), n)]).astype(np.int64)
        self.tau: Optional[FloatArray] = None
        self.n_brute = 0
        self.n_rounds = 0

    # -- one ant colony iteration -----------------------------------------------
    def construct(self, weights: FloatArray, n_uav: int
                  ) -> Tuple[FloatArray, IntArray, IntArray, IntArray, IntArray]:
        """
        Let every ant build a full plan of ``n_uav`` tours with edge ``weights`` (N + 1, k).

        :returns: ``(costs, agents, cells, prev, slots)``: per-ant cost (m), and the
            move log: agent (ant * U + uav), target cell, node it came from,
            candidate slot used (-1 when the move was a fallback).

        """
        n, k, n_ant = self.n, self.k, self.n_ants
        em = self.em
        rate_v = em.rate / em.speed
        dwell_e = em.rate * em.dwell
        m_all = n_ant * n_uav
        ant_of = np.repeat(np.arange(n_ant), n_uav)
        cur = np.full(m_all, n, dtype=np.int64)
        energy = np.full(m_all, em.capacity)
        length = np.zeros(m_all)
        visited = np.zeros((n_ant, n + 1), dtype=bool)
        visited[:, n] = True
        remaining = np.full(n_ant, n, dtype=np.int64)
        slack = self.params.balance_slack
        log_agent: List[IntArray] = []
        log_cell: List[IntArray] = []
        log_prev: List[IntArray] = []
        log_slot: List[IntArray] = []
        cand_tab = self.cand
        xy_ext, back_ext = self.xy_ext, self.back_ext
        while True:
            live = remaining > 0
            self.n_rounds += 1
            if not live.any():
                break
            minlen = length.reshape(n_ant, n_uav).min(axis=1)
            mv = np.flatnonzero(live[ant_of] & (length <= minlen[ant_of] + slack))
            c = cur[mv]
            a = ant_of[mv]
            cand = cand_tab[c]
            avail = ~visited[a[:, None], cand]
            w = weights[c] * avail
            cw = np.cumsum(w, axis=1)
            tot = cw[:, -1]
            r = self.rng.random(mv.size) * tot
            slot = np.minimum((cw <= r[:, None]).sum(axis=1), k - 1)
            has = avail.any(axis=1)
            idx = np.arange(mv.size)
            bad = has & ((tot <= 0) | ~avail[idx, slot])
            if bad.any():
                # Zero total weight (pheromone underflow) or a rounding overshoot:
                # the nearest available candidate (lists are sorted by distance).
                slot[bad] = np.argmax(avail[bad], axis=1)
            target = cand[idx, slot]
            slot = np.where(has, slot, -1)
            none = np.flatnonzero(~has)
            if none.size:
                target[none] = self._fallback(c[none], a[none], visited)
            # One cell per ant per round: the first agent (lowest index) wins a conflict.
            key = a * (n + 1) + target
            _, first = np.unique(key, return_index=True)
            if first.size != mv.size:
                mv, c, a, target, slot = mv[first], c[first], a[first], target[first], slot[first]
            # Battery rule of EnergyModel.plan_move, vectorised.
            here = xy_ext[c]
            goal = xy_ext[target]
            direct = np.hypot(goal[:, 0] - here[:, 0], goal[:, 1] - here[:, 1])
            back = back_ext[target]
            e_left = energy[mv]
            need = rate_v * direct + dwell_e + rate_v * back + em.reserve
            via = need > e_left + _ENERGY_EPS
            dist = np.where(via, back_ext[c] + back, direct)
            left = np.where(via, em.capacity - rate_v * back, e_left - rate_v * dist)
            energy[mv] = left - dwell_e
            length[mv] += dist
            visited[a, target] = True
            remaining -= np.bincount(a, minlength=n_ant)
            cur[mv] = target
            log_agent.append(mv)
            log_cell.append(target)
            log_prev.append(c)
            log_slot.append(slot)
        costs = length.reshape(n_ant, n_uav).sum(axis=1)
        return (costs, np.concatenate(log_agent), np.concatenate(log_cell),
                np.concatenate(log_prev), np.concatenate(log_slot))

    def construct_giant(self, weights: FloatArray
                        ) -> Tuple[IntArray, IntArray, IntArray, IntArray]:
        """
        Let every ant build one giant tour over all cells with edge ``weights`` (N + 1, k).

        The lean path of :meth:`construct` for one tour per ant: all ants take
        exactly N steps, no conflicts, no battery bookkeeping (the cost is
        computed on the split tours). The step loop is compiled
        (:func:`.aco_kernel.construct_giant_tours`); the draws come from ``rng``
        here, one (N, ants) block per iteration.

        :returns: (agents, cells, prev, slots): the move log, as :meth:`construct`'s.

        """
        n, n_ant = self.n, self.n_ants
        draws = self.rng.random((n, n_ant))
        cells, prev, slots, brute = construct_giant_tours(
            np.ascontiguousarray(weights, dtype=float), self.cand, self.fallback,
            self.xy, self.xy_ext, draws)
        self.n_brute += int(brute)
        agents = np.broadcast_to(np.arange(n_ant), (n, n_ant))
        return (agents.T.reshape(-1), cells.T.reshape(-1), prev.T.reshape(-1),
                slots.T.reshape(-1))

    def _fallback(self, nodes: IntArray, ants: IntArray, visited: BoolArray) -> IntArray:
        """Nearest unvisited cell for agents whose candidates are all visited."""
        ext = self.fallback[nodes]
        free = ~visited[ants[:, None], ext]
        got = free.any(axis=1)
        out: IntArray = ext[np.arange(nodes.size), np.argmax(free, axis=1)]
        miss = np.flatnonzero(~got)
        if miss.size:
            xy = self.map.xy
            for ant in np.unique(ants[miss]):
                sel = miss[ants[miss] == ant]
                unv = np.flatnonzero(~visited[ant, :self.n])
                p = self.xy_ext[nodes[sel]]
                d2 = ((xy[unv, 0][None, :] - p[:, 0:1]) ** 2
                      + (xy[unv, 1][None, :] - p[:, 1:2]) ** 2)
                out[sel] = unv[np.argmin(d2, axis=1)]
                self.n_brute += sel.size
        return out

    def _plans(self, agents: IntArray, cells: IntArray, n_uav: int) -> List[Plan]:
        """Per-ant lists of per-UAV cell sequences from the move log."""
        order = np.argsort(agents, kind='stable')
        ag, ce = agents[order], cells[order]
        bounds = np.searchsorted(ag, np.arange(self.n_ants * n_uav + 1))
        tours = [ce[bounds[i]:bounds[i + 1]] for i in range(self.n_ants * n_uav)]
        if n_uav == 1:
            return [split_balanced(t, self.map.xy, self.depot_xy, self.n_uavs) for t in tours]
        return [tours[a * n_uav:(a + 1) * n_uav] for a in range(self.n_ants)]

    def run(self) -> Tuple[Plan, StopRule]:
        """Search until the stop rule; returns (best plan, StopRule)."""
        p = self.params
        rule = StopRule(p.patience, p.max_iterations)
        nn_plan = split_balanced(nearest_neighbour_order(self.map, self.depot), self.map.xy,
                                 self.depot_xy, self.n_uavs)
        l_nn = float(plan_lengths(nn_plan, self.map.xy, self.depot_xy, self.em).sum())
        tau0 = self.n_ants / max(l_nn, 1e-9)
        tau = self.tau = np.full(self.cand.shape, tau0)
        tau[self.cand == self.n] = 0.0
        best_plan: Optional[Plan] = None
        rows = self.cand.shape[0] * self.k
        while True:
            tau_a = tau if p.alpha == 1.0 else tau ** p.alpha
            n_uav = 1 if p.split == 'giant' else self.n_uavs
            if n_uav == 1:
                agents, cells, prev, slots = self.construct_giant(tau_a * self.eta_beta)
            else:
                costs, agents, cells, prev, slots = self.construct(tau_a * self.eta_beta, n_uav)
            plans = self._plans(agents, cells, n_uav)
            if n_uav == 1:
                costs = np.array([plan_lengths(pl, self.map.xy, self.depot_xy, self.em).sum()
                                  for pl in plans])
            best = int(np.argmin(costs))
            if costs[best] < rule.best * (1.0 - 1e-12):
                best_plan = plans[best]
            # Ant System update: evaporation, then every ant deposits Q / L on its edges.
            used = slots >= 0
            flat = prev[used] * self.k + slots[used]
            amount = (p.q / costs)[agents[used] // n_uav]
            tau *= (1.0 - p.rho)
            tau += np.bincount(flat, weights=amount, minlength=rows).reshape(tau.shape)
            if not rule.update(costs[best]):
                break
        assert best_plan is not None, 'the first iteration improves on an infinite cost'
        return best_plan, rule


class AcoPolicy(OfflinePlanPolicy):
    """
    Ant System baseline (paper section 5.1); flies its best plan via PlanPolicy.

    :param params: flat parameter dict (``aco.*`` keys) or an AcoParams; None = paper values.

    After ``reset``: ``history`` (best cost so far per iteration, m), ``iterations``,
    ``best_cost`` (m) and ``plans``.
    """

    name = 'aco'

    def __init__(self, params: Union[AcoParams, Mapping[str, Any], None] = None) -> None:
        super().__init__()
        self.params = params if isinstance(params, AcoParams) else AcoParams.from_params(params)

    def optimise(self, ctx: MissionContext) -> Tuple[Plan, StopRule]:
        """Run the Ant System on ``ctx`` (seeded from ``ctx.rng``)."""
        search = AntSystem(ctx.map, ctx.depot_xy, ctx.energy, ctx.n_uavs, self.params,
                           ctx.rng, ctx.depot)
        plans, rule = search.run()
        if self.params.split == 'giant' and self.params.balance == 'flown':
            plans = rebalance(plans, ctx.map.xy, ctx.depot_xy, ctx.energy)
        return plans, rule
