"""
``booby-inspection run``: fly one mission in the in-process simulator.

Prints the five paper metrics with their lower-bound ratios, writes the
MissionResult JSON and a PNG (zones, UAV paths, defects with detection times).
"""

import argparse
import os

from ..progress import add_progress_option, CellProgress, wanted

HELP = 'fly one mission in-process with a chosen planner; print metrics, write JSON and PNG'


def add_arguments(parser):
    """Register the options of ``run``."""
    parser.add_argument('--planner', default='booby',
                        help='booby, minmax, aco, pso, ota or random (default: booby)')
    parser.add_argument('--uavs', type=int, help='fleet size U (default: config uavs)')
    parser.add_argument('--severity', help='defect preset: simple, average, advanced or a '
                        'custom one of the scenarios file (default: config severity)')
    parser.add_argument('--seed', type=int, help='mission seed: defects, zones, roles '
                        '(default: config seed)')
    parser.add_argument('--map', help='nav2 map YAML (default: config map, the bundled floor)')
    parser.add_argument('--depot', type=int, nargs=2, metavar=('ROW', 'COL'),
                        help="depot grid cell (default: config depot, else the map's own)")
    parser.add_argument('--config', help='ROS parameter YAML (default: the bundled '
                        'config/mission.yaml)')
    parser.add_argument('--out', default='results',
                        help='folder for the result JSON and PNG (default: results)')
    parser.add_argument('--no-plot', action='store_true', help='skip the PNG')
    parser.add_argument('--record', metavar='DIR', default=None,
                        help='also write the mission as a rosbag2 bag in MCAP storage (a new '
                             'folder DIR): the ROS mission topics rebuilt from the result, '
                             'stamped with sim time, for Foxglove (docs/recording.md; needs '
                             'the ROS message packages)')
    add_progress_option(parser)


def run(args):
    """Run the mission; returns the exit status."""
    from ..evaluation.runner import run_one
    from ..report import metrics_table
    from .checks import writable_folder
    from ..core.errors import ConfigError

    writable_folder(args.out, '--out')
    if args.record is not None:
        from .observers import check_observer_options
        check_observer_options(argparse.Namespace(record=args.record, foxglove=None))
        try:        # before the mission, not after it: the bag needs the ROS message types
            import nav_msgs.msg  # noqa: F401
            import rclpy.serialization  # noqa: F401
        except ImportError as exc:
            raise ConfigError(f'--record needs rclpy and the ROS message packages ({exc}); '
                              'run scripts/quickstart setup or source a ROS 2 Jazzy install')
    bar = CellProgress(f'run {args.planner}', wanted(args))
    try:
        mission = run_one(args.planner, uavs=args.uavs, severity=args.severity,
                          seed=args.seed, map_path=args.map, config_path=args.config,
                          depot=args.depot, progress=bar)
    finally:
        bar.close()
    result, setup, config = mission.result, mission.setup, mission.setup.config
    print(f'{args.planner} on {setup.map.name} ({setup.map.n_cells} cells), U = {config.uavs}, '
          f'{config.severity} ({len(setup.scenario.defects)} defects), seed {config.seed}')
    print(metrics_table(result))
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.join(args.out, f'{args.planner}_U{config.uavs}_{config.severity}_'
                                  f's{config.seed}')
    result.to_json(stem + '.json')
    print(f'result: {stem}.json')
    if not args.no_plot:
        from ..mission_plot import render_mission_png
        render_mission_png(stem + '.png', setup.map, result, setup.scenario,
                           zoning=getattr(mission.policy, 'zoning', None))
        print(f'picture: {stem}.png')
    if args.record is not None:
        from ..recording.synth import write_result_bag
        counts = write_result_bag(args.record, setup.map, result,
                                  zoning=getattr(mission.policy, 'zoning', None))
        print(f'bag: {args.record} ({sum(counts.values())} messages on {len(counts)} topics)')
    return 0
