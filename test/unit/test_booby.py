"""The booby heuristic: Eqs. 5-9, central control, role state machines, invariants."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.pipe_map import PipeMap
from booby_inspection.core.planners.booby import (
    agent_rng, BoobyParams, BoobyPolicy, initial_assignment, PRIMARY, SECONDARY)
from booby_inspection.core.planners.booby_rules import (
    join_fitness, role_split, temp_quota, temp_rounds)
from booby_inspection.core.simulator import run_mission
from booby_inspection.core.zoning import best_k, make_zones, score_k
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest


# -- equations --------------------------------------------------------------
@pytest.mark.parametrize('uavs,expected', [(1, (1, 0)), (2, (1, 1)), (7, (4, 3)), (16, (8, 8))])
def test_role_split_eqs_5_6(uavs, expected):
    assert role_split(uavs) == expected


def test_role_split_rejects_empty_fleet():
    with pytest.raises(ValueError):
        role_split(0)


def test_temp_quota_eq_7_spans_one_to_u():
    assert temp_quota(100, 100, 500, 8) == 1      # smallest zone: one request
    assert temp_quota(500, 100, 500, 8) == 8      # largest zone: U requests
    assert temp_quota(300, 100, 500, 8) == 5      # 0.5 * 7 + 1 = 4.5 -> 5 (half up)
    assert temp_quota(250, 250, 250, 6) == 6      # one size (or one zone): U
    assert temp_quota(123, 10, 900, 1) == 1       # U = 1


@given(size=st.integers(1, 1000), lo=st.integers(1, 1000), span=st.integers(0, 1000),
       uavs=st.integers(1, 64))
def test_temp_quota_always_in_range(size, lo, span, uavs):
    hi = lo + span
    size = min(max(size, lo), hi)
    assert 1 <= temp_quota(size, lo, hi, uavs) <= uavs


def test_temp_rounds_eq_9():
    assert temp_rounds(1000, 1000, 16) == 16      # untouched zone: U rounds
    assert temp_rounds(0, 1000, 16) == 1
    assert temp_rounds(700, 1000, 11) == 8        # 0.7 * 10 + 1 = 8
    assert temp_rounds(5, 10, 1) == 1


def test_join_fitness_eq_8():
    assert join_fitness(3, 10.0) == pytest.approx(2 * 3 - 10.0)
    assert join_fitness(0, 0.0) == 0
    assert join_fitness(5, 1.0, w_defects=1.0, w_cost=2.0) == pytest.approx(3.0)


# -- central control ----------------------------------------------------------
def _zoning(k, seed=0):
    pipe_map, _ = line_map(seed, 30, 30, 8)
    return make_zones(pipe_map, k, seed)


def test_initial_assignment_largest_zones_first_and_leftovers_secondary():
    zoning = _zoning(3)
    plan = initial_assignment(zoning, 8, seed=1)        # 4 primaries, 3 zones
    roles = [role for _, role, _ in plan]
    assert roles.count(PRIMARY) == 3 and roles.count(SECONDARY) == 5
    zones = sorted(z for _, role, z in plan if role == PRIMARY)
    assert zones == [0, 1, 2]
    assert len({z for _, r, z in plan if r == PRIMARY}) == 3   # never two primaries


def test_initial_assignment_few_uavs_take_the_largest_zones():
    zoning = _zoning(5)
    plan = initial_assignment(zoning, 3, seed=2)        # 2 primaries, 5 zones
    primary_zones = {z for _, r, z in plan if r == PRIMARY}
    largest = set(np.argsort(-zoning.sizes, kind='stable')[:2].tolist())
    assert primary_zones == largest


def test_single_uav_is_primary():
    plan = initial_assignment(_zoning(2), 1, seed=0)
    assert plan[0][1] == PRIMARY


def test_zoning_is_seeded_and_partitions_the_map():
    pipe_map, _ = line_map(4, 30, 30, 8)
    a, b = make_zones(pipe_map, 4, 7), make_zones(pipe_map, 4, 7)
    assert np.array_equal(a.labels, b.labels)
    assert a.sizes.sum() == pipe_map.n_cells
    assert sorted(np.concatenate(a.members).tolist()) == list(range(pipe_map.n_cells))


def test_auto_k_scores_every_k_and_picks_a_clear_optimum():
    # Three far-apart blobs of pipe: every index should prefer k = 3.
    grid = np.zeros((60, 60), dtype=bool)
    for r, c in [(5, 5), (5, 45), (45, 25)]:
        grid[r:r + 8, c:c + 8] = True
    pipe_map = PipeMap(grid)
    scores = score_k(pipe_map.xy, range(2, 7), seed=0)
    assert sorted(scores) == [2, 3, 4, 5, 6]
    assert best_k(scores) == 3
    zoning = make_zones(pipe_map, 0, seed=0, k_max=6)
    assert zoning.k == 3 and zoning.scores is not None


# -- missions ---------------------------------------------------------------
class CheckedBooby(BoobyPolicy):
    """BoobyPolicy that checks the board's invariants after every decision."""

    def reset(self, ctx):
        super().reset(ctx)
        self.checks = 0

    def decide(self, uav, now):
        choice = super().decide(uav, now)
        board = self.board
        roles = [(a.st.role, a.st.zone) for a in self.agents]
        for z in range(board.zoning.k):
            holders = [u for u, (r, zz) in enumerate(roles) if r == PRIMARY and zz == z]
            assert len(holders) <= 1, f'zone {z} has primaries {holders}'
            assert board.primary_of[z] == (holders[0] if holders else -1)
        self.checks += 1
        return choice


