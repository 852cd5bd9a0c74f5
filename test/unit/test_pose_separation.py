"""core.pose_separation: Crazyswarm2's ellipsoid rule over steps and time-stamped traces."""

import dataclasses

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.pose_separation import (colliding_pairs, CRAZYSWARM2_RADII,
                                                   CRAZYSWARM2_THRESHOLD, mission_rule,
                                                   segment_minimum, trace_separation)
import numpy as np
import pytest


def test_the_rule_is_crazyswarm2s_scaled_distance():
    # crazyflie_py util.check_ellipsoid_collisions: pdist(positions / radii) < 1.97
    at = {'a': (0.0, 0.0, 1.0)}
    for offset, hit in (((0.24, 0.0, 0.0), True), ((0.25, 0.0, 0.0), False),
                        ((0.0, 0.0, 0.73), True), ((0.0, 0.0, 0.74), False)):
        pos = dict(at, b=tuple(np.add(at['a'], offset)))
        assert bool(colliding_pairs(pos, pos)) is hit, offset
    assert CRAZYSWARM2_RADII == (0.125, 0.125, 0.375) and CRAZYSWARM2_THRESHOLD == 1.97


def test_a_crossing_between_two_steps_is_caught_and_parked_robots_are_not():
    # 1 m apart before, 1 m apart the other way after: they passed through each other
    before = {'a': (0.0, 0.0, 1.0), 'b': (1.0, 0.0, 1.0), 'c': (0.0, 0.0, 0.0),
              'd': (0.0, 0.0, 0.0)}
    after = {'a': (1.0, 0.0, 1.0), 'b': (0.0, 0.0, 1.0), 'c': (0.0, 0.0, 0.0),
             'd': (0.0, 0.0, 0.0)}
    pairs = colliding_pairs(before, after)
    assert [(a, b) for a, b, _ in pairs] == [('a', 'b')] and pairs[0][2] == pytest.approx(0)
    assert segment_minimum(np.array([[1.0, -1.0, 0]]), np.array([[1.0, 1.0, 0]]))[0] == 1.0


def test_trace_separation_counts_conflicts_per_pair_and_the_closest_approach():
    t = np.arange(0.0, 10.0, 0.05)
    still = (t, [(0.0, 0.0, 1.0)] * len(t))
    # b flies past a at 0.5 m, c swings through a twice
    b = (t, [(x, 0.5, 1.0) for x in np.linspace(-5, 5, len(t))])
    c = (t, [(0.1 * np.cos(0.6 * s) * 20, 0.0, 1.0) for s in t])
    ground = (t, [(0.0, 0.0, 0.0)] * len(t))           # parked under a: no conflict
    out = trace_separation({'a': still, 'b': b, 'c': c, 'g': ground})
    assert out['conflicts'] == sum(p['conflicts'] for p in out['pairs'].values())
    assert set(out['pairs']) == {'a-c'}              # b stays 0.5 m (4 radii) from c
    assert out['pairs']['a-c']['conflicts'] == 2      # cos(0.6 t) = 0 at t = 2.62, 7.85 s
    # it enters when |2 cos(0.6 t)| < 0.125 x 1.97 m
    assert out['pairs']['a-c']['first_conflict_t'] == pytest.approx(2.41, abs=0.05)
    assert out['closest_m'] == pytest.approx(0.0, abs=1e-9)
    alone = trace_separation({'a': still, 'b': b})
    assert alone['conflicts'] == 0 and alone['pairs'] == {}
    assert alone['closest_m'] == pytest.approx(0.5, abs=1e-9)
    assert alone['closest_scaled'] == pytest.approx(4.0)
    assert alone['closest_fraction'] == pytest.approx(4.0 / 1.97)
    assert trace_separation({'a': still, 'g': ground})['closest_m'] is None


def test_the_rule_is_the_missions():
    defaults = MissionConfig()
    assert mission_rule(defaults) == ((0.125, 0.125, 0.375), 1.97)     # the core's model
    cfg = dataclasses.replace(defaults, separation_radius_xy=0.2, separation_radius_z=0.5,
                              separation_threshold=1.5)
    assert mission_rule(cfg) == ((0.2, 0.2, 0.5), 1.5)
