"""``booby-inspection run``: one in-process mission from the CLI."""

import json

from booby_inspection.cli import main
from booby_inspection.core.result import MissionResult
import pytest


@pytest.mark.parametrize('planner', ['booby', 'ota', 'random'])
def test_run_writes_result_and_picture(tmp_path, capsys, planner):
    rc = main(['run', '--planner', planner, '--uavs', '3', '--map', 'maps/small_floor.yaml',
               '--severity', 'simple', '--seed', '2', '--out', str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert 'mean detection time' in out and 'lower bound' in out
    stem = tmp_path / f'{planner}_U3_simple_s2'
    result = MissionResult.from_json(stem.with_suffix('.json'))
    assert result.planner == planner and result.n_uavs == 3
    assert sum(len(t.cells) for t in result.tours) == result.n_cells
    assert stem.with_suffix('.png').stat().st_size > 10_000
    data = json.loads(stem.with_suffix('.json').read_text())
    assert set(data['metrics']) >= {'mean_detection_time', 'total_distance',
                                    'max_tour_length', 'running_time', 'avg_energy'}


@pytest.mark.parametrize('argv,message', [
    (['--planner', 'nope'], 'unknown planner'),
    (['--severity', 'nightmare'], 'unknown severity'),
    (['--map', 'maps/does_not_exist.yaml'], 'not found'),
    (['--depot', '999', '999'], 'off the'),
    (['--uavs', '0'], 'uavs must be'),
])
def test_run_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    rc = main(['run', '--map', 'maps/small_floor.yaml', '--severity', 'simple',
               '--out', str(tmp_path), '--no-plot'] + argv)
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and 'Traceback' not in err
    assert len(err.strip().splitlines()) == 1
