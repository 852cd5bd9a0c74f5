"""The multi-process ROS 2 mission over DDS: determinism, a user's subscriber, shutdown."""

import os
import signal
import subprocess
import sys
import threading
import time

from booby_inspection.core.result import MissionResult
from booby_inspection.nodes import codec
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
import rclpy
import rclpy.executors
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile
from test_ros_nodes import assert_same_mission, mission, reference
from visualization_msgs.msg import MarkerArray

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]


def runner_cmd(domain_id, out, *extra):
    """Return the mission runner's command line (as `booby-inspection mission` runs it)."""
    return [sys.executable, '-m', 'booby_inspection.commands.mission_cmd',
            '--domain-id', str(domain_id), '--out', str(out), '--quiet', *extra]


def fault_runner_cmd(domain_id, out, *extra):
    """Return the command line of the runner with test faults (test/fault_mission.py)."""
    script = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                          'fault_mission.py')
    return [sys.executable, script, '--domain-id', str(domain_id), '--out', str(out),
            '--quiet', *extra]


class UserWatcher:
    """What a user writes: a plain rclpy node subscribing to the mission's topics."""

    def __init__(self, context, uav_names):
        self.node = rclpy.create_node('user_watcher', context=context)
        self.poses, self.coverage, self.detections, self.diagnostics = {}, [], [], []
        for name in uav_names:
            self.node.create_subscription(
                PoseStamped, f'/{name}/pose',
                lambda msg, name=name: self.poses.setdefault(name, []).append(msg),
                QoSProfile(depth=1000, reliability=qos_profile_sensor_data.reliability))
        latched = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
        self.paths = {}
        for name in uav_names:
            self.node.create_subscription(
                Path, f'/{name}/path',
                lambda msg, name=name: self.paths.__setitem__(name, msg), latched)
        self.node.create_subscription(OccupancyGrid, '/booby/coverage',
                                      self.coverage.append, latched)
        self.node.create_subscription(
            codec.topic_class('detections'), '/booby/detections',
            lambda msg: self.detections.append(codec.decode(msg, 'detection')), 100)
        self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                      self.diagnostics.append, 100)
        self.markers = []
        self.node.create_subscription(MarkerArray, '/booby/detection_markers',
                                      self.markers.append, latched)
        self.vandal = self.node.create_publisher(codec.topic_class('decision'),
                                                 '/booby/cf1/decision', 100)
        self.vandal_claims = self.node.create_publisher(codec.topic_class('claim'),
                                                        '/booby/cf1/claim', 100)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.spin, daemon=True)
        self.thread.start()

    def spin(self):
        while not self.stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def send_bad_input(self):
        """Wrong-version, unknown-UAV and impossible decisions and claims."""
        fields = {'uav': 'cf1', 'turn': 0, 'target': 1, 'ops': [], 'status': ['idle', -1],
                  'decide_s': 0.0}
        wrong_version = codec.message('decision', **fields)
        wrong_version.v = 7
        bad = [wrong_version, codec.message('decision', **dict(fields, uav='cf99')),
               codec.message('decision', **dict(fields, turn=10 ** 9, target=10 ** 6)),
               codec.message('decision', **dict(fields, decide_s=float('nan')))]
        for msg in bad:
            self.vandal.publish(msg)
            self.vandal_claims.publish(msg)

    def close(self):
        self.stop.set()
        self.thread.join(timeout=5)
        self.node.destroy_node()


