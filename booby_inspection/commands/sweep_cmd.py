"""
``booby-inspection sweep``: the paper's evaluation grid, in parallel and resumable.

Flies every (planner, U, severity, run) of a profile, stores each finished run
at once under ``--out`` (one JSON file per run, written atomically), skips the
runs already there, then writes the CSVs, Figures 12-16, Table 7 and report.md
(as ``booby-inspection report`` does).
"""

HELP = ('run an evaluation profile (planners x U x severities x runs) in parallel, '
        'resumably, then write CSV, figures, Table 7 and the claims report')


def add_arguments(parser):
    """Register the options of ``sweep``."""
    parser.add_argument('--profile', default='quick',
                        help='bundled profile name (paper: the full grid, 30 runs; quick: '
                        'U = 2, 8, 16, 10 runs, about 8 minutes on 2 free cores) or a profile '
                        'YAML path (default: quick)')
    parser.add_argument('--jobs', type=int,
                        help='local worker processes (default: the CPU count); '
                        'ignored with --scheduler')
    parser.add_argument('--out', help='sweep folder: runs/ holds one JSON per finished run; '
                        'rerunning with the same folder resumes (default: results/sweep_PROFILE)')
    parser.add_argument('--map', help="nav2 map YAML for every run (default: the profile's, "
                        "else the config's: the bundled floor)")
    parser.add_argument('--scheduler', metavar='ADDRESS',
                        help='run on a Dask cluster, e.g. tcp://host:8786 (needs '
                        'booby_inspection[dask]; workers need this package and the map path)')
    parser.add_argument('--keep-results', action='store_true',
                        help='also store each full MissionResult JSON under results/ (large)')
    parser.add_argument('--limit', type=int,
                        help='fly at most this many missing runs, then stop (a partial sweep)')
    parser.add_argument('--allow-mixed-versions', action='store_true',
                        help='add runs to a folder that holds runs of another code version '
                        '(refused by default: the report would mix two planners)')
    parser.add_argument('--no-report', action='store_true',
                        help='skip CSV, figures, Table 7 and report.md at the end')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')


def run(args):
    """Run the sweep; returns the exit status (1 when some run failed)."""
    import os
    import sys

    from ..core.errors import ConfigError
    from ..evaluation.profiles import load_profile
    from ..evaluation.sweep import default_jobs, run_sweep
    from .checks import scheduler_answers, writable_folder

    profile = load_profile(args.profile)
    if args.jobs is not None and args.jobs < 1:
        raise ConfigError(f'--jobs must be >= 1, got {args.jobs}')
    if args.limit is not None and args.limit < 0:
        raise ConfigError(f'--limit must be >= 0, got {args.limit}')
    out = args.out or os.path.join('results', f'sweep_{profile.name}')
    if args.scheduler:
        scheduler_answers(args.scheduler)
    writable_folder(out, '--out')
    where = (f'Dask scheduler {args.scheduler}' if args.scheduler
             else f'{args.jobs or default_jobs()} local processes')
    print(f'{profile.describe()}; {where}; folder {out}')
    outcome = run_sweep(profile, out, jobs=args.jobs, map_path=args.map,
                        scheduler=args.scheduler, keep_results=args.keep_results,
                        progress=not args.no_progress, limit=args.limit,
                        allow_mixed=args.allow_mixed_versions)
    print(f'sweep: {outcome.done} run(s) flown, {outcome.skipped} already stored, '
          f'{len(outcome.failed)} failed, of {outcome.total}; {outcome.wall_time:.1f} s')
    for key, message in sorted(outcome.failed.items()):
        print(f'  failed {key}: {message}', file=sys.stderr)
    if not args.no_report and outcome.done + outcome.skipped > 0:
        from .report_cmd import print_report
        print_report(out)
    return 1 if outcome.failed else 0
