"""Helpers shared by the mission nodes: parameters, diagnostics, grids, the main() loop."""

import array
import time

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from .. import ros_protocol as rp
from ..core.config import MissionConfig, resolve_path
from ..core.errors import BoobyInputError

# What each mission parameter means (units); the defaults are MissionConfig's own.
PARAM_TEXT = {
    'map': 'nav2 map YAML (relative: cwd, then package share)',
    'depot': "take-off grid cell [row, col]; [-1, -1]: the map YAML's depot",
    'uavs': 'fleet size U (the first U robots of the fleet file)',
    'severity': 'defect severity preset of scenarios_file',
    'seed': 'mission seed (defects, zones, agents)',
    'scenarios_file': 'severity presets YAML',
    'speed': 'flight speed (m/s)',
    'energy_rate': 'energy rate mu while flying (J/s)',
    'battery_capacity': 'battery capacity delta_m (J)',
    'battery_reserve': 'energy kept beyond the return-to-depot energy (J)',
    'dwell_time': 'inspection time per cell (s)',
    'loss_detection_delay': 'sim s from a UAV loss until the fleet learns of it',
    'zones_k': 'k-means zones (0 = automatic)',
    'zones_k_max': 'largest k tried by automatic zoning',
    'zones_n_init': 'k-means restarts',
    'temp_request_threshold': 'X: uninspected fraction above which temporaries are asked',
    'leave_threshold': 'uninspected fraction below which a primary may leave',
    'fitness_w_defects': 'Eq. 8 weight of defects found',
    'fitness_w_cost': 'Eq. 8 weight of distance cost (per m)',
}


def _mission_params():
    """Return {name: (default, text)} of every MissionConfig field (config/mission.yaml keys)."""
    import dataclasses
    out = {}
    for field in dataclasses.fields(MissionConfig):
        default = field.default
        out[field.name] = (list(default) if isinstance(default, tuple) else default,
                           PARAM_TEXT[field.name])   # KeyError: a new field needs its text
    return out


# Mission parameters every node declares, with units.
MISSION_PARAMS = _mission_params()


def declare(node, name, default, description):
    """Declare one parameter with a descriptor; returns its value (non-blocking)."""
    node.declare_parameter(name, default, ParameterDescriptor(description=description))
    return node.get_parameter(name).value


def declare_mission_config(node):
    """Declare every mission parameter on ``node`` and return the MissionConfig they give."""
    values = {name: declare(node, name, default, text)
              for name, (default, text) in MISSION_PARAMS.items()}
    values['depot'] = list(values['depot'])
    return with_depot(MissionConfig.from_params(values))


def with_depot(config):
    """``config`` with a concrete depot: (-1, -1) is replaced by the map YAML's ``depot``."""
    import dataclasses

    from ..core.errors import MapError
    from ..core.map_io import read_map_depot
    if config.depot[0] >= 0 and config.depot[1] >= 0:
        return config
    depot = read_map_depot(resolve_path(config.map))
    if depot is None:
        raise MapError(f'map {config.map} has no depot key: set the depot parameter')
    return dataclasses.replace(config, depot=tuple(depot))


def load_mission_map(config):
    """Load the PipeMap of ``config.map`` (blocks on file I/O)."""
    from ..core.map_io import load_map
    return load_map(resolve_path(config.map))


def steady_clock():
    """Return a steady (wall) clock for timers that must run before /clock starts."""
    return Clock(clock_type=ClockType.STEADY_TIME)


