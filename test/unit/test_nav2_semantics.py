"""nav2 map_server semantics: modes, 8/16-bit images, alpha, negate, thresholds, warnings."""

import logging

from booby_inspection.core import map_lint
from booby_inspection.core.errors import MapError
from booby_inspection.core.map_io import load_map
from booby_inspection.core.nav2_image import occupancy_values
import numpy as np
from PIL import Image
import pytest
import yaml

# One row of 8-bit shades: black, dark grey, mid grey, light grey, white.
ROW = np.array([[0, 40, 128, 200, 255]], dtype=np.uint8)


def _map(tmp_path, pixels, image='img.png', **meta):
    Image.fromarray(pixels).save(tmp_path / image)
    base = {'image': image, 'resolution': 0.5, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
            'occupied_thresh': 0.65, 'free_thresh': 0.25}
    base.update(meta)
    (tmp_path / 'm.yaml').write_text(yaml.safe_dump(base))
    return tmp_path / 'm.yaml'


def _pipe_cols(path):
    return [int(c) for c in load_map(path).cells[:, 1]]


def test_trinary_values_as_nav2_computes_them():
    shade = ROW / 255.0
    values = occupancy_values(shade, None, 'trinary', False, 0.65, 0.25)
    # occ = 1 - shade: 1.0, 0.84, 0.5, 0.22, 0.0
    assert values.tolist() == [[100, 100, -1, 0, 0]]
    negated = occupancy_values(shade, None, 'trinary', True, 0.65, 0.25)
    assert negated.tolist() == [[0, 0, -1, 100, 100]]


def test_scale_rescales_between_thresholds_and_alpha_is_unknown():
    shade = ROW / 255.0
    alpha = np.array([[1.0, 1.0, 1.0, 1.0, 0.5]])
    values = occupancy_values(shade, alpha, 'scale', False, 0.65, 0.25)
    # occ 0.498 lies between the thresholds: rint((0.498 - 0.25) / 0.4 * 100) = 62
    assert values.tolist() == [[100, 100, 62, 0, -1]]


def test_raw_is_the_pixel_value_and_is_not_negated():
    shade = np.array([[0, 40, 100, 101, 255]]) / 255.0
    for negate in (False, True):
        values = occupancy_values(shade, None, 'raw', negate, 0.65, 0.25)
        assert values.tolist() == [[0, 40, 100, -1, -1]]


def test_raw_mode_map_is_not_inverted(tmp_path):
    pixels = np.array([[0, 40, 70, 100, 255]], dtype=np.uint8)
    # raw: values 0, 40, 70, 100, unknown; pipe above 65 %: the 70 and the 100
    assert _pipe_cols(_map(tmp_path, pixels, mode='raw')) == [2, 3]


def test_unknown_mode_is_an_error(tmp_path):
    with pytest.raises(MapError, match="unknown mode 'trinery'"):
        load_map(_map(tmp_path, ROW, mode='trinery'))


def test_mode_defaults_to_trinary(tmp_path):
    assert _pipe_cols(_map(tmp_path, ROW)) == [0, 1]


@pytest.mark.parametrize('image', ['img.png', 'img.pgm'])
def test_sixteen_bit_images_keep_their_depth(tmp_path, image):
    pixels = (ROW.astype(np.uint16) * 257)          # the same shades on 0..65535
    pixels[0, 2] = 20000                            # 0.31 shade: occ 0.69, pipe
    Image.fromarray(pixels).save(tmp_path / image)     # mode I;16
    base = {'image': image, 'resolution': 0.5, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
            'occupied_thresh': 0.65, 'free_thresh': 0.25}
    (tmp_path / 'm.yaml').write_text(yaml.safe_dump(base))
    assert _pipe_cols(tmp_path / 'm.yaml') == [0, 1, 2]


def test_rgba_transparent_pixels_are_not_pipe_in_scale_mode(tmp_path):
    rgba = np.zeros((1, 3, 4), dtype=np.uint8)      # black everywhere
    rgba[..., 3] = [255, 0, 128]                    # opaque, transparent, half
    assert _pipe_cols(_map(tmp_path, rgba, mode='scale')) == [0]


def test_trinary_averages_alpha_in(tmp_path):
    rgba = np.zeros((1, 2, 4), dtype=np.uint8)
    rgba[0, :, :3] = 255                            # white ...
    rgba[0, :, 3] = [255, 0]                        # ... opaque, and transparent
    # transparent white: (3 * 1 + 0) / 4 = 0.75 shade, occ 0.25: not below free_thresh,
    # unknown (not pipe); opaque white is free. Black opaque pixel added for a network.
    rgba = np.concatenate([rgba, np.array([[[0, 0, 0, 255]]], dtype=np.uint8)], axis=1)
    assert _pipe_cols(_map(tmp_path, rgba)) == [2]


def test_thresholds_decide(tmp_path):
    assert _pipe_cols(_map(tmp_path, ROW, occupied_thresh=0.4)) == [0, 1, 2]


def test_origin_yaw_warns(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger='booby_inspection.map'):
        load_map(_map(tmp_path, ROW, origin=[0.0, 0.0, 0.3]))
    assert 'origin yaw 0.3 rad is ignored' in caplog.text


@pytest.mark.parametrize('origin', [[float('nan'), 0.0, 0.0], [0.0, float('inf'), 0.0]])
def test_non_finite_origin_is_an_error(tmp_path, origin):
    with pytest.raises(MapError, match='origin must be finite'):
        load_map(_map(tmp_path, ROW, origin=origin))


def test_building_occupancy_map_warns(tmp_path, caplog):
    rng = np.random.default_rng(0)
    pixels = np.full((80, 80), 205, dtype=np.uint8)             # unknown grey outside
    pixels[10:70, 10:70] = 254                                  # a free room ...
    pixels[10:70, 10:14] = pixels[10:14, 10:70] = 0             # ... thick walls
    for r, c in rng.integers(20, 60, size=(40, 2)):             # furniture specks
        pixels[r, c] = 0
    with caplog.at_level(logging.WARNING, logger='booby_inspection.map'):
        load_map(_map(tmp_path, pixels, image='bldg.pgm', free_thresh=0.196))  # TurtleBot3's
    assert 'looks like an occupancy map of a building' in caplog.text
    assert 'components' in caplog.text and 'unknown cells' in caplog.text
    assert 'maps/README.md' in caplog.text


def test_bundled_maps_do_not_warn(repo_root, caplog):
    map_lint._warned.clear()
    with caplog.at_level(logging.WARNING, logger='booby_inspection.map'):
        for name in ('tiny_floor', 'small_floor', 'sprinkler_floor'):
            load_map(repo_root / 'maps' / f'{name}.yaml')
    assert caplog.text == ''
