"""The stepped mission engine: its step protocol, horizons, losses and reported flights."""

import math

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.engine import (EngineError, Idle, LossDetected, MissionEngine,
                                          MissionOver, SimulationStuck, Turn)
from booby_inspection.core.flights import FlightReportError, ReportedFlights
from booby_inspection.core.pipe_map import PipeMap
from booby_inspection.core.planners.opportunistic import OpportunisticPolicy
from booby_inspection.core.planners.registry import make_planner
from booby_inspection.core.policy import FINISH, LOST, WAIT
from booby_inspection.core.simulator import planner_rng, run_mission
from booby_inspection.core.world import WorldRuleError
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest


def line_of_five():
    grid = np.zeros((1, 6), dtype=bool)
    grid[0, 1:] = True
    return PipeMap(grid, resolution=0.5)


def engine_on_line(uavs=2, **kwargs):
    return MissionEngine(line_of_five(), (0, 0), [2, 3], MissionConfig(uavs=uavs, **PAPER),
                         **kwargs)


def test_every_uav_decides_at_t0_in_index_order_then_the_earliest_arrival():
    engine = engine_on_line()
    first = engine.step()
    assert first == Turn(0, 0.0, None)
    leg = engine.decide(0, 4)           # 2.5 m away
    assert (leg.cell, leg.distance, leg.t_arrive) == (4, pytest.approx(2.5), pytest.approx(2.5))
    assert engine.step() == Turn(1, 0.0, None)
    engine.decide(1, 0)                 # 0.5 m away: arrives first
    turn = engine.step()
    assert turn.uav == 1 and turn.time == pytest.approx(0.5)
    assert (turn.arrival.cell, turn.arrival.defect) == (0, False)
    assert engine.world.inspected[0] and engine.fleet.cell[1] == 0


def test_decisions_out_of_turn_are_refused():
    engine = engine_on_line()
    engine.step()
    with pytest.raises(EngineError, match='open turn'):
        engine.decide(1, 3)
    with pytest.raises(EngineError, match='has not decided'):
        engine.step()
    engine.decide(0, 3)
    engine.step()
    with pytest.raises(WorldRuleError, match='reserved by UAV 0'):
        engine.decide(1, 3)
    assert engine.turn == 1               # a refused decision leaves the turn open
    with pytest.raises(WorldRuleError, match='off the map'):
        engine.decide(1, 99)
    engine.decide(1, 2)


def test_a_refused_decision_changes_nothing():
    engine = engine_on_line()
    engine.step()
    before = (engine.record.decisions, list(engine.energy), engine.world.reserved_by.tolist())
    for bad in (-7, 99):
        with pytest.raises(WorldRuleError):
            engine.decide(0, bad)
    assert engine.turn == 0
    assert (engine.record.decisions, list(engine.energy),
            engine.world.reserved_by.tolist()) == before


def test_a_relaunched_uav_lost_before_it_left_loses_only_that_leg():
    # UAV 1 inspects cell 0 at 0.5 s and flies home (there at 1.0 s). UAV 0 is lost at
    # 0.6 s, known at once: UAV 1 is re-tasked to cell 1 at 0.6 s but leaves the depot only
    # at 1.0 s. It is lost at 0.8 s, before it left: the whole 1 m leg is unflown, no more.
    engine = engine_on_line(loss_detection_delay=0.0, failures={0: 0.6, 1: 0.8})
    engine.step()
    engine.decide(0, 4)
    engine.step()
    engine.decide(1, 0)
    assert engine.step().uav == 1
    engine.decide(1, FINISH)
    assert isinstance(engine.step(), LossDetected)
    assert engine.step() == Turn(1, 0.6, None)
    leg = engine.decide(1, 1)
    assert leg.relaunch and leg.t_depart == 1.0 and leg.distance == pytest.approx(1.0)
    with pytest.raises(SimulationStuck):
        while True:
            engine.step()
    assert engine.unflown[1] == pytest.approx(1.0)
    # 0.5 m out, 0.5 m home (part of the tour once relaunched), the leg flown 0 of 1 m
    assert engine.record.tours[1].distance == pytest.approx(1.0)


def test_a_waiting_uav_is_asked_again_after_every_arrival():
    engine = engine_on_line()
    engine.step()
    engine.decide(0, 0)
    engine.step()
    engine.decide(1, WAIT)
    asked = []
    for _ in range(4):
        step = engine.step()
        asked.append(step.uav)
        engine.decide(step.uav, (int(np.flatnonzero(~engine.world.inspected
                                                    & (engine.world.reserved_by < 0))[0])
                                 if step.uav == 0 else WAIT))
    assert asked == [0, 1, 0, 1]          # UAV 0 on arrival, then waiting UAV 1


def test_waiting_uavs_are_asked_again_in_index_order():
    engine = engine_on_line(uavs=3)
    engine.step()
    engine.decide(0, 0)
    for uav in (1, 2):
        engine.step()
        engine.decide(uav, WAIT)
    asked = []
    for _ in range(3):
        step = engine.step()
        asked.append(step.uav)
        engine.decide(step.uav, 1 if step.uav == 0 else WAIT)
    assert asked == [0, 1, 2]


