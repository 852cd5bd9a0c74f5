"""
A corpus of user mistakes, run through every command and node executable.

Each case is a command line (``cli`` for ``booby-inspection``, a node module name for
a node) over files written by :func:`make_fixtures`, and a word its error message
must contain (the offending input). A case gives a *clear error* when the process
exits with status 2, prints no traceback, and its stderr is one line naming that word.

Run as a script to measure a code tree (e.g. an old commit unpacked with git archive)::

    python test/bad_inputs.py [--code-root DIR] [--jobs 2] [--verbose]
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import subprocess
import sys

REPO_ROOT = Path(__file__).resolve().parents[1]
TIMEOUT_S = 60


@dataclass(frozen=True)
class Case:
    """One bad input: ``prog`` (``cli`` or a module under booby_inspection), its arguments."""

    name: str
    prog: str
    args: tuple
    word: str        # the offending input, as the message must name it


def _cli(name, word, *args):
    return Case(name, 'cli', args, word)


def _node(name, node, word, *ros_args):
    return Case(name, node, ('--ros-args',) + ros_args, word)


WORLD, UAV, METRICS, CENTRAL = ('nodes.world', 'nodes.uav', 'nodes.metrics',
                                'nodes.central_control')
SERVER = 'crazyflie_standin.server'

CASES = [
    # -- maps
    _cli('run: --map is the PGM', 'tiny_floor.pgm', 'run', '--map', '{d}/tiny_floor.pgm'),
    _cli('mission: --map is the PGM', 'tiny_floor.pgm', 'mission', '--map',
         '{d}/tiny_floor.pgm'),
    _cli('map info: the PGM', 'tiny_floor.pgm', 'map', 'info', '{d}/tiny_floor.pgm'),
    _cli('scenario generate: the PGM', 'tiny_floor.pgm', 'scenario', 'generate', '--map',
         '{d}/tiny_floor.pgm', '--out', '{d}/s.json'),
    _node('world: map is the PGM', WORLD, 'tiny_floor.pgm', '-p', 'map:={d}/tiny_floor.pgm'),
    _node('uav: map is the PGM', UAV, 'tiny_floor.pgm', '-p', 'map:={d}/tiny_floor.pgm',
          '-p', 'uav_name:=cf1'),
    _node('metrics: map is the PGM', METRICS, 'tiny_floor.pgm',
          '-p', 'map:={d}/tiny_floor.pgm'),
    _node('central_control: map is the PGM', CENTRAL, 'tiny_floor.pgm',
          '-p', 'map:={d}/tiny_floor.pgm'),
    _cli('map info: non-UTF-8 YAML', 'latin1.yaml', 'map', 'info', '{d}/latin1.yaml'),
    _cli('map info: NaN origin', 'origin', 'map', 'info', '{d}/nan_origin.yaml'),
    _cli('map info: image over the pixel limit', 'huge.pgm', 'map', 'info', '{d}/huge.yaml'),
    _cli('map info: unknown mode', 'mode', 'map', 'info', '{d}/bad_mode.yaml'),
    _cli('map info: resolution 0', 'resolution', 'map', 'info', '{d}/zero_res.yaml'),
    _cli('run: map YAML is a list', 'list.yaml', 'run', '--map', '{d}/list.yaml'),
    # -- scenarios
    _cli('scenario info: 1e30 cell', 'defects', 'scenario', 'info', '{d}/big_cell.json'),
    _cli('scenario info: deep nesting', 'deep.json', 'scenario', 'info', '{d}/deep.json'),
    _cli('scenario info: not JSON', 'garbage.json', 'scenario', 'info', '{d}/garbage.json'),
    # -- command-line values
    _cli('run: --seed -1', 'seed', 'run', '--seed', '-1', '--map', '{d}/tiny_floor.yaml',
         '--severity', 'simple'),
    _cli('run: --uavs 0', 'uavs', 'run', '--uavs', '0'),
    _cli('run: unknown planner', 'nosuch', 'run', '--planner', 'nosuch'),
    _cli('run: unwritable --out', 'file.txt', 'run', '--out', '{d}/file.txt/sub',
         '--map', '{d}/tiny_floor.yaml', '--severity', 'simple'),
    _cli('run: unknown severity', 'nosuch', 'run', '--severity', 'nosuch'),
    _cli('map generate: size 0', 'size', 'map', 'generate', '--out', '{d}/g.yaml',
         '--size', '0', '0'),
    _cli('map generate: resolution -1', 'resolution', 'map', 'generate', '--out',
         '{d}/g.yaml', '--resolution', '-1'),
    _cli('map render: unwritable --out', 'file.txt', 'map', 'render',
         '{d}/tiny_floor.yaml', '--out', '{d}/file.txt/x.png'),
    _cli('mission: --turn-timeout 0', 'turn-timeout', 'mission', '--turn-timeout', '0'),
    _cli('mission: --timeout -1', 'timeout', 'mission', '--timeout', '-1'),
    _cli('mission: --node-param not a number', 'turn_timeout', 'mission',
         '--node-param', 'world:turn_timeout:=abc'),
    _cli('mission: --node-param unknown node', 'wrld', 'mission',
         '--node-param', 'wrld:turn_timeout:=3'),
    _cli('mission: more defects than cells', 'advanced', 'mission', '--map',
         '{d}/tiny_floor.yaml', '--severity', 'advanced'),
    _cli('mission: unwritable --out', 'file.txt', 'mission', '--out', '{d}/file.txt/sub'),
    _cli('mission: --record into something that exists', 'file.txt', 'mission', '--record',
         '{d}/file.txt'),
    _cli('mission: --foxglove port out of range', 'foxglove', 'mission', '--foxglove',
         '70000'),
    _cli('run: --record into something that exists', 'file.txt', 'run', '--record',
         '{d}/file.txt'),
    _cli('replay: no such result or bag', 'nosuch', 'replay', '{d}/nosuch.json'),
    _cli('sweep: scheduler not answering', '127.0.0.1:9', 'sweep', '--scheduler',
         'tcp://127.0.0.1:9', '--out', '{d}/sweep'),
    _cli('sweep: unknown profile', 'nosuch', 'sweep', '--profile', 'nosuch'),
    _cli('report: no such folder', 'nosuch', 'report', '{d}/nosuch'),
    # -- configuration files
    _cli('run: flat config without ros__parameters', 'ros__parameters', 'run', '--config',
         '{d}/flat.yaml'),
    _cli('run: mistyped key', 'uav', 'run', '--config', '{d}/typo.yaml'),
    _cli('run: uavs: true', 'uavs', 'run', '--config', '{d}/uavs_true.yaml'),
    _cli('run: speed: .inf', 'speed', 'run', '--config', '{d}/speed_inf.yaml'),
    _cli('run: zones_n_init: 0', 'zones_n_init', 'run', '--config', '{d}/n_init0.yaml',
         '--map', '{d}/tiny_floor.yaml', '--severity', 'simple'),
    _cli('mission: mistyped key', 'uav', 'mission', '--config', '{d}/typo.yaml'),
    _node('world: flat params file', WORLD, 'ros__parameters', '--params-file',
          '{d}/flat.yaml'),
    # the test-only fault parameters live in test/fault_nodes.py: unknown to users
    _cli('mission: a test-only parameter in the config', 'hang_at_decision', 'mission',
         '--config', '{d}/test_only.yaml'),
    _cli('mission: --node-param exit_at_decision', 'exit_at_decision', 'mission',
         '--node-param', 'uav_cf1:exit_at_decision:=3'),
    _node('world: fault_injection in its params file', WORLD, 'fault_injection',
          '--params-file', '{d}/fault_injection.yaml'),
    # -- node parameters
    _node('world: speed -1', WORLD, 'speed', '-p', 'speed:=-1'),
    _node('world: uavs a string', WORLD, 'uavs', '-p', 'uavs:=abc'),
    _node('world: turn_timeout a string', WORLD, 'turn_timeout', '-p', 'turn_timeout:=abc'),
    _node('uav: no such robot', UAV, 'cf99', '-p', 'uav_name:=cf99'),
    _node('uav group: no such robot', UAV, 'cf99', '-p', 'uav_names:=[cf1, cf99]'),
    _node('uav group: not a list', UAV, 'uav_names', '-p', 'uav_names:=cf1'),
    _cli('mission: --uav-processes -1', 'uav-processes', 'mission', '--uav-processes', '-1'),
    _cli('mission: --planner aco (in-process only)', 'aco', 'mission', '--planner', 'aco'),
    _cli('mission: config planner: ota', 'ota', 'mission', '--config',
         '{d}/planner_ota.yaml'),
    _node('central_control: planner aco', CENTRAL, 'aco', '-p', 'planner:=aco'),
    _node('metrics: seed -1', METRICS, 'seed', '-p', 'seed:=-1'),
    _node('central_control: speed .inf', CENTRAL, 'speed', '-p', 'speed:=.inf'),
    _node('crazyflie_server: bad fleet file', SERVER, 'nosuch.yaml',
          '-p', 'fleet_file:={d}/nosuch.yaml'),
    _node('recorder: bag folder exists', 'nodes.recorder', 'file.txt', '-p',
          'bag:={d}/file.txt'),
    _node('recorder: neither bag nor foxglove_port', 'nodes.recorder', 'nothing to do'),
]


def _write(path, text):
    Path(path).write_text(text, encoding='utf-8')


def _map_yaml(image='tiny_floor.pgm', **extra):
    keys = {'image': image, 'mode': 'trinary', 'resolution': 0.5, 'origin': '[0.0, 0.0, 0.0]',
            'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.25, 'depot': '[10, 10]'}
    keys.update(extra)
    return ''.join(f'{k}: {v}\n' for k, v in keys.items())


def _config(body):
    return '/**:\n  ros__parameters:\n' + ''.join(f'    {line}\n' for line in body)


def make_fixtures(folder):
    """Write every file the corpus refers to into ``folder`` (``{d}`` in the arguments)."""
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    for name in ('tiny_floor.yaml', 'tiny_floor.pgm'):
        shutil.copy(REPO_ROOT / 'maps' / name, d / name)
    (d / 'latin1.yaml').write_bytes(_map_yaml().encode() + b'# caf\xe9 \xff\n')
    _write(d / 'nan_origin.yaml', _map_yaml(origin='[.nan, 0.0, 0.0]'))
    (d / 'huge.pgm').write_bytes(b'P5\n20000 20000\n255\n' + bytes(64))
    _write(d / 'huge.yaml', _map_yaml('huge.pgm'))
    _write(d / 'bad_mode.yaml', _map_yaml(mode='trinery'))
    _write(d / 'zero_res.yaml', _map_yaml(resolution=0))
    _write(d / 'list.yaml', '- 1\n- 2\n')
    _write(d / 'big_cell.json', '{"severity": "simple", "seed": 0, "radius_cells": 30, '
           '"hotspots": [0], "defects": [1e30], "defect_hotspot": [0]}')
    _write(d / 'deep.json', '[' * 100000 + ']' * 100000)
    _write(d / 'garbage.json', 'not json at all')
    _write(d / 'file.txt', 'a file, not a folder\n')
    _write(d / 'flat.yaml', 'uavs: 4\nseed: 3\n')
    _write(d / 'typo.yaml', _config(['uav: 4']))
    _write(d / 'uavs_true.yaml', _config(['uavs: true']))
    _write(d / 'speed_inf.yaml', _config(['speed: .inf']))
    _write(d / 'n_init0.yaml', _config(['zones_n_init: 0']))
    _write(d / 'planner_ota.yaml', _config(['planner: ota']))
    _write(d / 'test_only.yaml', _config(['hang_at_decision: 3']))
    _write(d / 'fault_injection.yaml', _config(["fault_injection: 'drop=0.1'"]))


def case_env(domain_id, code_root=None):
    """Environment for a case: its own ROS domain, localhost discovery, ``code_root`` first."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    if code_root:
        env['PYTHONPATH'] = os.pathsep.join([str(code_root)] + [
            p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p])
    return env


