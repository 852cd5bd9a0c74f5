"""
The authoritative mission record: exactly-once inspection and cell reservations.

Every planner and the ROS ``world`` node go through this one object, so the
world rules hold the same way for all of them:

- a network cell is inspected at most once, by the UAV that reserved it;
- a cell is reserved by at most one UAV at a time (from the decision to fly there
  until the arrival), so no two UAVs ever aim at, or stand in, one cell;
- the hidden defects are only revealed by an inspection.

Listeners (objects with ``cell_taken(cell)`` and ``cell_returned(cell)``) are told
when a cell stops or starts being *free* (uninspected and unreserved), so spatial
indices elsewhere stay in step without scanning.
"""

import numpy as np

from .spatial_index import LiveCellIndex


class WorldRuleError(RuntimeError):
    """A planner broke a world rule (a bug in that planner, never user input)."""


class World:
    """
    Inspection record over the N network cells of ``pipe_map``.

    :param pipe_map: the PipeMap.
    :param defect_mask: bool array (N,), True where a hidden defect is.

    """

    def __init__(self, pipe_map, defect_mask):
        self.map = pipe_map
        n = pipe_map.n_cells
        self._defect = np.asarray(defect_mask, dtype=bool)
        if self._defect.shape != (n,):
            raise ValueError(f'defect mask must have shape ({n},), got {self._defect.shape}')
        self.inspected = np.zeros(n, dtype=bool)
        self.inspected_by = np.full(n, -1, dtype=np.int32)
        self.inspected_at = np.full(n, np.nan)
        self.reserved_by = np.full(n, -1, dtype=np.int32)
        self.n_uninspected = n
        self._listeners = []
        self._free_index = None   # built on first use: only some planners ask for it

    # -- listeners -----------------------------------------------------------
    def add_listener(self, listener):
        """Register an object told of ``cell_taken(cell)`` / ``cell_returned(cell)``."""
        self._listeners.append(listener)

    # -- queries -------------------------------------------------------------
    @property
    def n_defects(self):
        """Return the number of hidden defects."""
        return int(self._defect.sum())

    def is_free(self, cell):
        """Whether ``cell`` may be chosen as a target: uninspected and unreserved."""
        return not self.inspected[cell] and self.reserved_by[cell] < 0

    @property
    def complete(self):
        """Whether every network cell has been inspected."""
        return self.n_uninspected == 0

    @property
    def free_index(self):
        """Return the LiveCellIndex of the free cells (built on first use, then kept in step)."""
        if self._free_index is None:
            cells = self.map.cells
            live = ~self.inspected & (self.reserved_by < 0)
            self._free_index = LiveCellIndex(np.arange(self.map.n_cells), cells[:, 0],
                                             cells[:, 1], live)
            self.add_listener(_IndexListener(self._free_index))
        return self._free_index

    def nearest_free(self, row, col):
        """Return the free cell nearest to grid point (row, col) anywhere on the map, or -1."""
        return self.free_index.nearest(row, col)

    # -- rules ---------------------------------------------------------------
    def reserve(self, cell, uav):
        """Reserve ``cell`` for ``uav`` (its next target); WorldRuleError if not free."""
        if self.inspected[cell]:
            raise WorldRuleError(f'UAV {uav} chose cell {cell}, which is already inspected')
        holder = int(self.reserved_by[cell])
        if holder >= 0:
            raise WorldRuleError(f'UAV {uav} chose cell {cell}, reserved by UAV {holder}')
        self.reserved_by[cell] = uav
        for listener in self._listeners:
            listener.cell_taken(cell)

    def release(self, cell, uav):
        """Give back ``uav``'s reservation of an uninspected ``cell`` (e.g. the UAV was lost)."""
        if self.reserved_by[cell] != uav:
            raise WorldRuleError(f'UAV {uav} released cell {cell}, which it does not hold')
        self.reserved_by[cell] = -1
        if not self.inspected[cell]:
            for listener in self._listeners:
                listener.cell_returned(cell)

    def inspect(self, cell, uav, time):
        """
        Inspect ``cell`` on ``uav``'s arrival at ``time`` (s).

        The cell must be reserved by ``uav`` and not yet inspected (exactly-once).

        :returns: whether the cell holds a defect.
        """
        if self.inspected[cell]:
            raise WorldRuleError(f'cell {cell} inspected twice (first by UAV '
                                 f'{self.inspected_by[cell]}, again by UAV {uav})')
        if self.reserved_by[cell] != uav:
            raise WorldRuleError(f'UAV {uav} inspected cell {cell} without reserving it')
        self.inspected[cell] = True
        self.inspected_by[cell] = uav
        self.inspected_at[cell] = time
        self.reserved_by[cell] = -1
        self.n_uninspected -= 1
        return bool(self._defect[cell])

    def detections(self):
        """
        Return (defect cells, detection times s, detecting UAVs) for every defect.

        Detection time is NaN and detecting UAV -1 for a defect not found.
        """
        cells = np.flatnonzero(self._defect)
        return cells, self.inspected_at[cells], self.inspected_by[cells]


class _IndexListener:
    def __init__(self, index):
        self.index = index

    def cell_taken(self, cell):
        self.index.discard(cell)

    def cell_returned(self, cell):
        self.index.add(cell)
