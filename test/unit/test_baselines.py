"""Baseline planners (OTA, random, ACO, PSO): world invariants, search behaviour, helpers."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.planners.aco import AcoParams, AcoPolicy, AntSystem
from booby_inspection.core.planners.plan_tools import (plan_lengths, split_balanced, StopRule,
                                                       tour_length)
from booby_inspection.core.planners.pso import PsoParams, PsoPolicy, SwapVelocity
from booby_inspection.core.planners.registry import make_planner, PLANNERS
from booby_inspection.core.policy import PlanPolicy
from booby_inspection.core.simulator import run_mission
from hypothesis import given, HealthCheck, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest

FAST = {'aco.max_iterations': 12, 'aco.patience': 4, 'pso.max_iterations': 12,
        'pso.patience': 4}


def _mission(seed, uavs, factor):
    pipe_map, depot = line_map(seed)
    # the plans' own lengths are counted from the depot: the paper's model flies them as is
    cfg = MissionConfig(uavs=uavs, seed=seed, **PAPER,
                        battery_capacity=battery_for(pipe_map, depot, factor, reserve_s=0.0))
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(5, pipe_map.n_cells), replace=False)
    return pipe_map, depot, defects, cfg


@pytest.mark.parametrize('name', ['ota', 'random', 'aco', 'pso'])
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 5), factor=st.sampled_from([1.2, 3.0]))
def test_world_invariants(name, seed, uavs, factor):
    pipe_map, depot, defects, cfg = _mission(seed, uavs, factor)
    policy = make_planner(name, FAST)
    result = run_mission(pipe_map, depot, defects, policy, cfg)
    em = EnergyModel.from_config(cfg)
    assert_mission_invariants(result, pipe_map, defects, em)
    # No two UAVs in one non-depot cell at once: each cell hosts exactly one (cell, time) visit.
    visits = [(c, t) for tour in result.tours for c, t in zip(tour.cells, tour.times)]
    assert len({c for c, _ in visits}) == len(visits) == pipe_map.n_cells
    if name in ('aco', 'pso'):
        # The flown tours are exactly the optimised plan, a partition of the cells.
        plans = [list(p) for p in policy.plans]
        assert [list(t.cells) for t in result.tours] == plans
        flat = np.concatenate([np.asarray(p, dtype=np.int64) for p in plans])
        assert np.array_equal(np.sort(flat), np.arange(pipe_map.n_cells))
        lengths = plan_lengths(plans, pipe_map.xy, pipe_map.cell_to_xy(*depot), em)
        assert result.metrics()['total_distance'] == pytest.approx(lengths.sum(), rel=1e-9)


@pytest.mark.parametrize('name', ['aco', 'pso'])
@pytest.mark.parametrize('seed', [0, 3])
def test_flown_balance_shortens_the_longest_tour(name, seed):
    # balance=length flies the search's best plan; balance=flown re-cuts that giant
    # tour by flown length: never a longer longest tour.
    pipe_map, depot, defects, cfg = _mission(seed, 4, 1.2)
    out = {}
    for balance in ('length', 'flown'):
        policy = make_planner(name, dict(FAST, **{f'{name}.balance': balance}))
        result = run_mission(pipe_map, depot, defects, policy, cfg)
        out[balance] = result.metrics()['max_tour_length']
        if balance == 'length':
            assert result.metrics()['total_distance'] == pytest.approx(policy.best_cost)
    assert out['flown'] <= out['length'] + 1e-9


@pytest.mark.parametrize('factor', [1.05, 1.5, 4.0])
@pytest.mark.parametrize('seed', [0, 1, 2])
def test_tour_length_equals_flown_distance(seed, factor):
    pipe_map, depot, _, cfg = _mission(seed, 3, factor)
    rng = np.random.default_rng(seed)
    order = rng.permutation(pipe_map.n_cells)
    plans = split_balanced(order, pipe_map.xy, pipe_map.cell_to_xy(*depot), 3)
    result = run_mission(pipe_map, depot, [0], PlanPolicy(plans), cfg)
    em = EnergyModel.from_config(cfg)
    depot_xy = pipe_map.cell_to_xy(*depot)
    swaps = 0
    for plan, tour in zip(plans, result.tours):
        flown = tour_length(pipe_map.xy[plan], depot_xy, em)
        assert flown == pytest.approx(tour.distance, rel=1e-9, abs=1e-9)
        swaps += tour.swaps
    if factor < 1.2:
        assert swaps > 0  # the detours are really exercised


def test_tour_length_rejects_out_of_range():
    with pytest.raises(ConfigError):
        tour_length(np.array([[0.0, 500.0]]), (0.0, 0.0), EnergyModel())
    assert tour_length(np.zeros((0, 2)), (0.0, 0.0), EnergyModel()) == 0.0


def test_split_balanced_partitions():
    pipe_map, depot = line_map(3)
    order = np.random.default_rng(0).permutation(pipe_map.n_cells)
    for parts in (1, 4, pipe_map.n_cells + 3):
        pieces = split_balanced(order, pipe_map.xy, pipe_map.cell_to_xy(*depot), parts)
        assert len(pieces) == parts
        assert np.array_equal(np.concatenate(pieces), order)


def test_swap_velocity_moves_to_target_and_prefix_is_sequential():
    rng = np.random.default_rng(5)
    for n in (1, 2, 7, 300):
        x, p = rng.permutation(n), rng.permutation(n)
        v = SwapVelocity(x, p, rng)
        assert np.array_equal(v.apply(x, 1.0), p)
        if v.size == 0:
            continue
        c = float(rng.random())
        y = v.apply(x, c)
        ref, left = x.copy(), int(np.floor(c * v.size))
        for cyc in v.order:  # the swap list, one transposition at a time
            j = int(v.start[cyc])
            while left and int(v.q[j]) != int(v.start[cyc]):
                k = int(v.q[j])
                ref[[j, k]] = ref[[k, j]]
                left -= 1
                j = k
        assert np.array_equal(y, ref)


def test_stop_rule():
    rule = StopRule(patience=3, max_iterations=100)
    costs = [10, 9, 9, 8, 8, 8, 8, 1]
    ran = 0
    for c in costs:
        ran += 1
        if not rule.update(c):
            break
    assert ran == 7 and rule.history == [10, 9, 9, 8, 8, 8, 8]
    capped = StopRule(patience=50, max_iterations=4)
    assert [capped.update(10 - i) for i in range(4)] == [True, True, True, False]


def _search_ctx(seed=2, uavs=3):
    pipe_map, depot = line_map(seed, height=30, width=30, lines=7)
    cfg = MissionConfig(uavs=uavs, seed=seed)
    return pipe_map, depot, cfg


@pytest.mark.parametrize('name, params', [
    ('aco', {'aco.patience': 5, 'aco.max_iterations': 200}),
    ('aco', {'aco.patience': 5, 'aco.max_iterations': 200, 'aco.split': 'concurrent'}),
    ('pso', {'pso.patience': 5, 'pso.max_iterations': 200, 'pso.init': 'random'}),
])
def test_search_improves_and_stops_by_rule(name, params):
    pipe_map, depot, cfg = _search_ctx()
    policy = make_planner(name, params)
    run_mission(pipe_map, depot, [0], policy, cfg)
    hist = policy.history
    assert hist[-1] < hist[0]  # it improves on the first iteration
    assert all(b <= a for a, b in zip(hist, hist[1:]))
    last = max(i for i in range(len(hist)) if i == 0 or hist[i] < hist[i - 1])
    assert len(hist) == last + 1 + 5 == policy.iterations
    assert policy.best_cost == hist[-1]


@pytest.mark.parametrize('name, key', [('aco', 'aco'), ('pso', 'pso')])
def test_max_iterations_caps_search(name, key):
    pipe_map, depot, cfg = _search_ctx()
    policy = make_planner(name, {f'{key}.patience': 1000, f'{key}.max_iterations': 3})
    run_mission(pipe_map, depot, [0], policy, cfg)
    assert policy.iterations == 3


@pytest.mark.parametrize('name', ['random', 'aco', 'pso'])
def test_reproducible_per_seed(name):
    pipe_map, depot, _ = _search_ctx()
    params = dict(FAST, **{'pso.init': 'random'})

    def tours(seed):
        cfg = MissionConfig(uavs=3, seed=seed)
        res = run_mission(pipe_map, depot, [0, 5], make_planner(name, params), cfg)
        return [list(t.cells) for t in res.tours]

    assert tours(1) == tours(1)
    assert tours(1) != tours(2)


def test_concurrent_construction_cost_is_true_length():
    pipe_map, depot, _, cfg = _mission(7, 4, 1.1)
    em = EnergyModel.from_config(cfg)
    depot_xy = pipe_map.cell_to_xy(*depot)
    params = AcoParams(split='concurrent', max_iterations=1)
    search = AntSystem(pipe_map, depot_xy, em, 4, params, np.random.default_rng(0), depot)
    costs, agents, cells, _, _ = search.construct(search.eta_beta, 4)
    for ant, plan in enumerate(search._plans(agents, cells, 4)):
        true = sum(tour_length(pipe_map.xy[p], depot_xy, em) for p in plan)
        assert costs[ant] == pytest.approx(true, rel=1e-9)


def test_registry_and_params():
    assert set(PLANNERS) >= {'ota', 'random', 'aco', 'pso'}
    assert make_planner('aco').name == 'aco' and make_planner('pso').name == 'pso'
    assert isinstance(make_planner('aco', {'aco.beta': 2}), AcoPolicy)
    assert make_planner('aco', {'aco.beta': 2}).params.beta == 2.0
    assert isinstance(make_planner('pso'), PsoPolicy)
    assert AcoParams() == AcoParams(alpha=1.0, beta=5.0, rho=0.5, q=1.0, ants=0,
                                    max_iterations=1000, patience=30)
    assert PsoParams().max_iterations == 1000 and PsoParams().patience == 30
    with pytest.raises(ConfigError, match='known: ') as err:
        make_planner('nope')
    assert all(name in str(err.value) for name in PLANNERS)
    with pytest.raises(ConfigError):
        make_planner('aco', {'aco.rho': 0})
    with pytest.raises(ConfigError):
        make_planner('pso', {'pso.init': 'magic'})
    with pytest.raises(ConfigError):
        make_planner('aco', {'aco.ants': 'many'})
