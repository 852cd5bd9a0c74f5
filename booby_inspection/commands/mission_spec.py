"""
The ``mission`` runner's processes as data: which children, their command lines and environment.

:func:`build_spec` is a pure function of the checked options, the mission config, the
fleet's uav processes and the paths: it returns a :class:`MissionSpec`, every child in
start order (name, role, its full command line and the one of its restart) and the
children's environment (:func:`mission_env`). The runner (:mod:`.mission_cmd`) starts
what the spec lists and asks :mod:`.supervision` what to do when a child exits; a
caller may change the spec before it runs (``mission_cmd.run(args, adjust=...)``: e.g.
another command for one child), nothing else decides what runs.

Start order: the stand-in ``crazyflie_server`` (real-time missions with ``--server
standin``), ``central_control``, ``metrics``, the uav processes, ``world`` (the world
waits for every other node's readiness).
"""

from dataclasses import dataclass, field, replace
import os
import sys
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from .uav_groups import discovery_env, UavProcess

PACKAGE = 'booby_inspection.'
THREAD_VARS = ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS')


@dataclass(frozen=True)
class ProcessSpec:
    """
    One child of the mission.

    :param name: child and log name (``world``, ``uav_cf1``, ``uavs_2``, ``lander_cf3``...).
    :param role: ``server``, ``central_control``, ``metrics``, ``uav``, ``world`` or
        ``lander`` (what :mod:`.supervision` decides by).
    :param argv: the full command line.
    :param restart_argv: the command line of a restart (the world's resumes from its
        journal); empty: ``argv`` again.
    :param members: the UAVs a uav process hosts.

    """

    name: str
    role: str
    argv: Tuple[str, ...]
    restart_argv: Tuple[str, ...] = ()
    members: Tuple[str, ...] = ()

    def restart_command(self) -> Tuple[str, ...]:
        """Return the command line of this child's restart."""
        return self.restart_argv or self.argv


@dataclass(frozen=True)
class MissionSpec:
    """
    Everything the runner starts, and how.

    :param processes: the children in start order.
    :param env: the children's environment.
    :param common: the ``--ros-args`` every mission node gets (landers, the recorder).
    :param realtime: a real-time (crazyswarm) mission.
    :param stop_last: children stopped after the others (the robots' server).
    :param end_grace: s the uav processes get after the mission ends.
    :param result_path: the metrics node's result JSON.
    :param journal: the world's journal.

    """

    processes: Tuple[ProcessSpec, ...]
    env: Mapping[str, str]
    common: Tuple[str, ...]
    realtime: bool = False
    stop_last: Tuple[str, ...] = ()
    end_grace: float = 5.0
    result_path: str = ''
    journal: str = ''
    python: str = field(default=sys.executable)

    def process(self, name: str) -> ProcessSpec:
        """Return the child named ``name`` (KeyError if there is none)."""
        for proc in self.processes:
            if proc.name == name:
                return proc
        raise KeyError(name)

    def replace_process(self, name: str, **changes) -> 'MissionSpec':
        """Return this spec with child ``name`` changed (``argv=...``, ``restart_argv=...``)."""
        self.process(name)
        return replace(self, processes=tuple(
            replace(p, **changes) if p.name == name else p for p in self.processes))

    def lander(self, robot: str) -> ProcessSpec:
        """Return a lander for ``robot`` (started for a real-time uav process that died)."""
        return ProcessSpec(f'lander_{robot}', 'lander', node_command(
            'nodes.lander', list(self.common) + ['-p', f'robots:=[{robot}]'],
            python=self.python))


def node_command(module: str, ros_args: Sequence[str], extra: Sequence[str] = (),
                 enclave: Optional[str] = None, python: str = sys.executable) -> Tuple[str, ...]:
    """Return ``python -m booby_inspection.<module> --ros-args ...`` as a command line."""
    tail = ['--enclave', enclave] if enclave else []
    return (python, '-m', PACKAGE + module, '--ros-args', *ros_args, *extra, *tail)


def mission_env(environ: Mapping[str, str], domain_id: Optional[int], shm: bool) -> Dict[str, str]:
    """
    Return the children's environment: ``environ`` with the mission's DDS and thread settings.

    ``ROS_DOMAIN_ID`` from ``domain_id`` (else as inherited), localhost discovery, UDP
    only unless ``shm`` (and the bundled Fast DDS profile, :func:`.discovery_env`),
    unbuffered output, one thread per BLAS pool (U + 3 processes).
    """
    env = dict(environ)
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if not shm:
        env.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'UDPv4')
    env = discovery_env(env, shm)
    env['PYTHONUNBUFFERED'] = '1'
    for name in THREAD_VARS:
        env.setdefault(name, '1')
    return env


