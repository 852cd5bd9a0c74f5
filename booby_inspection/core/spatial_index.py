"""
Nearest *live* cell queries over a changing set of grid cells.

A count pyramid (a complete quadtree stored level by level): level 0 marks each
live cell, level k counts the live cells in each 2^k × 2^k block. Removing or
re-adding a cell updates one counter per level (O(log S)); a nearest query is a
best-first branch-and-bound descent that skips empty blocks, so it costs about
O(log S) block visits plus the blocks at the answer's distance, never a scan of
the whole set. Distances are Euclidean in cell units; the answer is exact and
ties are broken deterministically (by the order of the search, not at random).
"""

from array import array
import heapq
from typing import Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike


class LiveCellIndex:
    """
    The live subset of a fixed set of cells, with nearest-live-cell queries.

    :param ids: int array (M,) of the cells' ids (e.g. network indices).
    :param rows: int array (M,) grid rows of those cells.
    :param cols: int array (M,) grid columns of those cells.
    :param live: optional bool array (M,); all live by default.

    """

    def __init__(self, ids: ArrayLike, rows: ArrayLike, cols: ArrayLike,
                 live: Optional[ArrayLike] = None) -> None:
        ids = np.asarray(ids, dtype=np.int64)
        rows = np.asarray(rows, dtype=np.int64)
        cols = np.asarray(cols, dtype=np.int64)
        self._row0 = int(rows.min()) if rows.size else 0
        self._col0 = int(cols.min()) if cols.size else 0
        r = rows - self._row0
        c = cols - self._col0
        extent = int(max(r.max(initial=0), c.max(initial=0))) + 1
        self._levels = max(0, int(np.ceil(np.log2(extent))))
        side = 1 << self._levels
        self._side = side
        id_at = np.full(side * side, -1, dtype=np.int64)
        flat = r * side + c
        id_at[flat] = ids
        self._id_at: List[int] = id_at.tolist()
        self._where: Dict[int, int] = dict(zip(ids.tolist(), flat.tolist()))   # id -> position
        alive = np.ones(ids.size, dtype=bool) if live is None else np.asarray(live, dtype=bool)
        grid = np.zeros((side, side), dtype=np.int64)
        grid.reshape(-1)[flat[alive]] = 1
        self._counts: List['array[int]'] = []
        for _ in range(self._levels + 1):
            self._counts.append(array('i', grid.reshape(-1).tolist()))
            if grid.shape[0] > 1:
                grid = grid.reshape(grid.shape[0] // 2, 2, grid.shape[1] // 2, 2).sum(axis=(1, 3))
        self._size = int(alive.sum())

    def __len__(self) -> int:
        """Return the number of live cells."""
        return self._size

    def __contains__(self, cell_id: int) -> bool:
        """Whether ``cell_id`` is live."""
        pos = self._where.get(cell_id)

        return pos is not None and self._counts[0][pos] == 1

    def _update(self, cell_id: int, delta: int) -> None:
        pos = self._where[cell_id]
        side = self._side
        r, c = divmod(pos, side)
        for k, counts in enumerate(self._counts):
            counts[(r >> k) * (side >> k) + (c >> k)] += delta
        self._size += delta

    def discard(self, cell_id: int) -> None:
        """Make ``cell_id`` not live (no-op if it is not live or unknown)."""
        if cell_id in self:
            self._update(cell_id, -1)

    def add(self, cell_id: int) -> None:
        """Make ``cell_id`` live again (it must be one of the index's cells)."""
        if cell_id not in self._where:
            raise KeyError(f'cell {cell_id} is not part of this index')
        if cell_id not in self:
            self._update(cell_id, +1)

    def nearest(self, row: int, col: int) -> int:
        """Id of the live cell nearest to grid point (row, col), or -1 when none is live."""
        if self._size <= 0:
            return -1
        r = row - self._row0
        c = col - self._col0
        top = self._levels
        heap: List[Tuple[float, int, int, int]] = [(0.0, top, 0, 0)]

        counts = self._counts
        side = self._side
        while heap:
            _, k, i, j = heapq.heappop(heap)
            if counts[k][i * (side >> k) + j] == 0:
                continue
            if k == 0:
                return self._id_at[i * side + j]
            k1 = k - 1
            span = 1 << k1
            width = side >> k1
            child_counts = counts[k1]
            for ci in (2 * i, 2 * i + 1):
                lo_r = ci * span
                dr = lo_r - r if r < lo_r else (
                    r - (lo_r + span - 1) if r > lo_r + span - 1 else 0)
                for cj in (2 * j, 2 * j + 1):
                    if child_counts[ci * width + cj] == 0:
                        continue
                    lo_c = cj * span
                    if c < lo_c:
                        dc = lo_c - c
                    elif c > lo_c + span - 1:
                        dc = c - (lo_c + span - 1)
                    else:
                        dc = 0
                    heapq.heappush(heap, (float(dr * dr + dc * dc), k1, ci, cj))
        return -1
