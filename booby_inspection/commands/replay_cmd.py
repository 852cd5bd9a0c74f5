"""``booby-inspection replay RESULT_OR_BAG --out mission.gif|mp4``: watch a mission."""

HELP = 'animate a mission (result JSON or recorded bag) to a GIF or MP4'


def add_arguments(parser):
    """Register the options of ``replay``."""
    parser.add_argument('source', metavar='RESULT_OR_BAG',
                        help='a result JSON (run, mission) or a bag folder (mission --record, '
                             'run --record)')
    parser.add_argument('--out', default='mission.gif',
                        help='animation to write: .gif (Pillow, always works) or .mp4 (needs '
                             'ffmpeg on the PATH or pip install imageio-ffmpeg, the [mp4] '
                             'extra); default mission.gif')
    parser.add_argument('--map', default=None,
                        help="the mission's map YAML (default: the one the result names)")
    parser.add_argument('--frames', type=int, default=120, help='frames (default 120)')
    parser.add_argument('--fps', type=int, default=12, help='frames per second (default 12)')
    parser.add_argument('--still', metavar='PNG', default=None,
                        help='also write one frame (at 60 %% of the makespan) to this PNG')


def run(args):
    """Write the animation; returns the exit status (blocks, ~1 s per 10 frames)."""
    from ..core.config import resolve_path
    from ..core.errors import ConfigError
    from ..core.map_io import load_map
    from ..recording.replay import load_result, write_animation
    from .checks import writable_folder
    import os
    if args.frames < 2 or args.fps < 1:
        raise ConfigError('--frames must be >= 2 and --fps >= 1')
    result = load_result(args.source)
    map_path = args.map or result.config.get('map')
    if not map_path:
        raise ConfigError(f'{args.source} names no map: give --map')
    try:
        pipe_map = load_map(resolve_path(map_path), lint=False)
    except OSError as exc:
        raise ConfigError(f'map {map_path}: {exc}; give --map') from None
    writable_folder(os.path.dirname(os.path.abspath(args.out)), '--out')
    write_animation(args.out, pipe_map, result, frames=args.frames, fps=args.fps,
                    still=args.still)
    print(f'replay: {args.out} ({args.frames} frames, {args.frames / args.fps:.0f} s)'
          + (f'; frame: {args.still}' if args.still else ''))
    return 0