class Diagnostics:
    """
    Counts rejected inputs of a node and publishes them on /diagnostics (DiagnosticArray).

    Every rejected input is counted, but a flood of them must not cost the node its
    throughput (a foreign node on the domain can publish thousands a second): each
    reason is logged at most once per ``log_period`` s (the next line says how many
    were held back), and a rejection publishes the counts at most once per
    ``publish_period`` s. The node's own periodic :meth:`maybe_publish` publishes the
    final counts after the flood stops.
    """

    def __init__(self, node, name, log_period=1.0, publish_period=0.5):
        from diagnostic_msgs.msg import DiagnosticArray
        self.node = node
        self.name = name
        self.counts = {}
        self.notes = {}
        self.last = ''
        self.log_period = float(log_period)
        self.publish_period = float(publish_period)
        self.pub = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._t_last = -float('inf')
        self._logged = {}       # reason -> (wall time of its last log line, held back since)

    def maybe_publish(self, period=1.0):
        """Publish the status if ``period`` s (wall) passed since the last time (non-blocking)."""
        if time.monotonic() - self._t_last >= period:
            self.publish()

    def reject(self, reason, message):
        """Count a rejected input under ``reason``; log and publish it throttled (non-blocking)."""
        self.counts[reason] = self.counts.get(reason, 0) + 1
        self.last = f'{reason}: {message}'
        now = time.monotonic()
        t_logged, held = self._logged.get(reason, (-float('inf'), 0))
        if now - t_logged >= self.log_period:
            more = f' (and {held} more since the last such line)' if held else ''
            self.node.get_logger().warning(f'rejected input ({reason}): {message}{more}')
            self._logged[reason] = (now, 0)
        else:
            self._logged[reason] = (t_logged, held + 1)
        self.maybe_publish(self.publish_period)

    def decode(self, msg, kind, what):
        """
        Return the checked payload of a std_msgs/String ``msg``, or None if it was rejected.

        A payload that is not a valid ``kind`` (see :func:`ros_protocol.decode`) is
        rejected as ``malformed`` with ``what`` (the topic) in the log line.
        """
        try:
            return rp.decode(msg.data, kind)
        except rp.ProtocolError as exc:
            self.reject('malformed', f'{what}: {exc}')
            return None

    @property
    def rejected(self):
        """Total rejected inputs."""
        return sum(self.counts.values())

    def publish(self):
        """Publish one DiagnosticStatus: OK, or WARN with the rejected counts (non-blocking)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        self._t_last = time.monotonic()
        status = DiagnosticStatus()
        status.name = f'{self.name}: coordination input'
        status.hardware_id = self.name
        status.level = DiagnosticStatus.WARN if self.counts else DiagnosticStatus.OK
        status.message = (f'{self.rejected} rejected; last {self.last}' if self.counts
                          else 'no rejected input')
        values = [KeyValue(key='rejected', value=str(self.rejected))]
        values += [KeyValue(key=f'rejected.{k}', value=str(v))
                   for k, v in sorted(self.counts.items())]
        values += [KeyValue(key=k, value=str(v)) for k, v in sorted(self.notes.items())]
        status.values = values
        msg = DiagnosticArray()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.status = [status]
        self.pub.publish(msg)


def wait_acked(publishers, timeout_s):
    """
    Block until every reliable reader acknowledged what ``publishers`` sent, or ``timeout_s``.

    A node that ends right after its last publish can take unrepaired samples with it:
    under load a datagram dropped on loopback is only sent again after the reader
    asks, which needs the writer alive. Called before a node ends; best-effort
    publishers return at once. Returns the topic names not acknowledged in time.
    """
    from rclpy.duration import Duration
    deadline = time.monotonic() + float(timeout_s)
    late = []
    for pub in publishers:
        left = max(0.0, deadline - time.monotonic())
        try:
            if not pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))):
                late.append(pub.topic_name)
        except Exception:  # noqa: B902 - a context shutting down: nothing more to deliver
            late.append(getattr(pub, 'topic_name', '?'))
    return late


def guarded(topic):
    """
    Decorate a subscription callback ``(self, msg, *args)`` so that no input can raise out of it.

    Anything the handler raises (hostile input reaching an unforeseen path) is
    rejected once as ``malformed`` with the exception in the log line and counted
    in /diagnostics (``self.diag``), instead of killing the node's executor.

    :param topic: the topic name, for the log line.

    """
    import functools

    def wrap(handler):
        @functools.wraps(handler)
        def callback(self, msg, *args):
            watchdog = getattr(self, 'watchdog', None)
            if watchdog is not None:
                watchdog.t_busy = time.monotonic()
            try:
                return handler(self, msg, *args)
            except Exception as exc:  # noqa: B902 - hostile input must not kill the node
                self.diag.reject('malformed', f'{topic}: {type(exc).__name__}: {exc}'[:300])
                return None
            finally:
                if watchdog is not None:
                    watchdog.t_busy = None
        return callback
    return wrap


class Watchdog:
    """
    A daemon thread beside a node's executor: periodic beats and stuck-callback reports.

    Every ``period`` wall seconds it calls ``beat()`` (the uav node's heartbeat: it
    then tells that the *process* lives even while a long callback or a starved
    executor holds the main thread), and if a :func:`guarded` callback has been
    running for more than ``stall_s`` it logs that callback's stack once (a stuck
    node says where it is stuck). Non-blocking; :meth:`stop` ends the thread.

    :param node: the node (its logger).
    :param period: wall s between checks and beats.
    :param beat: callable or None.
    :param stall_s: wall s after which a running callback counts as stuck.

    """

    def __init__(self, node, period, beat=None, stall_s=5.0):
        import threading
        self.node = node
        self.period = max(0.01, float(period))
        self.beat = beat
        self.stall_s = float(stall_s)
        self.t_busy = None          # wall time the running guarded callback started
        self.reported = None
        self.main_id = threading.get_ident()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f'{node.get_name()}-watchdog',
                                        daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.wait(self.period):
            try:
                if self.beat is not None:
                    self.beat()
                self._check_stall()
            except Exception as exc:  # noqa: B902 - a shutting-down node: stop quietly
                if self._stop.is_set() or not self.node.context.ok():
                    return
                self.node.get_logger().warning(f'watchdog: {type(exc).__name__}: {exc}')

    def _check_stall(self):
        import sys
        import traceback
        started = self.t_busy
        if started is None or started == self.reported:
            return
        busy = time.monotonic() - started
        if busy < self.stall_s:
            return
        self.reported = started
        frame = sys._current_frames().get(self.main_id)
        stack = ''.join(traceback.format_stack(frame)) if frame is not None else '?'
        self.node.get_logger().error(f'a callback has been running for {busy:.1f} s; its '
                                     f'stack:\n{stack}')

    def stop(self):
        """End the thread (returns at once; the thread ends within ``period``)."""
        self._stop.set()


class FaultyPublisher:
    """
    Test-only fault injection on a publisher: drop, duplicate and reorder messages.

    The spec is ``drop=P,dup=P,reorder=P,seed=N`` (probabilities per message; any
    subset); an empty spec publishes unchanged. A reordered message is held back and
    sent after the next one (or by :meth:`flush`). Counts go to ``stats``.

    :param publisher: the rclpy publisher.
    :param spec: the fault spec (the nodes' ``fault_injection`` parameter).
    :param salt: mixed into the seed, so each publisher draws its own faults.

    """

    def __init__(self, publisher, spec, salt=''):
        self.publisher = publisher
        self.p = parse_fault_spec(spec)
        seed = int(self.p.pop('seed', 0))
        import zlib
        self.rng = np.random.default_rng([seed, zlib.crc32(salt.encode())])
        self.held = None
        self.stats = {'sent': 0, 'dropped': 0, 'duplicated': 0, 'reordered': 0}

    def publish(self, msg):
        """Publish ``msg``, perhaps dropping, duplicating or holding it back (non-blocking)."""
        p = self.p
        if not p:
            self.publisher.publish(msg)
            return
        if self.rng.random() < p.get('drop', 0.0):
            self.stats['dropped'] += 1
            return
        if self.held is None and self.rng.random() < p.get('reorder', 0.0):
            self.held = msg
            self.stats['reordered'] += 1
            return
        self.publisher.publish(msg)
        self.stats['sent'] += 1
        if self.rng.random() < p.get('dup', 0.0):
            self.publisher.publish(msg)
            self.stats['duplicated'] += 1
        self.flush()

    def flush(self):
        """Send the held-back message, if any."""
        held, self.held = self.held, None
        if held is not None:
            self.publisher.publish(held)

    def get_subscription_count(self):
        """Return the matched subscriptions of the wrapped publisher."""
        return self.publisher.get_subscription_count()


def parse_fault_spec(spec):
    """Parse ``drop=0.1,dup=0.1,reorder=0.1,seed=3`` into a dict; ConfigError if invalid."""
    from ..core.errors import ConfigError
    out = {}
    for part in filter(None, (p.strip() for p in (spec or '').split(','))):
        key, _, value = part.partition('=')
        if key not in ('drop', 'dup', 'reorder', 'seed'):
            raise ConfigError(f'fault_injection: unknown key {key!r} (drop, dup, reorder, seed)')
        try:
            out[key] = float(value)
        except ValueError:
            raise ConfigError(f'fault_injection: {part!r} needs a number') from None
        if key != 'seed' and not 0.0 <= out[key] < 1.0:
            raise ConfigError(f'fault_injection: {key} must be in [0, 1)')
    return out


def check_sender(diag, data, sender, what):
    """
    Whether payload ``data`` names ``sender``, the UAV whose own topic it came on.

    Otherwise it is rejected as ``impersonation`` (logged, counted): a node may speak
    only for the UAV whose topic it publishes on (SROS2 can pin that topic to it).
    """
    if data.get('uav') == sender:
        return True
    diag.reject('impersonation', f'{what} of {sender} names UAV {data.get("uav")!r:.40}')
    return False


def declare_faults(node):
    """Declare the test-only ``fault_injection`` parameter; returns its spec."""
    return declare(node, 'fault_injection', '',
                   'TEST ONLY: drop=P,dup=P,reorder=P,seed=N faults on the coordination '
                   'publishers of this node (empty = none)')


def grid_message(pipe_map, values, stamp=None):
    """
    Build an OccupancyGrid of ``pipe_map`` (frame ``world``), per-cell ``values`` (N,).

    Non-network cells are -1 (unknown). OccupancyGrid rows start at the map origin
    (bottom), so image row r is grid row H-1-r.
    """
    from nav_msgs.msg import OccupancyGrid
    height, width = pipe_map.shape
    grid = np.full((height, width), -1, dtype=np.int8)
    rows, cols = pipe_map.cells[:, 0], pipe_map.cells[:, 1]
    grid[height - 1 - rows, cols] = np.asarray(values, dtype=np.int8)
    msg = OccupancyGrid()
    msg.header.frame_id = 'world'
    if stamp is not None:
        msg.header.stamp = stamp
    msg.info.resolution = float(pipe_map.resolution)
    msg.info.width = int(width)
    msg.info.height = int(height)
    msg.info.origin.position.x = float(pipe_map.origin[0])
    msg.info.origin.position.y = float(pipe_map.origin[1])
    msg.info.origin.orientation.w = 1.0
    msg.data = array.array('b', grid.tobytes())   # far faster than a bytes/list assignment
    return msg


def grid_values(pipe_map, msg):
    """Return the per-network-cell values (N,) of an OccupancyGrid made by :func:`grid_message`."""
    height, width = pipe_map.shape
    grid = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return grid[height - 1 - pipe_map.cells[:, 0], pipe_map.cells[:, 1]]


def make_executor(context=None):
    """
    Return a single-threaded executor (non-blocking).

    rclpy's C++ EventsExecutor when available (much less overhead per message), else
    the SingleThreadedExecutor; BOOBY_EXECUTOR=single forces the latter.
    """
    import os
    if os.environ.get('BOOBY_EXECUTOR', 'events') == 'events':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor(context=context)
        except (ImportError, AttributeError):
            pass
    return SingleThreadedExecutor(context=context)


def wants_help(args, exe, doc):
    """
    Print the usage of node executable ``exe`` and return True if ``args`` ask for it.

    Only the arguments before ``--ros-args`` count (``-h``/``--help``).
    """
    import sys
    argv = list(sys.argv[1:] if args is None else args)
    if '--ros-args' in argv:
        argv = argv[:argv.index('--ros-args')]
    if '-h' not in argv and '--help' not in argv:
        return False
    print(f'usage: ros2 run booby_inspection {exe} --ros-args --params-file '
          'config/mission.yaml -p use_sim_time:=true [-p NAME:=VALUE ...]\n')
    print((doc or '').strip())
    print('\nmission parameters (config/mission.yaml):')
    for name, (default, text) in MISSION_PARAMS.items():
        print(f'  {name:<24} {text} (default {default!r})')
    print('\nnode parameters and topics: docs/ros_interfaces.md')
    return True


def run_node(factory, args=None, exe=None, doc=None):
    """
    Jazzy-style main: init, build the node, spin until it finishes or is interrupted.

    ``factory()`` builds the node; a node with a ``finished`` attribute ends the spin
    when it becomes True and its ``exit_code`` is returned. Blocks until then.
    """
    if exe is not None and wants_help(args, exe, doc):
        return 0
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = factory()
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok() and not getattr(node, 'finished', False):
            if getattr(node, 'spin_paused', False):
                # the node's own worker thread does the work: do not compete with it
                time.sleep(0.05)
                node.tick()
                continue
            executor.spin_once(timeout_sec=0.2)
        code = int(getattr(node, 'exit_code', 0))
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 130
    except BoobyInputError as exc:
        print(f'error: {exc}', flush=True)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def buffer_log_entries(node, entries, zone_k, max_gap=None):
    """
    Check, de-duplicate and buffer mission-log ``entries`` into ``node.pending``.

    The one in-order log reader of every replica (central_control, uav, metrics):
    ``node`` has ``n`` (UAVs), ``map``, ``next_seq``, ``pending`` (seq -> entry) and
    ``diag``. Malformed entries, entries seen already and (with ``max_gap``) entries
    too far ahead are rejected and counted; the caller then applies
    ``node.pending[node.next_seq]`` onwards in order.

    :returns: the sequence numbers of the duplicates (a world asking again).
    """
    dups = []
    for entry in entries:
        try:
            rp.check_entry(entry, node.n, node.map.n_cells, zone_k)
        except rp.ProtocolError as exc:
            node.diag.reject('malformed', f'log entry: {exc} ({entry!r:.80})')
            continue
        seq = entry['seq']
        if seq < node.next_seq or seq in node.pending:
            dups.append(seq)
            continue
        if max_gap is not None and seq > node.next_seq + max_gap:
            node.diag.reject('future', f'log entry {seq} is far ahead of {node.next_seq}')
            continue
        node.pending[seq] = entry
    if dups:
        node.diag.reject('duplicate', f'{len(dups)} log entries seen already (first '
                         f'{dups[0]})')
    return dups
