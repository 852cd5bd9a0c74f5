"""The mission log and its replicas, without ROS: a relayed mission equals the in-process one."""

import dataclasses

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.engine import MissionEngine, MissionOver, Turn
from booby_inspection.core.mission_log import leg_dict, leg_from_dict, MissionLog
from booby_inspection.core.planners.booby import BoobyPolicy, initial_assignment
from booby_inspection.core.planners.booby_board import MissionBoard
from booby_inspection.core.policy import LOST
from booby_inspection.core.replica import MissionReplica, ReplicaError
from booby_inspection.core.simulator import run_mission
from booby_inspection.core.zoning import make_zones, zoning_from_labels
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map
import numpy as np
import pytest


class GoesSilent(BoobyPolicy):
    """The in-process twin of a UAV that stops answering at its ``at``-th decision."""

    def __init__(self, uav, at):
        super().__init__()
        self.uav, self.at, self.count = uav, at, 0

    def decide(self, uav, now):
        if uav == self.uav:
            self.count += 1
            if self.count == self.at:
                return LOST
        return super().decide(uav, now)


def relay(pipe_map, cfg, defects, silent=None):
    """Fly a mission through a MissionLog and replicas; return (world, metrics, replicas)."""
    n = cfg.uavs
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    assignment = initial_assignment(zoning, n, cfg.seed)
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg))
    uavs = [MissionReplica(pipe_map, cfg, n, zoning=zoning, assignment=assignment, deciders=[u])
            for u in range(n)]
    central = MissionReplica(pipe_map, cfg, n, zoning=zoning, assignment=assignment)
    metrics = MissionReplica(pipe_map, cfg, n, record=True)
    replicas = uavs + [central, metrics]
    applied = 0
    asked = [0] * n
    while True:
        step = log.advance()
        for entry in log.entries[applied:]:
            for replica in replicas:
                if not (silent and replica is uavs[silent[0]] and asked[silent[0]] >= silent[1]):
                    replica.apply(entry)
        applied = len(log.entries)
        if isinstance(step, MissionOver):
            break
        assert isinstance(step, Turn)
        asked[step.uav] += 1
        if silent and step.uav == silent[0] and asked[step.uav] >= silent[1]:
            log.gone(step.uav)
            continue
        decision = uavs[step.uav].decide(step.uav)
        if any(op[0] == 'role' and op[2] == 'primary' for op in decision.ops):
            assert central.board.check_claim(decision.ops) == ''
        log.decide(step.uav, decision.target, decision.ops, decision.status, decision.decide_s)
    world = log.engine.result('booby', decision_time=log.decide_s)
    relay.log = log                 # the last relayed mission's log, for journal tests
    return world, metrics.result('booby'), replicas


def same_mission(a, b):
    assert [(d['cell'], d['time'], d['uav']) for d in a.defects] == \
        [(d['cell'], d['time'], d['uav']) for d in b.defects]
    for x, y in zip(a.tours, b.tours):
        assert dataclasses.asdict(x) == dataclasses.asdict(y)
    assert (a.decisions, a.makespan) == (b.decisions, b.makespan)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 5000), uavs=st.integers(1, 7), k=st.integers(1, 4),
       battery=st.floats(1.1, 3.0))
def test_a_log_relayed_mission_equals_the_in_process_one(seed, uavs, k, battery):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=k, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, battery))
    defects = np.random.default_rng(seed).choice(pipe_map.n_cells, size=6, replace=False)
    ref = run_mission(pipe_map, depot, defects, BoobyPolicy(), cfg)
    world, metrics, replicas = relay(pipe_map, cfg, defects)
    same_mission(world, ref)
    same_mission(metrics, ref)
    boards = [r.board for r in replicas if r.board is not None]
    for board in boards[1:]:          # every replica's board ends the same
        assert np.array_equal(board.remaining, boards[0].remaining)
        assert board.role == boards[0].role and board.primary_of.tolist() == \
            boards[0].primary_of.tolist()


def test_a_uav_that_goes_silent_is_covered_as_in_process():
    pipe_map, depot = line_map(11, lines=8)
    cfg = MissionConfig(uavs=4, seed=11, zones_k=3, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 2.0))
    defects = [1, 9, 20]
    ref = run_mission(pipe_map, depot, defects, GoesSilent(2, 6), cfg)
    world, metrics, _ = relay(pipe_map, cfg, defects, silent=(2, 6))
    assert ref.tours[2].lost_at is not None
    same_mission(world, ref)
    same_mission(metrics, ref)


def board_state(board):
    return (board.primary_of.tolist(), board.remaining.tolist(), list(board.role),
            list(board.zone_of_uav), board._next_rid,
            {rid: (r.kind, r.primary, r.zone, r.open) for rid, r in board.requests.items()})


