"""
Fault trials: seeded UAV losses on the default map, and what they cost.

Each trial draws 1..U/2 UAVs to lose at uniform random times within the
fault-free mission's makespan, flies the mission with that failure schedule and
checks that every network cell was inspected exactly once and every defect
found. Prints one row per trial, then the count of clean trials and the extra
mission time (makespan) and distance the losses cost.

Run: ``.venv/bin/python benchmarks/bench_faults.py [--trials 20] [--uavs 8]
[--planner booby] [--severity advanced] [--delay 2.0]`` (in-process simulator).
"""

import argparse
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import run_mission
import numpy as np


def clean(result, n_cells):
    """Return whether every cell was inspected exactly once and every defect found."""
    cells = np.concatenate([np.asarray(t.cells, dtype=np.int64) for t in result.tours])
    exactly_once = np.array_equal(np.sort(cells), np.arange(n_cells))
    found = all(d['time'] is not None and np.isfinite(d['time']) for d in result.defects)
    return exactly_once and found


def main(argv=None):
    """Run the fault trials and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--trials', type=int, default=20)
    parser.add_argument('--uavs', type=int, default=8)
    parser.add_argument('--planner', default='booby')
    parser.add_argument('--severity', default='advanced')
    parser.add_argument('--delay', type=float, default=2.0,
                        help='loss detection delay (s), the heartbeat timeout')
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    cfg = MissionConfig.load(uavs=args.uavs, severity=args.severity, seed=args.seed,
                             loss_detection_delay=args.delay)
    setup = load_mission(cfg)
    defects = setup.scenario.defects
    base = run_mission(setup.map, setup.depot, defects, make_planner(args.planner), cfg)
    base_m = base.metrics()
    print(f'{args.planner}, U = {args.uavs}, {args.severity}, {setup.map.n_cells} cells; '
          f'fault-free makespan {base.makespan:.0f} s, distance {base_m["total_distance"]:.0f} m')
    print(f'{"trial":>5} {"lost":>4} {"kill times s":<40} {"ok":>3} {"makespan s":>10}'
          f' {"extra s":>8} {"extra %":>8} {"wall s":>7}')
    rng = np.random.default_rng(args.seed)
    ok_count, extra = 0, []
    for trial in range(args.trials):
        losses = int(rng.integers(1, max(1, args.uavs // 2) + 1))
        lost = rng.choice(args.uavs, size=losses, replace=False)
        failures = {int(u): float(rng.uniform(0, base.makespan)) for u in lost}
        t0 = time.perf_counter()
        result = run_mission(setup.map, setup.depot, defects, make_planner(args.planner), cfg,
                             failures=failures)
        wall = time.perf_counter() - t0
        ok = clean(result, setup.map.n_cells)
        ok_count += ok
        dt = result.makespan - base.makespan
        extra.append(dt)
        times = ', '.join(f'{failures[u]:.0f}' for u in sorted(failures))
        print(f'{trial:>5} {losses:>4} {times:<40} {"yes" if ok else "NO":>3}'
              f' {result.makespan:>10.0f} {dt:>8.0f} {100 * dt / base.makespan:>7.1f}%'
              f' {wall:>7.2f}')
    print(f'\nclean trials: {ok_count} of {args.trials}; extra makespan: mean '
          f'{np.mean(extra):.0f} s ({100 * np.mean(extra) / base.makespan:.1f} %), '
          f'max {np.max(extra):.0f} s')


if __name__ == '__main__':
    main()
