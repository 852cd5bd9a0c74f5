#!/usr/bin/env python3
"""
Benchmark the multi-process ROS 2 mission against the in-process simulator.

For each fleet size (default U = 4 and 16; beyond the 16 robots of config/crazyflies.yaml
a generated fleet file cf1..cfU) on the default map with advanced severity:
the in-process ``Simulator(...).run()`` wall time (median of 3 runs before and 2 after
the ROS run), then the same mission as a ROS
multi-process run (``booby-inspection mission``, its uav nodes in ``--uav-processes``
processes, default the runner's): the whole wall time (process start, DDS discovery,
zoning, the flight, result and exit), the start-up (runner start to the world's "mission
starts"), the mission phase alone (first log entry to the end, as the metrics node
measures it), the number of processes, and the peak memory of the
whole process tree (sum over the runner's descendants of their VmHWM, read from /proc
while they run). It also checks that both runs give the same mission, and reads every
process's CPU time from /proc: by role over the whole run, and over the mission phase
(the last ``wall_time`` seconds before the world process ended) per decision, and the
world's count of turns answered ahead (a uav process answering its waiting mates' turns
with the open one: those turns cost no round trip; docs/ros_interfaces.md).

The transport floor is measured in the same run (``ros_floor.py``): a bare rclpy
ping-pong between two processes (the mission's ``ordered`` QoS, the nodes' executor, a
1 KB turn and a 300 B answer), so ``round trips x round trip`` (the round trips: the
turns not answered ahead) is the least a mission of strictly sequential world -> uav ->
world turns can take here, whatever the nodes do; and so is the CPU a bare rclpy reader
process spends per message it receives (U readers of one writer). No process the
benchmark starts outlives it: the mission runner is stopped (SIGINT, then SIGKILL) if the
benchmark ends early, the floors' helpers are killed with their process groups.

``--planner minmax`` flies minmax on both sides (central_control plans once over ROS); the
planning time of each (in-process ``reset``, central_control's ``make_plan``) is printed.

Usage: ``python benchmarks/bench_ros_mission.py [--uavs 4 16] [--uav-processes N]
[--domain-id 90] [--floor-domain-id 91] [--planner booby|minmax] [--json FILE]
[--png FILE]`` (``--png``: wall times, CPU per decision by role, decisions and round
trips against U;
``benchmarks/plot_ros_mission.py`` draws the same from a ``--json`` file).
Blocks for a few minutes.
"""

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

from booby_inspection.core.result import TIMING_METRICS

from ros_floor import cpu_s, delivery_cpu_s, round_trip_s  # the script's folder


