"""The mission runner stopped by a signal during start-up: no child outlives it (issue 27)."""

import os
import signal
import subprocess
import time

import pytest
from test_ros_faults import SMALL
from test_ros_mission import _alive, _children, fault_runner_cmd

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]


def _wait_for(predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_during_start_up_stops_every_child_even_one_ignoring_sigterm(
        ros_domain_id, tmp_path, sig):
    # the world is replaced by a process ignoring SIGINT and SIGTERM (as a node busy in a
    # long start-up may be): the mission never starts, the runner waits in its start-up
    proc = subprocess.Popen(fault_runner_cmd(ros_domain_id, tmp_path, *SMALL, '--stubborn',
                                             'world'),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    world_log = tmp_path / 'logs' / 'world.log'
    kids = []
    try:
        assert _wait_for(lambda: world_log.exists() and 'stubborn' in world_log.read_text(),
                         60), proc.poll()
        kids = _children(proc.pid)
        assert len(kids) == 4       # central_control, metrics, the uav process, the world
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 130, err
        assert f'[mission] {signal.Signals(sig).name} received: stopping every node' in err
        assert _wait_for(lambda: not any(_alive(k) for k in kids), 5), \
            [k for k in kids if _alive(k)]
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in kids:        # what a broken runner left behind
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
