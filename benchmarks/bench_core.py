"""
Benchmark the in-process booby mission: mission time, decision latency, scaling.

Prints three tables (figures, not pass/fail):
1. the bundled default map, U in {2, 8, 16} x the three severities: whole-mission
   wall time, planner time, mean per-decision latency;
2. scaling with map size: generated sprinkler floors of 250..2000 cells a side
   (battery scaled so every cell stays reachable), U = 16, advanced severity,
   with time / (N log N) normalised to the smallest map;
3. scaling with fleet size on the default map, U up to 64.

Run: ``.venv/bin/python benchmarks/bench_core.py [--quick] [--repeat R]``.
"""

import argparse
import math
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.defects import make_scenario
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners.booby import BoobyPolicy
from booby_inspection.core.simulator import Simulator
from booby_inspection.core.sprinkler import generate_sprinkler_map
import numpy as np


def fly(pipe_map, depot, defects, cfg, repeat):
    """Best-of-``repeat`` (wall s, planner s, mean decision us, result) of a booby mission."""
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = Simulator(pipe_map, depot, defects, BoobyPolicy(), cfg).run()
        wall = time.perf_counter() - t0
        row = (wall, result.running_time, result.metrics()['mean_decision_us'], result)
        if best is None or wall < best[0]:
            best = row
    return best


def main(argv=None):
    """Run the benchmark tables."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='fewer sizes and fleets')
    parser.add_argument('--repeat', type=int, default=3, help='runs per cell, best kept')
    args = parser.parse_args(argv)

    base = MissionConfig.load()
    setup = load_mission(base)
    print(f'default map {setup.map.name}: {setup.map.n_cells} network cells, depot '
          f'{setup.depot}')
    print('\n1. default map, booby, in-process')
    print(f'{"U":>3} {"severity":<9} {"wall s":>8} {"planner s":>10} {"decision us":>12}'
          f' {"mean det s":>11} {"makespan s":>11}')
    for uavs in (2, 8, 16):
        for severity in ('simple', 'average', 'advanced'):
            cfg = MissionConfig.load(uavs=uavs, severity=severity)
            scenario = make_scenario(setup.map, severity, cfg.seed)
            wall, planner, dec_us, res = fly(setup.map, setup.depot, scenario.defects, cfg,
                                             args.repeat)
            m = res.metrics()
            print(f'{uavs:>3} {severity:<9} {wall:>8.3f} {planner:>10.3f} {dec_us:>12.1f}'
                  f' {m["mean_detection_time"]:>11.1f} {m["makespan"]:>11.1f}')

    print('\n2. map size scaling (U = 16, advanced, battery scaled to reach every cell)')
    print(f'{"side":>5} {"N cells":>8} {"wall s":>8} {"decision us":>12} {"us/cell":>8}'
          f' {"t/(N logN) rel":>15}')
    sides = (250, 500, 1000) if args.quick else (250, 500, 1000, 2000)
    ref = None
    for side in sides:
        pipe_map, depot = generate_sprinkler_map(side, side, 0.5, seed=0)
        far = float(np.hypot(*(pipe_map.xy - pipe_map.cell_to_xy(*depot)).T).max())
        cfg = MissionConfig(uavs=16, seed=1, battery_capacity=max(2430.0, 2.2 * far * 5.8))
        defects = make_scenario(pipe_map, 'advanced', 1).defects
        wall, _, dec_us, _ = fly(pipe_map, depot, defects, cfg, 1 if side >= 2000 else
                                 args.repeat)
        n = pipe_map.n_cells
        norm = wall / (n * math.log(n))
        ref = ref or norm
        print(f'{side:>5} {n:>8} {wall:>8.3f} {dec_us:>12.1f} {1e6 * wall / n:>8.1f}'
              f' {norm / ref:>15.2f}')

    print('\n3. fleet size scaling (default map, advanced)')
    print(f'{"U":>3} {"wall s":>8} {"decision us":>12} {"makespan s":>11}')
    fleets = (2, 8, 32) if args.quick else (2, 4, 8, 16, 32, 64)
    scenario = make_scenario(setup.map, 'advanced', 1)
    for uavs in fleets:
        cfg = MissionConfig.load(uavs=uavs)
        wall, _, dec_us, res = fly(setup.map, setup.depot, scenario.defects, cfg, args.repeat)
        print(f'{uavs:>3} {wall:>8.3f} {dec_us:>12.1f} {res.makespan:>11.1f}')


if __name__ == '__main__':
    main()
