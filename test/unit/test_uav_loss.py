"""UAV loss in the in-process simulator: the survivors finish the mission, nothing lost."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.planners.booby import BoobyPolicy, LOST, PRIMARY
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.policy import LOST as LOST_DECISION
from booby_inspection.core.simulator import run_mission
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest

FAST = {'aco.max_iterations': 5, 'aco.patience': 2, 'pso.max_iterations': 5,
        'pso.patience': 2}


def _schedule(rng, uavs, losses, horizon):
    lost = rng.choice(uavs, size=losses, replace=False)
    return {int(u): float(rng.uniform(0, horizon)) for u in lost}


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(2, 8),
       planner=st.sampled_from(['booby', 'ota', 'random', 'aco', 'pso', 'minmax']),
       delay=st.sampled_from([0.0, 2.0, 30.0]), data=st.data())
def test_survivors_inspect_everything_exactly_once(seed, uavs, planner, delay, data):
    pipe_map, depot = line_map(seed, 24, 24, 6)
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(10, pipe_map.n_cells), replace=False)
    losses = data.draw(st.integers(1, uavs - 1), label='losses')
    horizon = pipe_map.n_cells * pipe_map.resolution / uavs * 1.5
    failures = _schedule(rng, uavs, losses, horizon)
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=3, loss_detection_delay=delay,
                        battery_capacity=battery_for(pipe_map, depot, 1.5, reserve_s=0.0), **PAPER)
    result = run_mission(pipe_map, depot, defects, make_planner(planner, FAST), cfg,
                         failures=failures)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    for u, t_fail in failures.items():
        tour = result.tours[u]
        if tour.lost_at is not None:
            assert tour.lost_at == pytest.approx(t_fail)
            assert all(t <= t_fail + 1e-9 for t in tour.times), 'a lost UAV kept inspecting'


def test_a_lost_primarys_zone_gets_a_new_primary():
    pipe_map, depot = line_map(21, 30, 30, 8)
    cfg = MissionConfig(uavs=4, seed=2, zones_k=2)
    base = run_mission(pipe_map, depot, [], BoobyPolicy(), cfg)
    primary = next(u for u, t in enumerate(base.tours) if t.roles[0][1] == PRIMARY)
    zone = base.tours[primary].roles[0][2]
    policy = BoobyPolicy()
    result = run_mission(pipe_map, depot, [], policy, cfg, failures={primary: 5.0},
                         loss_detection_delay=1.0)
    assert result.tours[primary].roles[-1][1] == LOST
    later_primaries = [u for u, t in enumerate(result.tours) if u != primary and any(
        role == PRIMARY and z == zone and time >= 6.0 for time, role, z in t.roles)]
    assert later_primaries, "nobody took over the lost primary's zone"
    assert sum(len(t.cells) for t in result.tours) == pipe_map.n_cells


def test_losses_cost_mission_time_not_cells():
    pipe_map, depot = line_map(8, 30, 30, 8)
    cfg = MissionConfig(uavs=4, seed=1, zones_k=2)
    base = run_mission(pipe_map, depot, [], BoobyPolicy(), cfg)
    hit = run_mission(pipe_map, depot, [], BoobyPolicy(), cfg, failures={0: 3.0, 1: 4.0})
    assert sum(len(t.cells) for t in hit.tours) == pipe_map.n_cells
    assert hit.makespan > base.makespan


# -- runtime-detected losses (what the ROS world node reports) -----------------
class LoseAtDecision:
    """Wrap a policy: UAV ``u`` answers ``LOST`` from its ``n``-th decision on (1-based)."""

    def __init__(self, policy, schedule):
        self.policy, self.schedule, self.calls = policy, dict(schedule), {}
        self.name = policy.name
        self.lost_at = {}

    def __getattr__(self, name):
        return getattr(self.policy, name)

    def decide(self, uav, now):
        self.calls[uav] = self.calls.get(uav, 0) + 1
        if uav in self.schedule and self.calls[uav] >= self.schedule[uav]:
            self.lost_at.setdefault(uav, now)
            return LOST_DECISION
        return self.policy.decide(uav, now)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(2, 6),
       planner=st.sampled_from(['booby', 'ota', 'aco']), data=st.data())
def test_a_uav_that_answers_lost_is_lost_then(seed, uavs, planner, data):
    pipe_map, depot = line_map(seed, 24, 24, 6)
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(10, pipe_map.n_cells), replace=False)
    lost = data.draw(st.lists(st.integers(0, uavs - 1), min_size=1, max_size=uavs - 1,
                              unique=True), label='lost')
    schedule = {u: data.draw(st.integers(1, 40), label=f'n{u}') for u in lost}
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=3, loss_detection_delay=1.0,
                        battery_capacity=battery_for(pipe_map, depot, 1.5))
    policy = LoseAtDecision(make_planner(planner, FAST), schedule)
    result = run_mission(pipe_map, depot, defects, policy, cfg)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    for u, t in policy.lost_at.items():
        assert result.tours[u].lost_at == pytest.approx(t)
        assert all(tt <= t + 1e-9 for tt in result.tours[u].times)


def test_loss_source_is_polled_and_losses_stop_the_uav_then():
    pipe_map, depot = line_map(8, 30, 30, 8)
    cfg = MissionConfig(uavs=4, seed=1, zones_k=2, loss_detection_delay=0.5)
    seen = []

    def source(now):
        seen.append(now)
        return [2] if now >= 10.0 else []

    result = run_mission(pipe_map, depot, [], BoobyPolicy(), cfg, loss_source=source)
    assert seen == sorted(seen) and seen[0] == 0.0
    t_lost = next(t for t in seen if t >= 10.0)
    assert result.tours[2].lost_at == t_lost
    assert all(t <= t_lost for t in result.tours[2].times)
    assert result.tours[2].roles[-1][1] == LOST
    assert sum(len(t.cells) for t in result.tours) == pipe_map.n_cells
    # the same loss time as a failure schedule gives the same tours (no event ties here)
    ref = run_mission(pipe_map, depot, [], BoobyPolicy(), cfg, failures={2: t_lost + 1e-9})
    assert [t.cells for t in ref.tours] == [t.cells for t in result.tours]
