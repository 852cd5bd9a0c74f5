"""The separation model: ellipsoid conflicts, exact distances, pads, the flown check."""

from booby_inspection.core.airspace import Airspace
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.pads import check_pads, layout_pads
from booby_inspection.core.separation import (closest_approach, segment_distances,
                                              SeparationModel)
from booby_inspection.core.separation_check import separation_summary, Track
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

coords = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coords, coords, coords)


def _sampled_segments(a0, a1, b0, b1, n=401):
    s = np.linspace(0.0, 1.0, n)
    pa = np.asarray(a0) + (np.asarray(a1) - np.asarray(a0)) * s[:, None]
    pb = np.asarray(b0) + (np.asarray(b1) - np.asarray(b0)) * s[:, None]
    return np.sqrt(((pa[:, None] - pb[None]) ** 2).sum(axis=2)).min()


@settings(max_examples=200, deadline=None)
@given(a0=point, a1=point, b0=point, b1=point)
def test_segment_distance_matches_a_sampled_reference(a0, a1, b0, b1):
    exact = float(segment_distances(a0, a1, b0, b1))
    sampled = _sampled_segments(a0, a1, b0, b1)
    step = (np.linalg.norm(np.subtract(a1, a0)) + np.linalg.norm(np.subtract(b1, b0))) / 400
    assert exact <= sampled + 1e-6    # never more than a sampled pair (segments < 1e-6 m: points)
    assert exact >= sampled - step - 1e-9        # and the sampling is within one step


def test_segment_distance_degenerate_cases():
    assert float(segment_distances([0, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0])) == 1.0
    assert float(segment_distances([0, 0, 0], [2, 0, 0], [1, 1, 0], [1, 1, 0])) == 1.0
    assert float(segment_distances([1, 1, 0], [1, 1, 0], [0, 0, 0], [2, 0, 0])) == 1.0
    assert float(segment_distances([0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0])) == 1.0
    assert float(segment_distances([0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0])) == 1.0


@settings(max_examples=200, deadline=None)
@given(p0=point, p1=point, q0=point, q1=point)
def test_closest_approach_of_two_linear_motions_matches_sampling(p0, p1, q0, q1):
    d, s = closest_approach(p0, p1, q0, q1)
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    gap = (np.asarray(p0) + (np.subtract(p1, p0)) * t) - (np.asarray(q0)
                                                          + np.subtract(q1, q0) * t)
    sampled = np.sqrt((gap ** 2).sum(axis=1))
    rel = np.linalg.norm(np.subtract(p1, p0) - np.subtract(q1, q0)) / 2000
    assert float(d) <= sampled.min() + 1e-9
    assert float(d) >= sampled.min() - rel - 1e-9
    assert 0.0 <= float(s) <= 1.0


def test_defaults_are_crazyswarm2s_ellipsoid_check():
    m = SeparationModel()
    # crazyflie_py util.check_ellipsoid_collisions: scaled distance < 1.97, radii 0.125/0.375
    assert (m.radius_xy, m.radius_z, m.threshold) == (0.125, 0.125 * 3, 1.97)
    assert m.clearance_xy == pytest.approx(0.24625)
    inside = np.linalg.norm(m.scale([0.24, 0.0, 0.0])) < m.threshold
    outside = np.linalg.norm(m.scale([0.25, 0.0, 0.0])) < m.threshold
    above_in = np.linalg.norm(m.scale([0.0, 0.0, 0.73])) < m.threshold
    above_out = np.linalg.norm(m.scale([0.0, 0.0, 0.74])) < m.threshold
    assert inside and not outside and above_in and not above_out
    assert m.layer_gap == pytest.approx(0.74) and m.layers == 3   # 1.0, 1.74, 2.48 <= 2.5


def test_airspace_limits_are_checked():
    with pytest.raises(ConfigError):
        SeparationModel(altitude=3.0, ceiling=2.5)
    with pytest.raises(ConfigError):
        SeparationModel(pad_spacing=0.1)
    with pytest.raises(ConfigError, match='crossing layer'):
        SeparationModel(ceiling=1.2)          # one layer: a hover on a leg's line blocks it
    assert SeparationModel(ceiling=1.2, enabled=False).layers == 1
    assert SeparationModel(ceiling=1.8).layers == 2


