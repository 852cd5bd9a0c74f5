"""
Planned swaps change nothing for the planners that do not ask for them.

The digests pin each planner's tours (cells, times, waypoints, distance, energy,
swaps, loss) and metrics on one small map, with and without a UAV loss, as
computed at commit ad15f6a, before the engine learnt planned swaps (MissionEngine
``swap``, EnergyModel.plan_move ``swap``, Policy.swap_first). A planner whose
results change on purpose must have its digests recomputed (run ``_digest`` at
the new commit) and say why in its commit.
"""

import hashlib

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import run_mission
from maps_for_tests import battery_for, line_map, PAPER
import pytest

_METRICS = ('mean_detection_time', 'total_distance', 'max_tour_length', 'avg_energy',
            'makespan', 'defects_found', 'defects_total', 'battery_swaps', 'return_distance',
            'mean_inspection_time')     # every metric but the timings

PINNED = {     # (planner, loss at s or None): sha256[:16] at ad15f6a
    ('ota', None): '3dcb18afd125cdb7',
    ('ota', 20.0): 'aa7886fc84b8218b',
    ('random', None): 'fadcc4b1b7e0a516',
    ('random', 20.0): 'ec6e1591a2300049',
    ('aco', None): 'ba913ed6c62f5d30',
    ('aco', 20.0): 'e1dd09b53d90f05e',
    ('pso', None): 'ef437aa7804f61d8',
    ('pso', 20.0): '1df52b87703e1202',
    ('booby', None): 'e5a2f6252bfe3a73',
    ('booby', 20.0): 'bacb24b1789e3735',
}


def _digest(name, lost_at):
    """Fly ``name`` (UAV 1 lost at ``lost_at`` s, or never) and hash its record."""
    pipe_map, depot = line_map(6)
    # pinned before pads and separation: the paper's model, as then
    cfg = MissionConfig(uavs=3, seed=5, **PAPER,
                        battery_capacity=battery_for(pipe_map, depot, 1.2, reserve_s=0.0))
    failures = None if lost_at is None else {1: lost_at}
    r = run_mission(pipe_map, depot, [4, 30, 61], make_planner(name), cfg, failures=failures)
    tours = [(t.cells, [round(x, 6) for x in t.times], t.waypoints, round(t.distance, 6),
              round(t.energy, 6), t.swaps, t.lost_at) for t in r.tours]
    m = {k: round(v, 6) for k, v in r.metrics().items() if k in _METRICS}
    return hashlib.sha256(repr((tours, m)).encode()).hexdigest()[:16], r


@pytest.mark.parametrize('name, lost_at', sorted(PINNED, key=str))
def test_tours_and_metrics_are_those_before_planned_swaps(name, lost_at):
    digest, result = _digest(name, lost_at)
    assert sum(t.swaps for t in result.tours) > 0        # the battery rule did swap
    assert (result.tours[1].lost_at is not None) == (lost_at is not None)
    assert digest == PINNED[name, lost_at]
