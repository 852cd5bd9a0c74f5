"""
The ``booby-inspection`` command line: one sub-command per module in ``commands/``.

Each command module exposes ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``. Bad user input (BoobyInputError) ends in a one-line error
and exit status 2, never a traceback.
"""

import argparse
import importlib
import sys

from .core.errors import BoobyInputError

# sub-command name -> module under booby_inspection.commands
COMMANDS = {
    'map': 'map_cmd',
    'scenario': 'scenario_cmd',
    'run': 'run_cmd',
    'mission': 'mission_cmd',
    'sweep': 'sweep_cmd',
    'report': 'report_cmd',
}


def build_parser():
    """Build the argparse parser with every sub-command registered."""
    parser = argparse.ArgumentParser(
        prog='booby-inspection',
        description='Plan, simulate and evaluate multi-UAV pipe-network inspections '
                    '(booby heuristic and baselines).')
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
    try:
        return int(args._run(args) or 0)
    except BoobyInputError as exc:
        print(f'booby-inspection {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'booby-inspection {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
