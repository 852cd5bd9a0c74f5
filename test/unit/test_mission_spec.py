"""The mission runner's spec (commands/mission_spec.py): pure, no process started."""

import argparse

from booby_inspection.commands.mission_spec import build_spec, mission_env, MissionInputs
from booby_inspection.commands.uav_groups import group_fleet
from booby_inspection.core.config import MissionConfig
import pytest

NAMES = ['cf1', 'cf2', 'cf3', 'cf4']


def _args(**over):
    args = {'turn_timeout': 10.0, 'start_delay': 1.0, 'heartbeat_timeout': 2.0,
            'real_time_factor': 0, 'resume': None, 'server': 'standin', 'end_grace': None,
            'enclaves': False, 'domain_id': 7, 'shm': False}
    args.update(over)
    return argparse.Namespace(**args)


def _inputs(processes=0, extra=None, overlay=None):
    cfg = MissionConfig(uavs=4, depot=(3, 5), seed=2, severity='simple')
    return MissionInputs(cfg, 'booby', '/c/mission.yaml', '/m/small.yaml', '/f/fleet.yaml',
                         tuple(group_fleet(NAMES, processes)), extra or {}, '/out', overlay)


def _params(argv):
    """Return {NAME: VALUE} of the ``-p NAME:=VALUE`` pairs of a command line."""
    pairs = [argv[i + 1] for i, a in enumerate(argv) if a == '-p']
    return dict(p.split(':=', 1) for p in pairs)


def test_a_simulated_mission_starts_its_nodes_in_order_with_the_mission_keys():
    spec = build_spec(_inputs(processes=4), _args(), {'HOME': '/h'}, python='py')
    assert [p.name for p in spec.processes] == [
        'central_control', 'metrics', 'uav_cf1', 'uav_cf2', 'uav_cf3', 'uav_cf4', 'world']
    assert [p.role for p in spec.processes] == [
        'central_control', 'metrics'] + ['uav'] * 4 + ['world']
    world = spec.process('world')
    assert world.argv[:4] == ('py', '-m', 'booby_inspection.nodes.world', '--ros-args')
    assert world.argv[4:6] == ('--params-file', '/c/mission.yaml')
    p = _params(world.argv)
    assert p['use_sim_time'] == 'true' and p['uavs'] == '4' and p['depot'] == '[3,5]'
    assert p['map'] == '/m/small.yaml' and p['planner'] == 'booby' and p['resume'] == 'false'
    assert p['journal'] == '/out/journal.log' and p['turn_timeout'] == '10.0'
    assert _params(world.restart_command())['resume'] == 'true'       # goes on from its journal
    assert spec.process('metrics').restart_command() == spec.process('metrics').argv
    assert _params(spec.process('metrics').argv)['result_file'] == '/out/result.json'
    assert _params(spec.process('uav_cf2').argv)['uav_name'] == 'cf2'
    assert spec.process('uav_cf2').members == ('cf2',)
    assert not spec.realtime and spec.stop_last == () and spec.end_grace == 5.0


def test_node_params_go_to_their_node_and_all_to_every_one():
    extra = {'all': ['-p', 'speed:=2.0'], 'uav_cf2': ['-p', 'stall_report:=1.0'],
             'world': ['-p', 'log_period:=0.5']}
    spec = build_spec(_inputs(processes=4, extra=extra), _args(), {})
    assert all(_params(p.argv)['speed'] == '2.0' for p in spec.processes)
    assert _params(spec.process('uav_cf2').argv)['stall_report'] == '1.0'
    assert 'stall_report' not in _params(spec.process('uav_cf1').argv)
    assert _params(spec.process('world').restart_command())['log_period'] == '0.5'
    grouped = build_spec(_inputs(processes=1, extra=extra), _args(), {})
    assert [p.name for p in grouped.processes if p.role == 'uav'] == ['uavs_1']
    argv = grouped.process('uavs_1').argv
    assert 'uav_cf2:stall_report:=1.0' in argv and 'uav_names:=[cf1,cf2,cf3,cf4]' in argv


def test_a_real_time_mission_starts_the_standin_server_first_and_stops_it_last():
    spec = build_spec(_inputs(overlay='/c/crazyswarm.yaml'), _args(), {})
    assert spec.processes[0].name == 'crazyflie_server' and spec.processes[0].role == 'server'
    assert spec.stop_last == ('crazyflie_server',) and spec.realtime and spec.end_grace == 60
    p = _params(spec.process('world').argv)
    assert p['use_sim_time'] == 'false' and p['flight_backend'] == 'crazyswarm'
    assert '/c/crazyswarm.yaml' in spec.process('world').argv
    lander = spec.lander('cf3')
    assert lander.name == 'lander_cf3' and 'booby_inspection.nodes.lander' in lander.argv
    assert _params(lander.argv)['robots'] == '[cf3]'
    external = build_spec(_inputs(overlay='/c/crazyswarm.yaml'), _args(server='external'), {})
    assert 'crazyflie_server' not in [p.name for p in external.processes]


def test_enclaves_resume_and_a_replaced_command():
    spec = build_spec(_inputs(), _args(enclaves=True, resume='/j.log', end_grace=7.0), {})
    assert spec.process('metrics').argv[-2:] == ('--enclave', '/booby/metrics')
    assert _params(spec.process('world').argv)['resume'] == 'true' and spec.end_grace == 7.0
    other = spec.replace_process('metrics', argv=('python', 'other.py'))
    assert other.process('metrics').argv == ('python', 'other.py')
    assert other.process('world') == spec.process('world')
    with pytest.raises(KeyError):
        spec.replace_process('nobody', argv=())


def test_the_environment_keeps_dds_on_this_host():
    env = mission_env({'PATH': '/bin'}, 42, shm=False)
    assert env['ROS_DOMAIN_ID'] == '42' and env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['FASTDDS_BUILTIN_TRANSPORTS'] == 'UDPv4' and env['PYTHONUNBUFFERED'] == '1'
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'].endswith('config/fastdds_localhost.xml')
    assert env['OMP_NUM_THREADS'] == '1' and env['PATH'] == '/bin'
    shm = mission_env({'ROS_DOMAIN_ID': '5', 'OMP_NUM_THREADS': '4'}, None, shm=True)
    assert shm['ROS_DOMAIN_ID'] == '5' and 'FASTDDS_BUILTIN_TRANSPORTS' not in shm
    assert 'FASTRTPS_DEFAULT_PROFILES_FILE' not in shm and shm['OMP_NUM_THREADS'] == '4'
