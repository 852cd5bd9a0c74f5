"""``booby-inspection map``: generate, inspect and render pipe-network maps."""

from ..core.config import MissionConfig, resolve_path
from ..core.defects import load_presets, make_scenario
from ..core.map_io import load_map, save_map
from ..core.pipe_map import check_depot, check_reachable, farthest_cell

HELP = 'generate a sprinkler floor map, print map statistics, or render a map to PNG'


def default_range_m():
    """One-way straight-line range (m) of a full battery with the default mission config."""
    cfg = MissionConfig()
    return (cfg.battery_capacity - cfg.battery_reserve) / cfg.energy_rate * cfg.speed / 2.0


def add_arguments(parser):
    """Register ``map generate|info|render``."""
    sub = parser.add_subparsers(dest='map_command', metavar='ACTION')
    sub.required = True
    gen = sub.add_parser(
        'generate', help='write a seeded fire-sprinkler floor map (nav2 YAML + PGM)',
        description='Generate a reflected-ceiling-plan sprinkler layout (riser, feed and '
                    'cross mains, branch lines, heads) and save it in the nav2 map_server '
                    'format. The same size, resolution and seed give the same map.')
    gen.add_argument('--out', required=True, help='output map YAML path (the PGM goes beside)')
    gen.add_argument('--size', nargs=2, type=int, default=(500, 500), metavar=('H', 'W'),
                     help='grid rows and columns in cells (default 500 500)')
    gen.add_argument('--seed', type=int, default=0, help='generator seed (default 0)')
    gen.add_argument('--resolution', type=float, default=0.5,
                     help='cell edge in m (default 0.5)')
    info = sub.add_parser(
        'info', help='print size, network cells, components, bounding box, depot range',
        description="Print a map's grid size, resolution, network cells, 8-connected "
                    'components and bounding box (cells and m); with --depot, check every '
                    'network cell is within battery range of it.')
    info.add_argument('map', metavar='MAP', help='nav2 map YAML')
    _depot_args(info)
    render = sub.add_parser(
        'render', help='draw a map (and optionally depot and defects) to a PNG',
        description='Render a map as a PNG: pipes dark on light paper, axes in m; '
                    'optionally the depot and a defect scenario drawn with --severity/--seed.')
    render.add_argument('map', metavar='MAP', help='nav2 map YAML')
    render.add_argument('--out', required=True, help='output PNG path')
    render.add_argument('--depot', nargs=2, type=int, metavar=('ROW', 'COL'),
                        help='depot grid cell to mark')
    render.add_argument('--severity', help='draw a defect scenario of this preset')
    render.add_argument('--seed', type=int, default=0, help='scenario seed (default 0)')
    render.add_argument('--presets', default='config/scenarios.yaml',
                        help='severity presets YAML (default config/scenarios.yaml)')
    render.add_argument('--title', help='picture title')


def _depot_args(parser):
    parser.add_argument('--depot', nargs=2, type=int, metavar=('ROW', 'COL'),
                        help='depot grid cell; checks every network cell is within range')
    parser.add_argument('--range', type=float, default=None, dest='range_m', metavar='M',
                        help='one-way range in m (default: battery / energy rate * speed / 2 '
                             f'= {default_range_m():.1f} m)')


def run(args):
    """Run the chosen map action; returns the exit status."""
    return {'generate': _generate, 'info': _info, 'render': _render}[args.map_command](args)


def _generate(args):
    from ..core.errors import ConfigError
    from .checks import positive, writable_file
    if min(args.size) < 16:
        raise ConfigError(f'--size must be at least 16 x 16 cells, got {args.size[0]} x '
                          f'{args.size[1]}')
    positive(args.resolution, '--resolution', 'm')
    writable_file(args.out, '--out')
    from ..core.sprinkler import generate_sprinkler_map     # scipy.ndimage: only here
    pipe_map, depot = generate_sprinkler_map(args.size[0], args.size[1], args.resolution,
                                             args.seed)
    check_reachable(pipe_map, depot, default_range_m())
    save_map(pipe_map, args.out, depot=depot)
    count, _ = pipe_map.components()
    print(f'wrote {args.out}: {pipe_map.shape[0]} x {pipe_map.shape[1]} cells of '
          f'{pipe_map.resolution:g} m, {pipe_map.n_cells} network cells, {count} component(s), '
          f'riser/depot at {list(depot)}')
    return 0


def _info(args):
    pipe_map = load_map(resolve_path(args.map))
    depot = check_depot(pipe_map, args.depot) if args.depot is not None else None
    height, width = pipe_map.shape
    res = pipe_map.resolution
    count, labels = pipe_map.components()
    r0, c0, r1, c1 = pipe_map.bounding_box()
    print(f'map          {pipe_map.name}')
    print(f'grid         {height} x {width} cells, {res:g} m/cell ({height * res:g} m x '
          f'{width * res:g} m), origin {list(pipe_map.origin)}')
    share = 100.0 * pipe_map.n_cells / (height * width)
    print(f'network      {pipe_map.n_cells} cells ({share:.2f} % of the grid)')
    print(f'components   {count} (8-connected)')
    print(f'bounding box rows {r0}..{r1}, cols {c0}..{c1} ({(r1 - r0 + 1) * res:g} m x '
          f'{(c1 - c0 + 1) * res:g} m)')
    if depot is not None:
        range_m = default_range_m() if args.range_m is None else args.range_m
        on_net = pipe_map.cell_index(*depot) >= 0
        i, dist = farthest_cell(pipe_map, depot)
        far = tuple(int(v) for v in pipe_map.cells[i])
        kind = 'a network cell' if on_net else 'not a network cell'
        print(f'depot        {list(depot)} ({kind}), farthest cell {list(far)} at '
              f'{dist:.1f} m, range {range_m:.1f} m')
        check_reachable(pipe_map, depot, range_m)
        print('reachable    yes: every network cell is within range of the depot')
    return 0


def _render(args):
    from .checks import writable_file
    pipe_map = load_map(resolve_path(args.map))
    writable_file(args.out, '--out')
    depot = check_depot(pipe_map, args.depot) if args.depot is not None else None
    scenario = None
    if args.severity:
        presets = load_presets(resolve_path(args.presets))
        scenario = make_scenario(pipe_map, args.severity, args.seed, presets)
    from ..plotting import render_map_png
    render_map_png(args.out, pipe_map, depot=depot, scenario=scenario, title=args.title)
    print(f'wrote {args.out}')
    return 0
