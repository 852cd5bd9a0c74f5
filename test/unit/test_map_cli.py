"""The ``map`` and ``scenario`` commands: outputs, and bad input as a one-line error, exit 2."""

import importlib.util
import json
import os
import subprocess
import sys

from booby_inspection import cli
from booby_inspection.core.config import package_share
from booby_inspection.core.map_io import load_map
import numpy as np
from PIL import Image
import pytest
import yaml

MAPS = os.path.join(package_share(), 'maps')
SMALL = os.path.join(MAPS, 'small_floor.yaml')
TINY = os.path.join(MAPS, 'tiny_floor.yaml')


def _commands():
    """cli.COMMANDS without modules not written yet (the run command is another issue)."""
    return {name: mod for name, mod in cli.COMMANDS.items()
            if importlib.util.find_spec(f'booby_inspection.commands.{mod}') is not None}


@pytest.fixture
def main(monkeypatch, capsys):
    monkeypatch.setattr(cli, 'COMMANDS', _commands())

    def run(*argv):
        code = cli.main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return code, out, err
    return run


def _assert_input_error(result, needle):
    code, _, err = result
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert 'Traceback' not in err
    assert needle in err


def test_generate_info_render(main, tmp_path):
    out = tmp_path / 'm.yaml'
    code, text, _ = main('map', 'generate', '--out', out, '--size', 60, 60, '--seed', 1)
    assert code == 0 and '195 network cells' in text
    np.testing.assert_array_equal(load_map(out).occupied, load_map(SMALL).occupied)
    code, text, _ = main('map', 'info', out, '--depot', 30, 26)
    assert code == 0
    assert '60 x 60 cells' in text and '195 cells' in text and 'components   1' in text
    assert 'reachable    yes' in text and 'a network cell' in text
    png = tmp_path / 'm.png'
    code, _, _ = main('map', 'render', out, '--out', png, '--depot', 30, 26,
                      '--severity', 'simple', '--seed', 4)
    assert code == 0
    with Image.open(png) as img:
        assert img.size[0] > 500


def test_scenario_generate_and_info(main, tmp_path):
    out = tmp_path / 's.json'
    code, text, _ = main('scenario', 'generate', '--map', SMALL, '--severity', 'average',
                         '--seed', 3, '--out', out)
    assert code == 0 and '180 defects' in text
    assert len(json.loads(out.read_text())['defects']) == 180
    code, text, _ = main('scenario', 'info', out, '--map', SMALL)
    assert code == 0
    assert text.count(', 20 defects') == 9


def _write_map(folder, image, **meta):
    base = {'image': image, 'resolution': 0.5, 'origin': [0, 0, 0], 'negate': 0,
            'occupied_thresh': 0.65, 'free_thresh': 0.25}
    base.update(meta)
    path = folder / 'bad.yaml'
    path.write_text(yaml.safe_dump({k: v for k, v in base.items() if v is not None}))
    return path


def test_bad_input_is_one_line_exit_2(main, tmp_path):
    _assert_input_error(main('map', 'info', _write_map(tmp_path, 'absent.pgm')),
                        'map image not found')
    (tmp_path / 'junk.pgm').write_bytes(b'\x00garbage')
    _assert_input_error(main('map', 'info', _write_map(tmp_path, 'junk.pgm')),
                        'cannot read map image')
    _assert_input_error(main('map', 'info', _write_map(tmp_path, 'junk.pgm', origin=None)),
                        'lacks key(s): origin')
    Image.fromarray(np.full((5, 5), 255, dtype=np.uint8)).save(tmp_path / 'blank.png')
    _assert_input_error(main('map', 'render', _write_map(tmp_path, 'blank.png'),
                             '--out', tmp_path / 'x.png'), 'no network cells')
    _assert_input_error(main('map', 'info', SMALL, '--depot', 60, 0), 'off the 60 x 60 grid')
    _assert_input_error(main('map', 'info', SMALL, '--depot', 0, 0, '--range', 5),
                        'beyond the 5.0 m')
    _assert_input_error(main('map', 'render', SMALL, '--out', tmp_path / 'x.png',
                             '--depot', -1, 3), 'off the')
    _assert_input_error(main('scenario', 'generate', '--map', TINY, '--severity', 'average',
                             '--out', tmp_path / 's.json'), 'needs 180 defects')
    _assert_input_error(main('scenario', 'generate', '--map', TINY, '--severity', 'nope',
                             '--out', tmp_path / 's.json'), 'known: advanced, average, simple')
    _assert_input_error(main('scenario', 'info', tmp_path / 'absent.json'), 'not found')
    _assert_input_error(main('map', 'generate', '--out', tmp_path / 'g.yaml', '--size', 8, 8),
                        'at least 16 x 16')


def test_real_process_exit_status_and_stderr(tmp_path):
    code = ('import sys, importlib.util; from booby_inspection import cli; '
            'cli.COMMANDS = {k: v for k, v in cli.COMMANDS.items() if '
            'importlib.util.find_spec("booby_inspection.commands." + v)}; '
            'sys.exit(cli.main(sys.argv[1:]))')
    proc = subprocess.run([sys.executable, '-c', code, 'map', 'info', str(tmp_path / 'no.yaml')],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        f'booby-inspection map: error: map file not found: {tmp_path / "no.yaml"}']


def test_help_texts_explain(main, capsys):
    helps = (['map', '--help'], ['map', 'generate', '--help'], ['scenario', 'generate', '--help'])
    for argv in helps:
        with pytest.raises(SystemExit) as info:
            main(*argv)
        assert info.value.code == 0
    text = capsys.readouterr().out
    assert 'sprinkler' in text and 'nav2' in text and 'Table 3' in text
