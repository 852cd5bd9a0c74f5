"""
``booby-inspection mission``: fly the multi-node ROS 2 mission as separate processes.

Starts ``central_control``, ``world``, ``metrics`` and the ``uav`` nodes, one per UAV, in
``--uav-processes`` processes (default one per 32 UAVs; :mod:`.uav_groups`), each with
``--ros-args --params-file CONFIG -p use_sim_time:=true ...`` and in its own process
group; with ``--backend crazyswarm`` a real-time mission instead (``use_sim_time``
false, ``config/crazyswarm.yaml`` as a second parameter file, each uav flying its robot
through a crazyflie_server: the stand-in one, started first and stopped last, or an
external Crazyswarm2 one). It waits for the mission to end, prints the metrics table
with the bound ratios and writes ``result.json`` and ``mission.png`` into ``--out``.
A ``uav`` child that dies does not stop the mission (the world detects the loss of each of
its UAVs by their heartbeats and the survivors finish; in a real-time mission a lander
lands each of its robots); a ``metrics`` child that dies is restarted
(``--metrics-restarts``) and rebuilds its record from the world's log; so are a ``world``
(it goes on from its journal, ``OUT/journal.log``) and ``central_control`` (``--restarts``,
simulated missions). ``--resume JOURNAL`` goes on with a crashed run's mission. On
Ctrl-C, the failure of a node beyond its restarts or the time limit it stops every
child (SIGINT, then SIGTERM, then SIGKILL, with deadlines) and exits non-zero. Node
logs go to ``OUT/logs/<node>.log``.
"""

import ctypes
import os
import shutil
import signal
import subprocess
import sys
import time

from .observers import add_observer_options, check_observer_options, start_observers
from .uav_groups import discovery_env, group_fleet
from ..core.config import default_config_path, load_ros_params, MissionConfig, resolve_path
from ..core.errors import ConfigError
from ..progress import add_progress_option, CellProgress, LogProgress, wanted

HELP = 'run the multi-node ROS 2 mission (central_control, world, metrics, a uav node per UAV)'

PACKAGE = 'booby_inspection.'
STOP_STEPS = ((signal.SIGINT, 5.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0))
# uav exit statuses after which its robot is down or on its way down (declared lost, a
# failed flight, the battery guard, a signal): any other, a crash or a kill, gets a lander
LANDED_ITSELF = (0, 3, 4, 5, 130)


