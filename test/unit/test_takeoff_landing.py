"""Take-off, landing and the tracking margin in the plan (core/separation.py, airspace.py)."""

from booby_inspection.core.airspace import Airspace
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.engine import MissionEngine
from booby_inspection.core.separation import SeparationModel
from booby_inspection.core.separation_check import separation_summary, Track
from maps_for_tests import line_map
import numpy as np
import pytest

MODEL = SeparationModel(takeoff_s=2.0, climb_speed=1.0, margin=0.03)


def test_one_clock_times_take_offs_climbs_and_cruise():
    path = [(0, 0, 0.0), (0, 0, 1.0), (0, 0, 1.77), (3, 0, 1.77), (3, 0, 1.0), (3, 0, 0.0)]
    t = MODEL.times(path, 4.0)        # take-off 2 s, climb at 1 m/s, cruise at 4 m/s, landing
    assert np.allclose(np.diff(t), [2.0, 0.77, 0.75, 0.77, 2.0])
    assert MODEL.extra_s(path, 4.0) == pytest.approx(t[-1] - (3.0 + 2 * 1.77) / 4.0)
    flat = np.array([(0, 0, 1.0), (0.3, 0.4, 1.0), (1.3, 0.4, 1.0)])
    steps = np.linalg.norm(np.diff(flat, axis=0), axis=1)
    assert np.array_equal(MODEL.times(flat, 3.0),            # bit for bit, as before
                          np.concatenate([[0.0], np.cumsum(steps)]) / 3.0)
    assert MODEL.extra_s(flat, 3.0) == 0.0
    # a take-off lasts at least its height over the climb speed
    assert SeparationModel(takeoff_s=0.5, climb_speed=0.25).column_s() == pytest.approx(4.0)


def test_the_plan_keeps_the_margin_the_flown_check_the_ellipsoid():
    planned = MODEL.planned()
    assert planned.clearance_xy == pytest.approx(0.24625 + 0.03)
    assert planned.layer_gap == pytest.approx(0.77)      # 0.739 + 0.03, up to the cm
    assert MODEL.layer_gap == pytest.approx(0.74)
    assert Airspace(MODEL, 2).model.layer_gap == pytest.approx(0.77)


def test_a_leg_from_the_pad_takes_off_and_the_flight_home_lands():
    pipe_map, depot = line_map(3)
    cfg = MissionConfig(uavs=2, takeoff_duration=2.0, climb_speed=1.0)
    engine = MissionEngine(pipe_map, depot, [0], cfg)
    step = engine.step()
    leg = engine.decide(step.uav, 5)
    pad = engine.pad_xy[step.uav]
    assert leg.path[0] == pytest.approx((*pad, 0.0))          # on the floor at its pad
    assert leg.path[1] == pytest.approx((*pad, 1.0))          # up the column
    horizontal = float(np.hypot(*(np.asarray(leg.path[-1][:2]) - pad)))
    climbs = sum(abs(b[2] - a[2]) for a, b in zip(leg.path[1:], leg.path[2:]))
    assert leg.t_arrive - leg.t_depart == pytest.approx(2.0 + (horizontal + climbs) / cfg.speed)


def test_a_neighbour_waits_for_a_landing_under_its_path():
    # UAV 0 flies home and lands on its pad: over it at t = 3 s, down at 5 s (2 s landing).
    # UAV 1, decided at 2.8 s, would cross right over the pad at the inspection altitude:
    # it must wait until UAV 0 is down (no time margin: the landing's own time counts)
    model = SeparationModel(takeoff_s=2.0, climb_speed=1.0, margin=0.03, time_margin=0.0)
    air, speed = Airspace(model, 2, piece=0.25), 1.0     # held in short pieces
    home, t0 = air.plan(0, [(0.0, -3.0), (0.0, 0.0)], 0.0, speed, home=True)
    assert home[-1][2] == 0.0 and t0 == 0.0
    air.commit(0, home, 0.0, t0, speed, home=True)
    air.layers = 1      # at the inspection altitude (the layer above would pass over it)
    across, t1 = air.plan(1, [(-1.0, 0.0), (1.0, 0.0)], 2.8, speed)
    assert across[:, 2].max() == 1.0 and t1 + 1.0 >= 5.0 - 1e-9    # over it once down
    tracks = []
    for path, leave in ((home, t0), (across, t1)):
        tr = Track()
        tr.leg(leave, path, speed, leave + model.times(path, speed)[-1], True, clock=model)
        tracks.append(tr)
    sep = separation_summary(tracks, model)
    assert sep['conflicts'] == 0, sep['pairs']
