"""The world and central_control restarted mid-mission, over ROS: nothing recorded is lost."""

import os
import signal
import subprocess
import time

from booby_inspection.core.result import MissionResult
import pytest
from test_ros_faults import _child, _finish, _wait_for_start, SMALL
from test_ros_mission import fault_runner_cmd, runner_cmd
from test_ros_nodes import assert_same_mission, mission, reference

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

MODULES = {'world': 'booby_inspection.nodes.world',
           'central_control': 'booby_inspection.nodes.central_control'}


def _fly_and_kill(ros_domain_id, out, victims, *extra):
    """Fly the small mission, SIGKILL each of ``victims`` in turn mid-flight; return proc, text."""
    proc = subprocess.Popen(runner_cmd(ros_domain_id, out, *SMALL, '--real-time-factor', '25',
                                       *extra),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert _wait_for_start(proc, out), _finish(proc)
        for victim in victims:
            time.sleep(1.0)
            os.kill(_child(proc, MODULES[victim]), signal.SIGKILL)
            time.sleep(1.0)
    except BaseException:
        proc.kill()
        raise
    return proc, _finish(proc)


@pytest.mark.parametrize('victims', [('world',), ('central_control',),
                                     ('world', 'central_control')])
def test_a_restarted_world_or_central_control_loses_nothing(ros_domain_id, tmp_path, victims):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    proc, out = _fly_and_kill(ros_domain_id, tmp_path, victims)
    assert proc.returncode == 0, out
    for k, victim in enumerate(victims, 1):
        assert f'{victim} exited with status -9; restarting it ({k}/3)' in out, out
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_same_mission(result, ref)
    world_log = (tmp_path / 'logs' / 'world.log').read_text()
    if 'world' in victims:
        assert 'world restarted: ' in world_log and 'log entries restored' in world_log
    assert 'UAV cf' not in world_log or ' lost (' not in world_log      # nobody lost


def test_a_crashed_mission_resumes_from_its_journal(ros_domain_id, tmp_path):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    first = tmp_path / 'first'
    proc, out = _fly_and_kill(ros_domain_id, first, ('world',), '--restarts', '0')
    assert proc.returncode == 1 and 'node world exited with status -9' in out, out
    assert not (first / 'result.json').exists()
    again = tmp_path / 'again'
    done = subprocess.run(runner_cmd(ros_domain_id, again, *SMALL, '--resume',
                                     str(first / 'journal.log')),
                          capture_output=True, text=True, timeout=150)
    assert done.returncode == 0, done.stdout + done.stderr
    assert_same_mission(MissionResult.from_json(str(again / 'result.json')), ref)
    # another mission's journal is refused with one line, and not retried
    other = subprocess.run(runner_cmd(ros_domain_id, tmp_path / 'other', *SMALL, '--seed', '3',
                                      '--resume', str(first / 'journal.log')),
                           capture_output=True, text=True, timeout=150)
    assert other.returncode == 1, other.stdout + other.stderr
    assert 'restarting' not in other.stderr
    assert 'is of another mission or code version' in other.stderr and 'seed' in other.stderr


def test_a_claim_pending_when_central_control_dies_is_judged_after_its_restart(
        ros_domain_id, tmp_path):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    flag = tmp_path / 'crashed'
    done = subprocess.run(fault_runner_cmd(ros_domain_id, tmp_path, *SMALL, '--fault',
                                           f'central_control:exit_at_claim:={flag}'),
                          capture_output=True, text=True, timeout=150)
    assert done.returncode == 0, done.stdout + done.stderr
    assert flag.exists()
    assert 'central_control exited with status -9; restarting it (1/3)' in done.stderr
    central_log = (tmp_path / 'logs' / 'central_control.log').read_text()
    assert 'exiting with a zone claim pending' in central_log
    assert_same_mission(MissionResult.from_json(str(tmp_path / 'result.json')), ref)
