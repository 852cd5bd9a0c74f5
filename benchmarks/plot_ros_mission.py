#!/usr/bin/env python3
"""
Draw what ``bench_ros_mission.py --json`` measured, one fleet size per point.

Three panels against the fleet size U: the wall times (the ROS whole run, its start-up
and mission phase, the in-process run), the mission phase's CPU per decision by node role
(stacked), and the decisions against the round trips world -> uav -> world left once the
turns answered ahead are taken off (rows without that count show the decisions only).

Usage: ``python benchmarks/plot_ros_mission.py FIGURES.json [--out ros_scaling.png]``
(``bench_ros_mission.py --png PATH`` draws the same at the end of its run).
"""

import argparse
import json
import sys
from typing import List, Sequence

ROLES = ('uav', 'world', 'metrics', 'central_control')


def plot(rows: Sequence[dict], path: str, title: str = '') -> None:
    """Write the figure of ``rows`` (bench_ros_mission's JSON rows) to ``path`` (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows = sorted(rows, key=lambda r: r['uavs'])
    us = [r['uavs'] for r in rows]
    fig, (ax_t, ax_c, ax_n) = plt.subplots(1, 3, figsize=(15, 4.6))
    for key, label, style in (('ros_total_s', 'ROS whole run', 'o-'),
                              ('ros_mission_s', 'ROS mission phase', 's-'),
                              ('start_up_s', 'ROS start-up', '^-'),
                              ('in_process_s', 'in-process run', 'd--')):
        ax_t.plot(us, [r[key] for r in rows], style, label=label)
    ax_t.set(xlabel='UAVs', ylabel='wall time (s)', title='Wall time')
    ax_t.legend()
    bottom = [0.0] * len(rows)
    width = max(1.0, 0.6 * min((b - a for a, b in zip(us, us[1:])), default=4))
    for role in ROLES:
        ms = [1e3 * r['mission_cpu_s_by_role'].get(role, 0.0) / r['decisions'] for r in rows]
        ax_c.bar(us, ms, width, bottom=bottom, label=role)
        bottom = [b + m for b, m in zip(bottom, ms)]
    ax_c.set(xlabel='UAVs', ylabel='CPU per decision (ms)',
             title='Mission phase: CPU per decision by role')
    ax_c.set_ylim(0, 1.4 * max(bottom + [1e-3]))      # room for the legend above the bars
    ax_c.legend(loc='upper center', ncol=2)
    ax_n.plot(us, [r['decisions'] for r in rows], 'o-', label="decisions (the planner's)")
    trips = [(r['uavs'], r['turns'] - r['turns_answered_ahead']) for r in rows
             if r.get('turns')]
    if trips:
        ax_n.plot(*zip(*trips), 's-', label='round trips (turns not answered ahead)')
    ax_n.set(xlabel='UAVs', ylabel='count', title='Decisions and round trips')
    ax_n.legend()
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: List[str] = None) -> int:
    """Command line: read the JSON, write the PNG."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('json', help='the file bench_ros_mission.py --json wrote')
    parser.add_argument('--out', default='ros_scaling.png', help='the PNG to write')
    parser.add_argument('--title', default='', help='a title over the three panels')
    args = parser.parse_args(argv)
    try:
        with open(args.json, encoding='utf-8') as f:
            rows = json.load(f)
    except (OSError, ValueError) as exc:
        print(f'plot_ros_mission: cannot read {args.json}: {exc}', file=sys.stderr)
        return 2
    if not isinstance(rows, list) or not rows:
        print(f'plot_ros_mission: {args.json} holds no rows', file=sys.stderr)
        return 2
    plot(rows, args.out, args.title)
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
