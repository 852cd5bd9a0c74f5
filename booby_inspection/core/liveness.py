"""
Which UAVs are alive, from their heartbeats (ROS-free; wall times are passed in, s).

A UAV is *quiet* when it has not been heard for ``timeout`` s while another was (so
a ground station that was itself starved, hearing nobody, does not blame the
fleet); it counts as *stale*, i.e. lost, once that suspicion has held for
``timeout / 4`` more, because heartbeats queued behind a long callback arrive
together. It is *reachable* (worth sending the log to in the background) while
it is neither lost nor quiet for a quarter of the timeout.
"""

from typing import Iterable, List, Optional, Set


class Liveness:
    """
    Heartbeat bookkeeping of a fleet of ``n_uavs``; every call is non-blocking.

    :param n_uavs: fleet size.
    :param timeout: heartbeat timeout (s).

    """

    def __init__(self, n_uavs: int, timeout: float) -> None:
        if not timeout >= 0:
            raise ValueError(f'heartbeat timeout must be >= 0 s, got {timeout!r}')
        self.timeout = float(timeout)
        self.last_beat: List[Optional[float]] = [None] * n_uavs   # each UAV's last heartbeat
        self.suspect: List[Optional[float]] = [None] * n_uavs     # when each was found quiet
        self.t_any: Optional[float] = None          # the last heartbeat of anyone
        self.dead: Set[int] = set()                 # UAVs declared lost

    def start(self, now: float) -> None:
        """Count every UAV as heard at ``now`` (the mission starts)."""
        self.last_beat = [float(now)] * len(self.last_beat)
        self.t_any = float(now)

    def beat(self, uav: int, now: float) -> None:
        """Note a heartbeat of ``uav`` at ``now`` (it clears a suspicion of it)."""
        self.t_any = float(now)
        self.last_beat[uav] = float(now)
        self.suspect[uav] = None

    def quiet_for(self, uav: int) -> float:
        """Return the s since ``uav`` was last heard, measured at the last heartbeat of anyone."""
        last = self.last_beat[uav]
        if self.t_any is None or last is None:
            return 0.0
        return self.t_any - last

    def reachable(self, uav: int) -> bool:
        """Whether ``uav`` is neither lost nor quiet for a quarter of the timeout."""
        return uav not in self.dead and self.quiet_for(uav) <= self.timeout / 4

    def stale(self, uav: int, now: float) -> bool:
        """Whether ``uav`` has been quiet for ``timeout`` and suspected for ``timeout / 4``."""
        if self.quiet_for(uav) <= self.timeout:
            self.suspect[uav] = None
            return False
        since = self.suspect[uav]
        if since is None:
            since = self.suspect[uav] = float(now)
        return now - since >= self.timeout / 4

    def lost_now(self, uavs: Iterable[int], now: float) -> List[int]:
        """Return those of ``uavs`` not yet lost that are stale at ``now``; now they are lost."""
        lost = [u for u in uavs if u not in self.dead and self.stale(u, now)]
        self.dead.update(lost)
        return lost
