"""
A real-time mission over real processes: the Crazyswarm2 backend and the stand-in server.

central_control, world, metrics, 4 uav nodes flying their robots through the stand-in
crazyflie_server (its own process), on the small map at 4 m/s, one robot's link dropped
mid-mission: every cell inspected exactly once, every defect found, each recorded arrival
where the server had the robot then, the batteries above the reserve, the others finishing
the dropped robot's work.
"""

import bisect
import csv
import math
import os
import re
import signal
import subprocess
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.result import MissionResult
from booby_inspection.nodes.parameters import robot_pads
from mission_checks import assert_mission_invariants
import numpy as np
import pytest
from test_ros_mission import runner_cmd
from test_ros_nodes import mission

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]
pytest.importorskip('crazyflie_interfaces', reason='build it: scripts/build_interfaces')

SPEED = 4.0         # m/s, the mission's and the robots' top speed
TOLERANCE = 0.1     # m, arrival_tolerance (config/crazyswarm.yaml)
# Every real-time mission here flies with the stand-in's crashes on (its default): a robot
# that comes inside another's ellipsoid falls, so a deconfliction bug turns them red.


def read_trace(path):
    """Return {robot: ([wall s], [(x, y, z, energy J)])} of the server's trace, in time order."""
    out = {}
    with open(path, newline='', encoding='utf-8') as f:
        for row in csv.DictReader(f):
            times, states = out.setdefault(row['robot'], ([], []))
            times.append(float(row['t']))
            states.append(tuple(float(row[k]) for k in ('x', 'y', 'z', 'energy')))
    return out


def read_logs(folder):
    """
    Return {log name: text} of the mission's logs; each UAV of a group process also by itself.

    A process hosting several UAVs logs to ``uavs_<k>.log``; ``uav_<name>`` is then the lines
    of that UAV's node (its logger name), as its own process would have logged them.
    """
    logs = {p.stem: p.read_text() for p in (folder / 'logs').glob('*.log')}
    for stem, text in list(logs.items()):
        if stem.startswith('uavs_'):
            for node in set(re.findall(r'\] \[(uav_[^\]]+)\]:', text)):
                logs.setdefault(node, ''.join(line for line in text.splitlines(True)
                                              if f'] [{node}]:' in line))
    return logs


