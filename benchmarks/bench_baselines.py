"""
Benchmark the planners on the default map: running time and the paper's five metrics.

For each planner (ota, random, aco, pso, and booby when the registry knows it),
each fleet size U and each severity, one mission is flown in the in-process
simulator and a table row is printed: planning time (s), the five metrics
(mean detection time s, total distance m, max tour length m, running time s,
average energy J), the search's iterations and the whole run's wall time (s).

Usage: ``python benchmarks/bench_baselines.py [--quick] [--planners aco pso] ...``
"""

import argparse
import os
import sys

from booby_inspection.core.config import load_ros_params, MissionConfig
from booby_inspection.core.map_io import load_map
from booby_inspection.core.planners.registry import make_planner, PLANNERS
from booby_inspection.core.simulator import run_mission
import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SEVERITIES = ('simple', 'average', 'advanced')
FALLBACK_DEFECTS = {'simple': 30, 'average': 180, 'advanced': 810}


def map_depot(yaml_path):
    """Return the optional ``depot: [row, col]`` of a map YAML, or None."""
    with open(yaml_path, encoding='utf-8') as f:
        depot = (yaml.safe_load(f) or {}).get('depot')
    return None if depot is None else (int(depot[0]), int(depot[1]))


def defects_for(pipe_map, severity, seed):
    """Defect cells of ``severity``: the project's scenario generator, else a seeded draw."""
    try:
        from booby_inspection.core.defects import make_scenario
    except ImportError:
        rng = np.random.default_rng(seed)
        count = min(FALLBACK_DEFECTS[severity], pipe_map.n_cells)
        return rng.choice(pipe_map.n_cells, size=count, replace=False)
    return make_scenario(pipe_map, severity, seed).defects


def main(argv=None):
    """Run the benchmark grid and print the table (blocks for minutes on the full grid)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--map', default=os.path.join(ROOT, 'maps', 'sprinkler_floor.yaml'),
                    help='nav2 map YAML (default: the bundled default map)')
    ap.add_argument('--depot', type=int, nargs=2, metavar=('ROW', 'COL'),
                    help="depot cell (default: the map YAML's depot key, else (250, 250))")
    ap.add_argument('--planners', nargs='+', default=['ota', 'random', 'aco', 'pso', 'booby'])
    ap.add_argument('--uavs', type=int, nargs='+', default=[2, 8, 16])
    ap.add_argument('--severities', nargs='+', default=list(SEVERITIES), choices=SEVERITIES)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--quick', action='store_true',
                    help='subset: U = 16, severity advanced, planners aco and pso')
    args = ap.parse_args(argv)
    if args.quick:
        args.uavs, args.severities = [16], ['advanced']
        args.planners = [p for p in args.planners if p in ('aco', 'pso')] or ['aco', 'pso']
    pipe_map = load_map(args.map)
    depot = tuple(args.depot) if args.depot else (map_depot(args.map) or (250, 250))
    params = load_ros_params(os.path.join(ROOT, 'config', 'mission.yaml'))
    print(f'map {pipe_map.name}: {pipe_map.n_cells} cells, depot {depot}, seed {args.seed}')
    head = (f'{"planner":8} {"U":>3} {"severity":9} {"plan s":>7} {"det s":>8} '
            f'{"total m":>9} {"max m":>8} {"run s":>7} {"energy J":>9} {"iters":>5} '
            f'{"found":>7} {"wall s":>7}')
    print(head)
    print('-' * len(head))
    for name in args.planners:
        if name not in PLANNERS:
            print(f'{name:8} skipped: not in the planner registry')
            continue
        for uavs in args.uavs:
            for severity in args.severities:
                defects = defects_for(pipe_map, severity, args.seed)
                cfg = MissionConfig(uavs=uavs, seed=args.seed, depot=depot, severity=severity)
                policy = make_planner(name, params)
                res = run_mission(pipe_map, depot, defects, policy, cfg, severity=severity)
                m = res.metrics()
                iters = getattr(policy, 'iterations', '')
                print(f'{name:8} {uavs:3d} {severity:9} {res.planning_time:7.2f} '
                      f'{m["mean_detection_time"]:8.1f} {m["total_distance"]:9.1f} '
                      f'{m["max_tour_length"]:8.1f} {m["running_time"]:7.2f} '
                      f'{m["avg_energy"]:9.1f} {iters!s:>5} '
                      f'{m["defects_found"]:>3}/{m["defects_total"]:<3} {m["wall_time"]:7.2f}',
                      flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
