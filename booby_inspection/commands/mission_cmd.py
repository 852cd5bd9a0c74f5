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
Ctrl-C, SIGTERM or SIGHUP (also during the start-up), the failure of a node beyond its
restarts or the time limit it stops every child (SIGINT, then SIGTERM, then SIGKILL, with
deadlines) and exits non-zero. Node logs go to ``OUT/logs/<node>.log``.

The children are data: :mod:`.mission_spec` builds them (command lines, environment) by a
pure function, :mod:`.supervision` holds the policy table (which exit restarts what,
which is fatal, what is printed), :mod:`.mission_processes` starts and stops them; this
module checks the input, runs the spec, consults the table and reports.
"""

import os
import shutil
import signal
import sys
import time

from .mission_options import add_arguments
from .mission_processes import MissionProcesses
from .mission_spec import build_spec, MissionInputs
from .observers import check_observer_options, start_observers
from .supervision import final_error, Supervisor
from .uav_groups import group_fleet
from ..core.config import default_config_path, load_ros_params, MissionConfig, resolve_path
from ..core.errors import ConfigError
from ..progress import CellProgress, LogProgress, wanted

HELP = 'run the multi-node ROS 2 mission (central_control, world, metrics, a uav node per UAV)'
__all__ = ['add_arguments', 'HELP', 'main', 'run']


def check_interfaces():
    """Raise ConfigError unless the crazyflie_interfaces types import (the Crazyswarm2 backend)."""
    try:
        import crazyflie_interfaces.srv  # noqa: F401
    except ImportError:
        raise ConfigError('--backend crazyswarm needs the crazyflie_interfaces types: build them '
                          'with scripts/build_interfaces (or install Crazyswarm2)') from None


class Stopped(KeyboardInterrupt):
    """SIGTERM (or SIGHUP) reached the runner: stop every child, as on Ctrl-C."""


def _on_stop_signal(number, frame):
    """Raise :class:`Stopped` once; further signals wait for the children to be stopped."""
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)
    raise Stopped(signal.Signals(number).name)


def run(args, adjust=None):
    """
    Run the mission; returns the exit status (blocks until it ends).

    :param adjust: ``adjust(spec) -> spec`` applied to the :class:`~.mission_spec.MissionSpec`
        before any child starts (e.g. another command for one child); None: as built.
    """
    mission, pipe_map = prepare(args)
    spec = build_spec(mission, args, os.environ)
    if adjust is not None:
        spec = adjust(spec)
    cfg, groups = mission.cfg, mission.groups
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    say(f'[mission] {pipe_map.name}: {pipe_map.n_cells} cells, {cfg.uavs} UAVs '
        f'({", ".join(n for g in groups for n in g.members)}) in {len(groups)} uav '
        f'process(es), planner {mission.planner}, severity {cfg.severity}, seed {cfg.seed}, '
        f'ROS_DOMAIN_ID={spec.env.get("ROS_DOMAIN_ID", "0")}; logs in {mission.out}/logs')
    t0 = time.monotonic()
    procs = MissionProcesses(os.path.dirname(spec.result_path), dict(spec.env))
    status = supervise(spec, args, procs, pipe_map.n_cells, say)
    if status:
        return status
    return report(args, spec, procs, mission, pipe_map, time.monotonic() - t0)


def prepare(args):
    """
    Check every input and resolve the mission (blocks on file I/O); no child starts yet.

    Returns (:class:`~.mission_spec.MissionInputs`, the PipeMap). A ``--resume``
    journal is copied to ``OUT/journal.log``; an old ``OUT/result.json`` is removed.

    :raises ConfigError: (or another BoobyInputError) for the first mistake in the input.
    """
    from .checks import writable_folder
    from .mission_checks import check_options, parse_node_params
    from ..core.mission_setup import load_mission
    from ..nodes.parameters import with_depot
    from ..ros_protocol import load_fleet
    check_options(args)
    check_observer_options(args)
    config_path = resolve_path(args.config) if args.config else default_config_path()
    depot = tuple(args.depot) if args.depot else None
    cfg = with_depot(MissionConfig.load(config_path, uavs=args.uavs, map=args.map, depot=depot,
                                        seed=args.seed, severity=args.severity))
    planner = mission_planner(config_path, args.planner)
    pipe_map = load_mission(cfg).map      # map, depot, range and defect scenario checked
    fleet_path = resolve_path(args.fleet)
    names = load_fleet(fleet_path, cfg.uavs)
    extra = parse_node_params(args.node_param, names)
    out = os.path.abspath(writable_folder(args.out, '--out'))
    realtime = args.backend == 'crazyswarm'
    if realtime:
        check_interfaces()
    _resume_journal(args.resume, realtime, os.path.join(out, 'journal.log'))
    result_path = os.path.join(out, 'result.json')
    if os.path.exists(result_path):
        os.remove(result_path)
    overlay = resolve_path('config/crazyswarm.yaml') if realtime else None
    return MissionInputs(cfg, planner, config_path, resolve_path(cfg.map), fleet_path,
                         tuple(group_fleet(names, args.uav_processes)), extra, out,
                         overlay), pipe_map


def _resume_journal(resume, realtime, journal):
    """Copy the ``--resume`` journal to ``journal`` (blocks on I/O); ConfigError if it cannot."""
    if not resume:
        return
    if realtime:
        raise ConfigError('--resume: a real-time mission cannot be resumed (its flights '
                          'were flown by robots)')
    source = os.path.abspath(resume)
    if not os.path.isfile(source):
        raise ConfigError(f'--resume {resume}: no such journal file')
    if source != journal:
        os.makedirs(os.path.dirname(journal), exist_ok=True)
        shutil.copyfile(source, journal)


def supervise(spec, args, procs, n_cells, say):
    """
    Start the spec's children, act on their exits by the policy table until the end (blocks).

    Returns None when the mission ended (world and metrics with status 0), else the
    runner's exit status (1: a failure, printed; 130: Ctrl-C, SIGTERM or SIGHUP). Every
    child is stopped before it returns, also when it is interrupted during start-up.
    """
    out = os.path.dirname(spec.result_path)
    observers = None
    progress = LogProgress(procs.log_path('world'), CellProgress(
        'mission', wanted(args) and (args.progress or not args.quiet)))
    stops = (signal.SIGTERM, signal.SIGHUP)
    previous = {sig: signal.signal(sig, _on_stop_signal) for sig in stops}
    try:
        observers = start_observers(args, MissionProcesses(out, dict(spec.env)),
                                    list(spec.common), say)
        for child in spec.processes:
            procs.launch(child.name, child.argv)
        return _watch(spec, args, procs, progress)
    except KeyboardInterrupt as exc:
        why = 'interrupted' if not isinstance(exc, Stopped) else f'{exc} received'
        print(f'[mission] {why}: stopping every node', file=sys.stderr, flush=True)
        procs.stop(last=spec.stop_last)
        return 130
    finally:
        for sig in stops:
            signal.signal(sig, signal.SIG_IGN)
        if procs.codes().get('world') == 0:        # every cell inspected
            progress.bar(n_cells, n_cells)
        progress.bar.close()
        procs.stop(last=spec.stop_last)
        if observers is not None:
            observers.stop()        # after every node: the last messages are in the bag
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _watch(spec, args, procs, progress):
    """Poll the children every 0.1 s and carry out the policy's actions (blocks)."""
    boss = Supervisor({c.name: c.role for c in spec.processes},
                      {c.name: c.members for c in spec.processes if c.role == 'uav'},
                      {'restarts': args.restarts, 'metrics_restarts': args.metrics_restarts},
                      spec.realtime, spec.end_grace, args.timeout, time.monotonic())
    while not procs.all_done():
        for action in boss.step(procs.codes(), time.monotonic()):
            if action.kind == 'restart':
                print(action.message, file=sys.stderr, flush=True)
                procs.launch(action.name, spec.process(action.name).restart_command())
            elif action.kind == 'lost':
                print(action.message, file=sys.stderr, flush=True)
            elif action.kind == 'land':
                for robot in action.robots:
                    lander = spec.lander(robot)
                    procs.launch(lander.name, lander.argv)
            elif action.kind == 'done':
                return None
            else:               # fatal, error: stop everything
                procs.stop(last=spec.stop_last)
                tail = (f' Its log ({procs.log_path(action.name)}) ends with:\n'
                        f'{procs.log_tail(action.name)}' if action.kind == 'fatal' else '')
                print(action.message + tail, file=sys.stderr)
                return 1
        progress.poll()
        time.sleep(0.1)
    return None


def report(args, spec, procs, mission, pipe_map, wall):
    """Judge the stopped children, print the metrics and write the picture; the exit status."""
    bad = final_error(procs.codes())
    if bad is not None:
        name, code = bad
        print(f'[mission] error: node {name} exited with status {code}; its log ends '
              f'with:\n{procs.log_tail(name)}', file=sys.stderr)
        return 1
    result_path = spec.result_path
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
        png = os.path.join(mission.out, 'mission.png')
        render_mission_png(png, pipe_map, mission.cfg, result)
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


def main(argv=None, adjust=None):
    """
    Console script ``mission``: the same as ``booby-inspection mission`` (blocks).

    :param adjust: as :func:`run`'s.
    """
    import argparse
    parser = argparse.ArgumentParser(prog='mission', description=HELP)
    add_arguments(parser)
    args = parser.parse_args(argv)
    from ..cli import run_guarded
    return run_guarded('mission', lambda a: run(a, adjust), args)


if __name__ == '__main__':
    sys.exit(main())
