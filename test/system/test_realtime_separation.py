"""
Eight stand-in robots fly a real-time mission without touching, by their own positions.

The stand-in server crashes two robots that come inside each other's ellipsoid
(Crazyswarm2's rule), so a mission whose airspace is not deconflicted goes red here: the
server's ``crash:`` lines say which robots met, where and when. The separation is measured
twice from what the robots did, never from the plan: from the server's trace, and by the
metrics node from ``/<cf>/pose`` (result.json ``metrics`` -> ``separation_from_poses``).
"""

import json
import math
import subprocess
import time

from booby_inspection.core.pose_separation import (CRAZYSWARM2_THRESHOLD, format_separation,
                                                   RESULT_KEY, trace_separation)
import pytest
from test_realtime_mission import read_logs, read_trace
from test_ros_mission import runner_cmd

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]
pytest.importorskip('crazyflie_interfaces', reason='build it: scripts/build_interfaces')

SPEED = 4.0         # m/s, the mission's and the robots' top speed
UAVS = 8


def positions(trace, first=-math.inf, last=math.inf):
    """Return {robot: (times, [(x, y, z)])} of the server's trace between two wall times (s)."""
    out = {}
    for name, (times, states) in trace.items():
        keep = [i for i, t in enumerate(times) if first <= t <= last]
        out[name] = ([times[i] for i in keep], [states[i][:3] for i in keep])
    return out


def test_eight_robots_fly_a_real_time_mission_without_a_crash(ros_domain_id, tmp_path,
                                                              repo_root):
    from booby_inspection.crazyflie_standin.server import CRASH_PREFIX
    trace_file = tmp_path / 'trace.csv'
    cmd = runner_cmd(ros_domain_id, tmp_path, '--backend', 'crazyswarm', '--map',
                     'maps/small_floor.yaml', '--uavs', str(UAVS), '--severity', 'simple',
                     '--no-png', '--timeout', '200', '--node-param', f'all:speed:={SPEED}',
                     '--node-param', f'crazyflie_server:max_speed:={SPEED}',
                     '--node-param', f'crazyflie_server:trace_file:={trace_file}')
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=repo_root, capture_output=True, text=True, timeout=300)
    wall = time.monotonic() - t0
    logs = read_logs(tmp_path)
    crashes = [line for line in logs.get('crazyflie_server', '').splitlines()
               if CRASH_PREFIX in line]
    trace = read_trace(trace_file)
    measured = trace_separation(positions(trace))
    print(f'{UAVS} robots, real time: {wall:.1f} s wall, {len(crashes)} crashes; server '
          f'trace: {format_separation(measured)}')
    assert len(trace) == UAVS
    assert not crashes, f'{len(crashes)} crashes:\n' + '\n'.join(crashes[:8])
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    # the server's own trace: no two airborne robots ever inside each other's ellipsoid
    assert measured['conflicts'] == 0, measured['pairs']
    assert measured['closest_scaled'] >= CRAZYSWARM2_THRESHOLD
    # the mission measured the same from /<cf>/pose, and says so in its result and summary
    with open(tmp_path / 'result.json', encoding='utf-8') as f:
        from_poses = json.load(f)['metrics'][RESULT_KEY]
    print('metrics node, /<cf>/pose:', format_separation(from_poses))
    assert from_poses['source'] == '/<cf>/pose' and from_poses['robots'] == UAVS
    assert from_poses['conflicts'] == 0
    assert from_poses['closest_scaled'] >= CRAZYSWARM2_THRESHOLD
    # ... and it is what the robots did: over the same span the server's trace agrees
    window = trace_separation(positions(trace, *from_poses['span_s']))
    print('server trace over the same span:', format_separation(window))
    assert abs(from_poses['closest_m'] - window['closest_m']) <= 0.05
    assert from_poses['samples'] >= 0.8 * window['samples']
    assert 'separation from poses: closest' in proc.stdout