def test_mission_over_lists_the_flights_home_and_stays_over():
    engine = MissionEngine(line_of_five(), (0, 0), [], MissionConfig(uavs=1, **PAPER))
    for cell in range(5):
        engine.step()
        engine.decide(0, cell)
    over = engine.step()
    assert isinstance(over, MissionOver) and over.time == pytest.approx(2.5)
    assert over.arrival.cell == 4
    assert [(leg.uav, leg.home, leg.distance) for leg in over.returns] == \
        [(0, True, pytest.approx(2.5))]
    assert engine.step() is over
    result = engine.result('hand')
    assert result.tours[0].return_distance == pytest.approx(2.5)
    assert result.tours[0].cells == [0, 1, 2, 3, 4]


def test_a_horizon_holds_events_back_and_idle_says_until_when():
    engine = engine_on_line(uavs=1)
    engine.step()
    engine.decide(0, 4)
    assert engine.step(horizon=1.0) == Idle(pytest.approx(2.5))
    turn = engine.step(horizon=2.5)
    assert isinstance(turn, Turn) and turn.time == pytest.approx(2.5)


def test_loss_stops_the_uav_releases_its_cell_and_asks_the_others_again():
    engine = engine_on_line(loss_detection_delay=1.0, failures={0: 1.0})
    engine.step()
    engine.decide(0, 4)       # 2.5 m: lost 1 m along, 1.5 m never flown
    engine.step()
    engine.decide(1, WAIT)
    loss = engine.step()
    assert loss == LossDetected(0, pytest.approx(2.0), 4)
    assert engine.world.is_free(4)
    engine.record_status(0, ('lost', -1))
    turn = engine.step()
    assert turn.uav == 1 and turn.time == pytest.approx(2.0)
    tour = engine.record.tours[0]
    assert tour.lost_at == pytest.approx(1.0) and tour.distance == pytest.approx(1.0)
    assert tour.roles == [[2.0, 'lost', -1]]


def test_lost_answer_and_runtime_loss_are_losses_at_the_clock():
    engine = engine_on_line()
    engine.step()
    engine.decide(0, LOST)
    assert not engine.alive[0] and engine.record.tours[0].lost_at == 0.0
    engine.step()
    engine.decide(1, 0)
    engine.lose(1)
    assert not any(engine.alive)
    with pytest.raises(SimulationStuck, match='every UAV was lost'):
        while True:
            step = engine.step()
            assert isinstance(step, LossDetected)


def test_finish_early_and_relaunch_after_a_loss_are_recorded():
    engine = engine_on_line(loss_detection_delay=0.0, failures={1: 0.25})
    engine.step()
    engine.decide(0, FINISH)            # UAV 0 lands at once
    engine.step()
    engine.decide(1, 4)
    assert isinstance(engine.step(), LossDetected)
    turn = engine.step()                # the landed UAV 0 is asked again
    assert turn.uav == 0
    leg = engine.decide(0, 4)
    assert leg.relaunch and leg.t_depart == 0.25
    assert engine.record.tours[0].swaps == 1 and engine.record.tours[0].waypoints == [-1, 4]


# -- reported flights ------------------------------------------------------------------

def reported_engine(**kwargs):
    return engine_on_line(uavs=1, flights=ReportedFlights(speed=1.0, speed_tolerance=1.5,
                                                          position_tolerance=0.1), **kwargs)


def test_reported_leg_waits_for_its_report_and_checks_it():
    engine = reported_engine()
    engine.step()
    engine.decide(0, 4)                 # 2.5 m: no earlier than 2.5 / 1.5 s
    assert engine.step() == Idle(math.inf)
    xy = engine.map.xy[4]
    with pytest.raises(FlightReportError, match='flies to 4'):
        engine.report_arrival(0, 3, 3.0)
    with pytest.raises(FlightReportError, match='too early'):
        engine.report_arrival(0, 4, 1.0)
    with pytest.raises(FlightReportError, match='from the cell centre'):
        engine.report_arrival(0, 4, 3.0, position=(xy[0] + 0.2, xy[1]))
    with pytest.raises(FlightReportError, match='finite'):
        engine.report_arrival(0, 4, float('nan'))
    assert engine.report_arrival(0, 4, 3.1, position=(xy[0] + 0.05, xy[1])) == 3.1
    with pytest.raises(FlightReportError, match='no reported flight'):
        engine.report_arrival(0, 4, 3.2)
    turn = engine.step()
    assert turn.time == 3.1 and turn.arrival.cell == 4
    assert engine.record.tours[0].times == [3.1]


def test_a_report_older_than_the_clock_counts_now():
    engine = engine_on_line(flights=ReportedFlights())
    engine.step()
    engine.decide(0, 0)
    engine.step()
    engine.decide(1, 4)
    engine.report_arrival(1, 4, 5.0)
    assert engine.step().time == 5.0
    engine.decide(1, 3)
    assert engine.report_arrival(0, 0, 4.0) == 5.0   # heard late: no going back in time


