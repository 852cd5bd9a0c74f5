"""Issue 8 over ROS: UAV loss, a metrics restart, world death, message faults, foreign nodes."""

import dataclasses
import os
import random
import re
import signal
import subprocess
import time

from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.planners.booby import BoobyPolicy
from booby_inspection.core.policy import WAIT
from booby_inspection.core.result import MissionResult
from booby_inspection.core.simulator import Simulator
from maps_for_tests import PAPER
from mission_checks import assert_mission_invariants
import pytest
from test_ros_mission import _alive, _children, fault_runner_cmd, runner_cmd
from test_ros_nodes import assert_same_mission, mission, reference
from test_uav_loss import LoseAtDecision

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]

SMALL = ('--map', 'maps/small_floor.yaml', '--uavs', '4', '--seed', '2', '--severity',
         'simple', '--no-png', '--start-delay', '0')


def _cmdline(pid):
    try:
        with open(f'/proc/{pid}/cmdline', 'rb') as f:
            return f.read().replace(b'\0', b' ').decode()
    except OSError:
        return ''


def _child(proc, needle):
    """Return the pid of the runner's child whose command line contains ``needle``."""
    return next(k for k in _children(proc.pid) if needle in _cmdline(k))


def _wait_for_start(proc, out, timeout=60):
    log = out / 'logs' / 'world.log'
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if log.exists() and 'mission starts\n' in log.read_text():
            return True
        time.sleep(0.02)
    return False


def _finish(proc, timeout=120):
    try:
        out, _ = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
    return out


@pytest.mark.parametrize('processes, victim, at', [(4, 'cf2', 20), (1, 'cf2', 20)])
@pytest.mark.parametrize('how', ['exit', 'hang'])
def test_deterministic_loss_equals_the_in_process_mission(ros_domain_id, tmp_path, how,
                                                          processes, victim, at):
    """
    A UAV fails at its turn ``at``: exactly the in-process run where it answers LOST then.

    ``exit``: it goes silent and exits (found by its missing heartbeat). ``hang``: it
    hangs inside that callback while its watchdog thread keeps heartbeating (found by
    the world's turn_timeout; its log tells where it hangs). Answers ahead are on, as in
    production: with ``processes`` 1 the four UAVs share one process (its mates could
    answer its WAITs ahead; none of cf2's first 20 turns is such a turn, the log says so),
    and cf2 ending or hanging stops none of the other three.
    """
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    fault = ([f'--fault=uav_{victim}:exit_at_decision:={at}'] if how == 'exit' else
             ['--turn-timeout', '2', f'--fault=uav_{victim}:hang_at_decision:={at}',
              '--node-param', f'uav_{victim}:stall_report:=1.0'])
    proc = subprocess.run(fault_runner_cmd(ros_domain_id, tmp_path, *SMALL,
                                           '--heartbeat-timeout', '1', '--uav-processes',
                                           str(processes), *fault),
                          capture_output=True, text=True, timeout=150)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f'UAVs lost: {victim}' in proc.stdout
    world_log = (tmp_path / 'logs' / 'world.log').read_text()
    uav_log = (tmp_path / 'logs' / (f'uav_{victim}.log' if processes == 4 else 'uavs_1.log')
               ).read_text()
    found = re.search(rf'{victim}: (exit|hang)_at_decision reached at its turn (\d+) '
                      r'\(seq \d+; (\d+) of its turns were answered ahead\)', uav_log)
    assert found, uav_log[-3000:]
    turn, ahead = int(found.group(2)), int(found.group(3))
    assert (turn, ahead) == (20, 0)
    uav = names.index(victim)
    policy = LoseAtDecision(BoobyPolicy(), {uav: turn})
    ref = Simulator(pipe_map, cfg.depot, defects, policy, cfg, n_uavs=4, uav_names=names,
                    severity=cfg.severity).run()
    assert ref.tours[uav].lost_at is not None
    if how == 'exit':
        if processes == 4:
            assert f'uav_{victim} exited with status 17' in proc.stderr
        assert f'UAV {victim} lost (no heartbeat' in world_log
    else:
        assert f'UAV {victim} lost (turn ' in world_log
        assert 'not answered within 2 s' in world_log
        assert 'a callback has been running for' in uav_log and 'in apply' in uav_log
    if processes == 1:      # the others of its process flew on to the end
        for name in set(names) - {victim}:
            assert f'{name}: mission over after' in uav_log
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_same_mission(result, ref)
    assert [t.lost_at for t in result.tours] == [t.lost_at for t in ref.tours]
    assert 'rejected' not in (tmp_path / 'logs' / 'metrics.log').read_text()