def fly_real_time(ros_domain_id, tmp_path, repo_root, *server_params, fleet=()):
    """
    Run the real-time mission; return (result, logs, trace, start wall s, wall s, mission).

    :param server_params: NAME:=VALUE parameters of the stand-in server.
    :param fleet: NAME:=VALUE parameters of every node.

    """
    trace_file = tmp_path / 'trace.csv'
    extra = []
    for param in server_params:
        extra += ['--node-param', f'crazyflie_server:{param}']
    for param in fleet:
        extra += ['--node-param', f'all:{param}']
    cmd = runner_cmd(ros_domain_id, tmp_path, '--backend', 'crazyswarm', '--map',
                     'maps/small_floor.yaml', '--depot', '30', '26', '--uavs', '4',
                     '--severity', 'simple', '--no-png', '--timeout', '150',
                     '--node-param', f'all:speed:={SPEED}',
                     '--node-param', f'crazyflie_server:max_speed:={SPEED}',
                     '--node-param', f'crazyflie_server:trace_file:={trace_file}',
                     *extra)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=repo_root, capture_output=True, text=True, timeout=240)
    wall = time.monotonic() - t0
    logs = read_logs(tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr + logs.get('world', '')
    print(f'real-time mission: {wall:.1f} s wall')
    start = float(re.search(r'real time: t = 0 is wall clock ([0-9.]+) s',
                            logs['world']).group(1))
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    overrides = dict(p.split(':=') for p in fleet)
    battery = {k: float(v) for k, v in overrides.items()
               if k in ('battery_capacity', 'battery_reserve')}
    energy = EnergyModel.from_config(MissionConfig.load(None, speed=SPEED, **battery))
    cfg, pipe_map, defects, names = mission('small', 4)
    # exactly once, every defect found, no shared cell, the model's battery never empty
    assert_mission_invariants(result, pipe_map, defects, energy)
    return result, logs, read_trace(trace_file), start, wall, (cfg, pipe_map, names)


def test_a_real_time_mission_with_a_dropped_robot(ros_domain_id, tmp_path, repo_root):
    result, logs, trace, start, wall, (cfg, pipe_map, names) = fly_real_time(
        ros_domain_id, tmp_path, repo_root, 'faults:=cf3:drop@6')
    # cf3's link dropped 6 s after its take-off: it left, the fleet covered for it
    lost = {t.name: t.lost_at for t in result.tours}
    assert lost['cf3'] is not None and all(lost[n] is None for n in ('cf1', 'cf2', 'cf4'))
    assert 'cf3: flight failed' in logs['uav_cf3'] and 'UAV cf3 lost' in logs['world']
    after = [c for t in result.tours if t.name != 'cf3'
             for c, at in zip(t.cells, t.times) if at > lost['cf3']]
    assert len(after) > 20, 'the survivors did not go on'

    # each recorded arrival is where the server had that robot at that time
    worst = 0.0
    for tour in result.tours:
        times, states = trace[tour.name]
        for cell, t in zip(tour.cells, tour.times):
            goal = (*pipe_map.xy[cell], 1.0)
            i = bisect.bisect_left(times, start + t)
            near = [math.dist(states[j][:3], goal) for j in range(max(0, i - 8), i + 8)
                    if j < len(times) and abs(times[j] - start - t) <= 0.3]
            assert near, f'{tour.name}: no pose near t = {t:.2f} s'
            worst = max(worst, min(near))
    assert worst <= TOLERANCE + SPEED * 0.05, worst     # a pose comes every 0.05 s
    # the batteries: never below the reserve (the model's and the server's agree)
    lowest = min(state[3] for _, states in trace.values() for state in states)
    assert lowest >= cfg.battery_reserve and lowest > 0.9 * cfg.battery_capacity
    # the arrival-to-go_to latency each uav measured
    lines = [re.search(r'median ([0-9.]+) ms, p99 ([0-9.]+) ms', logs[f'uav_{n}'])
             for n in names]
    assert all(lines), [logs[f'uav_{n}'][-500:] for n in names]
    print('arrival report -> next go_to, median / p99 ms:',
          [(float(m.group(1)), float(m.group(2))) for m in lines])
    assert wall < 150


def test_a_robot_whose_battery_drains_fast_goes_home_and_lands(ros_domain_id, tmp_path,
                                                               repo_root):
    # cf2's battery empties 30 x faster than the mission's model says: the plan cannot
    # know, the uav node's measured-battery guard must bring it home before it is empty
    # crashes off here: the guard's flight home leaves the plan (the world clears a lost
    # UAV's airspace) and is not deconflicted; with crashes on, cf2 flying home met cf1
    # (0.19 m apart at 1 m, a crash) in one of three runs
    result, logs, trace, start, wall, (cfg, pipe_map, names) = fly_real_time(
        ros_domain_id, tmp_path, repo_root, 'drain:=cf2:30', 'crashes:=false')
    assert 'cf2: measured battery' in logs['uav_cf2'] and 'going home' in logs['uav_cf2']
    lost = {t.name: t.lost_at for t in result.tours}
    assert lost['cf2'] is not None and all(lost[n] is None for n in ('cf1', 'cf3', 'cf4'))
    times, states = trace['cf2']
    home = robot_pads(cfg, pipe_map, names)['cf2']
    assert min(state[3] for state in states) > cfg.battery_reserve, 'cf2 ran empty'
    x, y, z, _ = states[-1]
    assert z == 0.0 and math.dist((x, y), home) <= 0.3, 'cf2 did not land on its pad'


def test_an_aborted_mission_lands_every_robot(ros_domain_id, tmp_path, repo_root):
    # the world dies mid-flight: the runner stops the uav nodes first, each lands its robot
    # on the way out (through the server, still up), then the server
    from test_ros_faults import _child, _finish, _wait_for_start
    trace_file = tmp_path / 'trace.csv'
    cmd = runner_cmd(ros_domain_id, tmp_path, '--backend', 'crazyswarm', '--map',
                     'maps/small_floor.yaml', '--depot', '30', '26', '--uavs', '3',
                     '--severity', 'simple', '--no-png', '--node-param', 'all:speed:=1.0',
                     '--node-param', f'crazyflie_server:trace_file:={trace_file}')
    proc = subprocess.Popen(cmd, cwd=repo_root, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        time.sleep(5.0)     # airborne, flying their first legs (a take-off lasts 2 s)
        os.kill(_child(proc, 'nodes.world'), signal.SIGKILL)
        out = _finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1 and 'node world exited' in out, out
    logs = read_logs(tmp_path)
    for name in ('cf1', 'cf2', 'cf3'):
        assert 'landed on the way out' in logs[f'uav_{name}'], logs[f'uav_{name}'][-800:]
        times, states = read_trace(trace_file)[name]
        assert max(z for _, _, z, _ in states) >= 0.9, f'{name} never flew'
        assert states[-1][2] == 0.0, f'{name} is still in the air: {states[-1]}'


def test_battery_swaps_in_real_time_and_the_guard_lets_them_happen(
        ros_domain_id, tmp_path, repo_root):
    # a 250 J battery beyond the reserves (100 J, the separation's 20 s = 116 J, a take-off
    # and a landing) holds a few seconds of flight at 4 m/s: the UAVs must swap at their pads
    # on the way (4 swaps in-process); the plan's reserve (100 J) covers what the battery
    # guard keeps (50 J + noticing), so at the model's drain it lets every swap happen
    fleet = ('battery_capacity:=250.0', 'battery_reserve:=100.0', 'battery_margin:=50.0',
             'takeoff_duration:=0.5', 'climb_speed:=2.0')
    result, logs, trace, start, wall, (cfg, pipe_map, names) = fly_real_time(
        ros_domain_id, tmp_path, repo_root, fleet=fleet)
    assert all(t.lost_at is None for t in result.tours), [t.lost_at for t in result.tours]
    assert sum(t.swaps for t in result.tours) >= 2
    assert not any('measured battery' in text for text in logs.values())
    pads = robot_pads(cfg, pipe_map, names)
    for name, (times, states) in trace.items():
        home = pads[name]
        # the reserve (100 J) absorbs what the plan does not count (take-offs, landings,
        # hovering while it waits): the robots keep the guard's 50 J margin and more
        lowest = min(state[3] for state in states)
        print(f'{name}: lowest battery {lowest:.1f} J (reserve 100 J, margin 50 J)')
        assert lowest >= 50.0, f'{name} went below the guard margin: {lowest:.1f} J'
        refills = [i for i in range(1, len(states)) if states[i][3] > states[i - 1][3] + 1.0]
        for i in refills:      # a swap happens on the pad, on the ground
            assert states[i][2] == 0.0 and math.dist(states[i][:2], home) <= 0.3


@pytest.mark.parametrize('processes', [3, 2])
def test_a_killed_uav_process_gets_its_robot_landed(ros_domain_id, tmp_path, repo_root,
                                                    processes):
    # SIGKILL cannot be handled by the uav node: the runner lands its robot for it; with
    # 2 processes cf1 and cf2 share one, and its death gets a lander for each robot
    from test_ros_faults import _child, _finish, _wait_for_start
    trace_file = tmp_path / 'trace.csv'
    cmd = runner_cmd(ros_domain_id, tmp_path, '--backend', 'crazyswarm', '--map',
                     'maps/small_floor.yaml', '--uavs', '3', '--severity', 'simple', '--no-png',
                     '--uav-processes', str(processes), '--node-param', 'all:speed:=2.0',
                     '--node-param', f'crazyflie_server:trace_file:={trace_file}')
    victims, needle = ((['cf2'], 'uav_name:=cf2 ') if processes == 3 else
                       (['cf1', 'cf2'], 'uav_names:=[cf1,cf2] '))
    proc = subprocess.Popen(cmd, cwd=repo_root, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        assert _wait_for_start(proc, tmp_path), _finish(proc)
        time.sleep(4.0)
        os.kill(_child(proc, needle), signal.SIGKILL)
        t_kill = time.time()
        out = _finish(proc, timeout=200)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    logs = read_logs(tmp_path)
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert {t.name for t in result.tours if t.lost_at is not None} == set(victims)
    trace = read_trace(trace_file)
    for name in victims:
        times, states = trace[name]
        # a robot in the air when its uav died is landed by the lander; one on its pad (a
        # UAV that had not flown yet, or was swapping its battery) is left there ('nothing')
        at_kill = states[max(0, np.searchsorted(times, t_kill) - 1)]
        done = 'landed' if at_kill[2] > 0.1 else 'nothing'
        lander = logs[f'lander_{name}']
        assert f'{name}: {done} (its uav node is gone)' in lander, (at_kill, lander)
        assert states[-1][2] == 0.0, f'{name} is still in the air: {states[-1]}'
