#!/usr/bin/env python3
"""
The price of safety: missions flown with the separation off and on, side by side.

For each planner and fleet size, one in-process mission (as ``booby-inspection run
--planner P --uavs U --severity S --seed N --no-plot``) with ``separation: false`` (the
fleet flies as if alone, from the same pads) and one with ``separation: true`` (the
default). Printed per pair: the closest approach of two airborne UAVs (m, and as a
fraction of the ellipsoid), the conflicts, the makespan, the total distance and the
mean detection time, with their change, and the time per decision of the planner and
of the engine (the engine's: the whole run minus the planner's time and the flown
separation check, per decision, the lower bounds computed before; the check is given
apart). Timings are wall clock:
on a shared machine compare the two columns of one run, not runs of different days.

Usage: python benchmarks/bench_separation.py [--planners booby minmax] [--uavs 8 16 64]
       [--severity advanced] [--seed 1] [--map maps/sprinkler_floor.yaml]
(about 1-3 minutes at U = 64 per planner; blocks).
"""

import argparse
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.simulator import Simulator
from booby_inspection.evaluation.runner import mission_params


def fly(planner, uavs, severity, seed, map_path, separation, overrides=None):
    """Fly one mission (``overrides``: {mission key: value}); return its metrics (dict)."""
    flat = mission_params(None, {**(overrides or {}), 'separation': separation}, uavs=uavs,
                          severity=severity, seed=seed, map=map_path)
    config = MissionConfig.from_params(flat)
    setup = load_mission(config)
    sim = Simulator(setup.map, setup.depot, setup.scenario.defects, make_planner(planner, flat),
                    config, severity=config.severity)
    sim.engine.result(planner)      # the lower bounds, cached: not in the engine's time
    result = sim.run()
    t0 = time.perf_counter()
    sim.engine.result(planner)                  # the same result again: the check's time
    check = time.perf_counter() - t0
    m = result.metrics()
    n = max(1, result.decisions)
    engine = result.wall_time - result.planning_time - result.decision_time - check
    return {'closest': m['closest_approach'], 'fraction': m['closest_fraction'],
            'conflicts': m['conflicts'], 'makespan': m['makespan'],
            'distance': m['total_distance'], 'detection': m['mean_detection_time'],
            'planner_us': 1e6 * result.decision_time / n, 'engine_us': 1e6 * engine / n,
            'check_s': check, 'swaps': m['battery_swaps']}


def _value(key, text):
    """Return (key, the value of ``text``: bool, int, float or the text itself)."""
    if text.lower() in ('true', 'false'):
        return key, text.lower() == 'true'
    for kind in (int, float):
        try:
            return key, kind(text)
        except ValueError:
            pass
    return key, text


def _pct(before, after):
    return f'{100.0 * (after - before) / before:+.1f} %' if before else ''


def main(argv=None):
    """Parse the arguments, fly every pair, print the table."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--planners', nargs='+', default=['booby', 'minmax'])
    ap.add_argument('--uavs', nargs='+', type=int, default=[8, 16, 64])
    ap.add_argument('--severity', default='advanced')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--map', default=None, help="nav2 map YAML (default: the config's)")
    ap.add_argument('--set', nargs='+', default=[], metavar='KEY=VALUE',
                    help='mission parameters for both runs, e.g. '
                    'separation_position_margin=0.02 (a number or true / false)')
    args = ap.parse_args(argv)
    overrides = dict(_value(*item.split('=', 1)) for item in args.set)
    head = (f'{"planner":<7} {"U":>3} {"sep":<4} {"closest m":>9} {"frac":>5} {"confl":>5} '
            f'{"makespan s":>10} {"":>8} {"distance m":>10} {"":>8} {"mean det s":>10} '
            f'{"":>8} {"swaps":>5} {"plan us":>8} {"engine us":>9} {"check s":>7}')
    print(head)
    for planner in args.planners:
        for uavs in args.uavs:
            off = fly(planner, uavs, args.severity, args.seed, args.map, False, overrides)
            on = fly(planner, uavs, args.severity, args.seed, args.map, True, overrides)
            for label, r in (('off', off), ('on', on)):
                d = (lambda k: _pct(off[k], r[k])) if r is on else (lambda k: '')
                print(f'{planner:<7} {uavs:>3} {label:<4} {r["closest"]:>9.3f} '
                      f'{r["fraction"]:>5.2f} {r["conflicts"]:>5d} {r["makespan"]:>10.1f} '
                      f'{d("makespan"):>8} {r["distance"]:>10.1f} {d("distance"):>8} '
                      f'{r["detection"]:>10.1f} {d("detection"):>8} {r["swaps"]:>5d} '
                      f'{r["planner_us"]:>8.1f} {r["engine_us"]:>9.1f} {r["check_s"]:>7.2f}',
                      flush=True)


if __name__ == '__main__':
    main()
