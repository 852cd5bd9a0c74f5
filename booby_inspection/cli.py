"""
The ``booby-inspection`` command line: one sub-command per module in ``commands/``.

Each command module exposes ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``. Bad user input (BoobyInputError) ends in a one-line error
on stderr and exit status 2, never a traceback; so does output piped into a reader
that stops early (``| head``), with status 141 as after SIGPIPE.
"""

import argparse
import importlib
import os
import sys

from . import __version__
from .core.errors import BoobyInputError

EXIT_PIPE = 141     # 128 + SIGPIPE: what a shell shows for a writer whose reader left

# sub-command name -> module under booby_inspection.commands
COMMANDS = {
    'map': 'map_cmd',
    'scenario': 'scenario_cmd',
    'run': 'run_cmd',
    'mission': 'mission_cmd',
    'sweep': 'sweep_cmd',
    'report': 'report_cmd',
    'replay': 'replay_cmd',
}


def build_parser():
    """Build the argparse parser with every sub-command registered."""
    parser = argparse.ArgumentParser(
        prog='booby-inspection',
        description='Plan, simulate and evaluate multi-UAV pipe-network inspections '
                    '(booby heuristic and baselines).')
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for name, module_name in COMMANDS.items():
        module = importlib.import_module(f'{__package__}.commands.{module_name}')
        cmd = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv=None):
    """Entry point; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_guarded(f'booby-inspection {args.command}', args._run, args)


def run_guarded(prog, run, args):
    """
    Return ``run(args)``'s exit status; user errors, Ctrl-C and a closed pipe end quietly.

    :param prog: how messages name the command, e.g. ``'booby-inspection run'``.
    """
    try:
        return int(run(args) or 0)
    except BoobyInputError as exc:
        print(f'{prog}: error: {" ".join(str(exc).split())}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'{prog}: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout left (| head): nothing more to say, and no flush error
        # at exit either (Python's advice: point stdout at devnull).
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_PIPE


if __name__ == '__main__':
    sys.exit(main())