def run_case(case, folder, env, cwd=None):
    """Run ``case`` over the fixtures in ``folder``; return the CompletedProcess."""
    module = 'booby_inspection.cli' if case.prog == 'cli' else f'booby_inspection.{case.prog}'
    args = [a.replace('{d}', str(folder)) for a in case.args]
    try:
        return subprocess.run([sys.executable, '-m', module] + args, cwd=cwd or folder,
                              env=env, capture_output=True, text=True, timeout=TIMEOUT_S,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as exc:
        return subprocess.CompletedProcess(exc.cmd, 'timeout', exc.stdout or '',
                                           f'timed out after {TIMEOUT_S} s')


def verdict(case, proc):
    """Return '' when ``proc`` gave a clear error for ``case``, else what is wrong with it."""
    out = f'{proc.stdout or ""}{proc.stderr or ""}'
    lines = [line for line in (proc.stderr or '').splitlines() if line.strip()]
    if 'Traceback' in out:
        return 'traceback'
    if proc.returncode != 2:
        return f'exit status {proc.returncode}'
    if len(lines) != 1:
        return f'{len(lines)} lines on stderr'
    if case.word.lower() not in lines[0].lower():
        return f'message does not name {case.word!r}'
    return ''


def run_corpus(folder, code_root=None, jobs=2, first_domain=150, cases=CASES, domain_id=None):
    """
    Run every case (``jobs`` at a time); return [(case, proc, verdict)] in corpus order.

    Each case gets ROS_DOMAIN_ID ``domain_id``, or else its own from ``first_domain`` on.
    """
    make_fixtures(folder)

    def one(index):
        case = cases[index]
        cwd = Path(folder) / f'cwd{index}'
        cwd.mkdir(exist_ok=True)
        env = case_env(domain_id or first_domain + index % 40, code_root)
        proc = run_case(case, folder, env, cwd)
        return case, proc, verdict(case, proc)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(one, range(len(cases))))


def main(argv=None):
    """Measure the corpus over a code tree; print one line per case and the count."""
    import argparse
    import tempfile
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--code-root', help='folder holding the booby_inspection package to '
                        'test (default: the installed one)')
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--verbose', action='store_true', help='print each failing stderr')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        results = run_corpus(folder, args.code_root, args.jobs)
    clear = 0
    for case, proc, bad in results:
        clear += not bad
        print(f'{"ok  " if not bad else "BAD "} {case.name:<45} {bad}')
        if bad and args.verbose:
            print('     | ' + '\n     | '.join((proc.stderr or '').strip().splitlines()[-4:]))
    print(f'{clear} of {len(results)} inputs gave a clear one-line error with exit status 2')
    return 0


if __name__ == '__main__':
    sys.exit(main())
