"""Seeded defect scenarios: presets, invariants, determinism, errors, JSON."""

import os

from booby_inspection.core.config import package_share
from booby_inspection.core.defects import (DEFAULT_PRESETS, DefectScenario, load_presets,
                                           load_scenario, make_scenario, save_scenario)
from booby_inspection.core.errors import ScenarioError
from booby_inspection.core.map_io import load_map
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

MAPS = os.path.join(package_share(), 'maps')
SMALL = load_map(os.path.join(MAPS, 'small_floor.yaml'))
TINY = load_map(os.path.join(MAPS, 'tiny_floor.yaml'))
CUSTOM = dict(DEFAULT_PRESETS, dense={'hotspots': 4, 'defects_per_hotspot': 12,
                                      'radius_cells': 6})


def _check_invariants(pipe_map, scenario, hotspots, per_hotspot, radius):
    assert len(scenario.hotspots) == hotspots
    assert len(set(scenario.hotspots.tolist())) == hotspots
    assert len(scenario.defects) == hotspots * per_hotspot
    assert np.all(np.diff(scenario.defects) > 0)                  # sorted and distinct
    assert scenario.defects.min() >= 0 and scenario.defects.max() < pipe_map.n_cells
    np.testing.assert_array_equal(scenario.counts(), per_hotspot)
    centres = pipe_map.cells[scenario.hotspots[scenario.defect_hotspot]]
    dist = np.hypot(*(pipe_map.cells[scenario.defects] - centres).T)
    assert dist.max() <= radius + 1e-9
    mask = scenario.mask(pipe_map.n_cells)
    assert mask.sum() == len(scenario.defects) and mask[scenario.defects].all()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), severity=st.sampled_from(['simple', 'average', 'dense']))
def test_invariants_over_seeds(seed, severity):
    preset = CUSTOM[severity]
    scenario = make_scenario(SMALL, severity, seed, CUSTOM)
    _check_invariants(SMALL, scenario, preset['hotspots'], preset['defects_per_hotspot'],
                      preset['radius_cells'])


def test_advanced_on_the_bundled_floor():
    pipe_map = load_map(os.path.join(MAPS, 'sprinkler_floor.yaml'))
    scenario = make_scenario(pipe_map, 'advanced', seed=1)
    _check_invariants(pipe_map, scenario, 27, 30, 30)
    # defects cluster: the mean distance to the centre is well below the radius
    centres = pipe_map.cells[scenario.hotspots[scenario.defect_hotspot]]
    assert np.hypot(*(pipe_map.cells[scenario.defects] - centres).T).mean() < 20


def test_seed_determines_the_scenario():
    a = make_scenario(SMALL, 'average', seed=5)
    b = make_scenario(SMALL, 'average', seed=5)
    c = make_scenario(SMALL, 'simple', seed=6)
    d = make_scenario(SMALL, 'simple', seed=7)
    assert a.to_dict() == b.to_dict()
    assert not np.array_equal(c.defects, d.defects)


def test_unknown_severity_lists_the_known_ones():
    with pytest.raises(ScenarioError, match="unknown severity 'extreme'; known: advanced, "
                                            'average, simple'):
        make_scenario(SMALL, 'extreme')


def test_more_defects_than_cells():
    with pytest.raises(ScenarioError, match='needs 810 defects but map .* only 195'):
        make_scenario(SMALL, 'advanced')


def test_radius_too_small_for_its_defects():
    presets = {'narrow': {'hotspots': 1, 'defects_per_hotspot': 20, 'radius_cells': 2}}
    with pytest.raises(ScenarioError, match='cannot hold severity .*20 free network cells '
                                            'within 2 cells'):
        make_scenario(TINY, 'narrow', presets=presets)


def test_crowded_hotspots_fill_nearest_first():
    presets = {'crowded': {'hotspots': 2, 'defects_per_hotspot': 20, 'radius_cells': 30}}
    scenario = make_scenario(TINY, 'crowded', seed=3, presets=presets)
    _check_invariants(TINY, scenario, 2, 20, 30)


def test_presets_file(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('severities:\n  light: {hotspots: 1, defects_per_hotspot: 5, '
                    'radius_cells: 10}\n')
    presets = load_presets(path)
    assert presets['light'] == {'hotspots': 1, 'defects_per_hotspot': 5, 'radius_cells': 10}
    assert presets['advanced'] == DEFAULT_PRESETS['advanced']
    bundled = load_presets(os.path.join(package_share(), 'config', 'scenarios.yaml'))
    assert {k: bundled[k] for k in DEFAULT_PRESETS} == DEFAULT_PRESETS
    path.write_text('severities:\n  light: {hotspots: 1, radius_cells: 10}\n')
    with pytest.raises(ScenarioError, match='lacks key.*defects_per_hotspot'):
        load_presets(path)
    path.write_text('severities:\n  light: {hotspots: 0, defects_per_hotspot: 1, '
                    'radius_cells: 1}\n')
    with pytest.raises(ScenarioError, match='integer >= 1'):
        load_presets(path)
    path.write_text('other: 1\n')
    with pytest.raises(ScenarioError, match='severities'):
        load_presets(path)
    with pytest.raises(ScenarioError, match='not found'):
        load_presets(tmp_path / 'absent.yaml')


def test_json_round_trip_and_validation(tmp_path):
    scenario = make_scenario(SMALL, 'simple', seed=2)
    path = save_scenario(scenario, tmp_path / 'a' / 's.json')
    loaded = load_scenario(path)
    assert loaded.to_dict() == scenario.to_dict()
    assert DefectScenario.from_dict(scenario.to_dict()).check_map(SMALL) is not None
    with pytest.raises(ScenarioError, match='195'):
        loaded.check_map(TINY)
    broken = scenario.to_dict()
    broken['defects'] = broken['defects'][::-1]
    with pytest.raises(ScenarioError, match='sorted'):
        DefectScenario.from_dict(broken)
    del broken['seed']
    with pytest.raises(ScenarioError, match='lacks key.*seed'):
        DefectScenario.from_dict(broken)
    (tmp_path / 'bad.json').write_text('{not json')
    with pytest.raises(ScenarioError, match='cannot read scenario'):
        load_scenario(tmp_path / 'bad.json')
