"""
The pipe-network map: an occupancy grid whose occupied cells hold pipe.

Grid convention (same as a nav2 map image): ``grid[row, col]`` with row 0 at the
*top* of the image. Metric coordinates follow the map frame of nav2/ROS: the
``origin`` (m) is the lower-left corner of the lower-left cell, x grows with the
column and y grows *upwards* (with decreasing row). Cell centres are used for all
distances. Network cells are numbered 0..N-1 in row-major order.
"""

from dataclasses import dataclass, field
from typing import Any, Optional, Sequence, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .arrays import BoolArray, FloatArray, Int32Array
from .errors import MapError

if TYPE_CHECKING:       # annotations only: scipy is imported where it is used
    from scipy.spatial import cKDTree

# 4-neighbour directions in a fixed order (N, E, S, W) as (d_row, d_col); the
# index in this tuple is the "heading" used by the planner's default mode.
DIRS4 = ((-1, 0), (0, 1), (1, 0), (0, -1))
DIRS8 = DIRS4 + ((-1, 1), (1, 1), (1, -1), (-1, -1))


@dataclass
class PipeMap:
    """
    A pipe network on a square-cell grid.

    :ivar occupied: bool array (H, W); True where a cell holds pipe.
    :ivar resolution: cell edge length (m).
    :ivar origin: (x, y, yaw) of the lower-left corner of the grid (m, m, rad).
    :ivar name: a label for reports.

    """

    occupied: BoolArray
    resolution: float = 0.5
    origin: Tuple[float, ...] = (0.0, 0.0, 0.0)
    name: str = 'map'
    _tree: Optional['cKDTree'] = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupied, dtype=bool)
        if occ.ndim != 2 or occ.shape[0] == 0 or occ.shape[1] == 0:
            raise MapError(f'map grid must be a non-empty 2-D array, got shape {occ.shape}')
        if not np.isfinite(self.resolution) or self.resolution <= 0:
            raise MapError(f'map resolution must be a positive number of metres, '
                           f'got {self.resolution!r}')
        self.occupied = occ
        self.resolution = float(self.resolution)
        self.origin = tuple(float(v) for v in (list(self.origin) + [0.0, 0.0, 0.0])[:3])
        rows, cols = np.nonzero(occ)
        if rows.size == 0:
            raise MapError(f'map {self.name!r} has no network cells (no occupied pixels)')
        self.cells: Int32Array = np.stack([rows, cols], axis=1).astype(np.int32)
        self.index_of: Int32Array = np.full(occ.shape, -1, dtype=np.int32)
        self.index_of[rows, cols] = np.arange(rows.size, dtype=np.int32)
        self.xy: FloatArray = self.cell_to_xy(rows, cols)
        self.neighbours4 = self._neighbour_table(DIRS4)
        self.neighbours8 = self._neighbour_table(DIRS8)

    # -- sizes ---------------------------------------------------------------
    @property
    def shape(self) -> Tuple[int, ...]:
        """(H, W): grid rows and columns."""
        return self.occupied.shape

    @property
    def n_cells(self) -> int:
        """Return the number of network cells N."""
        return int(self.cells.shape[0])

    # -- coordinates ---------------------------------------------------------
    def cell_to_xy(self, row: ArrayLike, col: ArrayLike) -> FloatArray:
        """Metric centre (m) of grid cell(s) ``(row, col)``; arrays broadcast, shape (..., 2)."""
        row = np.asarray(row, dtype=float)
        col = np.asarray(col, dtype=float)
        height = self.occupied.shape[0]
        x = self.origin[0] + (col + 0.5) * self.resolution
        y = self.origin[1] + (height - 1 - row + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def xy_to_cell(self, x: float, y: float) -> Tuple[int, int]:
        """Grid ``(row, col)`` containing metric point (x, y) in m (may lie off the grid)."""
        height = self.occupied.shape[0]
        col = int(np.floor((x - self.origin[0]) / self.resolution))
        row = height - 1 - int(np.floor((y - self.origin[1]) / self.resolution))
        return row, col

    def on_grid(self, row: int, col: int) -> bool:
        """Whether ``(row, col)`` lies on the grid."""
        height, width = self.occupied.shape
        return bool(0 <= row < height and 0 <= col < width)

    def distance(self, i: int, j: int) -> float:
        """Return the straight-line distance in m between network cells ``i`` and ``j``."""
        d = self.xy[i] - self.xy[j]
        return float(np.hypot(d[0], d[1]))

    # -- topology ------------------------------------------------------------
    def _neighbour_table(self, dirs: Sequence[Tuple[int, int]]) -> Int32Array:
        height, width = self.occupied.shape
        table = np.full((self.n_cells, len(dirs)), -1, dtype=np.int32)
        rows, cols = self.cells[:, 0], self.cells[:, 1]
        for k, (dr, dc) in enumerate(dirs):
            r, c = rows + dr, cols + dc
            ok = (r >= 0) & (r < height) & (c >= 0) & (c < width)
            table[ok, k] = self.index_of[r[ok], c[ok]]
        return table

    def components(self) -> Tuple[int, Int32Array]:
        """
        Label the connected components of the network (8-connectivity).

        :returns: (count, labels): labels is an int array (N,) with values 0..count-1.

        """
        from scipy import ndimage      # here: a uav process never needs scipy (~0.4 s import)
        labels, count = ndimage.label(self.occupied, structure=np.ones((3, 3), dtype=int))
        per_cell = labels[self.cells[:, 0], self.cells[:, 1]] - 1
        return int(count), per_cell.astype(np.int32)

    def bounding_box(self) -> Tuple[int, int, int, int]:
        """(row_min, col_min, row_max, col_max) of the network cells, inclusive."""
        lo = self.cells.min(axis=0)
        hi = self.cells.max(axis=0)
        return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])

    # -- queries -------------------------------------------------------------
    @property
    def tree(self) -> 'cKDTree':
        """Return a k-d tree over the network cells' metric centres in m (built on first use)."""
        if self._tree is None:
            from scipy.spatial import cKDTree
            self._tree = cKDTree(self.xy)
        return self._tree

    def nearest_cell(self, x: float, y: float) -> int:
        """Index of the network cell nearest to metric point (x, y) in m."""
        _, idx = self.tree.query([x, y])
        return int(idx)

    def cell_index(self, row: int, col: int) -> int:
        """Network index of grid cell ``(row, col)``, or -1 when it holds no pipe / is off-grid."""
        if not self.on_grid(row, col):
            return -1
        return int(self.index_of[row, col])


