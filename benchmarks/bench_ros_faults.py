"""
Fault trials over ROS 2: uav processes SIGKILLed at random times on the default map.

First one fault-free ROS mission (its makespan is the baseline, its mission-phase
wall time the window for kills), then N seeded trials: each draws 1..U/2 uav
processes and SIGKILLs them at uniform random wall times within that window. A
trial is clean when the mission runner exits 0 and every network cell was
inspected exactly once and every defect found; a UAV the world declared lost
without being killed (starved, or hung past ``turn_timeout``) is listed at the end.
For each trial the in-process
simulator is also flown with the failure schedule ``{uav: lost_at}`` of the UAVs the
world reported lost (same ``loss_detection_delay``), to compare the makespans.
Prints one row per trial, then the clean count and the extra mission time.

Run: ``.venv/bin/python benchmarks/bench_ros_faults.py [--trials 20] [--uavs 8]
[--severity advanced] [--domain-id 90] [--heartbeat-timeout 2]``.
"""

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners.booby import BoobyPolicy
from booby_inspection.core.result import MissionResult
from booby_inspection.core.simulator import run_mission
import numpy as np


def clean(result, n_cells, n_defects):
    """Return whether every cell was inspected exactly once and every defect found."""
    cells = np.concatenate([np.asarray(t.cells, dtype=np.int64) for t in result.tours])
    exactly_once = np.array_equal(np.sort(cells), np.arange(n_cells))
    found = len(result.defects) == n_defects and all(
        d['time'] is not None and np.isfinite(d['time']) for d in result.defects)
    return bool(exactly_once and found)


def _children(pid):
    kids = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat') as f:
                    if int(f.read().rsplit(')', 1)[1].split()[1]) == pid:
                        kids.append(int(entry))
            except OSError:
                pass
    return kids


def child_pid(runner, needle):
    """Return the pid of the runner's child whose command line holds ``needle`` (bytes)."""
    for pid in _children(runner.pid):
        try:
            with open(f'/proc/{pid}/cmdline', 'rb') as f:
                if needle in f.read():
                    return pid
        except OSError:
            pass
    return None


def _uav_pid(runner, name):
    return child_pid(runner, f'uav_name:={name}\0'.encode())


def fly(args, out, kills=()):
    """Run one ROS mission, SIGKILLing ``kills`` [(wall s after start, name)]; returns dict."""
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--uavs',
           str(args.uavs), '--severity', args.severity, '--seed', str(args.seed), '--out', out,
           '--domain-id', str(args.domain_id), '--no-png', '--quiet', '--start-delay', '0',
           '--heartbeat-timeout', str(args.heartbeat_timeout)]
    return fly_and_kill(cmd, out, kills, _uav_pid, args.timeout)


def fly_and_kill(cmd, out, kills, find_pid, timeout):
    """
    Run the mission runner ``cmd`` and SIGKILL its children at ``kills`` (blocks).

    :param kills: [(wall s after the world's start, what)]; ``find_pid(runner, what)``
        names the child to kill (None: not found).
    :returns: dict of the runner's exit ``code``, ``result`` (None if it failed), its
        ``text``, the mission ``phase`` and the whole ``wall`` time (s).
    """
    t0 = time.monotonic()
    runner = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log = os.path.join(out, 'logs', 'world.log')
    t_start = None
    while runner.poll() is None and t_start is None:
        try:
            with open(log, encoding='utf-8') as f:
                if 'mission starts\n' in f.read():
                    t_start = time.monotonic()
        except OSError:
            pass
        time.sleep(0.02)
    for at, what in sorted(kills):
        while runner.poll() is None and time.monotonic() < t_start + at:
            time.sleep(0.01)
        pid = find_pid(runner, what)
        if pid is not None:
            os.kill(pid, signal.SIGKILL)
    text, _ = runner.communicate(timeout=timeout)
    t_end = time.monotonic()
    path = os.path.join(out, 'result.json')
    result = MissionResult.from_json(path) if runner.returncode == 0 and os.path.exists(
        path) else None
    return {'code': runner.returncode, 'result': result, 'text': text,
            'phase': t_end - (t_start or t0), 'wall': t_end - t0}


def trial_parser(doc, domain_id):
    """Return the options of a seeded ROS trial benchmark (``doc``: its module docstring)."""
    parser = argparse.ArgumentParser(description=doc.strip().split('\n\n')[0])
    parser.add_argument('--trials', type=int, default=20)
    parser.add_argument('--uavs', type=int, default=8)
    parser.add_argument('--severity', default='advanced')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--domain-id', type=int, default=domain_id)
    parser.add_argument('--timeout', type=float, default=600.0,
                        help='wall s one mission may take')
    return parser


