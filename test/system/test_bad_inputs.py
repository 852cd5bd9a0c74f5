"""
Every user mistake of the corpus (test/bad_inputs.py) through every executable.

Each must end with exit status 2, no traceback, one line on stderr naming the
offending input.
"""

import os
import subprocess
import sys

from bad_inputs import CASES, run_corpus
import pytest


def test_every_command_and_node_is_in_the_corpus():
    progs = {c.prog if c.prog != 'cli' else c.args[0] for c in CASES}
    assert {'run', 'mission', 'map', 'scenario', 'sweep', 'report', 'nodes.world',
            'nodes.uav', 'nodes.metrics', 'nodes.central_control',
            'crazyflie_standin.server', 'replay', 'nodes.recorder'} <= progs


@pytest.mark.ros
def test_each_bad_input_is_one_clear_line(tmp_path, ros_domain_id):
    jobs = min(4, os.cpu_count() or 1)
    results = run_corpus(tmp_path, jobs=jobs, domain_id=ros_domain_id)
    bad = [f'{case.name}: {why}\n  {" ".join(case.args)}\n  '
           + '\n  '.join(((proc.stdout or '') + (proc.stderr or '')).strip().splitlines()[-4:])
           for case, proc, why in results if why]
    assert not bad, f'{len(bad)} of {len(results)} inputs without a clear error:\n' + \
        '\n'.join(bad)


def test_output_piped_into_head_ends_quietly(repo_root):
    """``booby-inspection map info ... | head -1``: no BrokenPipeError traceback."""
    script = (f'"{sys.executable}" -m booby_inspection.cli map info '
              f'"{repo_root}/maps/tiny_floor.yaml" --depot 10 10 | head -c 1 >/dev/null; '
              'exit ${PIPESTATUS[0]}')
    proc = subprocess.run(['bash', '-c', script], capture_output=True, text=True, timeout=60)
    assert 'Traceback' not in proc.stderr and 'BrokenPipe' not in proc.stderr, proc.stderr
    assert proc.returncode in (0, 141), proc.stderr


def test_version(repo_root):
    from booby_inspection import __version__
    proc = subprocess.run([sys.executable, '-m', 'booby_inspection.cli', '--version'],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == f'booby-inspection {__version__}'
    assert f'<version>{__version__}</version>' in (repo_root / 'package.xml').read_text()
    assert f"version='{__version__}'" in (repo_root / 'setup.py').read_text()
