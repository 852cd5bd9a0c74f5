"""
Discovery on one host beyond 32 participants (localhost-only, the bundled Fast DDS profile).

With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST Fast DDS announces a participant on
127.0.0.1 to the ports of participant ids 0..31 only: the 33rd and later participants of
a domain never discover each other. ``booby-inspection mission`` sets the bundled
profile (:func:`~booby_inspection.commands.uav_groups.discovery_env`); here 36 bare
participants with it must all discover each other.
"""

import os
import subprocess
import sys
import time

from booby_inspection.commands.uav_groups import discovery_env
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess, pytest.mark.slow, pytest.mark.serial]

PARTICIPANTS = 36
CHILD = """
import os, sys, time
import rclpy
rclpy.init()
node = rclpy.create_node('p' + sys.argv[1])
path = sys.argv[2]
t_end = time.monotonic() + float(sys.argv[3])
while time.monotonic() < t_end and rclpy.ok():
    rclpy.spin_once(node, timeout_sec=0.5)
    seen = len(set(node.get_node_names()) - {node.get_name()})
    with open(path + '.tmp', 'w') as f:
        f.write(str(seen))
    os.replace(path + '.tmp', path)
"""


def test_36_participants_on_one_host_discover_each_other(ros_domain_id, tmp_path):
    env = discovery_env(dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                             FASTDDS_BUILTIN_TRANSPORTS='UDPv4'), shm=False)
    files = [tmp_path / f'p{i}' for i in range(PARTICIPANTS)]
    procs = [subprocess.Popen([sys.executable, '-c', CHILD, str(i), str(path), '150'],
                              env=env) for i, path in enumerate(files)]
    seen = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            seen = [int(p.read_text()) if p.exists() else -1 for p in files]
            if all(s == PARTICIPANTS - 1 for s in seen):
                break
            time.sleep(0.5)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    assert all(s == PARTICIPANTS - 1 for s in seen), f'others seen by each: {seen}'
