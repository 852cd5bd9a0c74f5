"""The minmax planner: giant tour, trip split, planned swaps, determinism, online repairs."""

import itertools

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.engine import MissionEngine
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.planners.flown_split import prefix_flown, split_flown
from booby_inspection.core.planners.giant_tour import giant_order, resolve_trips
from booby_inspection.core.planners.minmax import MinmaxParams, MinmaxPolicy
from booby_inspection.core.planners.plan_tools import (flight_profile, plan_lengths,
                                                       split_balanced)
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.planners.trip_split import (piece_plan, piece_time,
                                                       split_trip_pieces, TourCosts)
from booby_inspection.core.simulator import planner_rng, run_mission
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest


def _setup(seed, factor=1.5):
    pipe_map, depot = line_map(seed)
    em = EnergyModel(capacity=battery_for(pipe_map, depot, factor, reserve_s=0.0))
    return pipe_map, depot, pipe_map.cell_to_xy(*depot), em


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), factor=st.sampled_from([1.05, 1.5, 20.0]))
def test_prefix_flown_ends_at_the_simulators_flown_length(seed, factor):
    pipe_map, depot, dxy, em = _setup(seed, factor)
    order = np.random.default_rng(seed).permutation(pipe_map.n_cells)
    cum = prefix_flown(pipe_map.xy[order], dxy, em)
    assert np.all(np.diff(cum) >= 0)
    for k in (1, order.size // 2, order.size):
        assert cum[k - 1] == pytest.approx(flight_profile(pipe_map.xy[order[:k]], dxy, em)[0])


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 6),
       factor=st.sampled_from([1.05, 1.5, 20.0]), reverse=st.booleans())
def test_split_flown_partitions_and_beats_the_length_split(seed, uavs, factor, reverse):
    pipe_map, depot, dxy, em = _setup(seed, factor)
    order = giant_order(pipe_map, depot, dxy, trials=1, seed=seed + 1)
    pieces = split_flown(order, pipe_map.xy, dxy, em, uavs, reverse=reverse)
    assert len(pieces) == uavs
    assert np.array_equal(np.sort(np.concatenate(pieces)), np.arange(pipe_map.n_cells))
    mine = plan_lengths(pieces, pipe_map.xy, dxy, em).max()
    naive = plan_lengths(split_balanced(order, pipe_map.xy, dxy, uavs), pipe_map.xy, dxy,
                         em).max()
    assert mine <= naive * (1 + 1e-3) + 1e-9


def test_giant_order_is_a_reproducible_permutation():
    pipe_map, depot, dxy, _ = _setup(4)
    a = giant_order(pipe_map, depot, dxy, trials=1, seed=9)
    assert np.array_equal(np.sort(a), np.arange(pipe_map.n_cells))
    assert np.array_equal(a, giant_order(pipe_map, depot, dxy, trials=1, seed=9))


def _brute_piece(back, legs, limit, a, b, dw=0.0):
    """Least time (m) of positions a..b-1 as battery trips, the last one open; dw m per cell."""
    best = np.inf
    for k in range(b - a):
        for cuts in itertools.combinations(range(a + 1, b), k):
            bounds = (a,) + cuts + (b,)
            total = 0.0
            for x, y in zip(bounds, bounds[1:]):
                if back[x] + legs[x:y - 1].sum() + back[y - 1] + dw * (y - x) > limit:
                    break
                total += (back[x] + legs[x:y - 1].sum() + dw * (y - x)
                          + (back[y - 1] if y < b else 0.0))
            else:
                best = min(best, total)
    return best


def _brute_minmax(back, legs, limit, n_parts, dw=0.0):
    n, best = back.size, np.inf
    for cuts in itertools.combinations_with_replacement(range(n + 1), n_parts - 1):
        bounds = (0,) + cuts + (n,)
        worst = max(_brute_piece(back, legs, limit, x, y, dw) if y > x else 0.0
                    for x, y in zip(bounds, bounds[1:]))
        best = min(best, worst)
    return best


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 8), parts=st.integers(1, 3),
       slack=st.floats(1.0, 4.0), dwell=st.sampled_from([0.0, 0.5]),
       reserve=st.sampled_from([0.0, 30.0]))
