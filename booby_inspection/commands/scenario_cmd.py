"""``booby-inspection scenario``: draw seeded defect scenarios and describe them."""

from ..core.config import resolve_path
from ..core.defects import load_presets, load_scenario, make_scenario, save_scenario
from ..core.map_io import load_map

HELP = 'draw a seeded defect scenario (hotspots of corrosion) on a map, or describe one'


def add_arguments(parser):
    """Register ``scenario generate|info``."""
    sub = parser.add_subparsers(dest='scenario_command', metavar='ACTION')
    sub.required = True
    gen = sub.add_parser(
        'generate', help='draw hidden defects for a severity preset and save them as JSON',
        description='Draw a defect scenario: hotspot centres on random network cells, '
                    'defects from a normal (sigma = radius/2 cells) around each, snapped to '
                    'distinct network cells within the radius. Presets (paper Table 3): '
                    'simple 3x10, average 9x20, advanced 27x30, radius 30 cells.')
    gen.add_argument('--map', required=True, help='nav2 map YAML')
    gen.add_argument('--severity', default='advanced', help='preset name (default advanced)')
    gen.add_argument('--seed', type=int, default=0, help='scenario seed (default 0)')
    gen.add_argument('--presets', default='config/scenarios.yaml',
                     help='severity presets YAML (default config/scenarios.yaml)')
    gen.add_argument('--out', required=True, help='output scenario JSON path')
    info = sub.add_parser('info', help='print the defect counts of each hotspot of a scenario',
                          description='Print the severity, seed and radius of a scenario JSON '
                                      'file, and the defects of each hotspot.')
    info.add_argument('scenario', metavar='FILE.json', help='scenario JSON file')
    info.add_argument('--map', help='nav2 map YAML: also print hotspot cells (row, col)')


def run(args):
    """Run the chosen scenario action; returns the exit status."""
    return {'generate': _generate, 'info': _info}[args.scenario_command](args)


def _generate(args):
    from .checks import writable_file
    pipe_map = load_map(resolve_path(args.map))
    writable_file(args.out, '--out')
    presets = load_presets(resolve_path(args.presets))
    scenario = make_scenario(pipe_map, args.severity, args.seed, presets)
    save_scenario(scenario, args.out)
    print(f'wrote {args.out}: {len(scenario.hotspots)} hotspots, {len(scenario.defects)} '
          f'defects on {pipe_map.n_cells} network cells of {pipe_map.name}')
    return 0


def _info(args):
    scenario = load_scenario(args.scenario)
    pipe_map = None
    if args.map:
        pipe_map = load_map(resolve_path(args.map))
        scenario.check_map(pipe_map)
    print(f'severity {scenario.severity}, seed {scenario.seed}, radius {scenario.radius_cells} '
          f'cells, map {scenario.map_name or "?"} ({scenario.n_cells or "?"} network cells)')
    print(f'{len(scenario.hotspots)} hotspots, {len(scenario.defects)} defects')
    for k, (cell, count) in enumerate(zip(scenario.hotspots, scenario.counts())):
        where = ''
        if pipe_map is not None:
            where = f' at {[int(v) for v in pipe_map.cells[cell]]}'
        print(f'  hotspot {k:3d}: centre cell {int(cell)}{where}, {int(count)} defects')
    return 0
