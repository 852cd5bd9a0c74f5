"""nodes/flight_steps.py: a planned leg's path as a real-time backend's steps (ROS-free)."""

from types import SimpleNamespace

from booby_inspection.core.separation import SeparationModel
from booby_inspection.nodes.flight_steps import path_steps
import pytest

MODEL = SeparationModel(takeoff_s=2.0, climb_speed=1.0)
SETTINGS = SimpleNamespace(clock=lambda path: MODEL.times(path, 4.0), floor=0.0,
                           tolerance=0.1, waypoint_tolerance=0.015)


def test_a_swap_lands_waits_for_the_plans_time_and_takes_off_at_the_floor_points():
    # from a cell through the pad (landing, 3 s on it, take-off) to the next cell
    path = [(1, 0, 1.0), (0, 0, 1.0), (0, 0, 0.0), (0, 0, 1.0), (0, 2, 1.0)]
    steps = path_steps({'path': path, 'epoch_depart': 100.0, 'pause_at': 2, 'pause': 3.0,
                        'return': False}, SETTINGS, on_ground=False)
    kinds = [k for k, _ in steps]
    assert kinds == ['wait_until', 'go_to', 'land', 'wait_until', 'take_off', 'go_to']
    assert steps[0][1] == 100.0
    assert steps[1][1] == pytest.approx((0, 0, 1.0, 0.25, 0.015))   # a waypoint: passed close
    # the take-off waits for the plan: 0.25 s to the pad, 2 s landing, 3 s paused
    assert steps[3][1] == pytest.approx(100.0 + 0.25 + 2.0 + 3.0)
    assert steps[4][1] == 1.0
    assert steps[5][1] == pytest.approx((0, 2, 1.0, 0.5, 0.1))      # the goal: arrival tolerance


def test_a_first_leg_takes_off_at_its_start_and_the_flight_home_lands_once():
    out = path_steps({'path': [(0, 0, 0.0), (0, 0, 1.0), (3, 0, 1.0)], 'epoch_depart': 5.0,
                      'return': False}, SETTINGS, on_ground=True)
    assert [k for k, _ in out] == ['wait_until', 'take_off', 'go_to']
    home = path_steps({'path': [(3, 0, 1.0), (0, 0, 1.0), (0, 0, 0.0)], 'epoch_depart': 9.0,
                       'return': True}, SETTINGS, on_ground=False)
    assert [k for k, _ in home] == ['wait_until', 'go_to', 'land']