def test_multiprocess_mission_equals_in_process(ros_domain_id, tmp_path):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    context = rclpy.Context()
    rclpy.init(context=context)
    watcher = UserWatcher(context, names)
    try:
        proc = subprocess.Popen(runner_cmd(ros_domain_id, tmp_path, '--map',
                                           'maps/small_floor.yaml', '--uavs', '4',
                                           '--seed', '2', '--severity', 'simple',
                                           '--start-delay', '3'),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # vandalise while the fleet comes up and while it flies
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline:
            watcher.send_bad_input()
            time.sleep(0.1)
        out, _ = proc.communicate(timeout=max(1, deadline - time.monotonic()))
        assert proc.returncode == 0, out
        assert 'mean detection time' in out and 'ratio' in out
        time.sleep(0.5)
    finally:
        watcher.close()
        context.try_shutdown()
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_same_mission(result, ref)
    assert (tmp_path / 'mission.png').stat().st_size > 10000
    # the user's subscriber heard the mission
    assert set(watcher.poses) == set(names)       # /<uav>/pose: the latest arrival, <= 10 Hz
    assert all(p.header.frame_id == 'world' for ps in watcher.poses.values() for p in ps)
    for u, name in enumerate(names):               # /<uav>/path: every arrival, in order
        xy = [(p.pose.position.x, p.pose.position.y) for p in watcher.paths[name].poses]
        np.testing.assert_allclose(xy, pipe_map.xy[ref.tours[u].cells])
        # /<uav>/pose is best-effort telemetry: any pose may be dropped under load, but
        # each one heard is an arrival of that UAV's, heard in the order it flew them
        seen = [(p.pose.position.x, p.pose.position.y) for p in watcher.poses[name]]
        at = [int(np.argmin(np.hypot(*(np.array(xy) - q).T))) for q in seen]
        assert all(np.hypot(*(np.array(xy[i]) - q)) < 1e-9 for i, q in zip(at, seen))
        assert at == sorted(at), f'{name} poses out of order'
    assert watcher.coverage and watcher.coverage[-1].info.width == pipe_map.shape[1]
    last = watcher.coverage[-1].data
    assert sum(1 for v in last if v == 100) == pipe_map.n_cells
    assert len(watcher.markers[-1].markers[0].points) == len(ref.defects)
    heard = sorted(d['cell'] for d in watcher.detections)
    assert heard == sorted(d['cell'] for d in ref.defects)
    # the bad input was rejected and counted, and did not change the record
    assert 'rejected' not in (tmp_path / 'logs' / 'metrics.log').read_text()   # records agree
    logs = (tmp_path / 'logs' / 'world.log').read_text()
    assert 'rejected input (malformed)' in logs and 'rejected input (impersonation)' in logs
    warned = [s for a in watcher.diagnostics for s in a.status
              if (s.level if isinstance(s.level, int) else ord(s.level)) > 0]
    assert any(s.name.startswith('world') for s in warned)
    assert any(s.name.startswith('central_control') for s in warned)


def _children(pid):
    """Pids of the direct children of ``pid`` (from /proc)."""
    kids = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(entry))
    return kids


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


@pytest.mark.parametrize('processes', [1, 4])
def test_runner_stops_every_child_on_sigint(ros_domain_id, tmp_path, processes):
    """Ctrl-C stops every child (a dying world/uav: test_ros_faults.py)."""
    proc = subprocess.Popen(runner_cmd(ros_domain_id, tmp_path, '--uavs', '4',
                                       '--uav-processes', str(processes)),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        world_log = tmp_path / 'logs' / 'world.log'
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if world_log.exists() and 'mission starts\n' in world_log.read_text():
                break
            time.sleep(0.2)
        assert proc.poll() is None, proc.communicate()[0]
        kids = _children(proc.pid)
        assert len(kids) == processes + 3
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    assert 'interrupted' in out
    time.sleep(0.2)
    assert [k for k in kids if _alive(k)] == []


@pytest.mark.slow
def test_default_map_mission_equals_in_process(ros_domain_id, tmp_path):
    """The bundled default map, U = 4, advanced severity: the same mission over DDS."""
    from booby_inspection.core.config import MissionConfig
    from booby_inspection.core.mission_setup import load_mission
    from booby_inspection.core.planners.booby import BoobyPolicy
    from booby_inspection.core.simulator import Simulator
    cfg = MissionConfig.load(None, uavs=4)
    setup = load_mission(cfg)
    names = [f'cf{i + 1}' for i in range(4)]
    ref = Simulator(setup.map, setup.depot, setup.scenario.defects, BoobyPolicy(), cfg,
                    n_uavs=4, uav_names=names, severity=cfg.severity).run()
    proc = subprocess.run(runner_cmd(ros_domain_id, tmp_path, '--uavs', '4', '--no-png',
                                     '--start-delay', '0'),
                          capture_output=True, text=True, timeout=150)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert_same_mission(MissionResult.from_json(str(tmp_path / 'result.json')), ref)
