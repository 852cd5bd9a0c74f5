"""The mission journal and the restore from it, without ROS: a restarted mission is the same."""

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.engine import MissionEngine, MissionOver
from booby_inspection.core.journal import header, JournalError, JournalWriter, read_journal
from booby_inspection.core.log_restore import due_losses, loss_record, restore
from booby_inspection.core.mission_log import MissionLog
from booby_inspection.core.planners.booby import initial_assignment
from booby_inspection.core.replica import MissionReplica
from booby_inspection.core.zoning import make_zones
from hypothesis import given, HealthCheck, settings, strategies as st
from maps_for_tests import battery_for, line_map
import numpy as np
import pytest
from test_replica import same_mission

MISSION = {'map': 'line', 'seed': 1, 'uavs': 3}


def test_records_round_trip_and_a_torn_tail_is_cut_back(tmp_path):
    path = tmp_path / 'j.log'
    writer = JournalWriter(path, fsync_period=0.0)
    writer.append(header(MISSION))
    writer.append(*({'kind': 'entry', 'entry': {'seq': i}} for i in range(5)))
    writer.close()
    records, warnings = read_journal(path, header(MISSION))
    assert [r['entry']['seq'] for r in records[1:]] == [0, 1, 2, 3, 4] and warnings == []
    whole = path.read_bytes()
    path.write_bytes(whole[:-7])               # power lost in the middle of the last write
    records, warnings = read_journal(path, header(MISSION))
    assert [r['entry']['seq'] for r in records[1:]] == [0, 1, 2, 3]
    assert 'cut' in warnings[0] and path.read_bytes() == whole[:whole.rindex(b'\n', 0, -1) + 1]
    JournalWriter(path).append({'kind': 'entry', 'entry': {'seq': 4}})  # it goes on from there
    assert len(read_journal(path, header(MISSION))[0]) == 6


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, 10 ** 6), flip=st.booleans())
def test_any_damage_keeps_exactly_the_records_before_it(tmp_path, cut, flip):
    path = tmp_path / 'j.log'
    path.unlink(missing_ok=True)
    writer = JournalWriter(path)
    writer.append(header(MISSION), *({'kind': 'entry', 'entry': {'seq': i, 'x': 'y' * i}}
                                     for i in range(12)))
    writer.close()
    whole = path.read_bytes()
    at = len(whole.split(b'\n')[0]) + 1 + cut % (len(whole) - len(whole.split(b'\n')[0]) - 1)
    damaged = (whole[:at] + bytes([whole[at] ^ 0x20]) + whole[at + 1:]) if flip else whole[:at]
    path.write_bytes(damaged)
    records, _ = read_journal(path, header(MISSION))
    intact = whole[:at].count(b'\n')           # the lines wholly before the damage
    assert len(records) == intact
    assert path.read_bytes() == whole[:len(b''.join(whole.splitlines(keepends=True)[:intact]))]


def test_another_missions_or_versions_journal_is_refused(tmp_path):
    path = tmp_path / 'j.log'
    JournalWriter(path).append(header(MISSION))
    with pytest.raises(JournalError, match='seed 1 .this mission: 2'):
        read_journal(path, header({**MISSION, 'seed': 2}))
    other = header(MISSION)
    other['code'] = '0' * 16
    with pytest.raises(JournalError, match='code'):
        read_journal(path, other)
    (tmp_path / 'x.log').write_text('not a journal\n')
    with pytest.raises(JournalError, match='no valid header'):
        read_journal(tmp_path / 'x.log', header(MISSION))
    with pytest.raises(JournalError, match='No such file'):
        read_journal(tmp_path / 'missing.log', header(MISSION))