def test_pads_are_apart_and_off_the_cells():
    cells = np.array([[x * 0.5 + 0.25, 0.25] for x in range(-10, 10)])
    pads = layout_pads((0.25, 0.25), 12, 0.5, cells, 0.24625)
    assert len(pads) == 12
    check_pads(pads, 0.24625, cells)            # raises if two are too close
    with pytest.raises(ConfigError, match='apart'):
        check_pads(np.zeros((2, 2)), 0.24625)   # crazyflies.yaml's all-zero positions
    with pytest.raises(ConfigError, match='network cell'):
        check_pads(cells[:1], 0.24625, cells)


def _track(*legs):
    tr = Track()
    for t0, path, home in legs:
        length = np.linalg.norm(np.diff(np.asarray(path, float), axis=0), axis=1).sum()
        tr.leg(t0, path, 1.0, t0 + length, home)
    return tr


def test_flown_check_finds_a_crossing_and_not_a_staggered_one():
    m = SeparationModel()
    a = _track((0.0, [(-2, 0, 1), (2, 0, 1)], True))
    b = _track((0.0, [(0, -2, 1), (0, 2, 1)], True))
    hit = separation_summary([a, b], m)
    assert hit['conflicts'] == 1 and hit['closest_m'] == pytest.approx(0.0, abs=1e-9)
    assert hit['pairs'][0]['time'] == pytest.approx(2.0)
    late = _track((3.0, [(0, -2, 1), (0, 2, 1)], True))
    ok = separation_summary([a, late], m)
    assert ok['conflicts'] == 0 and ok['closest_fraction'] > 1.0
    assert ok['closest_m'] == pytest.approx(1.5 * np.sqrt(2.0), rel=1e-9)   # both up in 3..4 s


def test_a_lost_uav_is_not_checked_after_its_loss():
    m = SeparationModel()
    a = _track((0.0, [(-2, 0, 1), (2, 0, 1)], True))
    a.stop(1.0)                                  # lost 1 m before the crossing
    b = _track((0.0, [(0, -2, 1), (0, 2, 1)], True))
    assert separation_summary([a, b], m)['conflicts'] == 0


def test_airspace_holds_or_lifts_a_crossing_leg():
    m = SeparationModel()
    air = Airspace(m, 2)
    path, leave = air.plan(0, [(-5, 0), (5, 0)], 0.0, 1.0)
    assert leave == 0.0 and path[:, 2].max() == pytest.approx(m.altitude)
    air.commit(0, path, 0.0, leave, 1.0)
    cross, when = air.plan(1, [(0, -5), (0, 5)], 0.0, 1.0)
    flown = [(when, cross, False)]
    mine = _track((0.0, path, False))
    other = _track(*flown)
    assert separation_summary([mine, other], m)['conflicts'] == 0
    two = Airspace(SeparationModel(ceiling=1.8), 3)           # two layers, both taken
    two.commit(0, two.path([(-5, 0), (5, 0)], 0), 0.0, 0.0, 1.0)
    two.commit(2, two.path([(-5, 1.0), (5, -1.0)], 1), 0.0, 0.0, 1.0)
    crossing, wait = two.plan(1, [(0, -5), (0, 5)], 0.0, 1.0)
    assert wait > 0.0                                         # it must wait for them
    flown = [_track((0.0, two.path([(-5, 0), (5, 0)], 0), False)),
             _track((0.0, two.path([(-5, 1.0), (5, -1.0)], 1), False)),
             _track((wait, crossing, False))]
    assert separation_summary(flown, SeparationModel())['conflicts'] == 0


@settings(max_examples=25, deadline=None)
@given(spacing=st.floats(0.28, 0.7), seed=st.integers(0, 50))
def test_laid_out_pads_pass_the_engines_own_pad_check(spacing, seed):
    # mission_pads lays pads out with the clearance the engine then checks (the planned
    # one, margin included), so a layout is never refused by its own check
    import dataclasses
    from booby_inspection.core.config import MissionConfig
    from booby_inspection.core.pads import mission_pads
    from booby_inspection.core.separation import SeparationModel
    from maps_for_tests import line_map
    pipe_map, depot = line_map(seed)[:2]
    cfg = dataclasses.replace(MissionConfig(), pad_spacing=spacing)
    depot_xy = pipe_map.cell_to_xy(*depot)
    pads = mission_pads(pipe_map, depot_xy, 8, cfg)
    check_pads(pads, SeparationModel.from_config(cfg).planned().clearance_xy, pipe_map.xy)