def paper_config(repo_root):
    """Return the text of config/mission.yaml with the paper's airspace (:data:`PAPER`)."""
    text = (repo_root / 'config' / 'mission.yaml').read_text()
    for key, value in PAPER.items():
        text, n = re.subn(rf'^(\s+{key}:) \S+', rf'\g<1> {str(value).lower()}', text,
                          flags=re.M)
        assert n == 1, key
    return text


def _waits_from(cfg, pipe_map, defects, names, uav):
    """
    Return (turns, N): ``uav``'s turns in the in-process mission, and N (1-based).

    Every turn from N - 1 on is a WAIT: the first of them is its own arrival's (it answers
    it itself), those from N on are asked while it waits (its mates may answer them).
    """
    policy = BoobyPolicy()
    choices = []
    decide = policy.decide

    def counting(who, *args, **kwargs):
        choice = decide(who, *args, **kwargs)
        if who == uav:
            choices.append(choice)
        return choice
    policy.decide = counting
    Simulator(pipe_map, cfg.depot, defects, policy, cfg, n_uavs=len(names), uav_names=names,
              severity=cfg.severity).run()
    return len(choices), max(i for i, c in enumerate(choices) if c != WAIT) + 3


def test_a_member_whose_turns_its_mates_answer_ahead_is_not_needed(
        ros_domain_id, tmp_path, repo_root):
    """
    cf4's last turns, all WAITs, are answered ahead by its mates: a fault due there never comes.

    The four UAVs in one process: after its last flight cf4 only waits (turns N.. of the
    in-process mission), and its mates answer each of its WAITs ahead with theirs
    (core/ahead.py), so a member hung or gone from then on is found only at a turn it must
    answer itself (docs/robustness.md), here none: the mission is the fault-free one,
    decision for decision, and cf4 is not lost.
    """
    # the paper's airspace (no separation, every UAV at the depot): its waiting UAVs wait
    # on, and their WAITs come in runs that mates answer ahead; deconflicted missions of
    # this map have no such tail (the rule is the same, test_ahead.py covers it without ROS)
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    cfg = dataclasses.replace(cfg, **PAPER)
    config = tmp_path / 'paper.yaml'
    config.write_text(paper_config(repo_root))
    total, first_wait = _waits_from(cfg, pipe_map, defects, names, 3)
    assert total - first_wait >= 5      # the instance still has such a tail of WAITs
    proc = subprocess.run(fault_runner_cmd(ros_domain_id, tmp_path, *SMALL, '--config',
                                           str(config),
                                           '--heartbeat-timeout', '1', '--uav-processes', '1',
                                           f'--fault=uav_cf4:exit_at_decision:={first_wait}'),
                          capture_output=True, text=True, timeout=150)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'UAVs lost: none' in (tmp_path / 'logs' / 'world.log').read_text()
    uav_log = (tmp_path / 'logs' / 'uavs_1.log').read_text()
    found = re.search(r'cf4: (\d+) turns, (\d+) answered ahead by its mates; the fault due '
                      rf'at its turn {first_wait} never came', uav_log)
    assert found, uav_log[-3000:]
    turns, ahead = int(found.group(1)), int(found.group(2))
    assert turns == total and ahead >= turns - first_wait + 1
    assert_same_mission(MissionResult.from_json(str(tmp_path / 'result.json')),
                        reference(cfg, pipe_map, defects, names))


