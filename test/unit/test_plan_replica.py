"""minmax through the mission log and plan replicas, without ROS: it equals the in-process run."""

import copy

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.engine import MissionEngine, MissionOver, Turn
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.journal import JournalError
from booby_inspection.core.log_restore import restore
from booby_inspection.core.mission_log import MissionLog
from booby_inspection.core.planners.minmax import MinmaxPolicy
from booby_inspection.core.published_plan import (check_plan, check_ros_planner, make_plan,
                                                  plan_checksum, PlanError)
from booby_inspection.core.replica import MissionReplica, ReplicaError
from booby_inspection.core.simulator import run_mission
from maps_for_tests import battery_for, line_map
import numpy as np
import pytest
from test_replica import same_mission
from test_uav_loss import LoseAtDecision


def relay_plan(pipe_map, cfg, defects, params=None, silent=None, decide_first=False,
               groups=None):
    """
    Fly minmax through a MissionLog: central plans, every replica restores the plan.

    ``groups``: the deciders of each uav replica (default: one replica per UAV).
    """
    n = cfg.uavs
    plan = make_plan(pipe_map, cfg, n, 'minmax', params or {})
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg), roles=False)
    groups = groups or [[u] for u in range(n)]
    shared = [MissionReplica(pipe_map, cfg, n, plan=plan, deciders=g) for g in groups]
    uavs = [next(r for r in shared if u in r.deciders) for u in range(n)]
    central = MissionReplica(pipe_map, cfg, n, plan=plan)
    metrics = MissionReplica(pipe_map, cfg, n, record=True, roles=False)
    replicas = shared + [central, metrics]
    applied, asked = 0, [0] * n
    while True:
        step = log.advance()
        for entry in log.entries[applied:]:
            for replica in replicas:
                replica.apply(entry)
        applied = len(log.entries)
        # no choice is pending now: every copy of every UAV's plan state is the same
        states = [[(r.team.policy.plans[u], r.team.policy.uav_state(u)) for u in range(n)]
                  for r in replicas[:-1]]
        assert all(s == states[0] for s in states[1:]), f'replicas differ at {applied}'
        if isinstance(step, MissionOver):
            break
        assert isinstance(step, Turn)
        asked[step.uav] += 1
        if silent and step.uav == silent[0] and asked[step.uav] >= silent[1]:
            if decide_first:        # it chose, but its answer never reached the world
                uavs[step.uav].decide(step.uav)
            log.gone(step.uav)
            continue
        d = uavs[step.uav].decide(step.uav)
        assert d.ops == [] and d.status is None
        log.decide(step.uav, d.target, d.ops, d.status, d.decide_s, d.swap)
    relay_plan.log = log            # the last relayed mission's log, for journal tests
    return log.engine.result('minmax', decision_time=log.decide_s), \
        metrics.result('minmax'), replicas


def _mission(seed, uavs, battery=1.6):
    pipe_map, depot = line_map(seed, lines=7)
    cfg = MissionConfig(uavs=uavs, seed=seed, depot=depot, loss_detection_delay=1.0,
                        battery_capacity=battery_for(pipe_map, depot, battery))
    defects = np.random.default_rng(seed).choice(pipe_map.n_cells, size=6, replace=False)
    return pipe_map, cfg, defects


@pytest.mark.parametrize('seed, uavs, radius', [(3, 3, 0.0), (5, 4, 3.0), (8, 2, 0.0)])
def test_a_relayed_minmax_mission_equals_the_in_process_one(seed, uavs, radius):
    pipe_map, cfg, defects = _mission(seed, uavs)
    params = {'minmax.search_radius': radius}
    ref = run_mission(pipe_map, cfg.depot, defects, MinmaxPolicy(params), cfg)
    assert sum(ref.tours[u].swaps for u in range(uavs)) > 0     # planned swaps are flown
    world, metrics, replicas = relay_plan(pipe_map, cfg, defects, params)
    same_mission(world, ref)
    same_mission(metrics, ref)
    plans = [r.team.policy.plans for r in replicas if r.team is not None]
    assert all(p == plans[0] for p in plans[1:])      # every copy of every UAV's plan


@pytest.mark.parametrize('decide_first, groups', [(False, None), (True, None),
                                                  (True, [[0, 2], [1, 3]])])
def test_a_lost_uav_is_rebalanced_in_every_replica_as_in_process(decide_first, groups):
    """UAV 2 is lost at its 5th turn (it chose first: undone); ``groups``: shared replicas."""
    pipe_map, cfg, defects = _mission(11, 4)
    ref = run_mission(pipe_map, cfg.depot, defects, LoseAtDecision(MinmaxPolicy(), {2: 5}), cfg)
    assert ref.tours[2].lost_at is not None
    world, metrics, replicas = relay_plan(pipe_map, cfg, defects, silent=(2, 5),
                                          decide_first=decide_first, groups=groups)
    same_mission(world, ref)
    same_mission(metrics, ref)
    states = [(r.team.policy.plans, r.team.policy._next) for r in replicas[:-1]
              if 2 not in r.deciders]
    assert all(s == states[0] for s in states[1:])