def main(argv=None):
    """Run the ROS fault trials and print the table."""
    parser = trial_parser(__doc__, 90)
    parser.add_argument('--heartbeat-timeout', type=float, default=2.0)
    args = parser.parse_args(argv)
    cfg = MissionConfig.load(uavs=args.uavs, severity=args.severity, seed=args.seed)
    setup = load_mission(cfg)
    n_cells, n_defects = setup.map.n_cells, len(setup.scenario.defects)
    names = [f'cf{i + 1}' for i in range(args.uavs)]
    work = tempfile.mkdtemp(prefix='bench_ros_faults_')
    base = fly(args, os.path.join(work, 'base'))
    if base['result'] is None:
        print(base['text'])
        raise SystemExit('the fault-free ROS mission failed')
    makespan0 = base['result'].makespan
    window = max(1.0, base['phase'] - 1.0)
    print(f'ROS, booby, U = {args.uavs}, {args.severity}, {n_cells} cells, heartbeat timeout '
          f'{args.heartbeat_timeout:g} s, loss_detection_delay {cfg.loss_detection_delay:g} s; '
          f'fault-free makespan {makespan0:.0f} s, mission phase {base["phase"]:.1f} s wall')
    print(f'{"trial":>5} {"killed":<16} {"kill wall s":<22} {"lost at (sim s)":<26} {"ok":>3}'
          f' {"makespan":>8} {"extra %":>8} {"in-proc":>8} {"wall s":>7}')
    rng = np.random.default_rng(args.seed)
    ok_count, extra, gaps, false_losses = 0, [], [], []
    for trial in range(args.trials):
        losses = int(rng.integers(1, max(1, args.uavs // 2) + 1))
        victims = [names[int(u)] for u in rng.choice(args.uavs, size=losses, replace=False)]
        kills = [(float(rng.uniform(0, window)), name) for name in victims]
        run = fly(args, os.path.join(work, f'trial{trial}'), kills)
        result = run['result']
        ok = result is not None and clean(result, n_cells, n_defects)
        ok_count += ok
        killed = ','.join(name for _, name in sorted(kills))
        at = ','.join(f'{t:.1f}' for t, _ in sorted(kills))
        if result is None:
            print(f'{trial:>5} {killed:<16} {at:<22} {"runner exit " + str(run["code"]):<26}'
                  f' {"NO":>3}')
            print(run['text'][-2000:])
            continue
        lost = {u: t.lost_at for u, t in enumerate(result.tours) if t.lost_at is not None}
        unplanned = sorted(names[u] for u in lost if names[u] not in victims)
        if unplanned:       # lost without being killed: starved or hung (see the world log)
            false_losses.append((trial, unplanned))
        ref = run_mission(setup.map, setup.depot, setup.scenario.defects, BoobyPolicy(), cfg,
                          failures=lost) if lost else None
        dt = result.makespan - makespan0
        extra.append(dt)
        if ref is not None:
            gaps.append(result.makespan - ref.makespan)
        lost_text = ','.join(f'{names[u]}@{t:.0f}' for u, t in sorted(lost.items())) or '-'
        print(f'{trial:>5} {killed:<16} {at:<22} {lost_text:<26} {"yes" if ok else "NO":>3}'
              f' {result.makespan:>8.0f} {100 * dt / makespan0:>7.1f}%'
              f' {ref.makespan if ref else makespan0:>8.0f} {run["wall"]:>7.1f}', flush=True)
    print(f'\nclean trials: {ok_count} of {args.trials}; extra makespan over ROS: mean '
          f'{np.mean(extra):.0f} s ({100 * np.mean(extra) / makespan0:.1f} %), max '
          f'{np.max(extra):.0f} s' if extra else f'\nclean trials: {ok_count} of {args.trials}')
    print('UAVs lost without being killed (starved or hung, then covered for by the rest): '
          + ('; '.join(f'trial {t}: {", ".join(n)}' for t, n in false_losses) or 'none'))
    if gaps:
        print(f'ROS makespan minus the in-process run with the same loss times: mean '
              f'{np.mean(gaps):.1f} s, max |.| {np.max(np.abs(gaps)):.1f} s')
    print(f'outputs in {work}')


if __name__ == '__main__':
    main()
