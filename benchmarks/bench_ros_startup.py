#!/usr/bin/env python3
"""
Benchmark the ROS mission's start-up: from the runner's start to the world's "mission starts".

For each fleet size it runs ``booby-inspection mission`` (default map, advanced severity,
``--start-delay 0``, its uav nodes in ``--uav-processes`` processes, default the
runner's) and stops it with SIGINT as soon as the world logs "mission starts", so a
fleet whose mission phase takes many minutes is measured in seconds. From the nodes'
own log timestamps (ROS log lines carry the wall clock) it breaks the start-up down:

- ``<role> spawned``: the first process of that role started (/proc; the runner's own
  imports and mission loading come before);
- ``world up``: the world node constructed ("waiting for the fleet": process start,
  imports, map and scenario loaded);
- ``zones``: central_control published its zone table (its imports, then the zoning;
  ``zoning`` is the s it measured itself, scikit-learn's import included);
- ``replicas``: the first and the last UAV that built its replica (they need the zones);
- ``all ready``: the world's gate saw every ready and every link ("every node is ready");
- ``starts``: "mission starts".

It also reads every process's CPU time from /proc while the start-up runs: the CPU s by
role up to the start, and the share of the machine's cores they are (near 100 %: the
start-up is CPU-bound here and only less CPU makes it shorter).

Usage: ``python benchmarks/bench_ros_startup.py [--uavs 16 32 64] [--repeat 1]
[--uav-processes N] [--domain-id 90] [--json FILE] [--out DIR]``. Blocks for about a
minute per run.
"""

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_ros_mission import fleet_file, TreeStats  # noqa: E402 - the script's folder

STAMP = re.compile(r'^\[\w+\] \[(\d+\.\d+)\] \[[^\]]+\]: (.*)$')
ZONING = re.compile(r'zones on \d+ cells in ([\d.]+) s')


def log_events(folder):
    """Return {event: wall s} and central's zoning s from the node logs in ``folder``."""
    events, zoning, built = {}, float('nan'), []
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), encoding='utf-8', errors='replace') as f:
            for line in f:
                m = STAMP.match(line)
                if not m:
                    continue
                t, text = float(m.group(1)), m.group(2)
                if name == 'world.log' and 'waiting for the fleet' in text:
                    events.setdefault('world up', t)
                elif name == 'world.log' and text.startswith('every node is ready'):
                    events.setdefault('all ready', t)
                elif name == 'world.log' and text == 'mission starts':
                    events.setdefault('starts', t)
                elif name == 'central_control.log' and ZONING.search(text):
                    events.setdefault('zones', t)
                    zoning = float(ZONING.search(text).group(1))
                elif 'replica built' in text:
                    built.append(t)
    if built:
        events['first replica'], events['last replica'] = min(built), max(built)
    return events, zoning


def start_ticks(pid):
    """Return the s since boot at which process ``pid`` started (/proc), or NaN."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            return int(f.read().rsplit(')', 1)[1].split()[19]) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return float('nan')


def wait_for_start(log_path, proc, timeout):
    """Block until ``log_path`` says "mission starts" (True), ``proc`` ends or ``timeout``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with open(log_path, encoding='utf-8', errors='replace') as f:
                if 'mission starts\n' in f.read():
                    return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def start_up(uavs, args, fleet, domain_id):
    """Run the runner until "mission starts"; return a row of figures (blocks)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(args.out, f'u{uavs}_{time.strftime("%H%M%S")}') if args.out else tmp
        cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--uavs',
               str(uavs), '--severity', args.severity, '--seed', str(args.seed),
               '--domain-id', str(domain_id), '--out', out, '--no-png', '--quiet',
               '--start-delay', '0', '--fleet', fleet]
        if args.uav_processes is not None:
            cmd += ['--uav-processes', str(args.uav_processes)]
        t0 = time.time()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
        stats = TreeStats(proc.pid, period=0.1)
        started = wait_for_start(os.path.join(out, 'logs', 'world.log'), proc, args.timeout)
        cpu = stats.cpu_by_role
        stats.close()
        spawned = {}                # role -> s from the runner's start to its first process's
        for pid, role in stats.role.items():
            if role not in ('runner', 'other'):
                t = start_ticks(pid) - start_ticks(proc.pid)
                if t == t:          # not NaN: it was still running
                    spawned[role] = min(spawned.get(role, t), t)
        proc.send_signal(signal.SIGINT)         # the runner stops every node
        try:
            text, _ = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            text, _ = proc.communicate()
        if not started:
            raise RuntimeError(f'U={uavs}: no "mission starts" within {args.timeout:g} s:\n'
                               + text[-3000:])
        events, zoning = log_events(os.path.join(out, 'logs'))
    for role, t in spawned.items():
        events[f'{role} spawned'] = t0 + t
    wall = events['starts'] - t0
    cores = os.cpu_count() or 1
    return {'uavs': uavs, 'start_up_s': wall, 'zoning_s': zoning,
            'events_s': {k: v - t0 for k, v in sorted(events.items(), key=lambda kv: kv[1])},
            'cpu_s_by_role': cpu, 'cpu_s': sum(cpu.values()),
            'cpu_utilisation': sum(cpu.values()) / (wall * cores)}


def main(argv=None):
    """Measure and print the start-up of each fleet size; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--uavs', type=int, nargs='+', default=[16, 32, 64])
    parser.add_argument('--repeat', type=int, default=1, help='runs per fleet size')
    parser.add_argument('--severity', default='advanced')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--domain-id', type=int, default=90)
    parser.add_argument('--uav-processes', type=int, default=None, metavar='N',
                        help="uav processes (default: the runner's)")
    parser.add_argument('--timeout', type=float, default=300.0,
                        help='s to wait for "mission starts"')
    parser.add_argument('--json', default=None, help='also write the figures to this file')
    parser.add_argument('--out', default=None, metavar='DIR',
                        help="keep each run's output folder (its node logs) under DIR")
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    rows = []
    with tempfile.TemporaryDirectory() as fleets:
        for _ in range(args.repeat):
            for uavs in args.uavs:
                r = start_up(uavs, args, fleet_file(uavs, fleets), args.domain_id)
                rows.append(r)
                print(f'U={uavs:3d}: start-up {r["start_up_s"]:5.1f} s | '
                      + ', '.join(f'{k} {v:.1f}' for k, v in r['events_s'].items())
                      + f' (central zoning {r["zoning_s"]:.2f} s) | CPU s by role to the '
                      'start: ' + ', '.join(f'{k} {v:.1f}' for k, v in
                                            sorted(r['cpu_s_by_role'].items()))
                      + f' = {100 * r["cpu_utilisation"]:.0f} % of the cores', flush=True)
                if args.json:       # after every run: a later failure keeps the rows so far
                    with open(args.json, 'w', encoding='utf-8') as f:
                        json.dump(rows, f, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