def descendants(pid):
    """Return the pids of every descendant of ``pid`` (from /proc)."""
    parent = {}
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat') as f:
                    parent[int(entry)] = int(f.read().rsplit(')', 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def vm_hwm_kib(pid):
    """Return the peak resident set size (VmHWM, KiB) of ``pid``, or 0."""
    try:
        with open(f'/proc/{pid}/status') as f:
            for line in f:
                if line.startswith('VmHWM:'):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def role_of(pid):
    """Return the node of ``pid`` from its command line (world, uav, ...), or 'other'."""
    try:
        with open(f'/proc/{pid}/cmdline') as f:
            argv = f.read().split('\0')
    except OSError:
        return 'other'
    for arg in argv:
        if arg.startswith('booby_inspection.nodes.'):
            return arg.rsplit('.', 1)[1]
    return 'other'


class TreeStats:
    """
    Poll a process tree every ``period`` s in a thread: peak RSS and CPU time per process.

    ``peak_mib`` is the sum of every process's VmHWM; ``cpu_by_role`` the CPU seconds
    (user + system, the last value read before the process ended) summed by role.
    """

    def __init__(self, pid, period=0.25):
        self.pid = pid
        self.period = period
        self.seen = {}
        self.cpu = {}
        self.role = {}
        self.series = []        # (monotonic s, {role: CPU s so far})
        self.world_seen = None  # monotonic s the world process was last seen
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        """Poll until stopped."""
        while not self.stop.is_set():
            for p in [self.pid] + descendants(self.pid):
                hwm = vm_hwm_kib(p)
                if hwm:
                    self.seen[p] = max(self.seen.get(p, 0), hwm)
                used = cpu_s(p)
                if used is not None:
                    self.cpu[p] = used
                    if p == self.pid:
                        self.role[p] = 'runner'
                    elif self.role.get(p, 'other') == 'other':
                        # read again until it is known: a child seen between fork and
                        # exec still has the runner's command line
                        self.role[p] = role_of(p)
                    if self.role[p] == 'world':
                        self.world_seen = time.monotonic()
            self.series.append((time.monotonic(), self.cpu_by_role))
            time.sleep(self.period)

    @property
    def peak_mib(self):
        """Sum of every process's peak RSS (MiB)."""
        return sum(self.seen.values()) / 1024.0

    @property
    def cpu_by_role(self):
        """CPU seconds by role ({'uav': ..., 'world': ...}); misses a poll period's worth."""
        out = {}
        for p, used in self.cpu.items():
            out[self.role[p]] = out.get(self.role[p], 0.0) + used
        return out

    def cpu_in_last(self, seconds):
        """CPU s by role in the ``seconds`` before the world process ended (the mission phase)."""
        if not self.series or self.world_seen is None:
            return {}
        end = [c for t, c in self.series if t <= self.world_seen][-1]
        start = [c for t, c in self.series if t <= self.world_seen - seconds]
        start = start[-1] if start else {}
        return {k: v - start.get(k, 0.0) for k, v in end.items()}

    def close(self):
        """Stop polling (blocks briefly)."""
        self.stop.set()
        self.thread.join(timeout=2)


def fleet_file(uavs, folder):
    """Return the bundled fleet file, or one written into ``folder`` with robots cf1..cfU."""
    import yaml

    from booby_inspection.core.config import resolve_path
    from booby_inspection.ros_protocol import load_fleet
    bundled = resolve_path('config/crazyflies.yaml')
    try:
        load_fleet(bundled, uavs)
        return bundled
    except Exception:  # noqa: B902 - too few robots there
        pass
    robots = {f'cf{i}': {'enabled': True, 'uri': f'radio://0/80/2M/E7E7E7E7{i:02X}',
                         'initial_position': [0.0, 0.0, 0.0], 'type': 'cf21'}
              for i in range(1, uavs + 1)}
    path = os.path.join(folder, f'crazyflies_{uavs}.yaml')
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump({'robots': robots}, f, sort_keys=False)
    return path


def in_process(uavs, severity, seed, fleet, planner='booby'):
    """Run the in-process simulator; returns (MissionResult, wall s)."""
    from booby_inspection.core.config import (default_config_path, load_ros_params,
                                              MissionConfig, resolve_path)
    from booby_inspection.core.mission_setup import load_mission
    from booby_inspection.core.planners.registry import make_planner
    from booby_inspection.core.simulator import Simulator
    from booby_inspection.ros_protocol import load_fleet
    cfg = MissionConfig.load(None, uavs=uavs, severity=severity, seed=seed)
    setup = load_mission(cfg)
    names = load_fleet(resolve_path(fleet), uavs)
    policy = make_planner(planner, load_ros_params(default_config_path()))
    t0 = time.perf_counter()
    result = Simulator(setup.map, setup.depot, setup.scenario.defects, policy, cfg,
                       n_uavs=uavs, uav_names=names, severity=severity).run()
    return result, time.perf_counter() - t0


def watch_start(log_path, t0, done, found):
    """Thread: put the wall s from ``t0`` to the world's "mission starts" into ``found``."""
    while not done.is_set():
        try:
            with open(log_path, encoding='utf-8', errors='replace') as f:
                if 'mission starts\n' in f.read():
                    found.append(time.perf_counter() - t0)
                    return
        except OSError:
            pass
        time.sleep(0.05)


def ros_mission(uavs, severity, seed, domain_id, out, node_params=(), fleet=None,
                processes=None, timeout=900.0, planner='booby'):
    """
    Run the ROS multi-process mission (blocks).

    :returns: (MissionResult, wall s, TreeStats, start s, (turns, of them answered ahead)).
    """
    from booby_inspection.core.result import MissionResult
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--uavs', str(uavs),
           '--severity', severity, '--seed', str(seed), '--domain-id', str(domain_id),
           '--out', out, '--no-png', '--quiet', '--start-delay', '0',
           '--timeout', str(timeout), '--planner', planner]
    if fleet:
        cmd += ['--fleet', fleet]
    if processes is not None:
        cmd += ['--uav-processes', str(processes)]
    for item in node_params:
        cmd += ['--node-param', item]
    t0 = time.perf_counter()
    done, found = threading.Event(), []
    watcher = threading.Thread(target=watch_start, daemon=True,
                               args=(os.path.join(out, 'logs', 'world.log'), t0, done, found))
    watcher.start()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    stats = TreeStats(proc.pid)
    try:
        text, _ = proc.communicate()
    finally:
        if proc.poll() is None:     # ended early (Ctrl-C): the runner stops its nodes
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()         # its nodes get SIGTERM from the kernel (PDEATHSIG)
                proc.wait()
        done.set()
        stats.close()
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f'ROS mission failed ({proc.returncode}):\n{text}')
    start = found[0] if found else float('nan')
    turns = answered_ahead(os.path.join(out, 'logs', 'world.log'))
    return MissionResult.from_json(os.path.join(out, 'result.json')), wall, stats, start, turns


