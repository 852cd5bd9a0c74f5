#!/usr/bin/env python3
"""
Benchmark the recording overhead: the same ROS mission with and without ``--record``.

Runs the default mission (``booby-inspection mission``, U = 8 unless ``--uavs``, the
bundled map and config) ``--pairs`` times each way, alternating (without, with, ...)
so both see the same machine load, and prints per run the wall time of the whole
run and the CPU time of the runner and every process it started (user + system, from
``RUSAGE_CHILDREN``; the recorder's own share from its log), then the medians and their
ratios, the bag's size (zstd-compressed MCAP chunks) and, for the
last recorded run, the messages published per topic (the nodes' own counts) against
those in the bag (``recording.audit``).

Usage: ``python benchmarks/bench_record.py [--uavs 8] [--pairs 3] [--domain-id 73]``.
Blocks for a few minutes.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time


def run_mission(uavs, domain_id, out, record):
    """Run one mission; return (wall s, CPU s of the whole process tree)."""
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd', '--uavs', str(uavs),
           '--domain-id', str(domain_id), '--out', out, '--no-png', '--quiet']
    if record:
        cmd += ['--record', os.path.join(out, 'bag')]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f'mission failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}')
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def recorder_cpu(out):
    """Return the recorder's own CPU line from its log ('... took X s of CPU'), shortened."""
    with open(os.path.join(out, 'logs', 'recorder.log'), encoding='utf-8') as f:
        lines = [line for line in f if 's of CPU' in line]
    return lines[-1].split(']: ')[-1].strip() if lines else '(no CPU line)'


def main(argv=None):
    """Run the benchmark and print its figures (blocks)."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--uavs', type=int, default=8)
    parser.add_argument('--pairs', type=int, default=3)
    parser.add_argument('--domain-id', type=int, default=73)
    args = parser.parse_args(argv)
    from booby_inspection.recording.audit import compare, published_counts
    from booby_inspection.recording.bag import bag_counts
    runs = {False: [], True: []}
    with tempfile.TemporaryDirectory() as tmp:
        last = None
        for i in range(args.pairs):
            for record in (False, True):
                out = os.path.join(tmp, f'run{i}_{"rec" if record else "plain"}')
                wall, cpu = run_mission(args.uavs, args.domain_id, out, record)
                runs[record].append((wall, cpu))
                size = ''
                if record:
                    bag = os.path.join(out, 'bag')
                    mb = sum(os.path.getsize(os.path.join(bag, f))
                             for f in os.listdir(bag)) / 1e6
                    size = f', bag {mb:.2f} MB, the recorder itself {recorder_cpu(out)}'
                    last = (out, bag, mb)
                print(f'pair {i + 1} {"--record" if record else "plain   "}: wall {wall:6.2f} s, '
                      f'CPU {cpu:6.2f} s{size}', flush=True)
        med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
               for k, v in runs.items()}
        print(f'\nU = {args.uavs}, {args.pairs} pairs, medians: plain wall {med[False][0]:.2f} s '
              f'CPU {med[False][1]:.2f} s; --record wall {med[True][0]:.2f} s CPU '
              f'{med[True][1]:.2f} s; ratio wall {med[True][0] / med[False][0]:.3f}, CPU '
              f'{med[True][1] / med[False][1]:.3f}; bag {last[2]:.2f} MB')
        out, bag, _ = last
        (published, _), recorded = published_counts(out), bag_counts(bag)
        print(f'\n{"topic":<28}{"published":>10}{"recorded":>10}')
        for topic in sorted(set(published) | {t for t, n in recorded.items() if n}):
            print(f'{topic:<28}{published.get(topic, 0):>10}{recorded.get(topic, 0):>10}')
        print(f'{"total":<28}{sum(published.values()):>10}{sum(recorded.values()):>10}')
        problems = compare(out, bag)
        print('audit: ' + ('nothing lost' if not problems else '; '.join(problems)))


if __name__ == '__main__':
    main()
