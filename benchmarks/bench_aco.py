"""
Benchmark the ACO search against a reference version of aco.py, side by side, per seed.

For each fleet size U and seed, both versions optimise the same mission (default
map, planner rng of the seed) one after the other in this process; the script
prints each one's CPU time and wall time (s) of ``optimise``, its iterations and
best cost (m), and whether the two flown plans are identical. Run it on a quiet
machine if you can; on a shared one the CPU-time ratio is the figure to trust.

Usage::

    git show main:booby_inspection/core/planners/aco.py > /tmp/aco_ref.py
    python benchmarks/bench_aco.py --reference /tmp/aco_ref.py --uavs 2 8 16
"""

import argparse
import importlib.util
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners import aco
from booby_inspection.core.simulator import planner_rng, Simulator
from booby_inspection.evaluation.runner import mission_params


def load_reference(path):
    """Import an aco.py file as a sibling module of the package (its relative imports work)."""
    spec = importlib.util.spec_from_file_location('booby_inspection.core.planners._aco_ref',
                                                  path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def context(uavs, seed, params):
    """Return the MissionContext a policy's reset would see for (U, seed)."""
    flat = mission_params(None, params, uavs=uavs, severity='simple', seed=seed)
    config = MissionConfig.from_params(flat)
    setup = load_mission(config)
    sim = Simulator(setup.map, setup.depot, setup.scenario.defects, None, config)
    return sim.engine.context(planner_rng(seed)), flat


def timed_optimise(module, uavs, seed, params):
    """Return (cpu s, wall s, plans, rule) of one ``optimise`` by ``module.AcoPolicy``."""
    ctx, flat = context(uavs, seed, params)
    policy = module.AcoPolicy(flat)
    w0, c0 = time.perf_counter(), time.thread_time()
    plans, rule = policy.optimise(ctx)
    return time.thread_time() - c0, time.perf_counter() - w0, plans, rule


def main(argv=None):
    """Run the comparison and print one row per (U, seed) (blocks for minutes)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--reference', help='path of an older aco.py (omit: time this one only)')
    ap.add_argument('--uavs', type=int, nargs='+', default=[2, 8, 16])
    ap.add_argument('--seeds', type=int, nargs='+', default=[1])
    args = ap.parse_args(argv)
    ref = load_reference(args.reference) if args.reference else None
    timed_optimise(aco, 2, 1, {'aco.max_iterations': 1})  # compile the kernel first
    print('U seed | new cpu s  wall s  iters  cost m | ref cpu s  wall s  iters  cost m '
          '| cpu ratio ref/new | same plan')
    for u in args.uavs:
        for seed in args.seeds:
            cpu, wall, plans, rule = timed_optimise(aco, u, seed, {})
            row = (f'{u:2d} {seed:4d} | {cpu:9.2f} {wall:7.2f} {rule.iterations:6d} '
                   f'{rule.best:7.1f}')
            if ref is not None:
                r_cpu, r_wall, r_plans, r_rule = timed_optimise(ref, u, seed, {})
                same = (len(plans) == len(r_plans)
                        and all(list(a) == list(b) for a, b in zip(plans, r_plans)))
                row += (f' | {r_cpu:9.2f} {r_wall:7.2f} {r_rule.iterations:6d} '
                        f'{r_rule.best:7.1f} | {r_cpu / cpu:8.1f} | {"yes" if same else "NO"}')
            print(row, flush=True)


if __name__ == '__main__':
    main()