def add_arguments(parser):
    """Register the mission options."""
    parser.add_argument('--config', default=None,
                        help='ROS parameter YAML (default: the bundled config/mission.yaml)')
    parser.add_argument('--uavs', type=int, default=None, help='fleet size U (default: config)')
    parser.add_argument('--planner', default=None,
                        help='the planner the fleet flies: booby or minmax (central_control '
                             'plans once and publishes the plan; default: the planner '
                             'of the config, booby); the other planners fly in-process only '
                             '(booby-inspection run)')
    parser.add_argument('--map', default=None, help='nav2 map YAML (default: config)')
    parser.add_argument('--depot', type=int, nargs=2, metavar=('ROW', 'COL'), default=None,
                        help='take-off grid cell (default: config)')
    parser.add_argument('--seed', type=int, default=None, help='mission seed (default: config)')
    parser.add_argument('--severity', default=None, help='defect severity (default: config)')
    parser.add_argument('--fleet', default='config/crazyflies.yaml',
                        help='crazyflies.yaml-style fleet file (default config/crazyflies.yaml)')
    parser.add_argument('--out', default='mission_out',
                        help='output folder for result.json, mission.png, logs/ '
                             '(default mission_out)')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID for every node (default: $ROS_DOMAIN_ID or 0)')
    parser.add_argument('--timeout', type=float, default=900.0,
                        help='wall-time limit of the whole mission in s (default 900)')
    parser.add_argument('--turn-timeout', type=float, default=10.0,
                        help='wall s a UAV may take to answer its turn; one that still '
                             'heartbeats but does not answer is then lost (default 10)')
    parser.add_argument('--start-delay', type=float, default=1.0,
                        help='s between "every node ready" and the start, for observers to '
                             'discover the publishers (default 1)')
    parser.add_argument('--heartbeat-timeout', type=float, default=2.0,
                        help='wall s without a uav heartbeat before that UAV is lost '
                             '(default 2)')
    parser.add_argument('--real-time-factor', type=float, default=0.0,
                        help='run at most this many sim s per wall s (default 0: as fast as '
                             'possible)')
    parser.add_argument('--metrics-restarts', type=int, default=3,
                        help='times a dead metrics node is restarted (default 3)')
    parser.add_argument('--restarts', type=int, default=3,
                        help='times a dead world or central_control is restarted (default 3; '
                             'simulated missions): the world goes on from its journal '
                             '(OUT/journal.log), central_control rebuilds its board from the '
                             'log')
    parser.add_argument('--resume', metavar='JOURNAL',
                        help='go on with the mission of the journal a crashed run left (its '
                             'OUT/journal.log; same map, seed and settings): every node starts '
                             'afresh and catches up from the log'),
    parser.add_argument('--node-param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='extra ROS parameter for one node (world, central_control, metrics, '
                             'uav_<name>) or "all", e.g. uav_cf2:exit_at_decision:=40 '
                             '(repeatable; for tests and fault injection)')
    parser.add_argument('--uav-processes', type=int, default=0, metavar='N',
                        help='host the uav nodes (one per UAV) in N processes of consecutive '
                             'UAVs (default 0: one process per 32 UAVs; N >= U: one process '
                             'per UAV); a process that dies loses exactly its UAVs')
    parser.add_argument('--shm', action='store_true',
                        help='let Fast DDS use shared memory between the nodes (default: UDP '
                             'loopback only, the bundled config/fastdds_localhost.xml profile '
                             'unless FASTRTPS_DEFAULT_PROFILES_FILE is set: a SIGKILLed '
                             'process can leave shared-memory ports that starve other readers; '
                             'with --shm at most 32 processes discover each other)')
    parser.add_argument('--enclaves', action='store_true',
                        help='SROS2: start each node with --enclave /booby/<node> (set '
                             'ROS_SECURITY_* yourself; see docs/robustness.md)')
    parser.add_argument('--backend', choices=('sim', 'crazyswarm'), default='sim',
                        help='sim (default): the world simulates every flight, on sim time; '
                             'crazyswarm: each uav flies its robot through a crazyflie_server '
                             'in real time (adds --params-file config/crazyswarm.yaml; needs '
                             'the crazyflie_interfaces types, scripts/build_interfaces)')
    parser.add_argument('--server', choices=('standin', 'external'), default='standin',
                        help='with --backend crazyswarm: start the stand-in crazyflie_server '
                             '(default), or use one already running (Crazyswarm2 with real '
                             'robots, launched by you on the same ROS_DOMAIN_ID)')
    parser.add_argument('--end-grace', type=float, default=None,
                        help='s the uav nodes get after the mission ends to finish (fly home '
                             'and land); then they are stopped (default 5, 60 with crazyswarm)')
    add_observer_options(parser)
    parser.add_argument('--no-png', action='store_true', help='do not draw mission.png')
    parser.add_argument('--quiet', action='store_true', help='print only the summary')
    add_progress_option(parser)


def _pdeathsig():
    """In the child: die with SIGTERM when the runner dies (Linux), so nothing is orphaned."""
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


class MissionProcesses:
    """
    The mission's child processes, each in its own process group.

    :param out: output folder (logs go to ``out/logs``).
    :param env: environment for the children.

    """

    def __init__(self, out, env):
        self.out = out
        self.env = env
        self.children = []      # (name, Popen, log path)
        self.commands = {}      # name -> (module, ros_args), for restarts
        self.extra = {}         # name -> extra ros args (--node-param)
        self.enclaves = False   # SROS2: --enclave /booby/<name> for each child
        os.makedirs(os.path.join(out, 'logs'), exist_ok=True)

    def start(self, name, module, ros_args):
        """Start ``python -m booby_inspection.<module> --ros-args ...`` (non-blocking)."""
        log_path = os.path.join(self.out, 'logs', f'{name}.log')
        restart = name in self.commands
        self.commands[name] = (module, ros_args)
        log = open(log_path, 'a' if restart else 'w', encoding='utf-8')
        if restart:
            log.write(f'\n[mission] --- {name} restarted ---\n')
            log.flush()
        ros_args = ros_args + self.extra.get('all', []) + self.extra.get(name, [])
        if self.enclaves:
            ros_args = ros_args + ['--enclave', f'/booby/{name}']
        try:
            proc = subprocess.Popen(
                [sys.executable, '-m', PACKAGE + module, '--ros-args'] + ros_args,
                stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                start_new_session=True, preexec_fn=_pdeathsig)
        finally:
            log.close()
        self.children.append((name, proc, log_path))
        return proc

    def restart(self, name):
        """Start child ``name`` again with the same arguments (non-blocking)."""
        module, ros_args = self.commands[name]
        return self.start(name, module, ros_args)

    def codes(self):
        """Return the exit status of each child's latest process (None: running)."""
        return {name: proc.poll() for name, proc, _ in self.children}

    def log_path(self, name):
        """Return the log file of child ``name``."""
        return os.path.join(self.out, 'logs', f'{name}.log')

    def log_tail(self, name, lines=15):
        """Return the last ``lines`` lines of child ``name``'s log ('' if it has none)."""
        try:
            with open(self.log_path(name), encoding='utf-8', errors='replace') as f:
                return ''.join(f.readlines()[-lines:])
        except OSError:
            return ''

    def failed(self):
        """(name, returncode, log path) of the first child that exited non-zero, or None."""
        for name, proc, log_path in self.children:
            code = proc.poll()
            if code not in (None, 0):
                return name, code, log_path
        return None

    def all_done(self):
        """Whether every child has exited."""
        return all(proc.poll() is not None for _, proc, _ in self.children)

    def pids(self):
        """Process ids of every child started."""
        return [proc.pid for _, proc, _ in self.children]

    def stop(self, last=()):
        """
        Stop every child still running: SIGINT, SIGTERM, SIGKILL (blocks, at most ~10 s each).

        The children named in ``last`` are stopped after the others (the robots' server:
        the uav nodes land their robots on the way out, through it).
        """
        first = [c for c in self.children if c[0] not in last]
        if len(first) < len(self.children):
            self._stop(first)
        self._stop(self.children)

    def _stop(self, children):
        for sig, grace in STOP_STEPS:
            alive = [proc for _, proc, _ in children if proc.poll() is None]
            if not alive:
                break
            for proc in alive:
                try:
                    os.killpg(proc.pid, sig)
                except (ProcessLookupError, PermissionError):
                    pass
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline and any(p.poll() is None for p in alive):
                time.sleep(0.05)
        for _, proc, _ in children:            # reap, and the groups' leftovers
            try:
                proc.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


def check_interfaces():
    """Raise ConfigError unless the crazyflie_interfaces types import (the Crazyswarm2 backend)."""
    try:
        import crazyflie_interfaces.srv  # noqa: F401
    except ImportError:
        raise ConfigError('--backend crazyswarm needs the crazyflie_interfaces types: build them '
                          'with scripts/build_interfaces (or install Crazyswarm2)') from None


def run(args):
    """Run the mission; returns the exit status (blocks until it ends)."""
    from .checks import writable_folder
    from .mission_checks import check_options, parse_node_params
    check_options(args)
    check_observer_options(args)
    config_path = resolve_path(args.config) if args.config else default_config_path()
    depot = tuple(args.depot) if args.depot else None
    cfg = MissionConfig.load(config_path, uavs=args.uavs, map=args.map, depot=depot,
                             seed=args.seed, severity=args.severity)
    planner = mission_planner(config_path, args.planner)
    from ..core.mission_setup import load_mission
    from ..nodes.parameters import with_depot
    from ..ros_protocol import load_fleet
    cfg = with_depot(cfg)
    map_path = resolve_path(cfg.map)
    pipe_map = load_mission(cfg).map      # map, depot, range and defect scenario checked
    fleet_path = resolve_path(args.fleet)
    names = load_fleet(fleet_path, cfg.uavs)
    extra = parse_node_params(args.node_param, names)
    groups = group_fleet(names, args.uav_processes)
    out = os.path.abspath(writable_folder(args.out, '--out'))
    result_path = os.path.join(out, 'result.json')
    if os.path.exists(result_path):
        os.remove(result_path)
    env = dict(os.environ)
    if args.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if not args.shm:
        env.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'UDPv4')
    env = discovery_env(env, args.shm)
    env['PYTHONUNBUFFERED'] = '1'
    for name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        env.setdefault(name, '1')     # U + 3 processes: no thread pools each
    realtime = args.backend == 'crazyswarm'
    if realtime:
        check_interfaces()
    overlay = ['--params-file', resolve_path('config/crazyswarm.yaml'), '-p',
               'flight_backend:=crazyswarm'] if realtime else []
    end_grace = args.end_grace if args.end_grace is not None else (60.0 if realtime else 5.0)
    common = ['--params-file', config_path] + overlay + [
        '-p', f'use_sim_time:={"false" if realtime else "true"}',
        '-p', f'map:={map_path}', '-p', f'uavs:={cfg.uavs}', '-p', f'seed:={cfg.seed}',
        '-p', f'severity:={cfg.severity}', '-p', f'depot:=[{cfg.depot[0]},{cfg.depot[1]}]',
        '-p', f'fleet_file:={fleet_path}', '-p', f'planner:={planner}']
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    say(f'[mission] {pipe_map.name}: {pipe_map.n_cells} cells, {cfg.uavs} UAVs '
        f'({", ".join(names)}) in {len(groups)} uav process(es), planner {planner}, severity '
        f'{cfg.severity}, seed {cfg.seed}, ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0")}; '
        f'logs in {out}/logs')
    procs = MissionProcesses(out, env)
    procs.enclaves = args.enclaves
    procs.extra = extra
    journal = os.path.join(out, 'journal.log')
    resuming = 'false'
    if args.resume:
        if realtime:
            raise ConfigError('--resume: a real-time mission cannot be resumed (its flights '
                              'were flown by robots)')
        source = os.path.abspath(args.resume)
        if not os.path.isfile(source):
            raise ConfigError(f'--resume {args.resume}: no such journal file')
        if source != journal:
            shutil.copyfile(source, journal)
        resuming = 'true'
    t0 = time.monotonic()
    shown = wanted(args) and (args.progress or not args.quiet)
    progress = LogProgress(procs.log_path('world'), CellProgress('mission', shown))
    server = ('crazyflie_server',) if realtime and args.server == 'standin' else ()
    observers = start_observers(args, MissionProcesses(out, env), common, say)
    try:
        if server:
            procs.start('crazyflie_server', 'crazyflie_standin.server', common)
        procs.start('central_control', 'nodes.central_control', common)
        procs.start('metrics', 'nodes.metrics', common + ['-p', f'result_file:={result_path}'])
        for group in groups:
            procs.start(group.name, 'nodes.uav', common + group.ros_args(extra))
        world_args = common + [
            '-p', f'turn_timeout:={args.turn_timeout}', '-p', f'start_delay:={args.start_delay}',
            '-p', f'heartbeat_timeout:={args.heartbeat_timeout}',
            '-p', f'real_time_factor:={float(args.real_time_factor)}',
            '-p', f'journal:={journal}']
        procs.start('world', 'nodes.world', world_args + ['-p', f'resume:={resuming}'])
        restarts = 0
        node_restarts = 0
        gone = set()
        t_done = None
        while not procs.all_done():
            codes = procs.codes()
            fatal = [n for n in ('world', 'central_control') + server if codes[n] not in (None, 0)]
            # a node killed by a signal is restarted; one that exited with an error of its
            # own (bad input, an abort) would fail again the same way
            if fatal and fatal[0] in ('world', 'central_control') and not realtime and \
                    codes[fatal[0]] < 0 and node_restarts < args.restarts:
                name = fatal[0]
                node_restarts += 1
                how = ('it goes on from its journal' if name == 'world' else
                       'it rebuilds its board from the log')
                print(f'[mission] {name} exited with status {codes[name]}; restarting it '
                      f'({node_restarts}/{args.restarts}), {how}', file=sys.stderr, flush=True)
                if name == 'world':
                    procs.start('world', 'nodes.world', world_args + ['-p', 'resume:=true'])
                else:
                    procs.restart(name)
                continue
            if codes['metrics'] not in (None, 0):
                if restarts < args.metrics_restarts and codes['world'] is None:
                    restarts += 1
                    print(f'[mission] metrics exited with status {codes["metrics"]}; '
                          f'restarting it ({restarts}/{args.metrics_restarts}), it replays '
                          'the log', file=sys.stderr, flush=True)
                    procs.restart('metrics')
                    continue
                fatal.append('metrics')
            if fatal:
                name = fatal[0]
                procs.stop(last=server)
                print(f'[mission] error: node {name} exited with status {codes[name]}; the '
                      f'mission cannot go on without it. Its log ({procs.log_path(name)}) '
                      f'ends with:\n{procs.log_tail(name)}', file=sys.stderr)
                return 1
            for group in groups:
                code = codes[group.name]
                if code not in (None, 0) and group.name not in gone:
                    gone.add(group.name)
                    them = ('it' if len(group.members) == 1 else
                            f'its UAVs {", ".join(group.members)}')
                    print(f'[mission] {group.name} exited with status {code} mid-mission; the '
                          f'fleet goes on without {them} (the world detects each loss by its '
                          'heartbeat)', file=sys.stderr, flush=True)
                    if realtime and code not in LANDED_ITSELF:     # its robots may hover
                        for name in group.members:
                            procs.start(f'lander_{name}', 'nodes.lander',
                                        common + ['-p', f'robots:=[{name}]'])
            if codes['world'] == 0:
                t_done = t_done or time.monotonic()
                uavs_done = all(codes[g.name] is not None for g in groups)
                if codes['metrics'] == 0 and (uavs_done or time.monotonic() - t_done > end_grace):
                    break        # the rest (a UAV that missed the end, the server) is stopped
                if codes['metrics'] is None and time.monotonic() - t_done > 20.0:
                    procs.stop(last=server)
                    print('[mission] error: the world ended but the metrics node did not '
                          'finish within 20 s; every node was stopped', file=sys.stderr)
                    return 1
            if time.monotonic() - t0 > args.timeout:
                procs.stop(last=server)
                print(f'[mission] error: the mission did not end within {args.timeout:g} s; '
                      'every node was stopped', file=sys.stderr)
                return 1
            progress.poll()
            time.sleep(0.1)
    except KeyboardInterrupt:
        print('[mission] interrupted: stopping every node', file=sys.stderr, flush=True)
        procs.stop(last=server)
        return 130
    finally:
        if procs.codes().get('world') == 0:        # every cell inspected
            progress.bar(pipe_map.n_cells, pipe_map.n_cells)
        progress.bar.close()
        procs.stop(last=server)
        observers.stop()        # after every node: the last messages are in the bag
    codes = procs.codes()
    bad = [n for n in ('world', 'central_control', 'metrics') if codes[n] not in (0, None)]
    if bad and not (codes['world'] == 0 and codes['metrics'] == 0):
        name = bad[0]
        print(f'[mission] error: node {name} exited with status {codes[name]}; its log ends '
              f'with:\n{procs.log_tail(name)}', file=sys.stderr)
        return 1
    wall = time.monotonic() - t0
    if not os.path.exists(result_path):
        print(f'[mission] error: the metrics node wrote no result ({result_path})',
              file=sys.stderr)
        return 1
    from ..core.result import MissionResult
    result = MissionResult.from_json(result_path)
    print(format_summary(result, wall))
    from ..core.pose_separation import format_separation, read_separation
    separation = read_separation(result_path)   # a real-time mission's, from the poses
    if separation is not None:
        print(format_separation(separation))
    print(f'[mission] result: {result_path}')
    if not args.no_png:
        png = os.path.join(out, 'mission.png')
        render_mission_png(png, pipe_map, cfg, result)
        print(f'[mission] picture: {png}')
    return 0


