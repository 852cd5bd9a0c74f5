"""
Warnings about maps that load but are probably not what the user meant.

A pipe layout is thin dark lines (1-2 cells wide), one or a few connected networks,
no unknown cells. An occupancy map of a building made by SLAM (a TurtleBot3 or nav2
example map) has walls and furniture as many components, thick blobs, and large
unknown (grey) areas: flown as a pipe network, every wall cell would be "pipe".
The warnings go to the ``booby_inspection.map`` logger (stderr when nothing else is
configured), each once per process.
"""

import logging
from typing import List, Set

import numpy as np

from .arrays import BoolArray

LOG = logging.getLogger('booby_inspection.map')
MAX_COMPONENTS = 20        # more 8-connected pieces than this: not one pipe network
MAX_WIDE_SHARE = 0.10      # share of pipe cells inside a 3 x 3 block of pipe
MAX_UNKNOWN_SHARE = 0.02   # share of the grid nav2 marks unknown
_warned: Set[str] = set()


def warn_once(message: str) -> None:
    """Log ``message`` as a warning unless this process already did (non-blocking)."""
    if message not in _warned:
        _warned.add(message)
        LOG.warning('warning: %s', message)


def layout_signs(occupied: BoolArray, unknown: BoolArray) -> List[str]:
    """
    Return what makes a grid look like a building's occupancy map (a list of phrases).

    :param occupied: bool (H, W), the cells read as pipe.
    :param unknown: bool (H, W), the cells nav2 marks unknown (-1).
    """
    from scipy import ndimage
    signs = []
    count = ndimage.label(occupied, structure=np.ones((3, 3), dtype=bool))[1]
    if count > MAX_COMPONENTS:
        signs.append(f'{count} separate components')
    n = int(occupied.sum())
    if n:
        wide = ndimage.binary_erosion(occupied, structure=np.ones((3, 3), dtype=bool))
        share = wide.sum() / n
        if share > MAX_WIDE_SHARE:
            signs.append(f'{100 * share:.0f} % of its occupied cells in blobs wider than 2 cells')
    share = unknown.sum() / unknown.size
    if share > MAX_UNKNOWN_SHARE:
        signs.append(f'{100 * share:.0f} % unknown cells')
    return signs


def check_layout(name: str, occupied: BoolArray, unknown: BoolArray) -> None:
    """Warn (once) when map ``name`` looks like an occupancy map rather than a pipe layout."""
    signs = layout_signs(occupied, unknown)
    if signs:
        warn_once(f'map {name} looks like an occupancy map of a building, not a pipe layout '
                  f'({", ".join(signs)}): every occupied cell is flown as pipe. Draw the pipes '
                  'as dark lines 1-2 cells wide on white (or use `booby-inspection map '
                  'generate`); see maps/README.md')
