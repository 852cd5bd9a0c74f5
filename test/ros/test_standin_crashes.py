"""The stand-in crazyflie_server crashes robots that touch, and publishes /tf for its robots."""

import time

import pytest
import rclpy
from rclpy.parameter import Parameter
from test_ros_nodes import mission, spin_until

pytestmark = pytest.mark.ros
pytest.importorskip('crazyflie_interfaces', reason='build it: scripts/build_interfaces')
pytest.importorskip('tf2_msgs', reason='build it: scripts/build_interfaces')


def head_on(ros_context, crashes, trace_file=''):
    """
    Fly cf1 and cf2 head-on at 1 m, cf3 parked on the pad under their meeting point.

    Return (server, executor, {robot: [wall s of its poses]}, [(wall s, child frames)] of /tf).
    """
    from booby_inspection.crazyflie_standin.server import CrazyflieServer
    from booby_inspection.nodes.runtime import make_executor
    from geometry_msgs.msg import PoseStamped
    from tf2_msgs.msg import TFMessage
    cfg, pipe_map, _, names = mission('small', 3)
    server = CrazyflieServer(config=cfg, pipe_map=pipe_map, names=names, context=ros_context,
                             parameter_overrides=[Parameter('max_speed', value=4.0),
                                                  Parameter('crashes', value=crashes),
                                                  Parameter('trace_file', value=trace_file)])
    watcher = rclpy.create_node('watcher', context=ros_context)
    poses, frames = {n: [] for n in names}, []
    for name in names:
        watcher.create_subscription(PoseStamped, f'/{name}/pose',
                                    lambda m, n=name: poses[n].append(time.monotonic()), 10)
    watcher.create_subscription(TFMessage, '/tf', lambda m: frames.append(
        (time.monotonic(), {t.child_frame_id for t in m.transforms})), 100)
    executor = make_executor(ros_context)
    executor.add_node(server)
    executor.add_node(watcher)
    home = server.robots['cf3'].home
    for name, dx in (('cf1', -1.0), ('cf2', 1.0)):
        robot = server.robots[name]
        robot.x = home[0] + dx
        robot.take_off(1.0, 0.0)
    assert spin_until(executor, lambda: all(server.robots[n].z == 1.0 for n in ('cf1', 'cf2')),
                      5)
    assert spin_until(executor, lambda: frames and frames[-1][1] == set(names), 2), frames[-1:]
    for name, dx in (('cf1', 1.0), ('cf2', -1.0)):
        server.robots[name].go_to(home[0] + dx, home[1], 1.0, 0.0)     # through each other
    return server, executor, poses, frames


def test_two_robots_that_touch_both_fall_and_are_gone(ros_context, tmp_path):
    from booby_inspection.core.pose_separation import trace_separation
    from test_realtime_mission import read_trace
    server, executor, poses, frames = head_on(ros_context, True, str(tmp_path / 'trace.csv'))
    assert spin_until(executor, lambda: server.crashes, 3), 'they flew through each other'
    t_crash = time.monotonic()
    spin_until(executor, lambda: False, 0.5)
    assert [c[:2] for c in server.crashes] == [('cf1', 'cf2')]
    for name in ('cf1', 'cf2'):
        robot = server.robots[name]
        assert robot.z == 0.0 and robot.dropped, f'{name} did not fall'
        assert abs(robot.x - server.robots['cf3'].home[0]) < 0.3, 'crashed where they met'
        assert server.robot_services[name] == [], f'{name} still answers'
        assert not [t for t in poses[name] if t > t_crash + 0.1], f'{name} still reports'
    # the parked robot under them is untouched, and reports on (its pose, its tf frame)
    assert not server.robots['cf3'].dropped and poses['cf3'][-1] > t_crash + 0.3
    assert frames[-1][1] == {'cf3'}
    server.destroy_node()
    # the trace has them where they met: the separation from it shows the conflict
    trace = read_trace(tmp_path / 'trace.csv')
    measured = trace_separation({n: (t, [s[:3] for s in st]) for n, (t, st) in trace.items()})
    assert measured['conflicts'] == 1 and list(measured['pairs']) == ['cf1-cf2']


def test_without_crashes_they_fly_through_each_other(ros_context):
    server, executor, poses, frames = head_on(ros_context, False)
    assert spin_until(executor, lambda: server.robots['cf1'].goal is None, 3)
    assert not server.crashes and not server.robots['cf1'].dropped
    server.destroy_node()