def test_simulated_flights_take_no_reports():
    engine = engine_on_line(uavs=1)
    engine.step()
    engine.decide(0, 4)
    with pytest.raises(FlightReportError, match='no reported flight'):
        engine.report_arrival(0, 4, 3.0)


def fly_reported(pipe_map, depot, defects, policy, cfg, **kwargs):
    """Drive a ReportedFlights engine, each leg reported at its nominal time, in time order."""
    engine = MissionEngine(pipe_map, depot, defects, cfg, flights=ReportedFlights(
        speed=cfg.speed), **kwargs)
    policy.reset(engine.context(planner_rng(cfg.seed)))
    while True:
        step = engine.step()
        if isinstance(step, Idle):
            flying = sorted((engine.legs[u].t_arrive, u) for u in range(engine.n)
                            if engine.alive[u] and engine.target[u] >= 0
                            and engine.legs[u].cell == engine.target[u])
            reported = [u for t, u in flying if u in engine._in_flight]
            t, u = min((engine.legs[u].t_arrive, u) for u in reported)
            engine.report_arrival(u, engine.legs[u].cell, t, engine.map.xy[engine.legs[u].cell])
        elif isinstance(step, Turn):
            if step.arrival:
                policy.on_inspected(step.uav, step.arrival.cell, step.arrival.defect, step.time)
            engine.decide(step.uav, policy.decide(step.uav, step.time), policy.status(step.uav))
        elif isinstance(step, LossDetected):
            policy.on_uav_lost(step.uav, step.time)
            engine.record_status(step.uav, policy.status(step.uav))
        else:
            return engine.result(policy.name)


@pytest.mark.parametrize('planner', ['booby', 'ota'])
def test_reports_at_the_nominal_times_give_the_simulated_mission(planner):
    pipe_map, depot = line_map(3, lines=7)
    cfg = MissionConfig(uavs=3, seed=3, zones_k=2,
                        battery_capacity=battery_for(pipe_map, depot, 2.0))
    defects = [0, 7, 11]
    sim = run_mission(pipe_map, depot, defects, make_planner(planner), cfg)
    rep = fly_reported(pipe_map, depot, defects, make_planner(planner), cfg)
    for a, b in zip(sim.tours, rep.tours):
        assert (a.cells, a.times, a.waypoints, a.roles) == (b.cells, b.times, b.waypoints,
                                                            b.roles)
        assert a.distance == b.distance and a.return_distance == b.return_distance
    assert [d['time'] for d in sim.defects] == [d['time'] for d in rep.defects]


# -- a hand driver with arbitrary valid choices: the world rules always hold -------------

@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 6), battery=st.floats(1.05, 3.0),
       wait_p=st.floats(0.0, 0.5))
def test_any_valid_choices_keep_the_world_rules(seed, uavs, battery, wait_p):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=uavs, **PAPER,
                        battery_capacity=battery_for(pipe_map, depot, battery, reserve_s=0.0))
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(5, pipe_map.n_cells), replace=False)
    engine = MissionEngine(pipe_map, depot, defects, cfg)
    while True:
        step = engine.step()
        if isinstance(step, MissionOver):
            break
        world = engine.world
        free = np.flatnonzero(~world.inspected & (world.reserved_by < 0))
        if free.size == 0 or (rng.random() < wait_p and engine.target.count(-1) < uavs):
            engine.decide(step.uav, WAIT)
        else:
            engine.decide(step.uav, int(rng.choice(free)))
    result = engine.result('random choices')
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))
    assert result.decisions == engine.record.decisions


def test_the_simulator_is_the_engine_with_a_policy():
    pipe_map = line_of_five()
    result = run_mission(pipe_map, (0, 0), [2, 3], OpportunisticPolicy(),
                         MissionConfig(uavs=2, **PAPER))
    engine = engine_on_line()
    policy = OpportunisticPolicy()
    policy.reset(engine.context(planner_rng(1)))
    while not isinstance(step := engine.step(), MissionOver):
        engine.decide(step.uav, policy.decide(step.uav, step.time))
    assert [t.cells for t in engine.result('ota').tours] == [t.cells for t in result.tours]


def test_a_planned_swap_flies_via_the_depot_and_refills_the_battery():
    engine = engine_on_line(uavs=1)     # line of five cells, 0.5 m apart, depot 0.5 m west
    engine.step()
    first = engine.decide(0, 0, swap=True)          # at the depot: nothing to swap
    assert not first.via_depot and first.distance == pytest.approx(0.5)
    engine.step()
    leg = engine.decide(0, 4, swap=True)            # the battery would last: swap anyway
    em = engine.energy_model
    assert leg.via_depot and leg.distance == pytest.approx(0.5 + 2.5)
    assert engine.energy[0] == pytest.approx(em.capacity - em.energy(2.5))
    engine.step()
    plain = engine.decide(0, 3)                     # no swap asked: direct
    assert not plain.via_depot and plain.distance == pytest.approx(0.5)
    assert engine.record.tours[0].swaps == 1
