"""The runner's supervision policy (commands/supervision.py): the table, without processes."""

from booby_inspection.commands.supervision import final_error, Supervisor

ROLES = {'central_control': 'central_control', 'metrics': 'metrics', 'uav_cf1': 'uav',
         'uavs_2': 'uav', 'world': 'world'}
MEMBERS = {'uav_cf1': ('cf1',), 'uavs_2': ('cf2', 'cf3')}
RUNNING = dict.fromkeys(ROLES)


def _boss(realtime=False, restarts=3, metrics_restarts=3, roles=ROLES):
    return Supervisor(roles, MEMBERS, {'restarts': restarts,
                                       'metrics_restarts': metrics_restarts},
                      realtime=realtime, end_grace=5.0, timeout=100.0, t0=0.0)


def _kinds(actions):
    return [(a.kind, a.name) for a in actions]


def test_a_killed_world_or_central_control_is_restarted_within_one_shared_budget():
    boss = _boss(restarts=2)
    act = boss.step(dict(RUNNING, world=-9), 1.0)
    assert _kinds(act) == [('restart', 'world')]
    assert act[0].message == ('[mission] world exited with status -9; restarting it (1/2), '
                              'it goes on from its journal')
    act = boss.step(dict(RUNNING, central_control=-9), 2.0)
    assert _kinds(act) == [('restart', 'central_control')]
    assert '(2/2), it rebuilds its board from the log' in act[0].message
    act = boss.step(dict(RUNNING, world=-9), 3.0)      # the budget is spent
    assert _kinds(act) == [('fatal', 'world')]
    assert 'the mission cannot go on without it' in act[0].message


def test_an_error_exit_or_a_real_time_mission_is_fatal_at_once():
    assert _kinds(_boss().step(dict(RUNNING, world=1), 1.0)) == [('fatal', 'world')]
    assert _kinds(_boss().step(dict(RUNNING, central_control=2), 1.0)) == [
        ('fatal', 'central_control')]
    assert _kinds(_boss(realtime=True).step(dict(RUNNING, world=-9), 1.0)) == [
        ('fatal', 'world')]
    roles = dict(ROLES, crazyflie_server='server')
    assert _kinds(_boss(roles=roles).step(dict(RUNNING, crazyflie_server=-15), 1.0)) == [
        ('fatal', 'crazyflie_server')]


def test_metrics_restart_while_the_world_runs_on_their_own_budget():
    boss = _boss(restarts=0, metrics_restarts=1)
    act = boss.step(dict(RUNNING, metrics=1), 1.0)
    assert _kinds(act) == [('restart', 'metrics')] and 'it replays the log' in act[0].message
    assert _kinds(boss.step(dict(RUNNING, metrics=-9), 2.0)) == [('fatal', 'metrics')]
    after_world = _boss().step(dict(RUNNING, world=0, metrics=1), 1.0)
    assert _kinds(after_world) == [('fatal', 'metrics')]


def test_a_uav_process_is_lost_once_and_landers_come_only_when_needed():
    boss = _boss()
    act = boss.step(dict(RUNNING, uavs_2=-9), 1.0)
    assert _kinds(act) == [('lost', 'uavs_2')]
    assert 'the fleet goes on without its UAVs cf2, cf3' in act[0].message
    assert boss.step(dict(RUNNING, uavs_2=-9), 2.0) == []       # said once
    live = _boss(realtime=True)
    act = live.step(dict(RUNNING, uav_cf1=-9), 1.0)
    assert _kinds(act) == [('lost', 'uav_cf1'), ('land', 'uav_cf1')]
    assert act[1].robots == ('cf1',) and 'without it (' in act[0].message
    assert _kinds(_boss(realtime=True).step(dict(RUNNING, uav_cf1=3), 1.0)) == [
        ('lost', 'uav_cf1')]       # declared lost: it landed itself


def test_the_end_waits_for_metrics_and_the_uavs_within_their_graces():
    boss = _boss()
    assert boss.step(dict(RUNNING, world=0), 10.0) == []
    assert boss.step(dict(RUNNING, world=0, metrics=0), 14.0) == []      # uavs within grace
    assert _kinds(boss.step(dict(RUNNING, world=0, metrics=0), 15.5)) == [('done', '')]
    done = {'world': 0, 'metrics': 0, 'uav_cf1': 0, 'uavs_2': 0, 'central_control': None}
    assert _kinds(_boss().step(done, 1.0)) == [('done', '')]
    slow = _boss()
    slow.step(dict(RUNNING, world=0), 10.0)
    act = slow.step(dict(RUNNING, world=0), 30.5)
    assert _kinds(act) == [('error', '')] and 'did not finish within 20 s' in act[0].message
    act = _boss().step(RUNNING, 100.5)
    assert _kinds(act) == [('error', '')] and 'did not end within 100 s' in act[0].message


def test_the_final_verdict():
    assert final_error({'world': 0, 'metrics': 0, 'central_control': -2}) is None
    assert final_error({'world': 1, 'metrics': 0, 'central_control': 0}) == ('world', 1)
    assert final_error({'world': 0, 'metrics': -15, 'central_control': 0}) == ('metrics', -15)
    assert final_error({'world': -2, 'metrics': -2, 'central_control': -2}) == ('world', -2)