# -- restore -------------------------------------------------------------------
def fly(pipe_map, cfg, defects, path, crash_at=None, lose=None, torn=False):
    """
    Fly a journaled mission through a MissionLog and UAV replicas; returns the result.

    ``crash_at``: after this many entries the driver dies; a new one restores the mission
    from the journal and goes on. ``lose``: (uav, entries) — the driver finds that UAV dead
    once the log has that many entries (a heartbeat timeout). ``torn``: the driver dies
    after a step but before it journals (and so publishes) that step's entries; a UAV
    whose decision was lost answers its turn again, the same (as a uav node does).
    Every UAV is in one uav process, so turn entries name the UAVs asked next (``then``);
    a new driver learns the process only after its restore (as the world, from heartbeats).
    """
    n = cfg.uavs
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    assignment = initial_assignment(zoning, n, cfg.seed)
    uavs = [MissionReplica(pipe_map, cfg, n, zoning=zoning, assignment=assignment, deciders=[u])
            for u in range(n)]
    triggered, dead = set(), set()     # losses the source found once; UAVs this driver knows dead
    process = {'name': 'uavs_1'}       # what the driver knows of the UAVs' process

    def driver():
        log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg),
                         group=lambda u: process['name'])
        journal = JournalWriter(path)

        def source(clock):
            if lose and lose[0] not in triggered and len(log.entries) >= lose[1]:
                triggered.add(lose[0])
                dead.add(lose[0])
                journal.append(loss_record(log, lose[0]))
                return [lose[0]]
            return []
        log.engine.loss_source = source
        return log, journal
    log, journal = driver()
    journal.append(header(MISSION))
    applied, written, crashed = 0, 0, False
    answers = {}
    while True:
        step = None if log.open_turn else log.advance()
        due = crash_at is not None and not crashed and len(log.entries) >= crash_at
        if not (due and torn):
            journal.append(*({'kind': 'entry', 'entry': e} for e in log.entries[written:]))
            written = len(log.entries)
        if due:
            crashed = True                          # the driver dies; another takes over
            log, journal = driver()
            records, _ = read_journal(path, header(MISSION))
            process['name'] = None
            _, pending = restore(log, records)
            process['name'] = 'uavs_1'
            dead.clear()                            # the new driver knows what the log says
            dead.update(u for u in range(n) if not log.engine.alive[u])
            live = log.engine.loss_source

            def source(clock):
                due = due_losses(log, pending)
                dead.update(due)
                return live(clock) + due
            log.engine.loss_source = source
            journaled = sum(r['kind'] == 'entry' for r in records)
            journal.append(*({'kind': 'entry', 'entry': e} for e in log.entries[journaled:]))
            written = len(log.entries)
            continue
        for entry in log.entries[applied:]:
            for replica in uavs:
                replica.apply(entry)
        applied = len(log.entries)
        if isinstance(step, MissionOver) or log.over:
            break
        u = log.open_turn[1]
        if u in dead:
            log.gone(u)
            continue
        turn = log.open_turn[0]
        decision = answers.get((u, turn)) or uavs[u].decide(u)
        answers[(u, turn)] = decision
        log.decide(u, decision.target, decision.ops, decision.status, 0.0)
    return log.engine.result('booby', decision_time=0.0), log


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 3000), uavs=st.integers(2, 5), crash=st.floats(0.0, 1.0),
       lose=st.one_of(st.none(), st.floats(0.0, 1.0)), torn=st.booleans())
def test_a_mission_restored_from_its_journal_ends_as_the_uninterrupted_one(
        tmp_path, seed, uavs, crash, lose, torn):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=uavs, seed=seed, zones_k=2, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 1.6))
    defects = np.random.default_rng(seed).choice(pipe_map.n_cells, size=5, replace=False)
    for old in tmp_path.glob('*.log'):
        old.unlink()
    ref, ref_log = fly(pipe_map, cfg, defects, tmp_path / 'ref.log')
    total = len(ref_log.entries)
    loss = None if lose is None else (1, int(lose * total * 0.8))
    if loss:
        ref, ref_log = fly(pipe_map, cfg, defects, tmp_path / 'ref2.log', lose=loss)
    got, log = fly(pipe_map, cfg, defects, tmp_path / 'j.log', crash_at=int(crash * total),
                   lose=loss, torn=torn)
    same_mission(got, ref)
    assert [e.get('seq') for e in log.entries] == list(range(len(ref_log.entries)))
    records, _ = read_journal(tmp_path / 'j.log', header(MISSION))
    assert [r['entry'] for r in records if r['kind'] == 'entry'] == ref_log.entries
    assert log.entries == ref_log.entries       # 'then' too: as the world published them


