"""
One pad per robot: where each UAV takes off, swaps its battery and lands (ROS-free).

A simulated fleet gets pads laid out around the depot cell on a square grid of
``pad_spacing`` m, offset by half a spacing from the depot's centre (with the default
0.5 m on a 0.5 m map every pad lies between network cells, 0.35 m from the nearest
centre), nearest to the depot first (ties by angle from +x, counter-clockwise). A fleet
file gives them instead: each robot's ``initial_position`` in crazyflies.yaml
(:func:`fleet_pads`). Every pad must be at least the horizontal clearance of the
:class:`~.separation.SeparationModel` from every other pad and every network cell
centre (:func:`check_pads`), so a UAV on its pad or climbing from it never conflicts
with one hovering at a cell or at its own pad. Units: m.
"""

import math
from typing import List, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .errors import ConfigError


def layout_pads(depot_xy: ArrayLike, n_uavs: int, spacing: float,
                cell_xy: Optional[np.ndarray] = None, clearance: float = 0.0) -> np.ndarray:
    """
    Return (U, 2) pad positions (m) around ``depot_xy``, nearest first (see the module).

    Grid points closer than ``clearance`` to a network cell centre (``cell_xy``) are
    skipped. Non-blocking; O(U log U) plus a nearest-cell query.
    """
    depot = np.asarray(depot_xy, dtype=float).reshape(2)
    n = int(n_uavs)
    if spacing <= 0:
        return np.tile(depot, (n, 1))       # the paper's model: every UAV at the depot
    ring = int(math.ceil(math.sqrt(n))) + 2
    while True:
        k = np.arange(-ring, ring) + 0.5
        gx, gy = np.meshgrid(k, k)
        offsets = np.stack([gx.ravel(), gy.ravel()], axis=1) * float(spacing)
        if cell_xy is not None and len(cell_xy) and clearance > 0:
            near, _ = _nearest(depot + offsets, cell_xy, clearance)
            offsets = offsets[near >= clearance]
        if len(offsets) >= n:
            break
        ring *= 2
    angle = np.mod(np.arctan2(offsets[:, 1], offsets[:, 0]), 2.0 * math.pi)
    radius = np.round(np.hypot(offsets[:, 0], offsets[:, 1]), 9)
    order = np.lexsort((angle, radius))
    return depot + offsets[order[:n]]


def mission_pads(pipe_map, depot_xy: ArrayLike, n_uavs: int, config) -> np.ndarray:
    """Return the simulated fleet's (U, 2) pads (m) of a MissionConfig (:func:`layout_pads`)."""
    from .separation import SeparationModel
    sep = SeparationModel.from_config(config)
    return layout_pads(depot_xy, n_uavs, sep.pad_spacing, pipe_map.xy,
                       sep.planned().clearance_xy)  # the clearance check_pads asks for


def check_pads(pads: np.ndarray, clearance: float, cell_xy: Optional[np.ndarray] = None,
               names: Optional[Sequence[str]] = None) -> None:
    """
    Raise ConfigError unless every pad is ``clearance`` m from the others and the cells.

    :param pads: (U, 2) positions (m).
    :param names: the robots' names, for the message.
    """
    pads = np.asarray(pads, dtype=float).reshape(-1, 2)
    names = list(names) if names else [f'cf{i + 1}' for i in range(len(pads))]
    for i in range(len(pads)):
        gap = np.hypot(*(pads[i + 1:] - pads[i]).T)
        if gap.size and gap.min() < clearance:
            j = i + 1 + int(gap.argmin())
            raise ConfigError(f'pads of {names[i]} and {names[j]} are {gap.min():.3f} m apart, '
                              f'closer than the separation clearance {clearance:.3f} m')
    if cell_xy is not None and len(cell_xy):
        near, idx = _nearest(pads, cell_xy, clearance)
        bad = np.flatnonzero(near < clearance)
        if bad.size:
            i = int(bad[0])
            raise ConfigError(f'pad of {names[i]} at ({pads[i][0]:.3f}, {pads[i][1]:.3f}) m is '
                              f'{near[i]:.3f} m from network cell {int(idx[i])}, closer than the '
                              f'separation clearance {clearance:.3f} m')


def _nearest(points, cell_xy, within):
    """
    Return the distance (m) to, and the index of, the nearest cell of each point.

    Only cells closer than ``within`` count (farther: inf, -1). numpy only (a uav process
    loads no scipy); O(points x the cells in their bounding box).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    cells = np.asarray(cell_xy, dtype=float).reshape(-1, 2)
    lo, hi = points.min(axis=0) - within, points.max(axis=0) + within
    idx = np.flatnonzero(np.all((cells >= lo) & (cells <= hi), axis=1))
    if not idx.size:
        return np.full(len(points), np.inf), np.full(len(points), -1)
    d = np.hypot(*(points[:, None, :] - cells[idx][None]).transpose(2, 0, 1))
    k = d.argmin(axis=1)
    best = d[np.arange(len(points)), k]
    return np.where(best < within, best, np.inf), np.where(best < within, idx[k], -1)


def fleet_pads(path: str, names: Sequence[str]) -> np.ndarray:
    """
    Return the (U, 2) pads of ``names`` from a crazyflies.yaml's ``initial_position`` (m).

    Blocks on file I/O. :raises ConfigError: a robot without a 2- or 3-number position.
    """
    from .yaml_file import read_yaml
    doc = read_yaml(path, ConfigError, 'fleet file') or {}
    robots = doc.get('robots') if isinstance(doc, dict) else None
    out: List[List[float]] = []
    for name in names:
        spec = robots.get(name) if isinstance(robots, dict) else None
        pos = spec.get('initial_position') if isinstance(spec, dict) else None
        try:
            if len(pos) not in (2, 3):
                raise TypeError
            out.append([float(pos[0]), float(pos[1])])
        except (TypeError, ValueError):
            raise ConfigError(f'fleet file {path}: robot {name} needs initial_position: '
                              '[x, y, z] (m, its pad)') from None
    return np.asarray(out, dtype=float).reshape(-1, 2)
