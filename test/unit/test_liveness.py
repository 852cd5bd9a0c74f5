"""The heartbeat rule that decides which UAVs are lost (plain pytest, explicit wall times)."""

from booby_inspection.core.liveness import Liveness
import pytest


def test_a_quiet_uav_is_lost_only_after_the_suspicion_held_a_quarter_timeout():
    live = Liveness(2, timeout=2.0)
    live.start(0.0)
    live.beat(0, 2.5)                 # UAV 1 not heard since 0, UAV 0 heard at 2.5
    assert live.quiet_for(1) == 2.5
    assert not live.stale(1, 2.5)     # suspected now...
    assert not live.stale(1, 2.9)
    assert live.stale(1, 3.0)         # ... and still quiet 0.5 s (timeout / 4) later
    assert not live.stale(0, 3.0)


def test_a_world_that_heard_nobody_blames_nobody():
    live = Liveness(3, timeout=1.0)
    live.start(0.0)
    # nobody heard for 10 s: the world itself was starved, every heartbeat queued
    assert not any(live.stale(u, 10.0) for u in range(3))


def test_a_heartbeat_clears_the_suspicion():
    live = Liveness(2, timeout=1.0)
    live.start(0.0)
    live.beat(0, 1.5)
    assert not live.stale(1, 1.5)     # suspected at 1.5
    live.beat(1, 1.6)                 # heard again
    live.beat(0, 3.0)
    assert not live.stale(1, 3.0)     # quiet 1.4 s again: a fresh suspicion, not 1.5's
    assert not live.stale(1, 3.2)
    assert live.stale(1, 3.25)


def test_reachable_means_neither_lost_nor_quiet_for_a_quarter_timeout():
    live = Liveness(2, timeout=2.0)
    live.start(0.0)
    live.beat(0, 0.6)
    assert live.reachable(0) and not live.reachable(1)     # 0.6 s > 2.0 / 4
    live.dead.add(0)
    assert not live.reachable(0)


def test_a_negative_timeout_is_refused():
    with pytest.raises(ValueError, match='heartbeat timeout'):
        Liveness(1, -1.0)
