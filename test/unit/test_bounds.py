"""The lower bounds of docs/bounds.md against brute-force optima on tiny instances."""

import itertools
import math

from booby_inspection.core.bounds import (battery_trip_bound, held_karp_bound,
                                          inspection_time_bound, network_bounds)
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.mst import dense_prim, sparse_mst
from booby_inspection.core.planners.opportunistic import OpportunisticPolicy
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import run_mission
from hypothesis import given, settings, strategies as st
from maps_for_tests import line_map, PAPER
import numpy as np
import pytest


def fly(seq, xy, depot_xy, em, swaps=frozenset()):
    """
    Distance (m) and inspection times (s) of one UAV flying ``seq`` by the battery rule.

    ``swaps``: positions of ``seq`` before which the UAV makes a planned swap.
    """
    here, left, dist, times, now = tuple(depot_xy), em.capacity, 0.0, [], 0.0
    for k, c in enumerate(seq):
        via, d = em.plan_move(here, tuple(xy[c]), tuple(depot_xy), left, swap=k in swaps)
        if via:
            left = em.capacity - em.energy(math.dist(depot_xy, xy[c])) - em.rate * em.dwell
        else:
            left -= em.energy(d) + em.rate * em.dwell
        dist += d
        now += d / em.speed + em.dwell
        times.append(now)
        here = tuple(xy[c])
    return dist, times


def best_flight(seq, xy, depot_xy, em):
    """Least distance (m), last and summed inspection times (s) of ``seq`` over all swap sets."""
    best = [math.inf, math.inf, math.inf]
    for k in range(len(seq)):       # a swap before the first cell changes nothing
        for at in itertools.combinations(range(1, len(seq)), k):
            d, times = fly(seq, xy, depot_xy, em, frozenset(at))
            best = [min(best[0], d), min(best[1], times[-1]), min(best[2], sum(times))]
    return best


def optima(xy, depot_xy, n_uavs, em, planned=True):
    """
    Brute force over every ordered split into U sequences: min total, makespan, mean time.

    With ``planned`` every set of planned swaps of every sequence is tried too (each
    metric takes its own best set), else the UAVs swap only when they must.
    """
    n = len(xy)
    best = [math.inf, math.inf, math.inf]
    seen = {}

    def flight(part):
        if part not in seen:
            if planned:
                seen[part] = best_flight(part, xy, depot_xy, em)
            else:
                d, times = fly(part, xy, depot_xy, em)
                seen[part] = [d, times[-1], sum(times)]
        return seen[part]

    for perm in itertools.permutations(range(n)):
        for cuts in itertools.combinations_with_replacement(range(n + 1), n_uavs - 1):
            bounds = (0,) + cuts + (n,)
            flown = [flight(perm[a:b]) for a, b in zip(bounds, bounds[1:]) if b > a]
            best = [min(best[0], sum(f[0] for f in flown)),
                    min(best[1], max(f[1] for f in flown)),
                    min(best[2], sum(f[2] for f in flown) / n)]
    return best


