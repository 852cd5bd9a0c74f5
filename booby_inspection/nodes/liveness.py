"""The world's view of which UAV processes are alive, from their heartbeats (wall time)."""

import time


class Liveness:
    """
    Heartbeat bookkeeping of the fleet; non-blocking.

    A UAV is *quiet* when it has not been heard for ``timeout`` s while another was
    (so a world that was itself starved does not blame the fleet); it counts as
    *stale* once that suspicion has held for ``timeout / 4`` more, because heartbeats
    queued behind a long callback arrive together.

    :param n_uavs: fleet size.
    :param timeout: heartbeat timeout (wall s).

    """

    def __init__(self, n_uavs, timeout):
        self.timeout = float(timeout)
        self.last_beat = [None] * n_uavs   # wall time of each UAV's last heartbeat
        self.suspect = [None] * n_uavs     # wall time each was first found quiet
        self.t_any = None                  # wall time of the last heartbeat of anyone
        self.dead = set()                  # UAVs declared lost

    def start(self):
        """Count every UAV as heard now (the mission starts)."""
        now = time.monotonic()
        self.last_beat = [now] * len(self.last_beat)
        self.t_any = now

    def beat(self, uav):
        """Note a heartbeat of ``uav``."""
        now = time.monotonic()
        self.t_any = now
        self.last_beat[uav] = now

    def quiet_for(self, uav):
        """Wall s since ``uav`` was last heard, measured at the last heartbeat of anyone."""
        if self.t_any is None or self.last_beat[uav] is None:
            return 0.0
        return self.t_any - self.last_beat[uav]

    def reachable(self, uav):
        """Whether ``uav`` is neither lost nor quiet for a quarter of the timeout."""
        return uav not in self.dead and self.quiet_for(uav) <= self.timeout / 4

    def stale(self, uav):
        """Whether ``uav`` has been quiet for ``timeout``, and suspected for ``timeout / 4``."""
        if self.quiet_for(uav) <= self.timeout:
            self.suspect[uav] = None
            return False
        now = time.monotonic()
        if self.suspect[uav] is None:
            self.suspect[uav] = now
        return now - self.suspect[uav] >= self.timeout / 4