def test_split_trip_pieces_is_the_least_longest_piece(seed, n, parts, slack, dwell, reserve):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-5, 5, size=(n, 2))
    far = float(np.hypot(*xy.T).max())
    em = EnergyModel(capacity=(2 * far + dwell) * slack * 5.8 + reserve + 1e-3, dwell=dwell,
                     reserve=reserve)
    costs = TourCosts.of(np.arange(n), xy, np.zeros(2), em)
    dw = dwell * em.speed
    pieces = split_trip_pieces(costs, parts, tolerance=1e-6)
    assert len(pieces) == parts
    flat = [t for p in pieces for t in p]
    assert [t[0] for t in flat] == [0] + [t[1] for t in flat[:-1]] and flat[-1][1] == n
    legs = np.hypot(*np.diff(xy, axis=0).T)
    reach = (em.capacity - em.reserve) * em.speed / em.rate
    for i, j in flat:       # every trip, the open ones too, fits a battery with its dwells
        assert (costs.back[i] + legs[i:j - 1].sum() + costs.back[j - 1] + dw * (j - i)
                <= reach + 1e-9)
    longest = max(piece_time(costs, p) for p in pieces)
    assert longest == pytest.approx(_brute_minmax(costs.back, legs, costs.limit, parts, dw),
                                    rel=1e-5, abs=1e-9)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_resolve_trips_keeps_each_trips_cells_and_never_lengthens_it(seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-5, 5, size=(40, 2))
    order = rng.permutation(40)
    trips = [(0, 12, False), (12, 13, False), (13, 30, False), (30, 40, True)]
    new = resolve_trips(order, xy, np.zeros(2), trips, trials=1, seed=seed + 1)

    def length(cells, is_open):
        p = np.vstack([[0.0, 0.0], xy[cells]] + ([] if is_open else [[[0.0, 0.0]]]))
        return np.hypot(*np.diff(p, axis=0).T).sum()

    for i, j, is_open in trips:
        assert sorted(new[i:j]) == sorted(order[i:j])
        assert length(new[i:j], is_open) <= length(order[i:j], is_open) + 1e-9
    # the open trip (its flight home not counted) ends at its far end
    assert length(new[30:], True) <= length(new[30:][::-1], True) + 1e-9
    assert any(length(new[i:j], o) < length(order[i:j], o) - 1e-6 for i, j, o in trips)


def test_piece_plan_flies_closed_trips_densest_first_and_the_open_one_last():
    # depot at 0; a far trip of 2 cells, a near dense trip of 3 cells, an open trip
    xy = np.array([[9.0, 0], [9.5, 0], [1.0, 0], [1.5, 0], [2.0, 0], [5.0, 0], [6.0, 0]])
    costs = TourCosts.of(np.arange(7), xy, np.zeros(2), EnergyModel(capacity=5.8 * 40))
    seq, swaps = piece_plan(np.arange(7), costs, [(0, 2), (2, 5), (5, 7)])
    assert seq.tolist() == [2, 3, 4, 0, 1, 5, 6] and swaps == {3, 5}


@pytest.mark.parametrize('uavs, dwell, reserve', [(1, 0.0, 0.0), (3, 0.0, 0.0), (7, 0.0, 0.0),
                                                  (3, 0.5, 40.0)])
def test_minmax_mission_flies_its_plan_exactly_once(uavs, dwell, reserve):
    pipe_map, depot = line_map(11)
    defects = [0, 7, 20]
    # the plan is counted from the depot: the paper's model flies it leg for leg
    cfg = MissionConfig(uavs=uavs, seed=2, dwell_time=dwell, battery_reserve=reserve, **PAPER,
                        battery_capacity=battery_for(pipe_map, depot, 1.3, reserve_s=0.0)
                        + reserve
                        + 5.8 * dwell * 40)
    policy = make_planner('minmax')
    result = run_mission(pipe_map, depot, defects, policy, cfg)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    assert [t.cells for t in result.tours] == policy.plans   # no cell skipped, no wait
    # every swap is a planned one (the battery rule never had to swap), and the
    # distance is the planned trips': legs, via the depot before each planned swap
    assert [t.swaps for t in result.tours] == [len(s) for s in policy.swaps]
    dxy = pipe_map.cell_to_xy(*depot)
    for plan, swaps, tour in zip(policy.plans, policy.swaps, result.tours):
        pts = [dxy]
        for k, c in enumerate(plan):
            pts += [dxy, pipe_map.xy[c]] if k in swaps else [pipe_map.xy[c]]
        assert tour.distance == pytest.approx(np.hypot(*np.diff(pts, axis=0).T).sum())


