"""
A node's latched start-up samples, published again until the mission has started.

A latched topic (reliable, transient local) keeps each writer's last sample for late
readers, but a reader's history is one queue for all writers: a foreign writer that
floods ``/booby/zones`` or ``/booby/ready`` can push the owner's sample out of it
before it is taken, and nothing would send it again. The owner therefore publishes
its samples again every ``period`` s until :meth:`LatchedSamples.stop` (called when
the node sees the mission's log begin): a flood delays the start by at most a period
after it ends, it cannot stop it.
"""

from .runtime import steady_clock

PERIOD = 1.0    # s between two publications of the same samples


class LatchedSamples:
    """
    The latched samples a node owns; non-blocking.

    :param node: the node (for its timer).
    :param period: s between publications (steady clock).

    """

    def __init__(self, node, period: float = PERIOD):
        self.node = node
        self.samples = {}           # publisher -> its last message
        self.timer = node.create_timer(float(period), self.again, clock=steady_clock())

    def publish(self, publisher, msg) -> None:
        """Publish ``msg`` now and again every period until :meth:`stop`."""
        publisher.publish(msg)
        if self.timer is not None:
            self.samples[publisher] = msg

    def again(self) -> None:
        """Steady timer: publish every sample again."""
        for publisher, msg in self.samples.items():
            publisher.publish(msg)

    def stop(self) -> None:
        """Stop publishing again: the mission has started (idempotent)."""
        if self.timer is not None:
            self.node.destroy_timer(self.timer)
            self.timer = None
            self.samples = {}
