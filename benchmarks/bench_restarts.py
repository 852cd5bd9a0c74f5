"""
Restart trials over ROS 2: the world and central_control SIGKILLed at random times.

First the in-process run of the mission (the reference) and one fault-free ROS
mission (its mission phase is the window for kills; its journal gives the size and
the write cost per record, measured by appending the same records again). Then N
seeded trials: each kills the world, central_control, or both one after the other
(at least 2 s apart), at uniform random wall times in the window; the runner
restarts them (``--restarts``). A trial is *equal* when the runner exits 0 and the
result has the reference's detections and tours, cell for cell and time for time.
Prints one row per trial, then the equal count and the extra wall time per restart.

Run: ``.venv/bin/python benchmarks/bench_restarts.py [--trials 20] [--uavs 8]
[--severity advanced] [--domain-id 95]``.
"""

import json
import os
import sys
import tempfile
import time

from bench_ros_faults import child_pid, fly_and_kill, trial_parser
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.journal import JournalWriter
from booby_inspection.core.mission_setup import load_mission
from booby_inspection.core.planners.booby import BoobyPolicy
from booby_inspection.core.simulator import run_mission
import numpy as np

MODULES = {'world': b'booby_inspection.nodes.world\0',
           'central_control': b'booby_inspection.nodes.central_control\0'}


def same(result, ref):
    """Whether ``result`` has the reference's detections and tours (cells and times)."""
    key = [(d['cell'], d['time'], d['uav']) for d in result.defects]
    if key != [(d['cell'], d['time'], d['uav']) for d in ref.defects]:
        return False
    return all(a.cells == b.cells and a.times == b.times for a, b in zip(result.tours, ref.tours))


def _pid(runner, victim):
    return child_pid(runner, MODULES[victim])


def fly(args, out, kills=()):
    """Run one ROS mission, SIGKILLing ``kills`` [(wall s after start, node)]; returns dict."""
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--uavs',
           str(args.uavs), '--severity', args.severity, '--seed', str(args.seed), '--out', out,
           '--domain-id', str(args.domain_id), '--no-png', '--quiet', '--start-delay', '0']
    run = fly_and_kill(cmd, out, kills, _pid, args.timeout)
    run['restarts'] = run['text'].count('restarting it (')
    return run


def write_cost(journal, work):
    """
    Return (records, bytes, µs per record) of appending ``journal``'s records again.

    Each record is encoded and written by itself (one ``write`` each, ``fsync`` every
    second), as the world does for a batch of one; the world encodes each entry once for
    both the journal and the log, so this counts the encoding too.
    """
    with open(journal, 'rb') as f:
        lines = f.readlines()
    records = [json.loads(line[9:]) for line in lines]
    writer = JournalWriter(os.path.join(work, 'again.log'))
    t0 = time.perf_counter()
    for record in records:
        writer.append(record)
    writer.close()
    return len(records), sum(len(line) for line in lines), \
        1e6 * (time.perf_counter() - t0) / len(records)


def main(argv=None):
    """Run the restart trials and print the table."""
    args = trial_parser(__doc__, 95).parse_args(argv)
    cfg = MissionConfig.load(uavs=args.uavs, severity=args.severity, seed=args.seed)
    setup = load_mission(cfg)
    ref = run_mission(setup.map, setup.depot, setup.scenario.defects, BoobyPolicy(), cfg)
    work = tempfile.mkdtemp(prefix='bench_restarts_')
    base = fly(args, os.path.join(work, 'base'))
    if base['result'] is None:
        print(base['text'])
        raise SystemExit('the fault-free ROS mission failed')
    n_records, size, cost = write_cost(os.path.join(work, 'base', 'journal.log'), work)
    decisions = base['result'].decisions
    window = max(3.0, base['phase'] - 2.0)
    print(f'ROS, booby, U = {args.uavs}, {args.severity}, {setup.map.n_cells} cells; '
          f'fault-free: equal to in-process {same(base["result"], ref)}, mission phase '
          f'{base["phase"]:.1f} s wall, {decisions} decisions')
    print(f'journal: {n_records} records, {size / 1e6:.2f} MB ({size / decisions:.0f} B per '
          f'decision); appending them again: {cost:.1f} µs per record, '
          f'{cost * n_records / decisions:.1f} µs per decision')
    print(f'{"trial":>5} {"killed":<28} {"restarts":>8} {"equal":>5} {"phase s":>8} '
          f'{"extra s":>8}')
    rng = np.random.default_rng(args.seed)
    equal, extra = 0, []
    for trial in range(args.trials):
        which = ['world', 'central_control', 'both'][int(rng.integers(0, 3))]
        first = float(rng.uniform(0.5, window - 2.5))
        kills = ([(first, 'world'), (first + float(rng.uniform(2.0, 4.0)), 'central_control')]
                 if which == 'both' else [(first, which)])
        run = fly(args, os.path.join(work, f'trial{trial}'), kills)
        ok = run['result'] is not None and same(run['result'], ref)
        equal += ok
        if run['restarts']:
            extra.append((run['phase'] - base['phase']) / run['restarts'])
        text = ', '.join(f'{v}@{t:.1f}' for t, v in kills)
        print(f'{trial:>5} {text:<28} {run["restarts"]:>8} {"yes" if ok else "NO":>5} '
              f'{run["phase"]:>8.1f} {run["phase"] - base["phase"]:>8.1f}', flush=True)
        if run['result'] is None:
            print(run['text'][-1500:])
    print(f'\nequal to the uninterrupted run: {equal} of {args.trials}')
    if extra:
        print(f'extra wall time per restart: median {np.median(extra):.1f} s, max '
              f'{np.max(extra):.1f} s')
    print(f'outputs in {work}')


if __name__ == '__main__':
    main()
