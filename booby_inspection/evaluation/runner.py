"""
Fly one mission from (planner, U, severity, seed, map, params): shared by ``run`` and sweeps.

:func:`run_one` is what ``booby-inspection run`` does; :func:`run_task` is the
picklable unit of work a sweep sends to a process pool or a Dask worker: it
flies one :class:`~.profiles.Task` and returns its small summary record (and
the full MissionResult dict when asked).

Timing (record version 2): the record's ``running_time`` is the planner's own
CPU time (thread CPU clock, s), ``running_wall_time`` the same calls on the wall
clock. Before its first timed mission of a planner, each worker process flies
one untimed warm-up mission of that planner (same map and fleet, the searches
capped at :data:`WARMUP_PARAMS`), so one-time costs (imports, compiled kernels,
map caches) stay out of the timed region; its wall time is kept in the record
(``warmup_time``).
"""

from dataclasses import dataclass
import functools
import hashlib
import json
import os
import socket

from ..core.config import default_config_path, load_ros_params, MissionConfig, resolve_path
from ..core.mission_setup import load_mission
from ..core.planners.registry import make_planner
from ..core.result import strict_json
from ..core.simulator import Simulator

RECORD_VERSION = 2
# The warm-up mission's overrides: the offline searches stop after one iteration.
WARMUP_PARAMS = {'aco.max_iterations': 1, 'pso.max_iterations': 1}
_WARMED = set()   # (planner, fingerprint) already warmed up in this process


@dataclass
class MissionRun:
    """
    One flown mission.

    :ivar result: the MissionResult.
    :ivar setup: the MissionSetup (map, depot, scenario).
    :ivar policy: the planner object after the mission (e.g. booby's ``zoning``).
    :ivar params: the flat parameter dict the mission used.

    """

    result: object
    setup: object
    policy: object
    params: dict


def mission_params(config_path=None, params=None, **overrides):
    """
    Return the flat mission parameters: the config file, then ``params``, then overrides.

    ``overrides`` set to None are ignored (``uavs``, ``severity``, ``seed``, ``map``...).
    """
    out = load_ros_params(config_path or default_config_path())
    out.update(params or {})
    out.update({k: v for k, v in overrides.items() if v is not None})
    return out


def run_one(planner, uavs=None, severity=None, seed=None, map_path=None, params=None,
            config_path=None, depot=None, progress=None):
    """
    Fly one mission in the in-process simulator (blocks: 0.1 s to about 30 s).

    :param planner: planner name (booby, aco, pso, ota, random).
    :param uavs: fleet size U (None: the config's).
    :param severity: defect preset (None: the config's).
    :param seed: mission seed (None: the config's).
    :param map_path: nav2 map YAML (None: the config's map).
    :param params: flat parameter overrides applied over the config file.
    :param config_path: ROS parameter YAML (None: the bundled config/mission.yaml).
    :param depot: grid (row, col) of the depot (None: config, else the map's own).
    :param progress: optional callable ``(inspected, n_cells)`` (see Simulator.run).
    :returns: a :class:`MissionRun`.
    :raises BoobyInputError: for a bad planner name, map, preset or config value.
    """
    flat = mission_params(config_path, params, uavs=uavs, severity=severity, seed=seed,
                          map=map_path)
    config = MissionConfig.from_params(flat)
    setup = load_mission(config, depot=depot)
    policy = make_planner(planner, flat)
    sim = Simulator(setup.map, setup.depot, setup.scenario.defects, policy, config,
                    severity=config.severity)
    return MissionRun(result=sim.run(progress), setup=setup, policy=policy, params=flat)


def sweep_settings(profile, map_override=None):
    """
    Return what, besides the key and seed, decides a sweep run's outcome.

    A dict with the resolved map path, the flat parameters (config file plus the
    profile's overrides, without the per-run uavs/severity/seed) and their
    fingerprint: runs stored under another fingerprint are not comparable.
    """
    flat = mission_params(profile.config, profile.params)
    map_path = map_override or profile.map or flat.get('map')
    flat['map'] = resolve_path(map_path)
    for key in ('uavs', 'severity', 'seed'):
        flat.pop(key, None)
    flat = {k: flat[k] for k in sorted(flat)}
    # Content, not paths: a clone elsewhere or a copied results folder resumes fine.
    content = {k: v for k, v in flat.items() if k not in ('map', 'scenarios_file')}
    blob = json.dumps({'params': content, 'map_sha': _file_sha(flat['map']),
                       'scenarios_sha': _file_sha(resolve_path(flat['scenarios_file']))},
                      sort_keys=True, default=str)
    setting_fp = hashlib.sha256(blob.encode()).hexdigest()[:16]
    code = code_version()
    both = hashlib.sha256(f'{setting_fp} {code["digest"]}'.encode()).hexdigest()[:16]
    return {'map': flat['map'], 'params': flat, 'fingerprint': both,
            'settings_fingerprint': setting_fp, 'code': code}


