"""
Map files in the nav2 map_server format: a YAML description plus a PGM/PNG image.

YAML keys (as nav2): ``image`` (path relative to the YAML), ``resolution`` (m/cell),
``origin`` ([x, y, yaw], m and rad), ``negate`` (0/1 or a bool), ``occupied_thresh``
and ``free_thresh`` (0..1), and the optional ``mode`` (``trinary``, the default,
``scale`` or ``raw``; anything else is an error). How pixels become occupancy, per
mode, and which cells hold pipe: :mod:`.nav2_image`. The planner's grid is axis
aligned: an origin yaw other than 0 is ignored, with a warning.
"""

import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from PIL import Image
import yaml

from . import nav2_image
from .errors import MapError
from .map_lint import check_layout, warn_once
from .pipe_map import PipeMap
from .yaml_file import read_yaml

PathLike = Union[str, 'os.PathLike[str]']
REQUIRED_KEYS = ('image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh')
IMAGE_SUFFIXES = ('.pgm', '.png', '.bmp', '.jpg', '.jpeg', '.tif', '.tiff')


def load_map(yaml_path: PathLike, lint: bool = True) -> PipeMap:
    """
    Load a map from a nav2 map YAML file (blocks on file I/O).

    :param lint: warn when the map looks like a building's occupancy map
        (:mod:`.map_lint`; imports scipy, which a uav process does without).

    :raises MapError: with a one-line reason for any unreadable or invalid input.

    """
    yaml_path = check_not_image(yaml_path)
    meta = read_yaml(yaml_path, MapError, 'map file')
    if not isinstance(meta, dict):
        raise MapError(f'map YAML {yaml_path} must be a mapping of keys, '
                       f'got {type(meta).__name__}')
    missing = [k for k in REQUIRED_KEYS if k not in meta]
    if missing:
        raise MapError(f'map YAML {yaml_path} lacks key(s): {", ".join(missing)}')
    mode, negate, occupied_thresh, free_thresh, resolution, origin = _read_meta(yaml_path, meta)
    if origin[2] != 0.0:
        warn_once(f'map {yaml_path}: origin yaw {origin[2]:g} rad is ignored (the planner '
                  'uses the grid axis-aligned in the map frame); rotate the image instead')
    image_path = os.path.join(os.path.dirname(os.path.abspath(yaml_path)), str(meta['image']))
    shade, alpha = nav2_image.read_shade(image_path)
    values = nav2_image.occupancy_values(shade, alpha, mode, negate, occupied_thresh,
                                         free_thresh)
    occupied = nav2_image.pipe_cells(values, mode, occupied_thresh)
    name = os.path.splitext(os.path.basename(yaml_path))[0]
    pipe_map = PipeMap(occupied, resolution=resolution, origin=tuple(origin), name=name)

    if lint:
        check_layout(yaml_path, occupied, values == nav2_image.UNKNOWN)
    return pipe_map


def check_not_image(yaml_path: PathLike) -> str:
    """Return ``yaml_path`` (a str); MapError if its name is that of an image, not a YAML."""
    yaml_path = os.fspath(yaml_path)
    if yaml_path.lower().endswith(IMAGE_SUFFIXES):
        raise MapError(f'{yaml_path} is a map image: give the map YAML that names it '
                       '(image: ..., resolution: ..., origin: ...)')
    return yaml_path


def _read_meta(yaml_path: str, meta: Mapping[str, Any]
               ) -> Tuple[str, bool, float, float, float, List[float]]:
    """Return (mode, negate, occupied_thresh, free_thresh, resolution, origin) of a map YAML."""
    mode = meta.get('mode', 'trinary')
    if mode not in nav2_image.MODES:
        raise MapError(f'map YAML {yaml_path}: unknown mode {mode!r}; nav2 knows '
                       f'{", ".join(nav2_image.MODES)}')
    try:
        if isinstance(meta['negate'], bool):
            negate = meta['negate']
        elif isinstance(meta['negate'], int):
            negate = meta['negate'] != 0
        else:
            raise ValueError
        numbers = [meta['resolution'], meta['occupied_thresh'], meta['free_thresh']]
        if any(isinstance(v, bool) for v in numbers + list(meta['origin'])):
            raise ValueError
        resolution, occupied_thresh, free_thresh = (float(v) for v in numbers)
        origin = [float(v) for v in meta['origin']]
    except (TypeError, ValueError):
        raise MapError(f'map YAML {yaml_path}: resolution, origin, negate and thresholds '
                       'must be numbers (origin a list [x, y, yaw], negate 0 or 1)') from None
    if len(origin) != 3:
        raise MapError(f'map YAML {yaml_path}: origin must be [x, y, yaw], '
                       f'got {len(origin)} value(s)')
    if not all(math.isfinite(v) for v in origin):
        raise MapError(f'map YAML {yaml_path}: origin must be finite numbers, got {origin}')
    if not (math.isfinite(resolution) and resolution > 0):
        raise MapError(f'map YAML {yaml_path}: resolution must be a positive number of m per '
                       f'cell, got {meta["resolution"]!r}')
    if not 0.0 <= free_thresh <= occupied_thresh <= 1.0:
        raise MapError(f'map YAML {yaml_path}: need 0 <= free_thresh <= occupied_thresh <= 1, '
                       f'got free_thresh {free_thresh:g}, occupied_thresh {occupied_thresh:g}')
    return mode, negate, occupied_thresh, free_thresh, resolution, origin


def save_map(pipe_map: PipeMap, yaml_path: PathLike, image_name: Optional[str] = None,
             depot: Optional[Sequence[int]] = None) -> str:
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
    meta: Dict[str, Any] = {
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


def read_map_depot(yaml_path: PathLike) -> Optional[Tuple[int, int]]:
    """
    Return the optional ``depot: [row, col]`` of a map YAML as a tuple, or None.

    :raises MapError: when the key is there but is not two integers, or for an image path.
    """
    check_not_image(yaml_path)
    try:
        with open(yaml_path, encoding='utf-8') as f:
            meta = yaml.safe_load(f)
    except (OSError, ValueError, yaml.YAMLError):
        return None     # load_map reports an unreadable map YAML clearly
    depot = meta.get('depot') if isinstance(meta, dict) else None
    if depot is None:
        return None
    try:
        row, col = (int(v) for v in depot)
    except (TypeError, ValueError):
        raise MapError(f'map YAML {yaml_path}: depot must be [row, col]') from None
    return row, col
