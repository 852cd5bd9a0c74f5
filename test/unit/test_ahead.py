"""Turns answered ahead by one replica per process (no ROS): the in-process mission still."""

import dataclasses

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.engine import MissionEngine, MissionOver, Turn
from booby_inspection.core.mission_log import MissionLog
from booby_inspection.core.planners.booby import BoobyPolicy, initial_assignment
from booby_inspection.core.planners.booby_board import claims_zone
from booby_inspection.core.policy import WAIT
from booby_inspection.core.replica import MissionReplica
from booby_inspection.core.simulator import run_mission
from booby_inspection.core.zoning import make_zones
from hypothesis import given, settings, strategies as st
from maps_for_tests import battery_for, line_map, PAPER
import numpy as np
import pytest
from test_replica import board_state, GoesSilent, same_mission


def fly_grouped(pipe_map, cfg, defects, size, skip=lambda seq: False, give_up=None):
    """
    Fly a mission with one replica per group of ``size`` UAVs, answering ahead as a world would.

    ``skip(seq)``: the driver ignores the answer ahead for the turn at ``seq`` and asks
    for it (the process answers what it answered ahead). ``give_up``: ``(uav, n)``: the
    driver closes that UAV's ``n``-th turn unanswered although it answered (its answers
    ahead are then never taken). Returns (world result, metrics result, answers taken
    ahead, shared replicas).
    """
    n = cfg.uavs
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    assignment = initial_assignment(zoning, n, cfg.seed)
    group = [u // size for u in range(n)]
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg), group=group.__getitem__)
    shared = [MissionReplica(pipe_map, cfg, n, zoning=zoning, assignment=assignment,
                             deciders=[u for u in range(n) if group[u] == g])
              for g in range(max(group) + 1)]
    central = MissionReplica(pipe_map, cfg, n, zoning=zoning, assignment=assignment)
    metrics = MissionReplica(pipe_map, cfg, n, record=True)
    applied, ahead, taken, asked, gone = 0, {}, 0, [0] * n, None
    fly_grouped.undone = 0          # answers ahead undone at once (not a plain WAIT)
    answers = {}                    # uav -> its answer ahead, for the driver that asks again
    while True:
        step = log.advance()
        for entry in log.entries[applied:]:
            for replica in shared + [central, metrics]:
                replica.apply(entry)
            for replica in shared:      # every board in step once its decisions are in
                if entry['kind'] != 'turn' and not replica._decided:
                    assert board_state(replica.board) == board_state(central.board)
        applied = len(log.entries)
        if isinstance(step, MissionOver):
            break
        assert isinstance(step, Turn)
        seq, u = log.open_turn[0], step.uav
        rep = shared[group[u]]
        asked[u] += 1
        if gone is not None and u == gone[0]:
            log.gone(u)
            continue
        if ahead.pop(seq, None) == u and not skip(seq):
            decision = answers.pop(u)
            taken += 1
        elif rep.answered(u, seq):          # asked again: the answer given ahead
            decision = answers.pop(u)
        else:
            ahead.clear()
            decision = rep.decide(u)
            then = log.entries[seq].get('then') or []
            assert all(group[m] == group[u] for m in then)
            if decision.target == WAIT and not claims_zone(decision.ops):
                before = {m: rep.team.agent_state(m) for m in then}
                board = board_state(rep.board)
                given = rep.answer_ahead(then, seq)
                for i, d in enumerate(given, 1):
                    assert d.uav == then[i - 1] and d.turn == seq + 2 * i
                    assert d.target == WAIT and not claims_zone(d.ops)
                    ahead[seq + 2 * i], answers[d.uav] = d.uav, d
                for m in then[len(given):]:     # not answered ahead: as it was
                    assert rep.team.agent_state(m)[0] == before[m][0]
                    assert rep.team.agent_state(m)[1] == before[m][1]
                    fly_grouped.undone += m == then[len(given)]
                if not given:
                    assert board_state(rep.board) == board
            if give_up is not None and gone is None and u == give_up[0] and \
                    asked[u] >= give_up[1] and ahead:
                gone = (u, asked[u])        # the answers ahead were made; none is taken
                ahead.clear()
                log.gone(u)
                continue
        if claims_zone(decision.ops):
            assert central.board.check_claim(decision.ops) == ''
        log.decide(u, decision.target, decision.ops, decision.status, decision.decide_s)
    fly_grouped.gone = gone
    check_then(log.entries)
    return (log.engine.result('booby', decision_time=log.decide_s), metrics.result('booby'),
            taken, shared)