def _assignments(board):
    """Per (uav, assignment number): join and temp request counts and the quota bound."""
    per = {}
    count = {}
    for op in board.log:
        if op[0] == 'role' and op[2] == PRIMARY:
            count[op[1]] = count.get(op[1], 0) + 1
            per[(op[1], count[op[1]])] = {'join': 0, 'temp': 0, 'zone': op[3]}
        elif op[0] == 'post':
            _, kind, primary, zone = op
            key = (primary, count[primary])
            assert per[key]['zone'] == zone
            per[key][kind] += 1
    return per


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 12), k=st.integers(1, 5),
       battery=st.sampled_from([1.1, 2.0, 100.0]))
def test_booby_invariants_on_random_maps(seed, uavs, k, battery):
    pipe_map, depot = line_map(seed, 26, 26, 6)
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(12, pipe_map.n_cells), replace=False)
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=k,
                        battery_capacity=battery_for(pipe_map, depot, battery))
    policy = CheckedBooby()
    result = run_mission(pipe_map, depot, defects, policy, cfg)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    assert policy.checks > 0
    sizes = policy.zoning.sizes
    for (uav, _), got in _assignments(policy.board).items():
        assert got['join'] == 1, 'exactly one join request per primary assignment'
        quota = temp_quota(sizes[got['zone']], sizes.min(), sizes.max(), uavs)
        assert got['temp'] <= quota, 'temporary requests beyond the Eq. 7 quota'
    for req in policy.board.requests.values():
        assert not (req.taken_by >= 0 and req.withdrawn), 'a request both taken and withdrawn'


def _mission(seed, uavs=6, k=3):
    pipe_map, depot = line_map(11, 30, 30, 8)
    rng = np.random.default_rng(5)
    defects = rng.choice(pipe_map.n_cells, size=15, replace=False)
    return run_mission(pipe_map, depot, defects, BoobyPolicy(),
                       MissionConfig(uavs=uavs, seed=seed, zones_k=k))


def test_same_seed_same_mission_different_seed_different():
    a, b, c = _mission(1), _mission(1), _mission(2)
    assert [t.cells for t in a.tours] == [t.cells for t in b.tours]
    assert [d['time'] for d in a.defects] == [d['time'] for d in b.defects]
    assert [t.roles for t in a.tours] == [t.roles for t in b.tours]
    assert [t.cells for t in a.tours] != [t.cells for t in c.tours]


def test_roles_are_reported_with_times():
    result = _mission(3, uavs=6, k=3)
    first = [t.roles[0] for t in result.tours]
    assert sum(1 for _, role, _ in first if role == PRIMARY) == 3
    assert all(r[0] == 0.0 for r in first)


def test_more_uavs_than_twice_the_zones_still_completes():
    result = _mission(4, uavs=12, k=2)   # U > 2k: leftover primaries become secondaries
    assert sum(len(t.cells) for t in result.tours) == result.n_cells


def test_hand_worked_single_primary_on_a_line():
    # One UAV, one zone, five cells in a row, depot one cell west of them.
    # Primary: random first cell f, then straight east (heading kept), then the
    # nearest free cell west of f, then west to the end.
    grid = np.zeros((1, 6), dtype=bool)
    grid[0, 1:] = True
    pipe_map = PipeMap(grid, resolution=0.5)
    seed = 3
    f = int(agent_rng(seed, 0).integers(5))
    cfg = MissionConfig(uavs=1, seed=seed, zones_k=1, **PAPER)     # worked by hand from the depot
    result = run_mission(pipe_map, (0, 0), [], BoobyPolicy(), cfg)
    expected = list(range(f, 5)) + list(range(f - 1, -1, -1))
    assert result.tours[0].cells == expected
    dist = (0.5 * (f + 1) + 0.5 * (4 - f) + (0.5 * (4 - f + 1) if f > 0 else 0)
            + 0.5 * max(0, f - 1))
    assert result.tours[0].distance == pytest.approx(dist)
    assert result.tours[0].roles == [[0.0, PRIMARY, 0]]


def test_ars_mode_inspects_the_defect_neighbours_next():
    # A plus-shaped junction: finding the defect at the centre sends the UAV to
    # its remaining 8-neighbours before anything else.
    grid = np.zeros((9, 9), dtype=bool)
    grid[4, :] = True
    grid[:, 4] = True
    pipe_map = PipeMap(grid, resolution=0.5)
    centre = pipe_map.cell_index(4, 4)
    nbrs = {int(c) for c in pipe_map.neighbours8[centre] if c >= 0}
    params = BoobyParams(k=1)
    result = run_mission(pipe_map, (4, 0), [centre], BoobyPolicy(params),
                         MissionConfig(uavs=1, seed=0))
    cells = result.tours[0].cells
    i = cells.index(centre)
    pending = nbrs - set(cells[:i])
    assert set(cells[i + 1:i + 1 + len(pending)]) == pending