@st.composite
def tiny_instances(draw):
    n = draw(st.integers(2, 6))
    flat = draw(st.lists(st.integers(0, 15), min_size=n, max_size=n, unique=True))
    xy = np.array([[0.5 * (f % 4), 0.5 * (f // 4)] for f in flat])
    depot = np.array([0.5 * draw(st.integers(0, 3)), 0.5 * draw(st.integers(0, 3))])
    n_uavs = draw(st.integers(1, 3 if n <= 5 else 2))
    far = float(np.hypot(*(xy - depot).T).max())
    trips = draw(st.sampled_from([1.0, 1.3, 2.0, 50.0]))   # battery: round trips to the farthest
    dwell = draw(st.sampled_from([0.0, 0.25]))
    reserve = draw(st.sampled_from([0.0, 2.0]))
    em = EnergyModel(capacity=5.8 * (2 * far * trips + 0.5) + 5.8 * dwell + reserve,
                     dwell=dwell, reserve=reserve)
    return xy, depot, n_uavs, em


@settings(max_examples=40, deadline=None)
@given(tiny_instances())
def test_every_bound_is_below_the_brute_force_optimum(instance):
    xy, depot, n_uavs, em = instance
    total, makespan, mean_time = optima(xy, depot, n_uavs, em)
    b = network_bounds(xy, depot, 0.5, n_uavs, em)
    assert b['total_distance_held_karp'] <= total + 1e-9
    assert b['total_distance_trips'] <= total + 1e-9
    assert b['total_distance'] <= total + 1e-9
    assert b['makespan'] <= makespan + 1e-9
    assert b['mean_inspection_time'] <= mean_time + 1e-9


def test_a_planned_swap_beats_the_battery_rule_and_the_bounds_stay_below():
    # One UAV, four cells, 25.5 J: flying by the battery rule alone it must swap far
    # from the depot; a planned swap nearer the depot flies 4.62 m instead of 5.12 m.
    xy = np.array([[1.0, 1.0], [1.0, 0.0], [0.0, 1.5], [0.5, 1.0]])
    em = EnergyModel(capacity=5.8 * (2 * 1.5 * 1.3 + 0.5))
    planned = optima(xy, np.zeros(2), 1, em)
    forced = optima(xy, np.zeros(2), 1, em, planned=False)
    assert planned[0] == pytest.approx(4.6213203) and forced[0] == pytest.approx(5.1180340)
    assert planned[1] < forced[1] - 0.4
    b = network_bounds(xy, np.zeros(2), 0.5, 1, em)
    assert b['total_distance'] <= planned[0] and b['makespan'] <= planned[1]


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 4),
       factor=st.sampled_from([1.05, 1.3, 3.0]), dwell=st.sampled_from([0.0, 0.5]),
       reserve=st.sampled_from([0.0, 20.0]))
def test_minmax_missions_with_planned_swaps_respect_every_bound(
        seed, uavs, factor, dwell, reserve):
    pipe_map, depot = line_map(seed, height=12, width=12, lines=3)
    far = np.hypot(*(pipe_map.xy - pipe_map.cell_to_xy(*depot)).T).max()
    capacity = factor * 5.8 * (2 * far + dwell) + reserve
    # batteries of 1.05 round trips leave nothing to hold for the airspace: the paper's model
    cfg = MissionConfig(uavs=uavs, seed=seed, battery_capacity=capacity,
                        battery_reserve=reserve, dwell_time=dwell, **PAPER)
    policy = make_planner('minmax')
    result = run_mission(pipe_map, depot, [0], policy, cfg)
    ratios = result.bound_ratios()
    for key in ('total_distance', 'makespan', 'mean_inspection_time', 'old_total_distance',
                'old_makespan', 'total_distance_held_karp', 'total_distance_trips'):
        assert ratios[key] >= 1.0 - 1e-9, key


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 8),
       planner=st.sampled_from(['minmax', 'booby', 'ota']), factor=st.sampled_from([2.0, 3.0]))
def test_bounds_hold_from_the_pads_of_a_deconflicted_fleet(seed, uavs, planner, factor):
    # One pad per UAV around the depot, some nearer to a cell than the depot: the bounds
    # take every depot distance pad_offset shorter, so they still bound the flown mission.
    pipe_map, depot = line_map(seed, height=12, width=12, lines=3)
    far = np.hypot(*(pipe_map.xy - pipe_map.cell_to_xy(*depot)).T).max()
    cfg = MissionConfig(uavs=uavs, seed=seed,       # + the 20 s separation_reserve
                        battery_capacity=factor * 5.8 * 2 * far + 5.8 * 20.0)
    result = run_mission(pipe_map, depot, [0], make_planner(planner), cfg)
    assert result.separation['conflicts'] == 0
    ratios = result.bound_ratios()
    for key in ('total_distance', 'makespan', 'mean_inspection_time',
                'total_distance_held_karp', 'total_distance_trips'):
        assert ratios[key] >= 1.0 - 1e-9, key


def test_held_karp_is_exact_for_one_uav_on_a_line():
    # Depot at the end of a line of 5 cells: the only optimal path is the line itself.
    xy = np.array([[0.5 * i, 0.0] for i in range(1, 6)])
    assert held_karp_bound(xy, (0.0, 0.0), 1) == pytest.approx(2.5)