@functools.lru_cache(maxsize=1)
def code_version():
    """
    Return ``{'digest', 'version', 'describe'}`` of the code that flies the missions.

    ``digest`` hashes the package version, the record version and the source of
    booby_inspection/core (planners included): two sweeps with the same digest
    ran the same planners. ``describe`` is ``git describe`` of the checkout, for
    the reader only ('' outside a git work tree).
    """
    from .. import __version__
    from ..core.journal import code_digest
    digest = hashlib.sha256(f'{__version__} {RECORD_VERSION} {code_digest()}'.encode())
    return {'digest': digest.hexdigest()[:16], 'version': __version__,
            'describe': _git_describe()}


def _git_describe():
    import subprocess
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(['git', 'describe', '--always', '--dirty', '--tags'], cwd=here,
                             capture_output=True, text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return ''
    return out.stdout.strip() if out.returncode == 0 else ''


def _file_sha(path):
    """Return the sha256 of a YAML file and of the image it names (a map's), if any."""
    import yaml
    digest = hashlib.sha256()
    try:
        with open(path, 'rb') as f:
            text = f.read()
        digest.update(text)
        doc = yaml.safe_load(text)
        image = doc.get('image') if isinstance(doc, dict) else None
        if isinstance(image, str):
            with open(os.path.join(os.path.dirname(path), image), 'rb') as f:
                digest.update(f.read())
    except Exception:  # noqa: B902 - unreadable map: load_mission reports it clearly
        pass
    return digest.hexdigest()


def run_task(task, settings, keep_result=False):
    """
    Fly one sweep task and return its record (runs in a worker process or thread).

    :param task: a :class:`~.profiles.Task`.
    :param settings: the dict of :func:`sweep_settings` (map, params, fingerprint).
    :param keep_result: also return the full MissionResult dict under ``'result'``.
    :returns: ``{'record': {...}, 'result': dict or None}``; the record holds the
        key, seed, the five metrics (s, m, m, s, J; running_time = planner CPU time),
        running_wall_time (s), bound ratios, makespan (s), wall time (s), defects
        found, the code digest, the warm-up's wall and CPU time (s, 0 when none)
        and the whole mission's CPU time (s; setup, simulation and planner).
    """
    import time
    cpu0 = time.thread_time()
    warmup = warm_up(task, settings)
    cpu1 = time.thread_time()
    run = run_one(task.planner, uavs=task.uavs, severity=task.severity, seed=task.seed,
                  params=settings['params'])
    cpu2 = time.thread_time()
    result = run.result
    metrics = result.metrics()
    metrics['running_wall_time'] = metrics['running_time']
    metrics['running_time'] = metrics.pop('running_cpu_time')
    record = {
        'version': RECORD_VERSION,
        'key': task.key,
        'planner': task.planner,
        'uavs': task.uavs,
        'severity': task.severity,
        'run': task.run,
        'seed': task.seed,
        'map': result.map_name,
        'n_cells': result.n_cells,
        'fingerprint': settings['fingerprint'],
        'metrics': metrics,
        'bounds': result.bounds(),
        'bound_ratios': result.bound_ratios(),
        'decisions': result.decisions,
        'code': code_version()['digest'],
        'warmup_time': warmup,
        'warmup_cpu_time': cpu1 - cpu0,
        'mission_cpu_time': cpu2 - cpu1,
        'host': socket.gethostname(),
        'pid': os.getpid(),
    }
    return {'record': strict_json(record),
            'result': strict_json(result.to_dict()) if keep_result else None}


def warm_up(task, settings):
    """
    Fly one untimed mission of ``task.planner`` once per process and settings (blocks).

    :returns: its wall time (s), or 0.0 when this process had already warmed up.
    """
    import time
    key = (task.planner, settings['fingerprint'])
    if key in _WARMED:
        return 0.0
    start = time.perf_counter()
    run_one(task.planner, uavs=task.uavs, severity=task.severity, seed=task.seed,
            params=dict(settings['params'], **WARMUP_PARAMS))
    _WARMED.add(key)
    return time.perf_counter() - start