def check_depot(pipe_map: PipeMap, depot: Any) -> Tuple[int, int]:
    """
    Validate a depot grid cell ``(row, col)``; returns it as a tuple of ints.

    :raises MapError: if it is not two integers or lies off the grid.

    """
    try:
        row, col = (int(v) for v in depot)
    except (TypeError, ValueError):
        raise MapError(f'depot must be a grid cell [row, col], got {depot!r}') from None
    if not pipe_map.on_grid(row, col):
        height, width = pipe_map.shape
        raise MapError(f'depot ({row}, {col}) is off the {height} x {width} grid of map '
                       f'{pipe_map.name!r} (rows 0..{height - 1}, cols 0..{width - 1})')
    return row, col


def farthest_cell(pipe_map: PipeMap, depot: Sequence[int]) -> Tuple[int, float]:
    """(index, distance in m) of the network cell farthest in a straight line from the depot."""
    row, col = check_depot(pipe_map, depot)
    d = np.hypot(*(pipe_map.xy - pipe_map.cell_to_xy(row, col)).T)
    i = int(np.argmax(d))
    return i, float(d[i])


def check_reachable(pipe_map: PipeMap, depot: Sequence[int], max_range_m: float) -> float:
    """
    Check every network cell lies within ``max_range_m`` (m, straight line) of the depot.

    ``max_range_m`` is the one-way range: half the distance a full battery flies
    (battery J / energy rate J/s * speed m/s / 2).

    :returns: the largest depot-to-cell distance (m).

    :raises MapError: for a depot off the grid, or naming the farthest cell when out of range.

    """
    i, dist = farthest_cell(pipe_map, depot)
    if dist > max_range_m:
        row, col = (int(v) for v in pipe_map.cells[i])
        raise MapError(f'network cell ({row}, {col}) is {dist:.1f} m from depot '
                       f'{tuple(int(v) for v in depot)}, beyond the {max_range_m:.1f} m a full '
                       f'battery can reach and return from')
    return dist
