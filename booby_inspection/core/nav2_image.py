"""
Map images read the way nav2's map_server reads them: pixel shade to occupancy.

A pixel's *shade* is the mean of its colour channels scaled to 0..1 (8-bit by 255,
16-bit by 65535; a grey image has one channel). In ``trinary`` mode an image with
an alpha channel averages the alpha in as a fourth channel (opaque = 1). The
occupancy probability is ``1 - shade`` (``shade`` with ``negate: 1``). Per mode,
nav2 turns that into an OccupancyGrid value (0..100, or -1 unknown):

- ``trinary``: 100 above ``occupied_thresh``, 0 below ``free_thresh``, else -1;
- ``scale``: -1 where the pixel is not fully opaque; else 100 / 0 as in trinary,
  and in between the probability rescaled linearly to 0..100;
- ``raw``: the shade times 255, rounded, is the value itself (negate is *not*
  applied); values above 100 are -1.

A pipe cell is one nav2 marks occupied (100) in trinary and scale mode; in raw mode,
where the value is the occupancy in percent as written in the image, one whose value
is above ``occupied_thresh`` x 100. Unknown cells are never pipe.
"""

import os
from typing import Optional, Tuple, Union

import numpy as np
from PIL import Image, ImageFile, UnidentifiedImageError

from .arrays import BoolArray, FloatArray, Int16Array
from .errors import MapError

MODES = ('trinary', 'scale', 'raw')
UNKNOWN = -1


def read_shade(path: Union[str, 'os.PathLike[str]']) -> Tuple[FloatArray, Optional[FloatArray]]:
    """
    Return ``(shade, alpha)`` of image ``path``: float arrays (H, W) in 0..1 (blocks on I/O).

    ``alpha`` is None for an image without an alpha channel.

    :raises MapError: for a missing or unreadable image, or one over PIL's pixel limit.
    """
    try:
        with Image.open(path) as img:
            limit = Image.MAX_IMAGE_PIXELS
            if limit and img.width * img.height > limit:
                raise MapError(f'map image {path} has {img.width} x {img.height} pixels, over '
                               f'the limit of {limit} pixels (PIL.Image.MAX_IMAGE_PIXELS)')
            img.load()
            return _channels(img)
    except FileNotFoundError:
        raise MapError(f'map image not found: {path}') from None
    except Image.DecompressionBombError as exc:
        raise MapError(f'map image {path} is too large: {_one_line(exc)}') from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise MapError(f'cannot read map image {path}: {_one_line(exc)}') from None


def _channels(img: ImageFile.ImageFile) -> Tuple[FloatArray, Optional[FloatArray]]:
    mode = img.mode
    if mode in ('I;16', 'I;16B', 'I;16L', 'I'):      # 16-bit grey (PNG gives 'I')
        values = np.asarray(img, dtype=np.float64)
        return np.clip(values / 65535.0, 0.0, 1.0), None
    if mode == 'F':
        raise MapError(f'map image {os.fsdecode(img.filename)}: floating-point images are not '
                       'a nav2 map')
    pixels: Image.Image = img
    if mode == 'P':
        pixels = img.convert('RGBA' if 'transparency' in img.info else 'RGB')
    elif mode == '1':
        pixels = img.convert('L')
    elif mode not in ('L', 'LA', 'RGB', 'RGBA'):
        pixels = img.convert('RGBA' if 'A' in mode else 'RGB')
    values = np.asarray(pixels, dtype=np.float64) / 255.0
    if values.ndim == 2:
        return values, None
    if pixels.mode in ('LA', 'RGBA'):
        return values[..., :-1].mean(axis=2), values[..., -1]
    return values.mean(axis=2), None


def occupancy_values(shade: FloatArray, alpha: Optional[FloatArray], mode: str, negate: bool,
                     occupied_thresh: float, free_thresh: float) -> Int16Array:
    """
    Return nav2's OccupancyGrid values (int16 array (H, W): 0..100, -1 unknown) for a map.

    :param shade: pixel shades in 0..1 (:func:`read_shade`).
    :param alpha: alpha in 0..1 or None.
    :param mode: ``trinary``, ``scale`` or ``raw``.
    :param negate: whether dark means free (not applied in raw mode, as in nav2).
    """
    if mode == 'raw':
        value = np.rint(shade * 255.0)
        return np.where(value <= 100, value, UNKNOWN).astype(np.int16)
    if mode == 'trinary' and alpha is not None:
        shade = (shade * 3.0 + alpha) / 4.0        # alpha averaged in as a fourth channel
    occ = shade if negate else 1.0 - shade
    out = np.full(shade.shape, UNKNOWN, dtype=np.int16)
    out[occ > occupied_thresh] = 100
    out[occ < free_thresh] = 0
    if mode == 'scale':
        between = (occ >= free_thresh) & (occ <= occupied_thresh)
        span = max(occupied_thresh - free_thresh, 1e-12)
        out[between] = np.rint((occ[between] - free_thresh) / span * 100.0)
        if alpha is not None:
            out[alpha < 1.0] = UNKNOWN
    return out


def pipe_cells(values: Int16Array, mode: str, occupied_thresh: float) -> BoolArray:
    """Bool array of the pipe cells of OccupancyGrid ``values`` (see the module docstring)."""
    pipe: BoolArray = ((values >= 0) & (values > occupied_thresh * 100.0) if mode == 'raw'
                       else values == 100)
    return pipe


def _one_line(exc: BaseException) -> str:

    return ' '.join(str(exc).split()) or type(exc).__name__
