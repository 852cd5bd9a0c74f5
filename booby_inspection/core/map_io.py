"""
Map files in the nav2 map_server format: a YAML description plus a PGM/PNG image.

YAML keys (as nav2): ``image`` (path relative to the YAML), ``resolution`` (m/cell),
``origin`` ([x, y, yaw], m and rad), ``negate`` (0/1), ``occupied_thresh`` and
``free_thresh`` (0..1). A pixel's occupancy probability is ``(255 - v) / 255``
(``v / 255`` when negate is 1); pipe cells are those above ``occupied_thresh``.
"""

import os

import numpy as np
from PIL import Image, UnidentifiedImageError
import yaml

from .errors import MapError
from .pipe_map import PipeMap
from .yaml_file import read_yaml

REQUIRED_KEYS = ('image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh')


def load_map(yaml_path):
    """
    Load a map from a nav2 map YAML file (blocks on file I/O).

    :raises MapError: with a one-line reason for any unreadable or invalid input.

    """
    meta = read_yaml(yaml_path, MapError, 'map file')
    if not isinstance(meta, dict):
        raise MapError(f'map YAML {yaml_path} must be a mapping of keys, '
                       f'got {type(meta).__name__}')
    missing = [k for k in REQUIRED_KEYS if k not in meta]
    if missing:
        raise MapError(f'map YAML {yaml_path} lacks key(s): {", ".join(missing)}')
    try:
        resolution = float(meta['resolution'])
        origin = [float(v) for v in meta['origin']]
        negate = int(meta['negate'])
        occupied_thresh = float(meta['occupied_thresh'])
        free_thresh = float(meta['free_thresh'])
    except (TypeError, ValueError):
        raise MapError(f'map YAML {yaml_path}: resolution, origin, negate and thresholds '
                       'must be numbers (origin a list [x, y, yaw])') from None
    if len(origin) not in (2, 3):
        raise MapError(f'map YAML {yaml_path}: origin must be [x, y, yaw]')
    if not 0.0 <= free_thresh <= occupied_thresh <= 1.0:
        raise MapError(f'map YAML {yaml_path}: need 0 <= free_thresh <= occupied_thresh <= 1')
    image_path = os.path.join(os.path.dirname(os.path.abspath(yaml_path)), str(meta['image']))
    pixels = _read_image(image_path)
    prob = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    occupied = prob > occupied_thresh
    name = os.path.splitext(os.path.basename(yaml_path))[0]
    return PipeMap(occupied, resolution=resolution, origin=origin, name=name)


def _read_image(path):
    try:
        with Image.open(path) as img:
            img.load()
            if img.mode in ('RGBA', 'LA', 'RGB', 'P', 'I', 'F', 'I;16'):
                img = img.convert('L')
            elif img.mode != 'L':
                img = img.convert('L')
            return np.asarray(img, dtype=np.float64)
    except FileNotFoundError:
        raise MapError(f'map image not found: {path}') from None
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise MapError(f'cannot read map image {path}: {_one_line(exc)}') from None


def save_map(pipe_map, yaml_path, image_name=None, depot=None):
    """
    Write ``pipe_map`` as YAML + PGM (pipe black, free white); returns the YAML path.

    ``depot`` (grid ``(row, col)``), when given, is stored as an extra ``depot`` key,
    which nav2's map_server ignores and :func:`read_map_depot` reads back.
    """
    yaml_path = os.fspath(yaml_path)
    folder = os.path.dirname(os.path.abspath(yaml_path))
    os.makedirs(folder, exist_ok=True)
    if image_name is None:
        image_name = os.path.splitext(os.path.basename(yaml_path))[0] + '.pgm'
    pixels = np.where(pipe_map.occupied, 0, 254).astype(np.uint8)
    Image.fromarray(pixels, mode='L').save(os.path.join(folder, image_name))
    meta = {
        'image': image_name,
        'mode': 'trinary',
        'resolution': pipe_map.resolution,
        'origin': [float(v) for v in pipe_map.origin],
        'negate': 0,
        'occupied_thresh': 0.65,
        'free_thresh': 0.25,
    }
    if depot is not None:
        meta['depot'] = [int(depot[0]), int(depot[1])]
    with open(yaml_path, 'w', encoding='utf-8') as f:
        yaml.safe_dump(meta, f, sort_keys=False)
    return yaml_path


def read_map_depot(yaml_path):
    """
    Return the optional ``depot: [row, col]`` of a map YAML as a tuple, or None.

    :raises MapError: when the key is there but is not two integers.
    """
    try:
        with open(yaml_path, encoding='utf-8') as f:
            meta = yaml.safe_load(f)
    except (OSError, yaml.YAMLError):
        return None
    depot = meta.get('depot') if isinstance(meta, dict) else None
    if depot is None:
        return None
    try:
        row, col = (int(v) for v in depot)
    except (TypeError, ValueError):
        raise MapError(f'map YAML {yaml_path}: depot must be [row, col]') from None
    return row, col


def _one_line(exc):
    return ' '.join(str(exc).split()) or type(exc).__name__
