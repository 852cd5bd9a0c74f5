"""Every planner flies deconflicted missions: zero conflicts, with and without UAV losses."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import run_mission
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map
from mission_checks import assert_mission_invariants
import numpy as np

FAST = {'aco.max_iterations': 5, 'aco.patience': 2, 'pso.max_iterations': 5,
        'pso.patience': 2, 'minmax.tsp_trials': 1, 'minmax.tours': 1}
PLANNERS = ['booby', 'minmax', 'aco', 'pso', 'ota', 'random']


def _mission(seed, uavs, planner, losses, separation=True):
    pipe_map, depot = line_map(seed, 24, 24, 6)
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(8, pipe_map.n_cells), replace=False)
    horizon = pipe_map.n_cells * pipe_map.resolution / uavs * 1.5
    lost = rng.choice(uavs, size=losses, replace=False)
    failures = {int(u): float(rng.uniform(0, horizon)) for u in lost}
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=3, separation=separation,
                        battery_capacity=battery_for(pipe_map, depot, 3.0))
    result = run_mission(pipe_map, depot, defects, make_planner(planner, FAST), cfg,
                         failures=failures)
    return result, pipe_map, defects, EnergyModel.from_config(cfg)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(2, 8), planner=st.sampled_from(PLANNERS),
       data=st.data())
def test_no_two_uavs_ever_conflict(seed, uavs, planner, data):
    losses = data.draw(st.integers(0, uavs - 1), label='losses')
    result, pipe_map, defects, em = _mission(seed, uavs, planner, losses)
    assert_mission_invariants(result, pipe_map, defects, em)   # once, defects, battery
    sep = result.separation
    assert sep['conflicts'] == 0, f'conflicts: {sep["pairs"]}'
    assert not sep['closest_fraction'] < 1.0           # NaN: never two airborne at once
    assert result.metrics()['conflicts'] == 0


def test_without_separation_the_same_missions_conflict():
    # The switch off, as the deconfliction was before: the flown check must see conflicts
    # (the property above is not vacuous), and on again none.
    off = [_mission(seed, 6, planner, 0, separation=False)[0].separation['conflicts']
           for seed in range(3) for planner in PLANNERS]
    assert sum(off) > 0 and sum(1 for c in off if c) >= len(PLANNERS)
    on = [_mission(seed, 6, planner, 0)[0].separation['conflicts']
          for seed in range(3) for planner in PLANNERS]
    assert on == [0] * len(on)
