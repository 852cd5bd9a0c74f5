"""
``booby-inspection report DIR``: rebuild a sweep's outputs from its stored runs.

Writes runs.csv, summary.csv, Figures 12-16 (PNG), table7.md/.csv and report.md
into DIR without flying any mission, and prints the claims' verdicts.
"""

HELP = ('rebuild CSV, Figures 12-16, Table 7 and the claims report of a sweep folder '
        'from its stored runs (no rerun)')


def add_arguments(parser):
    """Register the options of ``report``."""
    parser.add_argument('folder', metavar='DIR', help='a folder written by `sweep --out DIR`')
    parser.add_argument('--no-figures', action='store_true', help='skip the PNG figures')


def print_report(folder, figures=True):
    """Build the report of ``folder`` and print where it is and the verdicts."""
    from ..evaluation.report import build_report

    outcome = build_report(folder, figures=figures)
    print(f'report: {outcome.paths["report.md"]} ({len(outcome.table)} runs); '
          f'csv: {outcome.paths["runs.csv"]}')
    width = max(len(c.label) for c in outcome.claims)
    for c in outcome.claims:
        print(f'  {c.cid:>3} {c.label:<{width}}  {c.text}')
    return outcome


def run(args):
    """Build the report; returns the exit status."""
    print_report(args.folder, figures=not args.no_figures)
    return 0