def answered_ahead(world_log):
    """Return (turns, of them answered ahead) from the world's "mission complete" line."""
    with open(world_log, encoding='utf-8', errors='replace') as f:
        found = re.search(r'(\d+) turns in [0-9.]+ s wall \((\d+) of them answered ahead',
                          f.read())
    return (int(found[1]), int(found[2])) if found else (0, 0)


def same(a, b):
    """Whether two results are the same mission (sequences, detections; timing aside)."""
    return ([t.cells for t in a.tours] == [t.cells for t in b.tours]
            and [t.times for t in a.tours] == [t.times for t in b.tours]
            and [d['time'] for d in a.defects] == [d['time'] for d in b.defects])


def same_metrics(a, b):
    """Whether two results have equal metrics, the timing ones aside (NaN equals NaN)."""
    mine = a.metrics()
    return all(mine[k] == v or (mine[k] != mine[k] and v != v)
               for k, v in b.metrics().items() if k not in TIMING_METRICS)


def main(argv=None):
    """Run the benchmark and print the table (blocks for minutes)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--uavs', type=int, nargs='+', default=[4, 16])
    parser.add_argument('--severity', default='advanced')
    parser.add_argument('--planner', default='booby', choices=('booby', 'minmax'),
                        help='the planner flown on both sides (default booby)')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--domain-id', type=int, default=90, help="the mission's ROS_DOMAIN_ID")
    parser.add_argument('--floor-domain-id', type=int, default=None, metavar='ID',
                        help='the ROS_DOMAIN_ID of the floor measurements, one after the '
                             'other (default: --domain-id + 1)')
    parser.add_argument('--json', default=None, help='also write the figures to this file')
    parser.add_argument('--node-param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='passed to the mission runner (A/B runs: world:log_period:=0.2)')
    parser.add_argument('--timeout', type=float, default=3600.0,
                        help="the runner's --timeout, wall s (default 3600)")
    parser.add_argument('--uav-processes', type=int, default=None, metavar='N',
                        help="the runner's --uav-processes (default: the runner's default)")
    parser.add_argument('--no-floor', action='store_true',
                        help='one in-process run each side, no rclpy floors (quicker A/B runs)')
    parser.add_argument('--png', help='also draw the figures to this PNG (plot_ros_mission.py)')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    rows = []
    cores = os.cpu_count() or 1
    fleets = tempfile.TemporaryDirectory()
    for uavs in args.uavs:
        fleet = fleet_file(uavs, fleets.name)
        # in-process runs on both sides of the ROS run (this machine's speed drifts by
        # up to 3x within an hour); the ratio uses their median
        runs = [in_process(uavs, args.severity, args.seed, fleet, args.planner)
                for _ in range(1 if args.no_floor else 3)]
        floor_domain = args.domain_id + 1 if args.floor_domain_id is None else \
            args.floor_domain_id
        rtt = float('nan') if args.no_floor else round_trip_s(floor_domain)
        per_msg = float('nan') if args.no_floor else delivery_cpu_s(floor_domain, uavs)
        with tempfile.TemporaryDirectory() as out:
            res, wall_ros, stats, start, (turns, ahead) = ros_mission(
                uavs, args.severity, args.seed, args.domain_id, out, args.node_param, fleet,
                args.uav_processes, args.timeout, args.planner)
        runs += [in_process(uavs, args.severity, args.seed, fleet, args.planner)
                 for _ in range(1 if args.no_floor else 2)]
        ref, wall_in = runs[0][0], sorted(w for _, w in runs)[len(runs) // 2]   # the median
        peak, cpu = stats.peak_mib, stats.cpu_by_role
        phase = stats.cpu_in_last(res.wall_time)
        n_procs = len(stats.role)       # the runner and every child it started
        trips = turns - ahead if turns else ref.decisions
        rows.append({'uavs': uavs, 'cells': ref.n_cells, 'decisions': ref.decisions,
                     'in_process_s': wall_in, 'ros_total_s': wall_ros, 'start_up_s': start,
                     'ros_mission_s': res.wall_time, 'ratio_total': wall_ros / wall_in,
                     'ratio_mission': res.wall_time / wall_in, 'peak_tree_mib': peak,
                     'processes': n_procs, 'same_result': same(res, ref),
                     'round_trip_s': rtt, 'round_trips': trips, 'floor_s': rtt * trips,
                     'ratio_floor': rtt * trips / wall_in,
                     'mission_over_floor': res.wall_time / (rtt * trips),
                     'cpu_s_by_role': cpu, 'cpu_s': sum(cpu.values()),
                     'mission_cpu_s_by_role': phase, 'reader_cpu_s_per_message': per_msg,
                     'cpu_utilisation': sum(cpu.values()) / (wall_ros * cores),
                     'planner': args.planner, 'in_process_planning_s': ref.planning_time,
                     'in_process_planner_cpu_s': ref.planner_cpu_time,
                     'ros_planning_s': res.planning_time, 'turns': turns,
                     'turns_answered_ahead': ahead,
                     'same_metrics': same_metrics(res, ref)})
        r = rows[-1]
        print(f'U={uavs:3d}: in-process {wall_in:6.2f} s | ROS total {wall_ros:6.1f} s '
              f'({r["ratio_total"]:5.1f}x), start-up {start:5.1f} s, mission phase '
              f'{res.wall_time:6.1f} s ({r["ratio_mission"]:5.1f}x, {ref.decisions} decisions)'
              f' | transport floor {1e6 * rtt:.0f} us per round trip x {trips} = '
              f'{r["floor_s"]:.1f} s ({r["ratio_floor"]:.1f}x in-process; the mission phase '
              f'is {r["mission_over_floor"]:.1f}x it) | peak memory of the tree {peak:7.0f} MiB '
              f'({n_procs} processes) | same result: {r["same_result"]}, same metrics: '
              f'{r["same_metrics"]}', flush=True)
        print(f'       turns: {turns}, of them {ahead} answered ahead with a process '
              f"mate's ({turns - ahead} round trips world -> uav -> world)", flush=True)
        print(f'       {args.planner} planning: in-process {ref.planning_time:.2f} s wall, '
              f'{ref.planner_cpu_time:.2f} s CPU; central_control {res.planning_time:.2f} s '
              'wall', flush=True)
        print('       CPU s by role (whole run, start-up included): '
              + ', '.join(f'{k} {v:.1f}' for k, v in sorted(cpu.items()))
              + f' | total {r["cpu_s"]:.1f} s = {100 * r["cpu_utilisation"]:.0f} % of '
              f'{cores} cores over the run', flush=True)
        if phase:
            per_decision = (', '.join(f'{k} {1e3 * v / ref.decisions:.2f} ms'
                                      for k, v in sorted(phase.items()) if v > 0)
                            + f' | total {1e3 * sum(phase.values()) / ref.decisions:.2f} ms = '
                            f'{100 * sum(phase.values()) / (res.wall_time * cores):.0f} % of '
                            'the cores in that phase')
        else:
            per_decision = 'unknown (the world process was not seen)'
        print(f'       mission phase CPU per decision: {per_decision} | a bare rclpy reader '
              f'(one of {uavs}) spends {1e6 * per_msg:.0f} us of CPU per 1 KB message it '
              'receives', flush=True)
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as f:
            json.dump(rows, f, indent=1)
    if args.png:
        from plot_ros_mission import plot
        plot(rows, args.png, f'bench_ros_mission.py --uavs {" ".join(map(str, args.uavs))}')
        print(f'wrote {args.png}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
