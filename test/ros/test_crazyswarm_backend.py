"""The Crazyswarm2 backend against the stand-in crazyflie_server, in one process over DDS."""

import dataclasses
import math
import threading
import time

from booby_inspection.core import battery
from booby_inspection.nodes.crazyswarm_backend import CrazyswarmBackend, CrazyswarmSettings
from booby_inspection.nodes.runtime import make_executor
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from test_ros_nodes import mission, spin_until

pytestmark = pytest.mark.ros
pytest.importorskip('crazyflie_interfaces', reason='build it: scripts/build_interfaces')

SETTINGS = CrazyswarmSettings(altitude=1.0, speed=4.0, tolerance=0.05, timeout_factor=2.0,
                              timeout_margin=1.0, takeoff_duration=0.5)


@pytest.fixture
def server_and_backends(ros_context, tmp_path):
    """Return (server, {name: backend}, events, executor): the stand-in and two backends."""
    from booby_inspection.crazyflie_standin.server import CrazyflieServer
    cfg, pipe_map, _, names = mission('small', 2)
    cfg = dataclasses.replace(cfg, climb_speed=2.0)     # the robots' (and plans') vertical m/s
    server = CrazyflieServer(config=cfg, pipe_map=pipe_map, names=names, context=ros_context,
                             parameter_overrides=[
                                 Parameter('max_speed', value=4.0),
                                 Parameter('faults', value='cf2:drop@1.5'),
                                 Parameter('trace_file', value=str(tmp_path / 'trace.csv'))])
    host = rclpy.create_node('backends', context=ros_context)
    events = []
    home = server.robots['cf1'].home        # cf1's pad (the depot without the core's pads)
    backends = {name: CrazyswarmBackend(
        host, name, server.robots[name].home, cfg.battery_capacity, SETTINGS,
        lambda x, y, z, t, n=name: events.append(('arrived', n, x, y, z)),
        lambda reason, n=name: events.append(('failed', n, reason))) for name in names}
    executor = make_executor(ros_context)
    executor.add_node(host)
    # the server spins in a thread of its own, as it runs in a process of its own in a
    # mission: the backend's blocking shutdown() must get its answer meanwhile
    server_executor = SingleThreadedExecutor(context=ros_context)
    server_executor.add_node(server)
    stop = threading.Event()
    thread = threading.Thread(target=lambda: [server_executor.spin_once(timeout_sec=0.02)
                                              for _ in iter(stop.is_set, True)], daemon=True)
    thread.start()
    yield server, backends, events, executor, home
    stop.set()
    thread.join(timeout=5)
    host.destroy_node()
    server.destroy_node()


def test_the_backend_flies_the_stand_in_robot_and_reports_its_arrival(server_and_backends):
    server, backends, events, executor, home = server_and_backends
    cf1 = backends['cf1']
    robot = server.robots['cf1']
    cf1.take_off(1.0)                                # noted: it takes off with its first leg
    assert spin_until(executor, cf1.ready, 10)       # services and pose
    spin_until(executor, lambda: False, 0.3)
    assert not robot.airborne, 'it hovers on the pad before it has anywhere to go'
    goal = (home[0] + 2.0, home[1] + 1.0, 1.0)
    t0 = time.monotonic()
    cf1.go_to(*goal)
    assert spin_until(executor, lambda: events, 5), 'no arrival'
    kind, name, x, y, z = events.pop()
    assert (kind, name) == ('arrived', 'cf1')
    assert math.dist((x, y, z), goal) <= SETTINGS.tolerance
    assert time.monotonic() - t0 >= math.dist(home, goal[:2]) / 4.0 - 0.1   # at 4 m/s
    assert math.dist((robot.x, robot.y, robot.z), goal) <= SETTINGS.tolerance
    spin_until(executor, lambda: False, 0.6)          # a /status message: the battery
    assert cf1.battery() == pytest.approx(robot.energy / robot.params.capacity, abs=0.01)
    # a leg through the depot: fly home, land (a fresh battery), take off, fly on
    robot.energy = 0.5 * robot.params.capacity
    cf1.fly_via_depot(home[0] - 1.0, home[1], 1.0)
    assert spin_until(executor, lambda: events, 10), 'no arrival after the swap'
    assert events.pop()[:2] == ('arrived', 'cf1')
    assert robot.energy > 0.95 * robot.params.capacity
    assert cf1.shutdown() == 'landed'
    assert not robot.airborne               # shutdown() returns once it is down
    # re-tasked from the ground (a relaunch after a loss): it takes off first, then flies
    cf1.go_to(home[0] + 1.0, home[1], 1.0)
    assert spin_until(executor, lambda: events, 10), 'no arrival from the ground'
    assert events.pop()[:2] == ('arrived', 'cf1') and robot.z == pytest.approx(1.0, abs=0.05)
    assert cf1.shutdown() == 'landed' and not robot.airborne