def test_held_karp_beats_the_plain_mst_on_a_star():
    # A depot with three long arms: the MST has a degree-3 hub, a path cannot.
    arms = [(0.5 * k * dx, 0.5 * k * dy) for dx, dy in ((1, 0), (-1, 0), (0, 1))
            for k in range(1, 5)]
    xy = np.array(arms) + np.array([0.0, 5.0])
    pts = np.vstack([[0.0, 0.0], xy])
    plain = dense_prim(pts, np.zeros(len(pts)))
    assert held_karp_bound(xy, (0.0, 0.0), 1) > plain + 0.5


def test_sparse_and_dense_mst_agree_on_a_complete_graph():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 10, size=(30, 2))
    pi = rng.uniform(0, 1, size=30)
    rows, cols = np.triu_indices(30, 1)
    w = np.hypot(*(pts[rows] - pts[cols]).T)
    value, degree = sparse_mst(30, rows, cols, w, pi)
    assert value == pytest.approx(dense_prim(pts, pi))
    assert degree.sum() == 2 * 29


def test_battery_trip_bound_worked_by_hand():
    # Four cells 10 m out, 0.5 m apart at least, 20.6 m per battery, one UAV. A trip
    # holding m cells beyond r is > 2r + 0.5 (m - 1): beyond r = 9.55 m at most
    # three fit, beyond 9.8 m two; so two trips reach beyond 9.55 m. Crossings:
    # 1 up to 9.55 m, then 2 * 2 - 1 = 3 over the last 0.45 m.
    bound = battery_trip_bound(np.full(4, 10.0), 0.5, 1, 20.6)
    assert bound == pytest.approx(9.55 + 3 * 0.45)
    # a second UAV takes the second trip's way out: one crossing per trip
    assert battery_trip_bound(np.full(4, 10.0), 0.5, 2, 20.6) == pytest.approx(9.55 + 2 * 0.45)


def test_inspection_bound_is_the_fleet_pace_on_a_line():
    back = 0.5 * np.arange(1, 7)
    # one UAV: the k-th inspection no earlier than 0.5 k; mean of 0.5..3.0
    assert inspection_time_bound(back, 0.5, 1, 1.0) == pytest.approx(1.75)
    # six UAVs: each cell no earlier than its own distance
    assert inspection_time_bound(back, 0.5, 6, 1.0) == pytest.approx(1.75)
    assert inspection_time_bound(back, 0.5, 3, 2.0) == pytest.approx(1.75 / 2)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_flown_missions_respect_the_bounds_and_the_new_ones_are_stronger(seed):
    pipe_map, depot = line_map(seed)
    result = run_mission(pipe_map, depot, [0, 5], OpportunisticPolicy(),
                         MissionConfig(uavs=2, seed=seed))
    ratios = result.bound_ratios()
    bounds = result.bounds()
    for key in ('total_distance', 'makespan', 'mean_inspection_time', 'old_total_distance',
                'old_makespan', 'total_distance_held_karp', 'total_distance_trips'):
        assert ratios[key] >= 1.0 - 1e-9, key
    assert bounds['total_distance'] >= bounds['old_total_distance']
    assert bounds['total_distance_held_karp'] > bounds['old_total_distance']


def test_held_karp_stays_below_a_flown_path_whatever_the_candidate_graph():
    # With one candidate neighbour per cell the sparse MST is far above the true one;
    # the bound is the exact (dense) MST at the penalties, so it stays below any plan,
    # here one UAV flying the nearest-neighbour path from the depot.
    rng = np.random.default_rng(5)
    xy = rng.uniform(0, 20, size=(150, 2))
    here, left, path = np.zeros(2), list(range(150)), 0.0
    while left:
        k = min(left, key=lambda c: np.hypot(*(xy[c] - here)))
        path += float(np.hypot(*(xy[k] - here)))
        here = xy[k]
        left.remove(k)
    assert held_karp_bound(xy, (0.0, 0.0), 1, neighbours=1) <= path
