"""The minmax planner: giant tour, flown-length split, trips, polish, online repairs."""

import itertools

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.planners.flown_split import prefix_flown, split_flown
from booby_inspection.core.planners.giant_tour import giant_order
from booby_inspection.core.planners.minmax import MinmaxParams, MinmaxPolicy
from booby_inspection.core.planners.plan_tools import (flight_profile, plan_lengths,
                                                       split_balanced)
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.planners.trips import polish_piece, split_trips
from booby_inspection.core.simulator import run_mission
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map
from mission_checks import assert_mission_invariants
import numpy as np
import pytest


def _setup(seed, factor=1.5):
    pipe_map, depot = line_map(seed)
    em = EnergyModel(capacity=battery_for(pipe_map, depot, factor))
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


def _brute_split(order, xy, depot_xy, limit):
    p, best = xy[order], np.inf
    back = np.hypot(*(p - depot_xy).T)
    legs = np.hypot(*np.diff(p, axis=0).T)
    n = order.size
    for k in range(n):
        for cuts in itertools.combinations(range(1, n), k):
            bounds = (0,) + cuts + (n,)
            total = 0.0
            for a, b in zip(bounds, bounds[1:]):
                trip = back[a] + legs[a:b - 1].sum() + back[b - 1]
                if trip > limit + 1e-9:
                    break
                total += trip
            else:
                best = min(best, total)
    return best


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 8), slack=st.floats(1.0, 3.0))
def test_split_trips_is_the_least_total_within_the_limit(seed, n, slack):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-5, 5, size=(n, 2))
    order = np.arange(n)
    limit = 2 * float(np.hypot(*xy.T).max()) * slack
    trips = split_trips(order, xy, np.zeros(2), limit)
    assert [t.start for t in trips] == [0] + [t.stop for t in trips[:-1]]
    assert trips[-1].stop == n and all(t.length <= limit + 1e-9 for t in trips)
    assert sum(t.length for t in trips) == pytest.approx(_brute_split(order, xy, np.zeros(2),
                                                                      limit))


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), factor=st.sampled_from([1.05, 1.5]))
def test_polish_keeps_the_cells_and_never_flies_longer(seed, factor):
    pipe_map, depot, dxy, em = _setup(seed, factor)
    piece = np.random.default_rng(seed).permutation(pipe_map.n_cells)[:60]
    out = polish_piece(piece, pipe_map.xy, dxy, em)
    assert np.array_equal(np.sort(out), np.sort(piece))
    assert (flight_profile(pipe_map.xy[out], dxy, em)[0]
            <= flight_profile(pipe_map.xy[piece], dxy, em)[0] + 1e-9)


@pytest.mark.parametrize('uavs', [1, 3, 7])
def test_minmax_mission_flies_its_plan_exactly_once(uavs):
    pipe_map, depot = line_map(11)
    defects = [0, 7, 20]
    cfg = MissionConfig(uavs=uavs, seed=2, battery_capacity=battery_for(pipe_map, depot, 1.3))
    policy = make_planner('minmax')
    result = run_mission(pipe_map, depot, defects, policy, cfg)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    assert [t.cells for t in result.tours] == policy.plans   # no cell skipped, no wait
    lengths = plan_lengths(policy.plans, pipe_map.xy, pipe_map.cell_to_xy(*depot),
                           EnergyModel.from_config(cfg))
    assert [t.distance for t in result.tours] == pytest.approx(list(lengths))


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


def test_a_lost_uavs_cells_are_shared_out():
    pipe_map, depot = line_map(5)
    cfg = MissionConfig(uavs=3, seed=1, battery_capacity=battery_for(pipe_map, depot, 1.5))
    result = run_mission(pipe_map, depot, [3], make_planner('minmax'), cfg,
                         failures={0: 2.0})
    assert_mission_invariants(result, pipe_map, [3], EnergyModel.from_config(cfg))
    assert len(result.tours[0].cells) < 10
    assert result.tours[1].cells and result.tours[2].cells


@pytest.mark.parametrize('key, value', [('tsp_trials', 0), ('tours', 0),
                                        ('search_radius', -1.0), ('tolerance', 1.0)])
def test_bad_parameters_are_config_errors(key, value):
    with pytest.raises(ConfigError, match=f'minmax.{key}'):
        MinmaxPolicy({f'minmax.{key}': value})


def test_parameters_are_read_from_the_flat_dict():
    assert MinmaxParams.from_params({'minmax.tours': 1}).tours == 1


def test_polish_flies_a_line_from_its_near_end():
    # Ten cells on a line east of the depot: out along the line is 5 m; from the far
    # end it is 10 m. Given either order, the polish flies 5 m.
    xy = np.array([[0.5 * i, 0.0] for i in range(1, 11)])
    em = EnergyModel()
    for piece in (np.arange(10), np.arange(10)[::-1].copy()):
        out = polish_piece(piece, xy, np.zeros(2), em)
        assert flight_profile(xy[out], np.zeros(2), em)[0] == pytest.approx(5.0)