@dataclass(frozen=True)
class MissionInputs:
    """
    What :func:`build_spec` builds from: the mission, checked and resolved.

    :param cfg: the MissionConfig (concrete depot).
    :param planner: the planner the nodes fly.
    :param config_path: the parameter file every node reads.
    :param map_path: the resolved map YAML.
    :param fleet_path: the resolved fleet file.
    :param groups: the uav processes (:func:`.uav_groups.group_fleet`).
    :param extra: ``--node-param`` arguments by node (``all``, child names).
    :param out: the output folder (absolute).
    :param overlay: the real-time parameter file (``config/crazyswarm.yaml``); None: simulated.

    """

    cfg: object
    planner: str
    config_path: str
    map_path: str
    fleet_path: str
    groups: Tuple[UavProcess, ...]
    extra: Mapping[str, List[str]]
    out: str
    overlay: Optional[str] = None


def common_args(m: MissionInputs) -> List[str]:
    """Return the ``--ros-args`` every mission node gets: the files and the mission's keys."""
    cfg = m.cfg
    realtime = m.overlay is not None
    overlay = ['--params-file', m.overlay, '-p', 'flight_backend:=crazyswarm'] if realtime \
        else []
    return ['--params-file', m.config_path] + overlay + [
        '-p', f'use_sim_time:={"false" if realtime else "true"}',
        '-p', f'map:={m.map_path}', '-p', f'uavs:={cfg.uavs}', '-p', f'seed:={cfg.seed}',
        '-p', f'severity:={cfg.severity}', '-p', f'depot:=[{cfg.depot[0]},{cfg.depot[1]}]',
        '-p', f'fleet_file:={m.fleet_path}', '-p', f'planner:={m.planner}']


def build_spec(m: MissionInputs, args, environ: Mapping[str, str],
               python: str = sys.executable) -> MissionSpec:
    """
    Return the mission's :class:`MissionSpec` (pure: no process, no file is touched).

    :param m: the checked mission (:class:`MissionInputs`).
    :param args: the ``mission`` options (``turn_timeout``, ``start_delay``,
        ``heartbeat_timeout``, ``real_time_factor``, ``resume``, ``server``,
        ``end_grace``, ``enclaves``, ``domain_id``, ``shm``).
    :param environ: the environment the children inherit.
    """
    realtime = m.overlay is not None
    common = common_args(m)
    journal = os.path.join(m.out, 'journal.log')
    result = os.path.join(m.out, 'result.json')

    def child(name, role, module, ros_args, members=(), restart=None):
        extra = list(m.extra.get('all', [])) + list(m.extra.get(name, []))
        enclave = f'/booby/{name}' if args.enclaves else None
        argv = node_command(module, ros_args, extra, enclave, python)
        again = node_command(module, restart, extra, enclave, python) if restart else ()
        return ProcessSpec(name, role, argv, again, tuple(members))

    server = realtime and args.server == 'standin'
    world = common + [
        '-p', f'turn_timeout:={args.turn_timeout}', '-p', f'start_delay:={args.start_delay}',
        '-p', f'heartbeat_timeout:={args.heartbeat_timeout}',
        '-p', f'real_time_factor:={float(args.real_time_factor)}', '-p', f'journal:={journal}']
    procs = [child('crazyflie_server', 'server', 'crazyflie_standin.server', common)] \
        if server else []
    procs += [child('central_control', 'central_control', 'nodes.central_control', common),
              child('metrics', 'metrics', 'nodes.metrics',
                    common + ['-p', f'result_file:={result}'])]
    procs += [child(g.name, 'uav', 'nodes.uav', common + g.ros_args(m.extra), g.members)
              for g in m.groups]
    procs.append(child('world', 'world', 'nodes.world', world + [
        '-p', f'resume:={"true" if args.resume else "false"}'],
        restart=world + ['-p', 'resume:=true']))
    grace = args.end_grace if args.end_grace is not None else (60.0 if realtime else 5.0)
    return MissionSpec(tuple(procs), mission_env(environ, args.domain_id, args.shm),
                       tuple(common), realtime, ('crazyflie_server',) if server else (),
                       grace, result, journal, python)