def test_a_planned_path_waits_for_its_departure_then_climbs_crosses_and_lands_on_the_pad(
        server_and_backends):
    # a leg as the engine's airspace plans it: leave at epoch_depart, climb a layer at the
    # start, cruise, descend at the goal; then a swap leg that pauses on the pad
    server, backends, events, executor, home = server_and_backends
    cf1, robot = backends['cf1'], server.robots['cf1']
    assert spin_until(executor, cf1.ready, 10)
    x, y = home
    depart = time.time() + 1.5
    path = [[x, y, 1.0], [x, y, 1.7], [x + 2.0, y, 1.7], [x + 2.0, y, 1.0]]
    cf1.fly_path({'path': path, 'epoch_depart': depart, 'return': False})
    assert spin_until(executor, lambda: robot.airborne, 3)
    assert time.time() >= depart - 0.05, 'it left the pad before its departure'
    highest = []
    assert spin_until(executor, lambda: highest.append(robot.z) or events, 10), 'no arrival'
    assert events.pop()[:2] == ('arrived', 'cf1') and max(highest) >= 1.65   # the layer
    assert math.dist((robot.x, robot.y, robot.z), path[-1]) <= SETTINGS.tolerance
    robot.energy = 0.5 * robot.params.capacity
    swap = [[x + 2.0, y, 1.0], [x, y, 1.0], [x - 1.0, y, 1.0]]
    cf1.fly_path({'path': swap, 'epoch_depart': 0.0, 'pause_at': 1, 'pause': 1.0,
                  'return': False})
    down = []           # monotonic s of the moments it stood on the pad
    assert spin_until(executor, lambda: (robot.airborne or down.append(time.monotonic()),
                                         events)[1], 15), 'no arrival after the pad'
    assert events.pop()[:2] == ('arrived', 'cf1') and robot.energy > 0.95 * robot.params.capacity
    assert down and down[-1] - down[0] >= 0.95, 'it did not stay its pause on the pad'
    cf1.fly_path({'path': [[x - 1.0, y, 1.0], [x, y, 1.0]], 'return': True})   # home
    assert spin_until(executor, cf1.idle, 10) and not robot.airborne
    assert math.dist((robot.x, robot.y), home) <= 0.05


def test_a_dropped_robot_misses_its_deadline_and_the_backend_says_so(server_and_backends):
    server, backends, events, executor, home = server_and_backends
    cf2 = backends['cf2']
    cf2.take_off(1.0)
    assert spin_until(executor, cf2.ready, 10)
    cf2.go_to(home[0], home[1] + 1.0, 1.0)    # takes off with it
    assert spin_until(executor, lambda: events, 5) and events.pop()[:2] == ('arrived', 'cf2')
    assert spin_until(executor, lambda: server.robots['cf2'].dropped, 3)   # 1.5 s after take-off
    cf2.go_to(home[0] + 3.0, home[1], 1.0)   # 0.75 s at 4 m/s: deadline 2 x 0.75 + 1 s
    t0 = time.monotonic()
    assert spin_until(executor, lambda: (cf2.check_deadline(), events)[1], 6)
    kind, name, reason = events.pop()
    assert (kind, name) == ('failed', 'cf2') and 'deadline' in reason
    assert 2.0 <= time.monotonic() - t0 <= 6.0
    assert cf2.shutdown(timeout_s=0.5) == 'emergency (not sent: no server)'   # nobody answers


def test_the_trace_and_the_status_follow_the_robots(server_and_backends, tmp_path):
    server, backends, events, executor, home = server_and_backends
    from crazyflie_interfaces.msg import Status
    heard = []
    host = backends['cf1'].node
    host.create_subscription(Status, '/cf1/status', heard.append, 10)
    assert spin_until(executor, lambda: heard, 5)
    assert heard[-1].battery_voltage == pytest.approx(battery.FULL_V)
    assert heard[-1].pm_state == Status.PM_STATE_BATTERY
    server.trace.flush()
    rows = (tmp_path / 'trace.csv').read_text().splitlines()
    assert rows[0] == 't,robot,x,y,z,energy' and len(rows) > 2
    assert {row.split(',')[1] for row in rows[1:]} == {'cf1', 'cf2'}


class _FakeUavNode:
    """What RealTimeFlight reads of a uav node, without ROS."""

    def __init__(self):
        from types import SimpleNamespace
        from booby_inspection.core.energy import EnergyModel
        self.name = 'cf1'
        self.p = SimpleNamespace(report_period=0.5, battery_margin=10.0)
        self.config = SimpleNamespace(takeoff_duration=2.0)
        self.energy = EnergyModel(capacity=1000.0, rate=5.0, speed=1.0, reserve=100.0)
        self.warnings = []
        self.get_logger = lambda: SimpleNamespace(warning=self.warnings.append)

    def create_publisher(self, *args):
        return None

    def create_timer(self, *args, **kwargs):
        return None


def test_flying_without_a_status_topic_is_warned_once(monkeypatch):
    from booby_inspection.nodes import uav_flight
    now = [100.0]
    monkeypatch.setattr(uav_flight.time, 'monotonic', lambda: now[0])
    node = _FakeUavNode()
    flight = uav_flight.RealTimeFlight(node)
    assert node.warnings == []          # the reserve covers what the guard keeps
    for blind in (True, True):          # just took off: the first /status may be on its way
        flight.check_status_heard(blind)
        now[0] += 2.0
    assert node.warnings == []
    flight.check_status_heard(False)    # heard: the count starts again
    for _ in range(4):
        now[0] += 2.0
        flight.check_status_heard(True)
    assert len(node.warnings) == 1 and 'no /cf1/status heard' in node.warnings[0]
    now[0] += 60.0
    flight.check_status_heard(True)
    assert len(node.warnings) == 1


def test_a_reserve_smaller_than_the_guard_keeps_is_warned():
    from booby_inspection.nodes import uav_flight
    node = _FakeUavNode()
    node.p.battery_margin = 200.0       # 5 J/s x 3 s + 200 J > the 100 J reserve
    uav_flight.RealTimeFlight(node)
    assert len(node.warnings) == 1 and 'below the 215 J' in node.warnings[0]
