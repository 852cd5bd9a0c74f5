"""The compiled ACO construction makes exactly the choices of the former numpy lockstep loop."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.planners.aco import AcoParams, AntSystem
from maps_for_tests import battery_for, line_map
import numpy as np
import pytest


def lockstep_reference(search, weights, draws):
    """Build the giant tours as aco.py did before the kernel (numpy; kept as the oracle)."""
    n, k, n_ant = search.n, search.k, search.n_ants
    stride = n + 1
    visited = np.zeros(n_ant * stride, dtype=bool)
    visited[n::stride] = True
    base = np.arange(n_ant) * stride
    ants = np.arange(n_ant)
    cur = np.full(n_ant, n, dtype=np.int64)
    log_cell = np.empty((n, n_ant), dtype=np.int64)
    log_prev = np.empty((n, n_ant), dtype=np.int64)
    log_slot = np.empty((n, n_ant), dtype=np.int64)
    last = k - 1
    for step in range(n):
        cand = search.cand[cur]
        avail = ~visited[base[:, None] + cand]
        cw = np.cumsum(weights[cur] * avail, axis=1)
        tot = cw[:, last]
        slot = np.minimum((cw <= (draws[step] * tot)[:, None]).sum(axis=1), last)
        ok = avail[ants, slot] & (tot > 0)
        target = cand[ants, slot]
        if not ok.all():
            bad = np.flatnonzero(~ok)
            has = avail[bad].any(axis=1)
            hb = bad[has]
            slot[hb] = np.argmax(avail[hb], axis=1)
            target[hb] = cand[hb, slot[hb]]
            nb = bad[~has]
            if nb.size:
                slot[nb] = -1
                target[nb] = search._fallback(cur[nb], nb, visited.reshape(n_ant, stride))
        visited[base + target] = True
        log_cell[step] = target
        log_prev[step] = cur
        log_slot[step] = slot
        cur = target
    return log_cell, log_prev, log_slot


@pytest.mark.parametrize('seed,candidates,ants', [(1, 16, 3), (2, 2, 4), (3, 1, 2), (4, 5, 1)])
def test_kernel_matches_the_numpy_lockstep_loop(seed, candidates, ants):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=3, seed=seed, battery_capacity=battery_for(pipe_map, depot, 3.0))
    em = EnergyModel.from_config(cfg)
    rng = np.random.default_rng(seed)
    params = AcoParams(candidates=candidates, ants=ants, max_iterations=1)
    search = AntSystem(pipe_map, pipe_map.cell_to_xy(*depot), em, 3, params,
                       np.random.default_rng(seed), depot)
    # Uneven weights, some zero (a pheromone underflow), so every branch is taken.
    weights = rng.random(search.cand.shape) ** 4
    weights[rng.random(weights.shape) < 0.2] = 0.0
    draws = rng.random((search.n, search.n_ants))
    search.rng = _Fixed(draws)
    agents, cells, prev, slots = search.construct_giant(weights)
    ref_cell, ref_prev, ref_slot = lockstep_reference(search, weights, draws)
    assert np.array_equal(cells, ref_cell.T.reshape(-1))
    assert np.array_equal(prev, ref_prev.T.reshape(-1))
    assert np.array_equal(slots, ref_slot.T.reshape(-1))
    assert np.array_equal(agents, np.repeat(np.arange(search.n_ants), search.n))
    for tour in cells.reshape(search.n_ants, search.n):
        assert sorted(tour) == list(range(search.n))     # every cell once per ant
    if candidates <= 2:
        assert (slots == -1).any()                       # the fallback path was exercised


class _Fixed:
    """A stand-in Generator whose ``random`` returns a fixed block of draws."""

    def __init__(self, draws):
        self.draws = draws

    def random(self, shape):
        """Return the fixed draws (``shape`` must match)."""
        assert tuple(shape) == self.draws.shape
        return self.draws
