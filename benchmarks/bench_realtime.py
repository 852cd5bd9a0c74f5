#!/usr/bin/env python3
"""
Benchmark the real-time mission: the Crazyswarm2 backend against the stand-in server.

Runs ``booby-inspection mission --backend crazyswarm`` R times (default 3) on the small map
with U robots of the stand-in crazyflie_server, and prints per run the wall time, the mission
time, the defects found, the stand-in's crashes and the separation measured from the
robots' poses, then, pooled over every UAV and run, the real-time mission's
extra latency per decision: the time from a uav node's arrival report to the next go_to it
sends (median, 90th and 99th percentile, max), as each uav node logs it.

Usage: ``python benchmarks/bench_realtime.py [--runs 3] [--uavs 4] [--speed 2.0]
[--no-crashes]``.
Needs the crazyflie_interfaces types (``scripts/build_interfaces``). Blocks for minutes.
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile
import time

from booby_inspection.core.pose_separation import format_separation, RESULT_KEY
from booby_inspection.crazyflie_standin.server import CRASH_PREFIX


def percentile(values, q):
    """Return the ``q`` (0..1) percentile of ``values`` (nearest rank)."""
    values = sorted(values)
    return values[min(len(values) - 1, max(0, int(round(q * len(values))) - 1))]


def run_once(args, out, domain_id):
    """Run one real-time mission into ``out``; return (wall s, result dict, latencies ms)."""
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--backend',
           'crazyswarm', '--map', 'maps/small_floor.yaml', '--uavs', str(args.uavs),
           '--severity', 'simple', '--seed', str(args.seed), '--out', out, '--quiet',
           '--no-png', '--domain-id', str(domain_id),
           '--node-param', f'all:speed:={args.speed}',
           '--node-param', f'crazyflie_server:max_speed:={max(2.0, args.speed)}',
           '--node-param', f'crazyflie_server:crashes:={str(not args.no_crashes).lower()}']
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        raise RuntimeError(f'mission failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}')
    with open(os.path.join(out, 'result.json'), encoding='utf-8') as f:
        result = json.load(f)
    latencies = []
    for path in glob.glob(os.path.join(out, 'logs', 'uav_*.log')):
        with open(path, encoding='utf-8') as f:
            match = re.search(r'every leg \(ms\): ([0-9. ]+)', f.read())
        if match:
            latencies += [float(v) for v in match.group(1).split()]
    with open(os.path.join(out, 'logs', 'crazyflie_server.log'), encoding='utf-8') as f:
        result['crashes'] = sum(CRASH_PREFIX in line for line in f)
    return wall, result, latencies


def main(argv=None):
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=3, help='missions to fly (default 3)')
    parser.add_argument('--uavs', type=int, default=4, help='robots (default 4)')
    parser.add_argument('--speed', type=float, default=2.0, help='mission speed, m/s (default 2)')
    parser.add_argument('--seed', type=int, default=1, help='mission seed (default 1)')
    parser.add_argument('--domain-id', type=int, default=95, help='ROS_DOMAIN_ID (default 95)')
    parser.add_argument('--no-crashes', action='store_true',
                        help='the stand-in lets robots that touch fly on (crashes:=false)')
    args = parser.parse_args(argv)
    pooled = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            wall, result, latencies = run_once(args, os.path.join(tmp, f'run{i}'),
                                               args.domain_id)
            pooled += latencies
            found = sum(1 for d in result['defects'] if d['time'] is not None)
            print(f'run {i + 1}: {wall:.1f} s wall, mission {result["makespan"]:.1f} s, '
                  f'{result["decisions"]} decisions, {found}/{len(result["defects"])} defects, '
                  f'{len(latencies)} legs timed, {result["crashes"]} crashes', flush=True)
            separation = result.get('metrics', {}).get(RESULT_KEY)
            if separation is not None:
                print(f'  {format_separation(separation)}', flush=True)
    if not pooled:
        print('no latencies were logged')
        return 1
    print(f'arrival report -> next go_to over {len(pooled)} legs ({args.uavs} UAVs x '
          f'{args.runs} runs, {args.speed:g} m/s): median {percentile(pooled, 0.5):.1f} ms, '
          f'p90 {percentile(pooled, 0.9):.1f} ms, p99 {percentile(pooled, 0.99):.1f} ms, max '
          f'{max(pooled):.1f} ms')
    return 0


if __name__ == '__main__':
    sys.exit(main())