def test_search_around_a_defect_takes_its_own_neighbours_first():
    pipe_map, depot = line_map(3)
    cfg = MissionConfig(uavs=2, seed=1)
    plain = run_mission(pipe_map, depot, [], make_planner('minmax'), cfg)
    plan = plain.tours[0].cells
    defect = plan[len(plan) // 2]
    policy = make_planner('minmax', {'minmax.search_radius': 0.75})
    result = run_mission(pipe_map, depot, [defect], policy, cfg)
    cells = result.tours[0].cells
    k = cells.index(defect)
    near = {c for c in plan[k + 1:] if pipe_map.distance(c, defect) <= 0.75 + 1e-9}
    assert near and set(cells[k + 1:k + 1 + len(near)]) == near
    assert policy.searches >= 1


def _planned(seed=3, uavs=2, factor=1.2, params=None):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=uavs, seed=1, **PAPER,     # swaps as counted from the depot
                        battery_capacity=battery_for(pipe_map, depot, factor, reserve_s=0.0))
    engine = MissionEngine(pipe_map, depot, [], cfg)
    policy = make_planner('minmax', params)
    policy.reset(engine.context(planner_rng(cfg.seed)))
    return pipe_map, engine, policy


def test_a_planned_swap_on_a_cell_walked_past_moves_to_the_next_cell():
    _, engine, policy = _planned()
    plan, p = policy.plans[0], min(policy.swaps[0])
    assert policy.decide(0, 0.0) == plan[0]
    for c in plan[:p + 1]:              # cells 0..p inspected meanwhile (by whoever)
        engine.world.inspected[c] = True
    assert policy.decide(0, 0.0) == plan[p + 1]
    assert policy.swap_first(0) and p not in policy.swaps[0]


def test_a_search_keeps_the_planned_swaps_of_the_cells_left():
    pipe_map, engine, policy = _planned(params={'minmax.search_radius': 0.75})
    plan = list(policy.plans[0])
    k = max(policy.swaps[0]) - 1        # a defect next to the last trip's first cell
    swaps = {p for p in policy.swaps[0] if p > k}
    policy._next[0] = k
    for c in plan[:k + 1]:
        engine.world.inspected[c] = True
    policy.on_inspected(0, plan[k], True, 0.0)
    assert policy.searches == 1
    new, moved = policy.plans[0], policy.swaps[0]
    near = {c for c in plan[k + 1:] if pipe_map.distance(c, plan[k]) <= 0.75 + 1e-9}
    assert plan[k + 1] in near          # that trip's start is searched first ...
    # ... and passes its swap on to the next cell of the plan not searched
    want = {next(c for c in plan[p:] if c not in near) for p in swaps}
    assert {new[p] for p in moved} == want and len(moved) == len(swaps)


def test_a_lost_uavs_cells_are_shared_out():
    pipe_map, depot = line_map(5)
    cfg = MissionConfig(uavs=3, seed=1, battery_capacity=battery_for(pipe_map, depot, 1.5))
    planned = make_planner('minmax')
    run_mission(pipe_map, depot, [3], planned, cfg)          # the same plan, no loss
    result = run_mission(pipe_map, depot, [3], make_planner('minmax'), cfg,
                         failures={0: 2.0})
    assert_mission_invariants(result, pipe_map, [3], EnergyModel.from_config(cfg))
    assert len(result.tours[0].cells) < 10
    for v in (1, 2):        # each survivor swaps its battery before its share of the rest
        tour, mine = result.tours[v], set(planned.plans[v])
        first = next(c for c in tour.cells if c not in mine)
        k = tour.waypoints.index(first)
        assert 0 < k and tour.waypoints[k - 1] == -1, (v, tour.waypoints[max(0, k - 3):k + 1])


def test_the_same_seed_gives_the_same_plan():
    pipe_map, depot = line_map(8)
    cfg = MissionConfig(uavs=3, seed=4, battery_capacity=battery_for(pipe_map, depot, 1.3))
    runs = [make_planner('minmax') for _ in range(2)]
    for policy in runs:
        run_mission(pipe_map, depot, [], policy, cfg)
    assert runs[0].plans == runs[1].plans and runs[0].swaps == runs[1].swaps
    assert any(runs[0].swaps)


@pytest.mark.parametrize('key, value', [('tsp_trials', 0), ('tours', 0), ('rounds', -1),
                                        ('search_radius', -1.0), ('tolerance', 1.0)])
def test_bad_parameters_are_config_errors(key, value):
    with pytest.raises(ConfigError, match=f'minmax.{key}'):
        MinmaxPolicy({f'minmax.{key}': value})


def test_parameters_are_read_from_the_flat_dict():
    assert MinmaxParams.from_params({'minmax.tours': 1}).tours == 1
