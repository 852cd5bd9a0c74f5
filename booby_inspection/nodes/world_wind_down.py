"""
The world after the mission's end: the end to every reader behind, then the node ends.

A lost last message has no later one to reveal the gap, so until every UAV still in
the mission has acknowledged the end (its heartbeat's ``seq``), or 5 s passed, the
world sends it again every ``retry_period`` s on each such UAV's turn topic and on
``/booby/log`` (nodes that have ended ignore it). With ``exit_on_end`` the node ends
once that settled and metrics reported its final figures (or 30 s passed), after
waiting up to ``end_ack_timeout`` s for the readers of its last samples.
"""

SETTLE_S = 5.0          # wall s after the end the world waits for the UAVs behind at most
METRICS_S = 30.0        # wall s after the end it waits for metrics' final report at most


class WindDown:
    """
    The world's steps after the end; polled by its tick (non-blocking but for the end).

    :param world: the world node: it has ``n``, ``fanout``, ``liveness``, ``display``,
        ``metrics_final``, ``p`` (``retry_period``, ``expect_metrics``, ``exit_on_end``,
        ``end_ack_timeout``) and a logger.
    :param now: the wall (monotonic) s of the end.

    """

    def __init__(self, world, now: float) -> None:
        self.world = world
        self.t_end = self.t_repeat = now

    def step(self, now: float) -> bool:
        """
        Repeat the end where it is due; return whether the node ends now.

        Blocks only when it ends: up to ``end_ack_timeout`` s for the last samples' readers.
        """
        world = self.world
        behind = world.fanout.behind([u for u in range(world.n)
                                      if u not in world.liveness.dead])
        if now - self.t_repeat >= world.p.retry_period:
            self.t_repeat = now
            for u in behind:
                world.fanout.resend(u)
            world.fanout.repeat_last()
        settled = not behind or now - self.t_end > SETTLE_S
        expect = world.p.expect_metrics
        metrics_done = world.metrics_final or not expect or now - self.t_end > METRICS_S
        if not (world.p.exit_on_end and settled and metrics_done):
            return False
        if not world.metrics_final and expect:
            world.get_logger().warning(f'metrics did not report within {METRICS_S:g} s; ending')
        late = world.display.wait_acked(world.p.end_ack_timeout)
        if late:
            world.get_logger().warning('ending with samples not acknowledged by every '
                                       f'reader on {", ".join(late)}')
        return True
