"""The one parameter registry (core/param_registry.py) and what is derived from it."""

import argparse
from dataclasses import fields
import subprocess
import sys

from booby_inspection.core import param_registry as registry
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.config_keys import check_keys
from booby_inspection.core.errors import ConfigError
import pytest

DECLARING = ('world', 'central_control', 'metrics', 'uav', 'crazyflie_server', 'recorder')


def test_no_reader_has_two_entries_of_one_name_and_each_entry_fits_its_type():
    readers = registry.check_unique()
    assert readers['retry_period'] == ('central_control', 'metrics', 'world')
    for p in registry.PARAMS:
        assert p.readers and set(p.readers) <= {registry.MISSION, *registry.NODES,
                                                *registry.PLANNERS}, p.name
        if p.lo is not None or p.hi is not None:
            assert isinstance(p.default, (int, float)) and not isinstance(p.default, bool)
            assert p.range_error(p.default) is None, p.name     # the default is in range


def test_mission_config_is_the_mission_entries():
    assert [f.name for f in fields(MissionConfig)] == [p.name for p in registry.mission_params()]
    assert MissionConfig() == MissionConfig(**{p.name: p.default
                                               for p in registry.mission_params()})
    assert MissionConfig.__module__ == 'booby_inspection.core.config'
    with pytest.raises(ConfigError, match=r'speed must be > 0 m/s, got 0.0'):
        MissionConfig(speed=0.0).validate()
    with pytest.raises(ConfigError, match=r'leave_threshold must be in \[0, 1\], got 1.5'):
        MissionConfig(leave_threshold=1.5).validate()
    with pytest.raises(ConfigError, match=r'battery_reserve must be in \[0, battery_capacity\)'):
        MissionConfig(battery_reserve=3000.0).validate()


def test_the_planners_dataclasses_are_their_entries():
    from booby_inspection.core.planners.aco import AcoParams
    from booby_inspection.core.planners.minmax import MinmaxParams
    from booby_inspection.core.planners.pso import PsoParams
    for prefix, cls in (('aco', AcoParams), ('pso', PsoParams), ('minmax', MinmaxParams)):
        entries = {p.name: p.default for p in registry.planner_params(prefix)}
        assert {f'{prefix}.{f.name}': f.default for f in fields(cls)} == entries


def test_a_new_entry_is_a_config_key_and_a_node_parameter(monkeypatch, tmp_path):
    # adding a parameter is one entry: the config check and the node's list follow it
    new = registry.Param('pad_margin', 0.5, 'distance kept from a pad', ('world',), lo=0.0,
                         unit='m')
    with pytest.raises(ConfigError, match="unknown parameter 'pad_margin'"):
        check_keys('c.yaml', {'pad_margin': 1.0})
    monkeypatch.setattr(registry, 'PARAMS', registry.PARAMS + (new,))
    check_keys('c.yaml', {'pad_margin': 1.0})
    assert new in registry.node_params('world') and new not in registry.node_params('uav')
    with pytest.raises(ConfigError, match="unknown parameter 'pad_margn'; did you mean "
                                          "'pad_margin'"):
        check_keys('c.yaml', {'pad_margn': 1.0})


def test_the_mission_options_default_to_the_world_parameters():
    from booby_inspection.commands import mission_cmd
    parser = argparse.ArgumentParser()
    mission_cmd.add_arguments(parser)
    args = parser.parse_args([])
    for option, name in (('turn_timeout', 'turn_timeout'), ('start_delay', 'start_delay'),
                         ('heartbeat_timeout', 'heartbeat_timeout'),
                         ('real_time_factor', 'real_time_factor')):
        assert getattr(args, option) == registry.default(name, 'world')
    assert args.fleet == registry.default('fleet_file')


def test_the_readme_table_is_the_generated_one(repo_root):
    done = subprocess.run([sys.executable, str(repo_root / 'scripts' / 'param_tables'),
                           '--check'], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_a_changed_readme_table_is_found(repo_root, tmp_path):
    readme = tmp_path / 'README.md'
    readme.write_text((repo_root / 'README.md').read_text().replace(
        '| `uavs` | int | `8` |', '| `uavs` | int | `9` |'))
    done = subprocess.run([sys.executable, str(repo_root / 'scripts' / 'param_tables'),
                           '--check', '--readme', str(readme)], capture_output=True, text=True)
    assert done.returncode == 1 and '+| `uavs` | int | `8` |' in done.stdout


def _node(kind, context, repo_root):
    from rclpy.parameter import Parameter
    overrides = [Parameter('map', value=str(repo_root / 'maps' / 'tiny_floor.yaml')),
                 Parameter('uavs', value=2), Parameter('severity', value='simple')]
    kw = {'context': context, 'parameter_overrides': overrides}
    if kind == 'world':
        from booby_inspection.nodes.world import WorldNode
        return WorldNode(**kw)
    if kind == 'central_control':
        from booby_inspection.nodes.central_control import CentralControlNode
        return CentralControlNode(**kw)
    if kind == 'metrics':
        from booby_inspection.nodes.metrics import MetricsNode
        return MetricsNode(**kw)
    if kind == 'uav':
        from booby_inspection.nodes.uav import UavNode
        return UavNode(uav_name='cf1', **kw)
    if kind == 'crazyflie_server':
        from booby_inspection.crazyflie_standin.server import CrazyflieServer
        return CrazyflieServer(**kw)
    from booby_inspection.nodes.recorder import RecorderNode
    return RecorderNode(sinks=[], **kw)


@pytest.mark.ros
@pytest.mark.parametrize('kind', DECLARING)
def test_each_node_declares_exactly_its_entries(ros_context, repo_root, kind):
    node = _node(kind, ros_context, repo_root)
    try:
        declared = {name for name in node._parameters
                    if name not in registry.ROS_KEYS and not name.startswith('qos_overrides.')}
        expected = {p.name for p in registry.mission_params()} | {
            p.name for p in registry.node_params(kind, own=True)} - {'uav_names'}
        assert declared == expected
        for p in registry.node_params(kind):        # with the registry's descriptor
            descriptor = node.describe_parameter(p.name)
            assert descriptor.description == p.text and descriptor.read_only == p.read_only
            if p.lo is not None and isinstance(p.default, float):
                assert descriptor.floating_point_range[0].from_value == p.lo
    finally:
        node.destroy_node()
