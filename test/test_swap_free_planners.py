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
from maps_for_tests import battery_for, line_map
import pytest

_WALL = {'running_time', 'wall_time', 'mean_decision_us'}     # wall-clock metrics

PINNED = {     # (planner, failures): sha256[:16] at ad15f6a
    ('ota', None): '51e69fbba853f47f',
    ('ota', 20.0): 'fdd6653a6cc0cdec',
    ('random', None): '6509d290c128cd87',
    ('random', 20.0): 'ec6a919610d5e7a3',
    ('aco', None): 'e72787416e350903',
    ('aco', 20.0): 'fe49d8216ff78d7c',
    ('pso', None): '5bec4f9519c566e7',
    ('pso', 20.0): 'ce748bff6072796a',
    ('booby', None): '5a1d647770bdf030',
    ('booby', 20.0): 'bf74bf5c441fb0e0',
}


def _digest(name, lost_at):
    """Fly ``name`` (UAV 1 lost at ``lost_at`` s, or never) and hash its record."""
    pipe_map, depot = line_map(6)
    cfg = MissionConfig(uavs=3, seed=5, battery_capacity=battery_for(pipe_map, depot, 1.2))
    failures = None if lost_at is None else {1: lost_at}
    r = run_mission(pipe_map, depot, [4, 30, 61], make_planner(name), cfg, failures=failures)
    tours = [(t.cells, [round(x, 6) for x in t.times], t.waypoints, round(t.distance, 6),
              round(t.energy, 6), t.swaps, t.lost_at) for t in r.tours]
    m = {k: round(v, 6) for k, v in sorted(r.metrics().items()) if k not in _WALL}
    return hashlib.sha256(repr((tours, m)).encode()).hexdigest()[:16], r


@pytest.mark.parametrize('name, lost_at', sorted(PINNED, key=str))
def test_tours_and_metrics_are_those_before_planned_swaps(name, lost_at):
    digest, result = _digest(name, lost_at)
    assert sum(t.swaps for t in result.tours) > 0        # the battery rule did swap
    assert (result.tours[1].lost_at is not None) == (lost_at is not None)
    assert digest == PINNED[name, lost_at]
