"""OTA (opportunistic) baseline: each UAV flies to its nearest free cell anywhere."""

from ..policy import FINISH, Policy, WAIT


class OpportunisticPolicy(Policy):
    """Nearest uninspected, unreserved cell on the whole map (paper section 5.1, [58])."""

    name = 'ota'

    def decide(self, uav: int, now: float) -> int:
        """Return the free cell nearest to ``uav`` (spatial index, no scan), WAIT or FINISH."""
        world = self.ctx.world
        if world.complete:
            return FINISH
        row, col = self.ctx.fleet.grid(uav)
        cell = world.nearest_free(row, col)
        return WAIT if cell < 0 else cell