def _paced_runner(ros_domain_id, tmp_path, real_time_factor, processes):
    """Start the small mission paced for kills, its UAVs in ``processes`` processes."""
    # The default 2 s heartbeat timeout: 0.5 s let a starved but healthy node be declared
    # lost on a loaded 2-core machine (seen once in CI-like runs).
    return subprocess.Popen(runner_cmd(ros_domain_id, tmp_path, *SMALL, '--heartbeat-timeout',
                                       '2.0', '--real-time-factor', str(real_time_factor),
                                       '--uav-processes', str(processes)),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


@pytest.mark.serial     # under load a replay can overlap the log: 'rejected (duplicate)'
@pytest.mark.parametrize('kills', [1, 2])
def test_sigkilled_uavs_are_detected_and_the_rest_finish(ros_domain_id, tmp_path, kills):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    rng = random.Random(ros_domain_id * 10 + kills)
    victims = rng.sample(names, kills)
    proc = _paced_runner(ros_domain_id, tmp_path, 25, 4)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        pids = {name: _child(proc, f'uav_name:={name} ') for name in victims}
        for name in victims:
            time.sleep(rng.uniform(0.0, 2.0 / kills))    # the mission lasts ~2.7 s
            os.kill(pids[name], signal.SIGKILL)
    except BaseException:
        proc.kill()
        raise
    out = _finish(proc)
    assert proc.returncode == 0, out
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    lost = {t.name for t in result.tours if t.lost_at is not None}
    assert lost <= set(victims)
    assert lost, 'no kill was detected'
    world_log = (tmp_path / 'logs' / 'world.log').read_text()
    for name in lost:
        assert f'UAV {name} lost (no heartbeat' in world_log
        assert f'uav_{name} exited with status -9' in out
    assert 'rejected' not in (tmp_path / 'logs' / 'metrics.log').read_text()


def test_a_killed_group_process_loses_exactly_its_uavs(ros_domain_id, tmp_path):
    """4 UAVs in 2 processes; SIGKILL one: exactly its 2 UAVs are lost, the others finish."""
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    victim = random.Random(ros_domain_id).choice([1, 2])
    members = names[:2] if victim == 1 else names[2:]
    proc = _paced_runner(ros_domain_id, tmp_path, 10, 2)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        assert len(_children(proc.pid)) == 2 + 3
        pid = _child(proc, f'uav_names:=[{",".join(members)}] ')
        time.sleep(0.5)             # the mission lasts ~6.7 s at 10x
        os.kill(pid, signal.SIGKILL)
    except BaseException:
        proc.kill()
        raise
    out = _finish(proc)
    assert proc.returncode == 0, out
    assert (f'uavs_{victim} exited with status -9 mid-mission; the fleet goes on without '
            f'its UAVs {", ".join(members)}') in out
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    assert {t.name for t in result.tours if t.lost_at is not None} == set(members)
    world_log = (tmp_path / 'logs' / 'world.log').read_text()
    for name in members:
        assert f'UAV {name} lost (no heartbeat' in world_log
    survivors = (tmp_path / 'logs' / f'uavs_{3 - victim}.log').read_text()
    for name in set(names) - set(members):
        assert f'{name}: mission over after' in survivors


def test_a_restarted_metrics_node_loses_nothing(ros_domain_id, tmp_path):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    proc = subprocess.Popen(runner_cmd(ros_domain_id, tmp_path, *SMALL, '--real-time-factor',
                                       '25'),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        time.sleep(1.0)
        os.kill(_child(proc, 'booby_inspection.nodes.metrics'), signal.SIGKILL)
    except BaseException:
        proc.kill()
        raise
    out = _finish(proc)
    assert proc.returncode == 0, out
    assert 'metrics exited with status -9; restarting it (1/3)' in out
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_same_mission(result, ref)
    world_log = (tmp_path / 'logs' / 'world.log').read_text()
    assert 'replayed log entries 0..' in world_log
    # the wall time is the mission's, not the restarted node's lifetime
    world_wall = float(re.search(r'turns in ([0-9.]+) s wall', world_log).group(1))
    assert result.wall_time == pytest.approx(world_wall, abs=0.2), (result.wall_time, world_wall)


@pytest.mark.parametrize('victim', ['world', 'central_control'])
def test_runner_exits_non_zero_when_world_or_central_dies(ros_domain_id, tmp_path, victim):
    # without restarts (test_ros_restart.py has them)
    proc = subprocess.Popen(runner_cmd(ros_domain_id, tmp_path, '--uavs', '4', '--restarts', '0',
                                       '--uav-processes', '4'),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        kids = _children(proc.pid)
        assert len(kids) == 4 + 3
        os.kill(_child(proc, f'booby_inspection.nodes.{victim} '), signal.SIGKILL)
    except BaseException:
        proc.kill()
        raise
    out = _finish(proc, 60)
    assert proc.returncode == 1, out
    assert f'node {victim} exited with status -9; the mission cannot go on' in out
    time.sleep(0.2)
    assert [k for k in kids if _alive(k)] == []
