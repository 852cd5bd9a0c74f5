"""Random baseline: each UAV flies to a uniformly random free cell anywhere."""

import numpy as np

from ..policy import FINISH, MissionContext, Policy, WAIT


class RandomPolicy(Policy):
    """
    Uniformly random uninspected, unreserved cell (paper section 5.1, [35]).

    Free cells are kept in an array with swap-remove, so a draw is O(1).
    """

    name = 'random'

    def reset(self, ctx: MissionContext) -> None:
        """Start with every cell free."""
        super().reset(ctx)
        n = ctx.map.n_cells
        self._cells = np.arange(n, dtype=np.int64)
        self._pos = np.arange(n, dtype=np.int64)
        self._size = n
        ctx.world.add_listener(self)

    def cell_taken(self, cell: int) -> None:
        """World listener: ``cell`` is no longer free."""
        i = self._pos[cell]
        if i < 0:
            return
        last = self._cells[self._size - 1]
        self._cells[i] = last
        self._pos[last] = i
        self._cells[self._size - 1] = cell
        self._pos[cell] = -1
        self._size -= 1

    def cell_returned(self, cell: int) -> None:
        """World listener: ``cell`` is free again."""
        if self._pos[cell] >= 0:
            return
        self._cells[self._size] = cell
        self._pos[cell] = self._size
        self._size += 1

    def decide(self, uav: int, now: float) -> int:
        """Return a uniformly random free cell, WAIT or FINISH."""
        if self.ctx.world.complete:
            return FINISH
        if self._size == 0:
            return WAIT
        return int(self._cells[self.ctx.rng.integers(self._size)])
