"""
Run a profile's grid: local process pool by default, a Dask cluster on request; resumable.

The main process lists the runs already in the store, sends the others to the
executor (longest expected first, so the pool drains evenly), and stores each
record the moment it comes back (:mod:`.store`). Workers never write, so a local
pool and remote Dask workers behave the same. A failed run is reported and left
out of the store: the next sweep retries it. Ctrl-C cancels what has not
started; every finished run stays stored.
"""

from concurrent.futures import as_completed, ProcessPoolExecutor
from dataclasses import dataclass, field
import os
import time

from .runner import run_task, sweep_settings
from .store import RunStore

# Rough CPU cost of one run, (s at U = 0, s per UAV), for scheduling order only
# (measured on the default map: ACO 1.2 s at U = 2 to 9 s at U = 16, PSO 0.8 to 6.7 s).
_COST = {'aco': (0.5, 0.5), 'pso': (0.2, 0.4)}


def expected_cost(task):
    """Return a rough expected run time of ``task`` (s), used only to order the queue."""
    base, per_uav = _COST.get(task.planner, (0.4, 0.0))
    return base + per_uav * task.uavs


@dataclass
class SweepOutcome:
    """
    What a sweep did.

    :ivar total: runs in the grid.
    :ivar skipped: runs already stored before this sweep.
    :ivar done: runs finished and stored by this sweep.
    :ivar failed: ``{key: error message}`` of runs that raised.
    :ivar wall_time: this sweep's wall time (s).

    """

    total: int
    skipped: int
    done: int = 0
    failed: dict = field(default_factory=dict)
    wall_time: float = 0.0


def default_jobs():
    """Return the default number of local worker processes: the usable CPU count."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def run_sweep(profile, out_dir, jobs=None, map_path=None, scheduler=None, keep_results=False,
              progress=True, executor=None, limit=None, allow_mixed=False):
    """
    Run every missing run of ``profile`` and store it under ``out_dir`` (blocks).

    :param profile: a :class:`~.profiles.Profile`.
    :param out_dir: the sweep folder (see :mod:`.store`).
    :param jobs: local worker processes (default: CPU count); ignored with a scheduler.
    :param map_path: nav2 map YAML overriding the profile's and the config's.
    :param scheduler: Dask scheduler address (``tcp://host:8786``) or a
        ``distributed.Client``; None runs on local processes.
    :param keep_results: also store each full MissionResult under ``results/``.
    :param progress: show a tqdm progress bar (stderr).
    :param executor: a ready ``concurrent.futures`` executor to use instead (tests).
    :param limit: run at most this many missing runs, then stop (None: all).
    :param allow_mixed: add to a folder holding runs of another code version.
    :returns: a :class:`SweepOutcome`.
    :raises ConfigError: when ``out_dir`` holds a sweep of other settings (or, unless
        ``allow_mixed``, other code).
    """
    start = time.perf_counter()
    settings = sweep_settings(profile, map_path)
    preflight(profile, settings)
    store = RunStore(out_dir)
    store.open_sweep(profile, settings, allow_mixed=allow_mixed)
    tasks = profile.tasks()
    done = store.done_keys()
    missing = [t for t in tasks if t.key not in done]
    todo = sorted(missing, key=expected_cost, reverse=True)[:limit]
    outcome = SweepOutcome(total=len(tasks), skipped=len(tasks) - len(missing))
    bar = _progress_bar(len(tasks), outcome.skipped, progress, profile.name)
    try:
        if todo:
            if scheduler is not None:
                _run_dask(scheduler, todo, settings, keep_results, store, outcome, bar)
            else:
                _run_local(executor, jobs, todo, settings, keep_results, store, outcome, bar)
    finally:
        bar.close()
        outcome.wall_time = time.perf_counter() - start
    return outcome


def preflight(profile, settings):
    """
    Check the map, each severity and each planner once, before any worker starts (~0.1 s).

    :raises BoobyInputError: for a map, preset or planner parameter no run could use.
    """
    from ..core.config import MissionConfig
    from ..core.mission_setup import load_mission
    from ..core.planners.registry import make_planner

    for severity in profile.severities:
        flat = dict(settings['params'], uavs=profile.uavs[0], severity=severity,
                    seed=profile.seed(0))
        load_mission(MissionConfig.from_params(flat))
    for planner in profile.planners:
        make_planner(planner, settings['params'])


def _progress_bar(total, initial, enabled, name):
    import sys

    from tqdm import tqdm
    # In a log file (no terminal) a line every 10 s is plenty.
    interval = 0.5 if sys.stderr.isatty() else 10.0
    return tqdm(total=total, initial=initial, disable=not enabled, unit='run',
                desc=f'sweep {name}', dynamic_ncols=True, smoothing=0.05,
                mininterval=interval)


def _store_one(store, outcome, bar, key, future_result, error, code):
    if error is None and future_result['record'].get('code') != code:
        error = RuntimeError(f'the worker runs other code (digest '
                             f'{future_result["record"].get("code")}, expected {code})')
    if error is not None:
        outcome.failed[key] = f'{type(error).__name__}: {error}'
        bar.write(f'run {key} failed: {outcome.failed[key]}')
    else:
        store.put(future_result['record'], future_result.get('result'))
        outcome.done += 1
    bar.update(1)
    bar.set_postfix(failed=len(outcome.failed), refresh=False)


def _run_local(executor, jobs, todo, settings, keep_results, store, outcome, bar):
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=jobs or default_jobs())
    futures = {}
    try:
        futures = {executor.submit(run_task, t, settings, keep_results): t.key for t in todo}
        for future in as_completed(futures):
            error = future.exception()
            _store_one(store, outcome, bar, futures[future],
                       None if error else future.result(), error, settings['code']['digest'])
    except BaseException:
        for future in futures:
            future.cancel()
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
            own = False
        raise
    finally:
        if own:
            executor.shutdown(wait=True)


def _run_dask(scheduler, todo, settings, keep_results, store, outcome, bar):
    try:
        from distributed import as_completed as dask_as_completed, Client
    except ImportError:
        from ..core.errors import ConfigError
        raise ConfigError('--scheduler needs dask.distributed: pip install '
                          "'booby_inspection[dask]' (or 'dask[distributed]')") from None
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    futures = {}
    try:
        for t in todo:
            future = client.submit(run_task, t, settings, keep_results, key=f'booby-{t.key}-'
                                   f'{settings["fingerprint"]}', pure=False)
            futures[future] = t.key
        for future in dask_as_completed(list(futures)):
            error = future.exception()
            _store_one(store, outcome, bar, futures[future],
                       None if error else future.result(), error, settings['code']['digest'])
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        if own:
            client.close()
