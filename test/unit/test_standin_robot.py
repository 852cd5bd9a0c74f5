"""The stand-in server's robot model and the battery voltage model (plain pytest)."""

import math

from booby_inspection.core import battery
from booby_inspection.core.energy import EnergyModel
from booby_inspection.crazyflie_standin.robot import Robot, RobotParams
from hypothesis import given, strategies as st
import pytest


def fly(robot, seconds, dt=0.01):
    for _ in range(int(round(seconds / dt))):
        robot.step(dt)


def test_take_off_go_to_land_at_the_commanded_speeds():
    robot = Robot('cf1', (1.0, 2.0), RobotParams(max_speed=2.0, climb_speed=1.0))
    robot.go_to(5, 5, 1, 1.0)              # ignored on the ground
    fly(robot, 0.1)
    assert (robot.x, robot.y, robot.z) == (1.0, 2.0, 0.0)
    robot.take_off(1.0, 2.0)               # 0.5 m/s: slower than the climb speed asks
    fly(robot, 1.0)
    assert robot.z == pytest.approx(0.5)
    fly(robot, 1.1)
    assert robot.z == pytest.approx(1.0) and robot.vz == 0.0
    robot.go_to(4.0, 6.0, 1.0, 2.5)        # 5 m in 2.5 s = 2 m/s (the limit)
    fly(robot, 1.25)
    assert math.dist((robot.x, robot.y), (2.5, 4.0)) == pytest.approx(0, abs=1e-6)
    fly(robot, 1.3)
    assert (robot.x, robot.y, robot.goal) == (4.0, 6.0, None)
    robot.go_to(4.0, 0.0, 1.0, 0.5)        # 6 m in 0.5 s would be 12 m/s: capped at 2
    fly(robot, 1.0)
    assert robot.y == pytest.approx(4.0)
    robot.land(1.0)
    fly(robot, 1.5)
    assert not robot.airborne and robot.goal is None


def test_the_battery_drains_in_the_air_and_fills_on_the_pad():
    params = RobotParams(capacity=100.0, energy_rate=10.0, pad_radius=0.3)
    robot = Robot('cf1', (0.0, 0.0), params)
    fly(robot, 1.0)
    assert robot.energy == 100.0           # on the ground: no drain
    robot.take_off(1.0, 0.0)
    fly(robot, 2.0)
    assert robot.energy == pytest.approx(80.0, abs=0.2)
    robot.go_to(2.0, 0.0, 1.0, 0.0)
    fly(robot, 2.0)
    robot.land(0.0)
    fly(robot, 2.0)
    assert not robot.airborne and robot.energy < 70.0      # landed away from the pad
    robot.take_off(1.0, 0.0)
    fly(robot, 1.5)
    robot.go_to(0.1, 0.0, 1.0, 0.0)
    fly(robot, 1.5)
    robot.land(0.0)
    fly(robot, 1.5)
    assert robot.energy == 100.0           # on the pad: a fresh battery


def test_an_empty_battery_brings_the_robot_down_and_faults_stop_it():
    robot = Robot('cf1', (0.0, 0.0), RobotParams(capacity=30.0, energy_rate=10.0))
    robot.take_off(1.0, 0.0)
    fly(robot, 1.1)
    robot.go_to(1.0, 0.0, 1.0, 0.0)        # off the pad, then 3 s of energy run out
    fly(robot, 2.5)
    assert robot.energy == 0.0 and not robot.airborne and robot.x == 1.0
    frozen = Robot('cf2', (0.0, 0.0))
    frozen.take_off(1.0, 0.0)
    fly(frozen, 1.2)
    frozen.frozen = True
    frozen.go_to(3.0, 0.0, 1.0, 1.0)
    fly(frozen, 2.0)
    assert (frozen.x, frozen.z) == (0.0, 1.0) and frozen.energy < frozen.params.capacity


def test_impossible_robot_parameters_are_refused():
    with pytest.raises(ValueError, match='max_speed'):
        RobotParams(max_speed=0.0)
    with pytest.raises(ValueError, match='energy_rate'):
        RobotParams(energy_rate=-1.0)


@given(st.floats(0.0, 1.0))
def test_voltage_and_charge_are_inverse(fraction):
    assert battery.charge(battery.voltage(fraction)) == pytest.approx(fraction, abs=1e-9)
    assert battery.EMPTY_V <= battery.voltage(fraction) <= battery.FULL_V


def test_the_return_guard_never_trips_at_the_models_drain_with_a_reserve_that_covers_it():
    em = EnergyModel(speed=1.0, rate=5.8, capacity=2430.0, reserve=150.0)
    margin, extra_s = 100.0, 3.0
    assert em.reserve >= em.guard_need(margin, extra_s) == pytest.approx(117.4)
    home = 5.8 * 10.0                      # 10 m from the depot
    # the least the plan leaves after a move: the flight home and the reserve
    plan_floor = home + em.reserve
    for rate in (None, 5.8, 8.0):          # the model's drain, or within the tolerance
        assert not em.must_return(plan_floor, (10.0, 0.0), (0.0, 0.0), margin, rate, extra_s)
    # below the guard's need (the battery reads lower than the plan): it trips
    assert em.must_return(home + 117.0, (10.0, 0.0), (0.0, 0.0), margin, None, extra_s)
    # and the engine plans a swap before it would leave less than the floor
    assert em.plan_move((10.0, 0.0), (10.5, 0.0), (0.0, 0.0), plan_floor)[0]


def test_the_return_guard_costs_the_way_home_at_a_clearly_worse_drain():
    em = EnergyModel(speed=2.0, rate=5.8, capacity=2430.0)
    # 10 m from home at 2 m/s: 5 s in the air + 3 s to land and notice, at 100 J/s: 800 J
    assert em.must_return(850.0, (10.0, 0.0), (0.0, 0.0), margin=100.0, rate=100.0,
                          extra_s=3.0)
    assert not em.must_return(950.0, (10.0, 0.0), (0.0, 0.0), margin=100.0, rate=100.0,
                              extra_s=3.0)


def test_a_drain_factor_empties_the_battery_that_much_faster():
    robot = Robot('cf1', (0.0, 0.0), RobotParams(capacity=100.0, energy_rate=1.0))
    robot.drain = 10.0
    robot.take_off(1.0, 0.0)
    fly(robot, 2.0)
    assert robot.energy == pytest.approx(80.0, abs=0.5)
