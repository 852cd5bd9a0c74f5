"""
Config files: node sections, unknown keys, and values refused where they make no sense.

That the nodes declare exactly the registry's parameters (the known keys):
test_param_registry.py::test_each_node_declares_exactly_its_entries.
"""

from dataclasses import fields

from booby_inspection.core.config import coerce, load_ros_params, MissionConfig
from booby_inspection.core.config_keys import known_keys, PLANNER_KEYS
from booby_inspection.core.errors import ConfigError
import pytest


def _config(tmp_path, text):
    path = tmp_path / 'c.yaml'
    path.write_text(text)
    return path


def test_planner_keys_are_the_planners_fields():
    from booby_inspection.core.planners.aco import AcoParams
    from booby_inspection.core.planners.minmax import MinmaxParams
    from booby_inspection.core.planners.pso import PsoParams
    planners = (('aco', AcoParams), ('pso', PsoParams), ('minmax', MinmaxParams))
    names = {f'{prefix}.{f.name}' for prefix, cls in planners for f in fields(cls)}
    assert names == set(PLANNER_KEYS)


def test_bundled_configs_pass(repo_root):
    for name in ('mission.yaml', 'crazyswarm.yaml'):
        load_ros_params(repo_root / 'config' / name)
    for profile in (repo_root / 'config' / 'profiles').glob('*.yaml'):
        assert profile.is_file()


def test_a_flat_file_is_an_error(tmp_path):
    with pytest.raises(ConfigError, match="top-level key 'uavs' is not a node section"):
        load_ros_params(_config(tmp_path, 'uavs: 4\n'))


def test_a_mistyped_key_is_an_error_with_a_suggestion(tmp_path):
    path = _config(tmp_path, '/**:\n  ros__parameters:\n    uav: 4\n')
    with pytest.raises(ConfigError, match="unknown parameter 'uav'; did you mean 'uavs'"):
        load_ros_params(path)


def test_node_sections_and_planner_keys_are_known(tmp_path):
    path = _config(tmp_path, '/**:\n  ros__parameters:\n    uavs: 3\n    aco: {alpha: 2.0}\n'
                   'world:\n  ros__parameters:\n    turn_timeout: 3.0\n'
                   '    qos_overrides: {/clock: {depth: 5}}\n')
    assert load_ros_params(path, 'world')['turn_timeout'] == 3.0
    assert 'aco.alpha' in known_keys()


@pytest.mark.parametrize('name, value', [('uavs', True), ('speed', float('inf')),
                                         ('speed', float('nan')), ('uavs', 2.5),
                                         ('depot', [True, 3]), ('uavs', 1e300)])
def test_values_of_the_wrong_kind_are_refused(name, value):
    with pytest.raises(ConfigError, match=name):
        MissionConfig.from_params({name: value})


@pytest.mark.parametrize('name, value', [('seed', -1), ('zones_n_init', 0), ('uavs', 0),
                                         ('speed', 0.0), ('fitness_w_cost', -1.0)])
def test_values_out_of_range_are_refused(name, value):
    with pytest.raises(ConfigError, match=name):
        MissionConfig.from_params({name: value})


def test_coerce_keeps_good_values():
    assert coerce(3, 1.0, 'speed') == 3.0
    assert coerce(4.0, 1, 'uavs') == 4
    assert coerce(False, True, 'flag') is False
    assert coerce([1, 2], (0, 0), 'depot') == (1, 2)


@pytest.mark.parametrize('name', ['exit_at_decision', 'hang_at_decision', 'fault_injection',
                                  'exit_at_claim'])
def test_the_test_only_fault_parameters_are_unknown_to_a_config(tmp_path, name):
    # they live in test/fault_nodes.py: no production node declares them
    path = _config(tmp_path, f'/**:\n  ros__parameters:\n    {name}: 3\n')
    with pytest.raises(ConfigError, match=f"unknown parameter '{name}'"):
        load_ros_params(path)


@pytest.mark.ros
@pytest.mark.parametrize('spec', ['uav_cf2:exit_at_decision:=20', 'all:fault_injection:=drop=0.1',
                                  'central_control:exit_at_claim:=/tmp/x',
                                  'uav_cf1:hang_at_decision:=3'])
def test_the_test_only_fault_parameters_are_no_node_param(spec):
    from booby_inspection.commands.mission_checks import parse_node_params
    with pytest.raises(ConfigError, match='has no parameter'):
        parse_node_params([spec], ['cf1', 'cf2'])