def test_a_replica_refuses_a_decision_its_plan_does_not_make():
    pipe_map, cfg, defects = _mission(3, 2)
    plan = make_plan(pipe_map, cfg, 2, 'minmax', {})
    replica = MissionReplica(pipe_map, cfg, 2, plan=plan, deciders=[0])
    replica.apply({'seq': 0, 'kind': 'turn', 'uav': 1, 't': 0.0, 'arrival': None})
    wrong = plan['plans'][1][1]
    with pytest.raises(ReplicaError, match='breaks the plan'):
        replica.apply({'seq': 1, 'kind': 'decision', 'uav': 1, 'turn': 0, 'target': wrong,
                       'ops': [], 'status': None, 'decide_s': 0.0, 'flight': None})


def _forged(plan, change):
    forged = copy.deepcopy(plan)
    change(forged)
    forged['checksum'] = plan_checksum(forged)
    return forged


def test_plan_fields_are_checked():
    pipe_map, cfg, _ = _mission(3, 3)
    plan = make_plan(pipe_map, cfg, 3, 'minmax', {})
    n = pipe_map.n_cells
    assert check_plan(plan, 3, n) is plan
    cases = {
        'checksum does not match': dict(plan, checksum='0' * 16),
        'exactly once': _forged(plan, lambda p: p['plans'][0].append(p['plans'][1][0])),
        'exactly once ': _forged(plan, lambda p: p['plans'][0].pop()),
        'one per UAV': _forged(plan, lambda p: p['plans'].pop()),
        'distinct positions': _forged(plan, lambda p: p['swaps'][0].append(10 ** 6)),
        'list of integers': _forged(plan, lambda p: p['plans'][0].__setitem__(0, 1.5)),
        "planner 'aco'": _forged(plan, lambda p: p.__setitem__('planner', 'aco')),
    }
    for why, fields in cases.items():
        with pytest.raises(PlanError, match=why.strip()):
            check_plan(fields, 3, n)
    bad_params = _forged(plan, lambda p: p['params'].__setitem__('tours', 0))
    with pytest.raises(PlanError, match='tours'):
        MissionReplica(pipe_map, cfg, 3, plan=check_plan(bad_params, 3, n))


def test_only_booby_and_minmax_fly_over_ros():
    assert check_ros_planner('minmax') == 'minmax'
    with pytest.raises(ConfigError, match="planner 'aco': the ROS nodes fly booby or minmax "
                       'only'):
        check_ros_planner('aco')
    with pytest.raises(ConfigError, match="unknown planner 'boby'"):
        check_ros_planner('boby')


def _restored(pipe_map, cfg, defects, entries, roles=False):
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg), roles=roles)
    n, _ = restore(log, [{'kind': 'entry', 'entry': e} for e in entries])
    return n, log


def test_a_minmax_journal_replays_with_its_planned_swaps():
    """A restarted world replays the decisions with their swaps (and role-less statuses)."""
    pipe_map, cfg, defects = _mission(11, 4)
    world, _, _ = relay_plan(pipe_map, cfg, defects, silent=(2, 5))
    entries = copy.deepcopy(relay_plan.log.entries)
    assert any(e.get('swap') for e in entries) and any(e['kind'] == 'lost' for e in entries)
    n, log = _restored(pipe_map, cfg, defects, entries)
    assert n == len(entries) and log.over
    same_mission(log.engine.result('minmax'), world)
    unswapped = copy.deepcopy(entries)      # a replay that drops the swaps flies elsewhere
    for e in unswapped:
        e.pop('swap', None)
    with pytest.raises(JournalError, match='differs'):
        _restored(pipe_map, cfg, defects, unswapped)


def test_a_booby_journal_without_the_swap_field_still_replays():
    from test_replica import relay
    pipe_map, cfg, defects = _mission(3, 3)
    cfg = MissionConfig(**dict(cfg.as_dict(), zones_k=2, depot=tuple(cfg.depot)))
    relay(pipe_map, cfg, defects)
    old = copy.deepcopy(relay.log.entries)
    for e in old:
        if e['kind'] == 'decision':
            assert e.pop('swap') is False
    n, _ = _restored(pipe_map, cfg, defects, old, roles=True)
    assert n == len(old)


def test_the_swap_and_null_status_fields_are_checked():
    from booby_inspection import ros_protocol as rp
    base = {'uav': 'cf1', 'turn': 3, 'target': 5, 'ops': [], 'status': None, 'decide_s': 0.0}
    assert rp.check_decision(dict(base, swap=True), 0, 10, 0)['swap'] is True
    assert 'swap' not in rp.check_decision(dict(base), 0, 10, 0)      # absent: false
    for bad, why in ((dict(base, swap=True, target=-2), 'needs a target cell'),   # (a bool:
                     (dict(base, swap=True, target=-1), 'needs a target cell'),   # its type)
                     (dict(base, status=['boss', 0]), 'bad status')):
        with pytest.raises(rp.ProtocolError, match=why):
            rp.check_decision(bad, 0, 10, 0)
    entry = dict(base, kind='decision', seq=4, uav=0, flight=None)
    assert rp.check_entry(dict(entry, swap=True), 2, 10, 0)
    with pytest.raises(rp.ProtocolError, match='needs a target cell'):
        rp.check_entry(dict(entry, swap=True, target=-1), 2, 10, 0)
    with pytest.raises(rp.ProtocolError, match='one per UAV'):
        rp.check_plan({'planner': 'minmax', 'params': {}, 'plans': [[0]], 'swaps': [[]],
                       'checksum': ''}, 2, 1)
