"""How the mission runner groups the fleet's uav nodes into processes, and their arguments."""

import os

from booby_inspection.commands.uav_groups import (default_processes, discovery_env,
                                                  group_fleet, UAVS_PER_PROCESS)
from booby_inspection.core.errors import ConfigError
from booby_inspection.nodes.uav_group import names_from_args
import pytest

NAMES = [f'cf{i}' for i in range(1, 11)]


def test_the_fleet_is_cut_into_consecutive_groups_of_near_equal_size():
    groups = group_fleet(NAMES, 3)
    assert [g.members for g in groups] == [tuple(NAMES[:4]), tuple(NAMES[4:7]),
                                           tuple(NAMES[7:])]
    assert [g.name for g in groups] == ['uavs_1', 'uavs_2', 'uavs_3']


def test_one_process_per_uav_keeps_the_old_names_and_arguments():
    groups = group_fleet(NAMES[:4], 9)
    assert [g.name for g in groups] == ['uav_cf1', 'uav_cf2', 'uav_cf3', 'uav_cf4']
    extra = {'uav_cf2': ['-p', 'exit_at_decision:=20']}
    # the runner adds uav_cf2's own parameters by its child name, as for any node
    assert groups[1].ros_args(extra) == ['-p', 'uav_name:=cf2', '-r', '__node:=uav_cf2']


def test_the_default_is_one_process_per_32_uavs():
    assert UAVS_PER_PROCESS == 32
    assert [default_processes(n) for n in (1, 8, 32, 33, 48, 64, 65)] == [1, 1, 1, 2, 2, 2, 3]
    assert len(group_fleet(NAMES, 0)) == 1


def test_a_group_gets_each_uavs_parameters_in_the_node_name_form():
    group = group_fleet(NAMES[:4], 2)[0]
    extra = {'uav_cf2': ['-p', 'exit_at_decision:=20', '-p', 'stall_report:=1.0'],
             'uav_cf3': ['-p', 'hang_at_decision:=5'], 'world': ['-p', 'turn_timeout:=2.0']}
    assert group.ros_args(extra) == ['-p', 'uav_names:=[cf1,cf2]',
                                     '-p', 'uav_cf2:exit_at_decision:=20',
                                     '-p', 'uav_cf2:stall_report:=1.0']


def test_uav_names_are_read_from_the_command_line():
    assert names_from_args(['--ros-args', '-p', 'uav_names:=[cf1, cf2]']) == ['cf1', 'cf2']
    assert names_from_args(['--ros-args', '-p', 'uav_name:=cf1']) is None
    for bad in ('uav_names:=cf1', 'uav_names:=[]', 'uav_names:=[cf1, cf1]', 'uav_names:=[1]'):
        with pytest.raises(ConfigError, match='uav_names'):
            names_from_args(['--ros-args', '-p', bad])


def test_the_bundled_discovery_profile_is_set_unless_shm_or_the_users_own():
    env = discovery_env({}, shm=False)
    path = env['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert os.path.isfile(path)
    text = open(path, encoding='utf-8').read()
    assert '<maxInitialPeersRange>120</maxInitialPeersRange>' in text
    assert '<address>127.0.0.1</address>' in text     # loopback only
    assert discovery_env({}, shm=True) == {}
    mine = {'FASTRTPS_DEFAULT_PROFILES_FILE': '/my/profile.xml'}
    assert discovery_env(mine, shm=False) == mine