def check_then(entries):
    """Every turn a ``then`` foresaw came, in order, at seq + 2, + 4... (nobody was gone)."""
    for entry in entries:
        for i, m in enumerate(entry.get('then') or [], 1):
            if any(e['kind'] == 'gone' for e in entries[entry['seq']:entry['seq'] + 2 * i]):
                break
            nxt = entries[entry['seq'] + 2 * i]
            assert (nxt['kind'], nxt['uav'], nxt['arrival']) == ('turn', m, None), (entry, nxt)


def mission(seed, uavs, k=3, lines=8):
    pipe_map, depot = line_map(seed, lines=lines)
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=k, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 2.0))
    defects = np.random.default_rng(seed).choice(pipe_map.n_cells, size=6, replace=False)
    return pipe_map, cfg, defects


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 5000), uavs=st.integers(2, 9), size=st.integers(2, 9),
       k=st.integers(1, 4))
def test_answers_ahead_give_the_in_process_mission(seed, uavs, size, k):
    pipe_map, cfg, defects = mission(seed, uavs, k)
    ref = run_mission(pipe_map, cfg.depot, defects, BoobyPolicy(), cfg)
    world, metrics, _, _ = fly_grouped(pipe_map, cfg, defects, size)
    same_mission(world, ref)
    same_mission(metrics, ref)


def test_a_large_fleet_answers_most_sweep_turns_ahead():
    """Eight UAVs in two processes: many turns are answered ahead, the mission unchanged."""
    pipe_map, cfg, defects = mission(18, 8, k=2)
    # the paper's model: its WAITs, some undone, are this test's case (deconflicted, none is)
    cfg = dataclasses.replace(cfg, **PAPER)
    ref = run_mission(pipe_map, cfg.depot, defects, BoobyPolicy(), cfg)
    world, _, taken, _ = fly_grouped(pipe_map, cfg, defects, 4)
    same_mission(world, ref)
    assert taken > 0.2 * ref.decisions, (taken, ref.decisions)
    assert fly_grouped.undone > 0       # some were not WAITs: undone, decided at their turns


@pytest.mark.parametrize('every', [3, 5])
def test_a_driver_that_asks_again_gets_the_answers_given_ahead(every):
    """A world that does not take the answers ahead (a restarted one) gets them again."""
    pipe_map, cfg, defects = mission(5, 7)
    ref = run_mission(pipe_map, cfg.depot, defects, BoobyPolicy(), cfg)
    world, metrics, taken, _ = fly_grouped(pipe_map, cfg, defects, 7,
                                           skip=lambda seq: seq % every == 0)
    same_mission(world, ref)
    same_mission(metrics, ref)
    assert taken > 0


@pytest.mark.parametrize('at', [2, 4, 7])
def test_answers_ahead_of_a_turn_never_taken_are_undone(at):
    """The world gives up on the UAV whose turn carried answers ahead: they are undone."""
    pipe_map, cfg, defects = mission(11, 6)
    candidates = range(cfg.uavs)
    for uav in candidates:          # the first UAV that answers ahead at its ``at``-th turn
        world, metrics, _, shared = fly_grouped(pipe_map, cfg, defects, 6, give_up=(uav, at))
        if fly_grouped.gone is not None:
            break
    assert fly_grouped.gone is not None
    ref = run_mission(pipe_map, cfg.depot, defects, GoesSilent(*fly_grouped.gone), cfg)
    assert ref.tours[fly_grouped.gone[0]].lost_at is not None
    same_mission(world, ref)
    same_mission(metrics, ref)
    assert not shared[0].ahead.pending


def test_an_undone_agent_is_its_old_self_random_stream_included():
    """What an answer ahead changed in a mate's agent, set_agent_state puts back (no ROS)."""
    pipe_map, cfg, defects = mission(3, 4)
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    rep = MissionReplica(pipe_map, cfg, 4, zoning=zoning,
                         assignment=initial_assignment(zoning, 4, cfg.seed), deciders=range(4))
    team, agent = rep.team, rep.team.agents[1]
    before = team.agent_state(1)
    draws = agent.rng.random(3)             # as a first cell chosen at random would
    agent.st.ars.append(5)
    agent.st.heading, agent.st.first_cell = 2, not agent.st.first_cell
    team.set_agent_state(1, before)
    assert team.agent_state(1)[0] == before[0] and agent.st.ars == []
    assert np.array_equal(agent.rng.random(3), draws)       # the same stream again
    agent.st.ars.append(7)                  # the state kept is a copy, not the agent's
    assert before[0].ars == []
