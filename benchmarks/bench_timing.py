"""
Benchmark how repeatable the planners' running time is: CPU clock against wall clock.

Flies each (planner, seed) mission twice in this process, after one untimed warm-up
mission per planner (as a sweep worker does), and prints per planner the median
relative difference |t1 - t2| / mean of the two measurements, for the planner's CPU
time and for its wall time. On a shared machine the wall time moves with the load;
the CPU time should not.

Usage: ``python benchmarks/bench_timing.py [--planners booby pso] [--uavs 8] [--seeds 1 2 3]``
"""

import argparse

from booby_inspection.evaluation.runner import run_one, WARMUP_PARAMS
import numpy as np


def main(argv=None):
    """Run the repeat measurements and print one row per planner (blocks for minutes)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--planners', nargs='+', default=['booby', 'pso', 'ota', 'random'])
    ap.add_argument('--uavs', type=int, default=8)
    ap.add_argument('--severity', default='simple')
    ap.add_argument('--seeds', type=int, nargs='+', default=[1, 2, 3])
    args = ap.parse_args(argv)
    print('planner | runs | median rel. diff CPU | median rel. diff wall | median CPU s | '
          'median wall s')
    for planner in args.planners:
        run_one(planner, uavs=args.uavs, severity=args.severity, seed=args.seeds[0],
                params=dict(WARMUP_PARAMS))
        cpu_d, wall_d, cpus, walls = [], [], [], []
        for seed in args.seeds:
            pair = [run_one(planner, uavs=args.uavs, severity=args.severity, seed=seed).result
                    for _ in range(2)]
            c = [r.planner_cpu_time for r in pair]
            w = [r.running_time for r in pair]
            cpu_d.append(abs(c[0] - c[1]) / np.mean(c))
            wall_d.append(abs(w[0] - w[1]) / np.mean(w))
            cpus += c
            walls += w
        print(f'{planner:7s} | {2 * len(args.seeds):4d} | {np.median(cpu_d) * 100:19.1f} % | '
              f'{np.median(wall_d) * 100:19.1f} % | {np.median(cpus):12.3f} | '
              f'{np.median(walls):13.3f}', flush=True)


if __name__ == '__main__':
    main()