def mission_planner(config_path, option=None):
    """
    Return the planner the nodes fly: ``--planner``, else the config's ``planner`` (booby).

    :raises ConfigError: for a planner the nodes do not fly, or a config whose
        world, central_control and metrics sections name different planners.
    """
    from ..core.published_plan import check_ros_planner
    if option is not None:
        return check_ros_planner(option)
    named = {load_ros_params(config_path, node).get('planner', 'booby')
             for node in ('central_control', 'world', 'metrics')}
    if len(named) > 1:
        raise ConfigError(f'config {config_path}: planner differs between the nodes '
                          f'({", ".join(sorted(map(str, named)))}); set it under /** once')
    try:
        return check_ros_planner(named.pop())
    except ConfigError as exc:
        raise ConfigError(f'config {config_path}: {exc}') from None


def format_summary(result, wall):
    """Return the metrics table (with lower bounds and ratios) as text, as ``run`` prints it."""
    from ..report import metrics_table
    return (f'{result.planner} mission over ROS 2: {result.map_name}, {result.n_cells} cells, '
            f'{result.n_uavs} UAVs, severity {result.severity}, seed {result.seed}\n'
            f'{metrics_table(result)}\n'
            f'{"wall time, ROS incl. start-up":<30}{wall:>14.1f}  s')


def render_mission_png(path, pipe_map, cfg, result, dpi=120):
    """
    Draw the mission picture (paths, detection times; booby's zones) to a PNG (blocks on I/O).

    minmax has no zones: its picture has none, as ``booby-inspection run`` draws it.
    """
    from ..core.zoning import make_zones
    from ..mission_plot import render_mission_png as draw
    zoning = None if result.planner != 'booby' else make_zones(
        pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    return draw(path, pipe_map, result, zoning=zoning, dpi=dpi)


def main(argv=None):
    """Console script ``mission``: the same as ``booby-inspection mission``."""
    import argparse
    parser = argparse.ArgumentParser(prog='mission', description=HELP)
    add_arguments(parser)
    args = parser.parse_args(argv)
    from ..cli import run_guarded
    return run_guarded('mission', run, args)


if __name__ == '__main__':
    sys.exit(main())
