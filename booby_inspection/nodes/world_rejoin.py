"""
A restarted world waits for its fleet before the mission goes on (non-blocking).

A world restored from its journal (:mod:`.world_journal`) does not go on at once: the
UAVs still flying must be *back* first: heard (a heartbeat), reading their turn topic,
and ready with central_control's zone table (a fresh uav node has built its replica).
It goes on once every one is back, or 3 heartbeat timeouts (at least 10 s) after the
first one was (the others are taken for dead: the heartbeat rule finds them), or
``start_timeout`` s after it began to wait.
"""

import time


class FleetRejoin:
    """
    Whether a restarted world may go on; polled by the world's tick.

    :param world: the world node: it has ``names``, ``n``, ``engine``, ``gate``,
        ``liveness``, ``fanout``, ``journal`` (its ``pending`` losses), ``p``
        (``heartbeat_timeout``, ``start_timeout``) and a logger.

    """

    def __init__(self, world) -> None:
        self.world = world
        self.since = time.monotonic()       # wall s it began to wait for the fleet
        self.t_first_back = None            # ... and when the first UAV was back

    def back(self, uav: int) -> bool:
        """Whether ``uav`` is back: heard, reading its turn topic, ready with the zones."""
        world = self.world
        ready = world.gate.ready.get(world.names[uav]) or {}
        return (world.gate.zones is not None and world.gate.matches(ready)
                and world.liveness.last_beat[uav] is not None
                and world.fanout.turn_pubs[uav].get_subscription_count() >= 1)

    def poll(self, now: float) -> bool:
        """Whether the mission goes on at ``now`` (monotonic s); warns of UAVs not back."""
        world = self.world
        gone = {u for _, _, u in world.journal.pending}    # found dead before the restart
        live = [u for u in range(world.n) if world.engine.alive[u]
                and not world.engine.done[u] and u not in gone]
        n_back = sum(self.back(u) for u in live)
        if n_back and self.t_first_back is None:
            self.t_first_back = now
        grace = max(10.0, 3 * world.p.heartbeat_timeout)
        waited = self.t_first_back is not None and now - self.t_first_back > grace
        late = now - self.since > world.p.start_timeout
        if n_back < len(live) and not (waited or late):
            return False
        if n_back < len(live):
            world.get_logger().warning(f'{len(live) - n_back} UAVs are not back; going on '
                                       '(the heartbeat rule finds them)')
        return True
