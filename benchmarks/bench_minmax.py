"""
Benchmark every planner per instance: the five metrics, makespan, old and new bound ratios.

Instances (``--instances``): ``default`` (the bundled map, its depot), ``generated``
(sprinkler maps from ``booby-inspection map generate``'s generator, other seeds and
sizes, depot at the riser), ``corner`` (a looped warehouse-like aisle grid with its
depot in a corner). Each instance is flown for every planner and fleet size in the
in-process simulator (severity and seed as given) and printed as one table: mean
detection time (s), total distance (m), max tour length (m), running time (s),
average energy (J), makespan (s), then metric / bound for total distance, makespan
and mean detection time, new bounds and old (``o.`` columns; docs/bounds.md), and
the mean inspection time over all cells against its bound (``insp``).

With ``--plan-time`` only the planners' ``reset`` (their planning) is run and timed,
apart from the mission: wall s and this process's CPU s, the best of ``--repeat``
runs, each taken alone (the CPU time does not count the other jobs of a shared machine).

Usage: ``python benchmarks/bench_minmax.py [--instances default generated corner]
[--planners minmax ota ...] [--uavs 2 8 16] [--params aco.balance=length ...]
[--plan-time [--repeat R]]``
"""

import argparse
import os
import sys
import time

from booby_inspection.core.config import load_ros_params, MissionConfig
from booby_inspection.core.defects import make_scenario
from booby_inspection.core.engine import MissionEngine
from booby_inspection.core.map_io import load_map, read_map_depot
from booby_inspection.core.pipe_map import PipeMap
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import planner_rng, run_mission
from booby_inspection.core.sprinkler import generate_sprinkler_map
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GENERATED = ((2, 400, 400), (3, 300, 500), (4, 500, 300), (5, 350, 350), (6, 450, 450))


def warehouse_map(height=240, width=240, spacing=12, resolution=0.5):
    """Return a looped aisle grid (pipes every ``spacing`` cells both ways), depot in a corner."""
    grid = np.zeros((height, width), dtype=bool)
    grid[::spacing, :] = True
    grid[:, ::spacing] = True
    grid[height - 1, :] = True
    grid[:, width - 1] = True
    return (PipeMap(grid, resolution=resolution, name=f'warehouse_{height}x{width}'),
            (height - 1, 0))


def instances(names):
    """Yield (label, PipeMap, depot) for the instance groups ``names``."""
    if 'default' in names:
        path = os.path.join(ROOT, 'maps', 'sprinkler_floor.yaml')
        yield 'default', load_map(path), read_map_depot(path)
    if 'generated' in names:
        for seed, h, w in GENERATED:
            pipe_map, depot = generate_sprinkler_map(h, w, seed=seed)
            yield pipe_map.name, pipe_map, depot
    if 'corner' in names:
        pipe_map, depot = warehouse_map()
        yield pipe_map.name + '_corner', pipe_map, depot


HEAD = (f'{"planner":8} {"U":>3} {"det s":>8} {"total m":>9} {"max m":>8} {"run s":>7} '
        f'{"energy J":>9} {"mksp s":>8} | {"r.tot":>5} {"r.mk":>5} {"r.det":>5} '
        f'{"r.insp":>6} | {"o.tot":>5} {"o.mk":>5} {"o.det":>5}')


def row(name, uavs, result):
    """Format one table row of a MissionResult."""
    m, r = result.metrics(), result.bound_ratios()
    return (f'{name:8} {uavs:3d} {m["mean_detection_time"]:8.1f} {m["total_distance"]:9.1f} '
            f'{m["max_tour_length"]:8.1f} {m["running_time"]:7.2f} {m["avg_energy"]:9.1f} '
            f'{result.makespan:8.1f} | {r["total_distance"]:5.2f} {r["makespan"]:5.2f} '
            f'{r["mean_detection_time"]:5.2f} {r.get("mean_inspection_time", np.nan):6.2f} | '
            f'{r["old_total_distance"]:5.2f} {r["old_makespan"]:5.2f} '
            f'{r["old_mean_detection_time"]:5.2f}')


def plan_time(pipe_map, depot, name, params, cfg, repeat):
    """Return (wall s, CPU s) of the planner's ``reset`` alone, each least of ``repeat`` runs."""
    walls, cpus = [], []
    for _ in range(repeat):
        engine = MissionEngine(pipe_map, depot, [], cfg)
        policy = make_planner(name, params)
        wall, cpu = time.perf_counter(), time.process_time()
        policy.reset(engine.context(planner_rng(cfg.seed)))
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus)


def main(argv=None):
    """Run the instances and print one table each (blocks for minutes)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--instances', nargs='+', default=['default', 'generated', 'corner'],
                    choices=['default', 'generated', 'corner'])
    ap.add_argument('--planners', nargs='+',
                    default=['minmax', 'ota', 'random', 'aco', 'pso', 'booby'])
    ap.add_argument('--uavs', type=int, nargs='+', default=[2, 8, 16])
    ap.add_argument('--severity', default='advanced')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--only', nargs='+', metavar='LABEL',
                    help='fly only the instances with these labels (e.g. sprinkler_300x500_s3)')
    ap.add_argument('--params', nargs='*', default=[], metavar='KEY=VALUE',
                    help='planner parameter overrides, e.g. aco.balance=length')
    ap.add_argument('--plan-time', action='store_true',
                    help='time only the planning (reset), apart from the mission')
    ap.add_argument('--repeat', type=int, default=1, help='with --plan-time: runs per row')
    args = ap.parse_args(argv)
    params = load_ros_params(os.path.join(ROOT, 'config', 'mission.yaml'))
    for kv in args.params:
        key, value = kv.split('=', 1)
        params[key] = value
    for label, pipe_map, depot in instances(args.instances):
        if args.only and label not in args.only:
            continue
        if args.plan_time:
            print(f'\n== {label}: {pipe_map.n_cells} cells, planning only')
            for uavs in args.uavs:
                for name in args.planners:
                    cfg = MissionConfig(uavs=uavs, seed=args.seed, depot=depot)
                    wall, cpu = plan_time(pipe_map, depot, name, params, cfg, args.repeat)
                    print(f'{name:8} {uavs:3d} wall {wall:7.2f} s  cpu {cpu:7.2f} s', flush=True)
            continue
        defects = make_scenario(pipe_map, args.severity, args.seed).defects
        print(f'\n== {label}: {pipe_map.n_cells} cells, depot {tuple(depot)}, '
              f'{args.severity}, seed {args.seed}', flush=True)
        print(HEAD)
        print('-' * len(HEAD))
        for uavs in args.uavs:
            for name in args.planners:
                cfg = MissionConfig(uavs=uavs, seed=args.seed, depot=depot,
                                    severity=args.severity)
                res = run_mission(pipe_map, depot, defects, make_planner(name, params), cfg,
                                  severity=args.severity)
                print(row(name, uavs, res), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
