"""Map files (nav2 YAML + PGM/PNG) and depot checks."""

from booby_inspection.core.errors import MapError
from booby_inspection.core.map_io import load_map, save_map
from booby_inspection.core.pipe_map import check_depot, check_reachable, PipeMap
import numpy as np
from PIL import Image
import pytest
import yaml


def _grid():
    grid = np.zeros((7, 9), dtype=bool)
    grid[1, 1:8] = True
    grid[1:6, 4] = True
    grid[5, 2] = True      # an isolated cell: a second component
    return grid


def _write_yaml(path, **meta):
    base = {'image': 'img.png', 'resolution': 0.5, 'origin': [1.0, -2.0, 0.0], 'negate': 0,
            'occupied_thresh': 0.65, 'free_thresh': 0.25}
    base.update(meta)
    base = {k: v for k, v in base.items() if v is not None}
    path.write_text(yaml.safe_dump(base))
    return path


def test_round_trip_pgm(tmp_path):
    original = PipeMap(_grid(), resolution=0.25, origin=(1.5, -3.0, 0.0), name='t')
    path = save_map(original, tmp_path / 'sub' / 't.yaml')
    loaded = load_map(path)
    assert (tmp_path / 'sub' / 't.pgm').exists()
    np.testing.assert_array_equal(loaded.occupied, original.occupied)
    assert loaded.resolution == 0.25
    assert loaded.origin == (1.5, -3.0, 0.0)
    np.testing.assert_array_equal(loaded.cells, original.cells)
    np.testing.assert_allclose(loaded.xy, original.xy)
    assert loaded.components()[0] == 2


def test_png_input_and_row_zero_is_top(tmp_path):
    pixels = np.full((4, 5), 255, dtype=np.uint8)
    pixels[0, 3] = 0
    pixels[2, 1] = 10
    Image.fromarray(pixels, mode='L').convert('RGB').save(tmp_path / 'img.png')
    pipe_map = load_map(_write_yaml(tmp_path / 'm.yaml'))
    assert pipe_map.cells.tolist() == [[0, 3], [2, 1]]
    # row 0 is the top: its centre has the largest y; origin (1, -2), 0.5 m cells
    np.testing.assert_allclose(pipe_map.xy[0], [1.0 + 3.5 * 0.5, -2.0 + 3.5 * 0.5])
    assert pipe_map.cell_index(2, 1) == 1
    assert pipe_map.cell_index(2, 2) == -1


def test_negate_one_reads_white_as_pipe(tmp_path):
    pixels = np.zeros((3, 3), dtype=np.uint8)
    pixels[1, :] = 255
    Image.fromarray(pixels, mode='L').save(tmp_path / 'img.png')
    pipe_map = load_map(_write_yaml(tmp_path / 'm.yaml', negate=1))
    assert pipe_map.cells.tolist() == [[1, 0], [1, 1], [1, 2]]


@pytest.mark.parametrize('case, needle', [
    ('missing_key', 'lacks key(s): resolution'),
    ('missing_image', 'map image not found'),
    ('garbage_image', 'cannot read map image'),
    ('empty', 'no network cells'),
    ('not_mapping', 'must be a mapping'),
    ('bad_number', 'must be numbers'),
    ('bad_thresholds', 'free_thresh <= occupied_thresh'),
    ('no_yaml', 'map file not found'),
])
def test_bad_map_files(tmp_path, case, needle):
    Image.fromarray(np.full((3, 3), 255, dtype=np.uint8), mode='L').save(tmp_path / 'blank.png')
    Image.fromarray(np.zeros((3, 3), dtype=np.uint8), mode='L').save(tmp_path / 'img.png')
    path = tmp_path / 'm.yaml'
    if case == 'missing_key':
        _write_yaml(path, resolution=None)
    elif case == 'missing_image':
        _write_yaml(path, image='nope.pgm')
    elif case == 'garbage_image':
        (tmp_path / 'junk.pgm').write_bytes(b'not an image at all')
        _write_yaml(path, image='junk.pgm')
    elif case == 'empty':
        _write_yaml(path, image='blank.png')
    elif case == 'not_mapping':
        path.write_text('- just\n- a list\n')
    elif case == 'bad_number':
        _write_yaml(path, resolution='fine')
    elif case == 'bad_thresholds':
        _write_yaml(path, free_thresh=0.9)
    elif case == 'no_yaml':
        path = tmp_path / 'absent.yaml'
    with pytest.raises(MapError) as info:
        load_map(path)
    message = str(info.value)
    assert needle in message
    assert '\n' not in message


def test_check_depot_and_reachable():
    pipe_map = PipeMap(_grid(), resolution=1.0)
    assert check_depot(pipe_map, [1, 4]) == (1, 4)
    for bad in ((7, 0), (0, 9), (-1, 0)):
        with pytest.raises(MapError, match='off the 7 x 9 grid'):
            check_depot(pipe_map, bad)
    with pytest.raises(MapError, match='grid cell'):
        check_depot(pipe_map, 'x')
    # farthest cell from (1, 4) is (5, 2) or (1, 1)/(1, 7): sqrt(16 + 4) = 4.47 m
    assert check_reachable(pipe_map, (1, 4), 4.5) == pytest.approx(np.sqrt(20.0))
    with pytest.raises(MapError, match=r'network cell \(5, 2\) is 4\.5 m from depot'):
        check_reachable(pipe_map, (1, 4), 4.4)
