"""The discrete-event simulator, world rules and battery model, with OTA and a fixed plan."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.energy import EnergyModel
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.pipe_map import PipeMap
from booby_inspection.core.planners.opportunistic import OpportunisticPolicy
from booby_inspection.core.policy import FINISH, PlanPolicy, Policy
from booby_inspection.core.result import MissionResult
from booby_inspection.core.simulator import run_mission, SimulationStuck
from booby_inspection.core.world import World, WorldRuleError
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
from mission_checks import assert_mission_invariants
import numpy as np
import pytest


def line_of_five():
    grid = np.zeros((1, 6), dtype=bool)
    grid[0, 1:] = True
    return PipeMap(grid, resolution=0.5)


def test_hand_worked_ota_two_uavs_on_a_line():
    # Depot at column 0, cells at columns 1..5 (0.5 m apart). Worked by hand:
    # t=0 UAV0 -> c0 (0.5 m), UAV1 -> c1 (1.0 m); UAV0 at 0.5 -> c2; UAV1 at 1.0
    # -> c3; UAV0 at 1.5 -> c4; UAV1 at 2.0 waits; UAV0 at 2.5 ends the mission.
    pipe_map = line_of_five()
    result = run_mission(pipe_map, (0, 0), [2, 3], OpportunisticPolicy(),
                         MissionConfig(uavs=2, **PAPER))
    a, b = result.tours
    assert a.cells == [0, 2, 4] and a.times == pytest.approx([0.5, 1.5, 2.5])
    assert b.cells == [1, 3] and b.times == pytest.approx([1.0, 2.0])
    m = result.metrics()
    assert m['total_distance'] == pytest.approx(4.5)
    assert m['max_tour_length'] == pytest.approx(2.5)
    assert m['mean_detection_time'] == pytest.approx((1.5 + 2.0) / 2)
    assert m['avg_energy'] == pytest.approx(5.8 * 4.5 / 2)
    assert a.return_distance == pytest.approx(2.5) and b.return_distance == pytest.approx(2.0)
    assert result.makespan == pytest.approx(2.5)
    assert result.bounds()['old_total_distance'] == pytest.approx(3 * 0.5)
    # one UAV flying the line out is optimal: 2.5 m; the Held-Karp bound finds it
    assert result.bounds()['total_distance'] == pytest.approx(2.5)


def test_battery_swap_trip_is_flown_and_counted():
    # Eleven cells, depot on the middle one; 6 m of flight per battery (34.8 J at
    # 5.8 J/m). Plan: 0, 1, ..., 10 = 2.5 m out, then 5 m along: a swap is needed.
    grid = np.ones((1, 11), dtype=bool)
    pipe_map = PipeMap(grid, resolution=0.5)
    cfg = MissionConfig(uavs=1, battery_capacity=5.8 * 6.0, **PAPER)
    result = run_mission(pipe_map, (0, 5), [], PlanPolicy([list(range(11))]), cfg)
    tour = result.tours[0]
    assert tour.swaps >= 1 and -1 in tour.waypoints
    assert_mission_invariants(result, pipe_map, [], EnergyModel.from_config(cfg))
    assert tour.distance > 7.5  # the swap detour is flown and counted


def test_out_of_range_cell_is_a_clear_error():
    pipe_map = line_of_five()
    cfg = MissionConfig(uavs=1, battery_capacity=5.8 * 2.0, **PAPER)
    with pytest.raises(ConfigError, match='out of battery range'):
        run_mission(pipe_map, (0, 0), [], OpportunisticPolicy(), cfg)


def test_world_rejects_double_inspection_and_double_reservation():
    world = World(line_of_five(), np.zeros(5, dtype=bool))
    world.reserve(1, uav=0)
    with pytest.raises(WorldRuleError):
        world.reserve(1, uav=1)
    with pytest.raises(WorldRuleError):
        world.inspect(1, uav=1, time=1.0)
    assert world.inspect(1, uav=0, time=1.0) is False
    with pytest.raises(WorldRuleError):
        world.reserve(1, uav=1)
    with pytest.raises(WorldRuleError):
        world.inspect(1, uav=0, time=2.0)


def test_released_cell_becomes_free_again():
    world = World(line_of_five(), np.zeros(5, dtype=bool))
    world.reserve(4, uav=0)
    assert world.nearest_free(0, 5) == 3
    world.release(4, uav=0)
    assert world.nearest_free(0, 5) == 4


class _Lazy(Policy):
    name = 'lazy'

    def decide(self, uav, now):
        return FINISH


def test_a_planner_that_gives_up_is_reported():
    with pytest.raises(SimulationStuck, match='uninspected'):
        run_mission(line_of_five(), (0, 0), [], _Lazy(), MissionConfig(uavs=2))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), uavs=st.integers(1, 9),
       battery=st.sampled_from([1.05, 1.5, 100.0]))
def test_ota_invariants_on_random_maps(seed, uavs, battery):
    pipe_map, depot = line_map(seed)
    rng = np.random.default_rng(seed)
    defects = rng.choice(pipe_map.n_cells, size=min(6, pipe_map.n_cells), replace=False)
    cfg = MissionConfig(uavs=uavs, seed=seed, **PAPER,
                        battery_capacity=battery_for(pipe_map, depot, battery, reserve_s=0.0))
    result = run_mission(pipe_map, depot, defects, OpportunisticPolicy(), cfg)
    assert_mission_invariants(result, pipe_map, defects, EnergyModel.from_config(cfg))


def test_result_json_round_trip(tmp_path):
    pipe_map, depot = line_map(3)
    result = run_mission(pipe_map, depot, [0, 5], OpportunisticPolicy(), MissionConfig(uavs=3))
    path = result.to_json(tmp_path / 'r.json')
    again = MissionResult.from_json(path)
    assert again.tours == result.tours
    assert again.defects == result.defects
    assert again.metrics() == pytest.approx(result.metrics())


def test_dwell_time_delays_detection_and_costs_energy():
    pipe_map = line_of_five()
    base = run_mission(pipe_map, (0, 0), [4], OpportunisticPolicy(), MissionConfig(uavs=1))
    slow = run_mission(pipe_map, (0, 0), [4], OpportunisticPolicy(),
                       MissionConfig(uavs=1, dwell_time=2.0))
    assert slow.defects[0]['time'] == pytest.approx(base.defects[0]['time'] + 5 * 2.0)
    assert slow.tours[0].energy == pytest.approx(base.tours[0].energy + 5 * 2.0 * 5.8)


# -- UAV loss (failure schedule) ----------------------------------------------
def test_lost_uav_stops_and_its_reserved_cell_is_flown_by_another():
    # Two UAVs on the line; UAV1 dies at t = 0.6 s on its way to c1 (arrival 1.0 s; worked
    # by hand with instant take-offs).
    pipe_map = line_of_five()
    result = run_mission(pipe_map, (0, 0), [1], OpportunisticPolicy(),
                         MissionConfig(uavs=2, takeoff_duration=0.0),
                         failures={1: 0.6}, loss_detection_delay=0.5)
    a, b = result.tours
    assert b.lost_at == pytest.approx(0.6) and b.cells == []
    assert b.distance == pytest.approx(0.6)      # flown until the loss, not the whole leg
    assert sorted(a.cells) == [0, 1, 2, 3, 4]    # the survivor inspects everything
    # c1 stays reserved until the loss is detected at 1.1 s, so UAV0 takes c2 first.
    assert a.cells[:3] == [0, 2, 3]
    assert b.return_distance == 0.0


def test_losing_every_uav_is_reported():
    with pytest.raises(SimulationStuck, match='lost'):
        run_mission(line_of_five(), (0, 0), [], OpportunisticPolicy(), MissionConfig(uavs=1),
                    failures={0: 0.7})


def test_a_lost_uavs_plan_is_handed_to_a_survivor():
    pipe_map = line_of_five()
    result = run_mission(pipe_map, (0, 0), [4], PlanPolicy([[0, 1], [2, 3, 4]]),
                         MissionConfig(uavs=2), failures={1: 1.0})
    assert result.tours[1].cells == []
    assert result.tours[0].cells == [0, 1, 2, 3, 4]


def test_failure_schedule_is_validated():
    with pytest.raises(ValueError, match='failure schedule'):
        run_mission(line_of_five(), (0, 0), [], OpportunisticPolicy(), MissionConfig(uavs=2),
                    failures={5: 1.0})
