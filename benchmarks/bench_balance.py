"""
ACO's and PSO's giant-tour cut before and after the flown-length balance, from one search.

For each planner and fleet size the search runs once (``balance=length``: its best
plan is cut by along-tour length, as before); the same giant tour is then re-cut by
:func:`~booby_inspection.core.planners.flown_split.rebalance` (``balance=flown``).
Both plans are partitions flown exactly as planned, so their flown lengths
(:func:`~booby_inspection.core.planners.plan_tools.plan_lengths`, the simulator's
rule) are their tours: printed are the longest (m, = makespan x speed), the mean,
their ratio and the total, before and after.

Usage: ``python benchmarks/bench_balance.py [--map default|corner] [--uavs 2 8 16]
[--planners aco pso]``
"""

import argparse
import os
import sys

from booby_inspection.core.config import load_ros_params, MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.planners.flown_split import rebalance
from booby_inspection.core.planners.plan_tools import plan_lengths
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import run_mission

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    """Print the before/after table (blocks for minutes: one search per row)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--map', default='corner', choices=['default', 'corner'])
    ap.add_argument('--uavs', type=int, nargs='+', default=[2, 8, 16])
    ap.add_argument('--planners', nargs='+', default=['aco', 'pso'])
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from bench_minmax import instances      # the sibling script's instances
    label, pipe_map, depot = next(instances([args.map]))
    params = load_ros_params(os.path.join(ROOT, 'config', 'mission.yaml'))
    print(f'{label}: {pipe_map.n_cells} cells, depot {tuple(depot)}')
    print(f'{"planner":8} {"U":>3} | {"max m":>8} {"max/mean":>8} {"total m":>9} | '
          f'{"max m":>8} {"max/mean":>8} {"total m":>9}   (before | after)')
    for name in args.planners:
        for uavs in args.uavs:
            cfg = MissionConfig(uavs=uavs, seed=1, depot=depot)
            em = EnergyModel.from_config(cfg)
            policy = make_planner(name, dict(params, **{f'{name}.balance': 'length'}))
            run_mission(pipe_map, depot, [], policy, cfg)
            dxy = pipe_map.cell_to_xy(*depot)
            before = plan_lengths(policy.plans, pipe_map.xy, dxy, em)
            after = plan_lengths(rebalance(policy.plans, pipe_map.xy, dxy, em), pipe_map.xy,
                                 dxy, em)
            cells = []
            for lengths in (before, after):
                cells.append(f'{lengths.max():8.1f} {lengths.max() / lengths.mean():8.2f} '
                             f'{lengths.sum():9.1f}')
            print(f'{name:8} {uavs:3d} | {cells[0]} | {cells[1]}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