@pytest.mark.parametrize('undo_kinds', [('post',), ('take',), ('role',)])
def test_one_shared_replica_undoes_a_decision_the_world_gave_up_on(undo_kinds):
    """A process's one replica for all its UAVs: a decision taken, then 'gone', is undone."""
    pipe_map, depot = line_map(11, lines=8)
    cfg = MissionConfig(uavs=6, seed=11, zones_k=3, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 2.0))
    defects = [1, 9, 20]
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    assignment = initial_assignment(zoning, 6, cfg.seed)
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg))
    shared = MissionReplica(pipe_map, cfg, 6, zoning=zoning, assignment=assignment,
                            deciders=range(6))
    central = MissionReplica(pipe_map, cfg, 6, zoning=zoning, assignment=assignment)
    metrics = MissionReplica(pipe_map, cfg, 6, record=True)
    applied, counts, gone = 0, [0] * 6, None
    while True:
        step = log.advance()
        for entry in log.entries[applied:]:
            for replica in (shared, central, metrics):
                replica.apply(entry)
            if entry['kind'] != 'turn':     # (the decider's ops reach central with its decision)
                assert board_state(shared.board) == board_state(central.board)
        applied = len(log.entries)
        if isinstance(step, MissionOver):
            break
        if gone is not None and step.uav == gone[0]:
            log.gone(step.uav)
            continue
        decision = shared.decide(step.uav)
        counts[step.uav] += 1
        if gone is None and counts[step.uav] > 1 and \
                any(op[0] in undo_kinds for op in decision.ops):
            gone = (step.uav, counts[step.uav])     # the world gave up: undone at 'gone'
            log.gone(step.uav)
            continue
        log.decide(step.uav, decision.target, decision.ops, decision.status, decision.decide_s)
    assert gone is not None
    ref = run_mission(pipe_map, depot, defects, GoesSilent(*gone), cfg)
    assert ref.tours[gone[0]].lost_at is not None
    same_mission(log.engine.result('booby', decision_time=log.decide_s), ref)
    same_mission(metrics.result('booby'), ref)


def test_a_decision_the_replica_did_not_take_is_divergence():
    pipe_map, depot = line_map(2)
    cfg = MissionConfig(uavs=2, seed=2, zones_k=2, depot=depot)
    zoning = make_zones(pipe_map, 2, 2)
    replica = MissionReplica(pipe_map, cfg, 2, zoning=zoning,
                             assignment=initial_assignment(zoning, 2, 2), deciders=[0])
    replica.apply({'seq': 0, 'kind': 'turn', 'uav': 0, 't': 0.0, 'arrival': None})
    with pytest.raises(ReplicaError, match='did not take'):
        replica.apply({'seq': 1, 'kind': 'decision', 'uav': 0, 'turn': 0, 'target': 3,
                       'ops': [], 'status': ['primary', 0], 'decide_s': 0.0, 'flight': None})
    with pytest.raises(ReplicaError, match='no open turn'):
        replica.decide(1)


def test_board_copy_is_independent_and_check_claim_judges_on_the_copy():
    pipe_map, _ = line_map(4)
    zoning = make_zones(pipe_map, 3, 4)
    board = MissionBoard(zoning, 3)
    board.op_role(0, 'primary', 0)
    rid = board.op_post('join', 0, 0)
    trial = board.copy()
    trial.op_take(rid, 1)
    trial.op_role(1, 'primary', 1)
    assert board.requests[rid].open and board.primary_of[1] == -1
    assert board.check_claim([['role', 1, 'primary', 0]]).startswith('zone 0 already has')
    assert board.check_claim([['role', 1, 'primary', 1]]) == ''
    assert board.primary_of.tolist() == [0, -1, -1]       # judged on a copy
    assert board.copy().op_post('temp', 0, 0) == board.op_post('temp', 0, 0)


def test_zoning_from_labels_rebuilds_make_zones_and_refuses_bad_tables():
    pipe_map, _ = line_map(5)
    zoning = make_zones(pipe_map, 3, 5)
    rebuilt = zoning_from_labels(pipe_map, zoning.labels)
    assert np.array_equal(rebuilt.sizes, zoning.sizes)
    assert np.array_equal(rebuilt.centroids, zoning.centroids)
    with pytest.raises(ValueError, match='no cells'):
        zoning_from_labels(pipe_map, np.where(zoning.labels == 1, 2, zoning.labels))
    with pytest.raises(ValueError, match='labels for'):
        zoning_from_labels(pipe_map, zoning.labels[1:])


def test_a_flight_field_round_trips_to_the_leg():
    pipe_map, depot = line_map(6)
    cfg = MissionConfig(uavs=1, depot=depot)
    engine = MissionEngine(pipe_map, depot, [], cfg)
    engine.step()
    leg = engine.decide(0, 5)
    data = leg_dict(leg, ['cf1'], pipe_map, engine.depot_xy, 2430.0)
    assert leg_from_dict(0, data) == leg
    assert (data['x'], data['y']) == tuple(float(v) for v in pipe_map.xy[5])