def test_a_restored_log_names_the_uavs_asked_next_as_journaled(tmp_path):
    """'then' is not replayed but restored: the world checks answers ahead against it."""
    pipe_map, depot = line_map(3)
    cfg = MissionConfig(uavs=4, seed=3, zones_k=2, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 1.6))
    defects = np.random.default_rng(3).choice(pipe_map.n_cells, size=5, replace=False)
    _, ref_log = fly(pipe_map, cfg, defects, tmp_path / 'ref.log')
    last = max(e['seq'] for e in ref_log.entries if 'then' in e)
    _, log = fly(pipe_map, cfg, defects, tmp_path / 'j.log', crash_at=last + 1)
    assert log.entries == ref_log.entries


def test_a_journal_that_does_not_replay_is_refused(tmp_path):
    pipe_map, depot = line_map(3)
    cfg = MissionConfig(uavs=2, seed=3, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 1.6))
    _, log = fly(pipe_map, cfg, [1, 2], tmp_path / 'j.log')
    records, _ = read_journal(tmp_path / 'j.log', header(MISSION))
    decision = next(r for r in records if r['kind'] == 'entry'
                    and r['entry']['kind'] == 'decision' and r['entry']['target'] >= 0)
    decision['entry']['flight']['leg_distance'] += 1.0     # not what this engine computes
    with pytest.raises(JournalError, match='differs at entry'):
        restore(MissionLog(MissionEngine(pipe_map, cfg.depot, [1, 2], cfg)), records)


def test_a_loss_found_after_the_last_journaled_entry_is_reached_on_restore(tmp_path):
    # the driver wrote the loss record, then died before the entries that follow it
    pipe_map, depot = line_map(5)
    cfg = MissionConfig(uavs=3, seed=5, zones_k=2, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 1.6))
    defects = [1, 4, 7]
    _, ref_log = fly(pipe_map, cfg, defects, tmp_path / 'j.log', lose=(1, 12))
    records, _ = read_journal(tmp_path / 'j.log', header(MISSION))
    cut = next(i for i, r in enumerate(records) if r['kind'] == 'loss') + 1
    log = MissionLog(MissionEngine(pipe_map, cfg.depot, defects, cfg))
    n, pending = restore(log, records[:cut])
    assert log.entries == ref_log.entries[:len(log.entries)]
    assert [u for _, _, u in pending] == [1] or log.engine.record.tours[1].lost_at is not None


@pytest.mark.parametrize('seed', [5, 8, 13])
def test_a_driver_dying_between_a_loss_and_its_entries_restores_the_same_mission(
        tmp_path, seed):
    pipe_map, depot = line_map(seed)
    cfg = MissionConfig(uavs=3, seed=seed, zones_k=2, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 1.6))
    defects = np.random.default_rng(seed).choice(pipe_map.n_cells, size=5, replace=False)
    loss = (1, 14)
    ref, ref_log = fly(pipe_map, cfg, defects, tmp_path / 'ref.log', lose=loss)
    pending_seen = 0
    for crash_at in range(loss[1], loss[1] + 4):    # around the step that finds the loss
        path = tmp_path / f'j{crash_at}.log'
        got, log = fly(pipe_map, cfg, defects, path, crash_at=crash_at, lose=loss, torn=True)
        same_mission(got, ref)
        assert log.entries == ref_log.entries
        records, _ = read_journal(path, header(MISSION))
        first_loss = next(i for i, r in enumerate(records) if r['kind'] == 'loss')
        at = records[first_loss]['entries']
        pending_seen += all(r['kind'] != 'entry' or r['entry']['seq'] < at
                            for r in records[:first_loss])
    assert pending_seen >= 1
