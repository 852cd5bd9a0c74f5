#!/usr/bin/env python3
"""
Print the share of fully annotated public functions of each folder given (default: the package's).

A function counts when every parameter but ``self``/``cls`` and its return are annotated
(``__init__`` needs no return). Public: its name has no leading underscore. Reads the
source with ``ast``; imports nothing of the package. ``scripts/annotation_share.py
booby_inspection/core booby_inspection/nodes``.
"""

import argparse
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ('core', 'protocol', 'nodes', 'commands', 'recording', 'evaluation')


def annotated(node):
    """Whether function ``node`` has every parameter and its return annotated."""
    args = node.args.posonlyargs + node.args.args + node.args.kwonlyargs
    args = [a for a in args if a.arg not in ('self', 'cls')]
    args += [a for a in (node.args.vararg, node.args.kwarg) if a]
    if any(a.annotation is None for a in args):
        return False
    return node.returns is not None or node.name == '__init__'


def share(folder):
    """Return (fully annotated, public functions) of every module under ``folder``."""
    full = total = 0
    for path in sorted(Path(folder).rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                    and (not node.name.startswith('_') or node.name == '__init__'):
                total += 1
                full += annotated(node)
    return full, total


def main():
    """Print one line per folder."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('folders', nargs='*', help='folders to read (default: %s)' % ', '.join(
        f'booby_inspection/{d}' for d in DEFAULT))
    args = parser.parse_args()
    for folder in args.folders or [ROOT / 'booby_inspection' / d for d in DEFAULT]:
        full, total = share(folder)
        print(f'{folder}: {full}/{total} = {100 * full / max(total, 1):.0f} % fully annotated')


if __name__ == '__main__':
    main()
