"""A waiting uav node wakes rarely: its due tick, pose and path timers run only when due."""

import threading
import time

from booby_inspection import ros_protocol as rp
from booby_inspection.nodes.central_control import CentralControlNode
from booby_inspection.nodes.diagnostics import Watchdog, WatchdogThread
from booby_inspection.nodes.runtime import make_executor
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import pytest
from test_ros_nodes import mission, spin_until


@pytest.mark.ros
def test_the_due_tick_runs_only_from_the_replica_to_the_ready(ros_context):
    cfg, pipe_map, _, names = mission('tiny', 2)
    kw = {'config': cfg, 'pipe_map': pipe_map, 'uav_names': names, 'context': ros_context}
    uav = UavNode(uav_name='cf1', **kw)
    executor = make_executor(ros_context)
    executor.add_node(uav)
    others = []
    try:
        spin_until(executor, lambda: False, 0.3)
        # no parameter services: 12 DDS endpoints fewer per UAV for every participant
        assert not [s.srv_name for s in uav.services if 'parameter' in s.srv_name]
        # waiting for the zones: only the idle tick (TICK_IDLE), no 20 Hz one, no telemetry
        assert uav.due_timer.is_canceled()
        assert uav.telemetry.pose_timer.is_canceled() and uav.telemetry.path_timer.is_canceled()
        others = [CentralControlNode(**kw), WorldNode(defect_cells=[], **kw)]
        for node in others:
            executor.add_node(node)
        assert spin_until(executor, lambda: uav.replica is not None, 10)
        assert not uav.due_timer.is_canceled()      # polling the links for the ready
        assert spin_until(executor, lambda: uav.ready_sent, 10)    # readiness still announced
        spin_until(executor, lambda: False, 0.2)
        assert uav.due_timer.is_canceled()          # ready: nothing due any more
    finally:
        for node in [uav] + others:
            node.destroy_node()


@pytest.mark.ros
def test_pose_and_path_follow_an_arrival_once_then_their_timers_rest(ros_context):
    import rclpy
    cfg, pipe_map, _, names = mission('tiny', 2)
    uav = UavNode(uav_name='cf1', config=cfg, pipe_map=pipe_map, uav_names=names,
                  context=ros_context)
    reader = rclpy.create_node('reader', context=ros_context)
    poses, paths = [], []
    reader.create_subscription(PoseStamped, '/cf1/pose', lambda m: poses.append(
        time.monotonic()), rp.qos('telemetry'))
    reader.create_subscription(Path, '/cf1/path', lambda m: paths.append(len(m.poses)),
                               rp.qos('latched'))
    executor = make_executor(ros_context)
    executor.add_node(uav)
    executor.add_node(reader)
    try:
        assert spin_until(executor, lambda: uav.telemetry.pose_pub.get_subscription_count() > 0
                          and uav.telemetry.path_pub.get_subscription_count() > 0, 10)
        t0 = time.monotonic()
        uav.telemetry.arrived(3, 1.0)
        uav.telemetry.arrived(4, 2.0)       # within one pose_period: one pose (the latest)
        assert spin_until(executor, lambda: poses and paths, 5)
        spin_until(executor, lambda: False, 0.3)
        assert len(poses) == 1 and poses[0] - t0 >= uav.p.pose_period * 0.9
        assert paths == [2]
        assert uav.telemetry.pose_timer.is_canceled() and uav.telemetry.path_timer.is_canceled()
        uav.telemetry.arrived(5, 3.0)
        assert spin_until(executor, lambda: len(poses) == 2 and len(paths) == 2, 5)
        assert paths == [2, 3]
    finally:
        reader.destroy_node()
        uav.destroy_node()


class FakeNode:
    """What a Watchdog needs of a node."""

    class context:      # noqa: N801 - stands in for an rclpy context
        @staticmethod
        def ok():
            return True

    def get_name(self):
        return 'fake'

    def get_logger(self):
        raise AssertionError('nothing to log')


def wait_for(done, deadline_s):
    """Sleep until ``done()`` or the deadline (s); returns done()."""
    end = time.monotonic() + deadline_s
    while not done() and time.monotonic() < end:
        time.sleep(0.01)
    return done()


def test_one_watchdog_thread_beats_each_node_at_its_own_period():
    thread = WatchdogThread('test-watchdogs')
    beats = {'fast': [], 'slow': []}

    def beat(kind):
        beats[kind].append(threading.get_ident())
    fast = Watchdog(FakeNode(), 0.05, lambda: beat('fast'), thread=thread)
    slow = Watchdog(FakeNode(), 0.2, lambda: beat('slow'), thread=thread)
    t0 = time.monotonic()
    assert wait_for(lambda: len(beats['slow']) >= 4, 10)
    elapsed = time.monotonic() - t0
    n_fast, n_slow = len(beats['fast']), len(beats['slow'])
    # never more often than its period; each at its own (4x as often; a loaded host: 2x)
    assert n_fast <= elapsed / 0.05 + 1 and n_slow <= elapsed / 0.2 + 1
    assert n_fast >= 2 * n_slow
    assert len(set(beats['fast'] + beats['slow'])) == 1       # one thread for both
    assert threading.get_ident() not in beats['fast']
    fast.stop()
    n_fast, n_slow = len(beats['fast']), len(beats['slow'])
    assert wait_for(lambda: len(beats['slow']) >= n_slow + 2, 10)   # the other beats on
    assert len(beats['fast']) <= n_fast + 1     # (one already taken from the heap)
    slow.stop()
    assert not thread._due          # a stopped watchdog (and its node) is not kept
    thread.stop()
    assert not thread._thread.is_alive()    # ended: nothing of the process is left running
