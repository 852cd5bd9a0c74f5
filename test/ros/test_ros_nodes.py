"""Node logic with real rclpy nodes in one process (injected dependencies, deadlines)."""

import time

from booby_inspection import ros_protocol as rp
from booby_inspection.core.config import MissionConfig, resolve_path
from booby_inspection.core.defects import load_presets, make_scenario
from booby_inspection.core.map_io import load_map
from booby_inspection.core.planners.booby import BoobyPolicy
from booby_inspection.core.result import MissionResult, TIMING_METRICS
from booby_inspection.core.simulator import Simulator
from booby_inspection.nodes import codec
from booby_inspection.nodes.central_control import CentralControlNode
from booby_inspection.nodes.diagnostics import Diagnostics
from booby_inspection.nodes.metrics import MetricsNode
from booby_inspection.nodes.process_log import ProcessLog
from booby_inspection.nodes.runtime import make_executor, wait_acked
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
from booby_interfaces.msg import LogEntry
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import String

pytestmark = pytest.mark.ros

MAPS = {'tiny': ('maps/tiny_floor.yaml', (10, 10)), 'small': ('maps/small_floor.yaml', (30, 26))}


def mission(name, uavs, seed=1, severity='simple'):
    """Return (config, map, defect cells, names) of a small test mission."""
    path, depot = MAPS[name]
    cfg = MissionConfig.load(None, map=path, depot=depot, uavs=uavs, seed=seed,
                             severity=severity)
    pipe_map = load_map(resolve_path(path))
    presets = load_presets(resolve_path(cfg.scenarios_file))
    defects = make_scenario(pipe_map, severity, seed, presets).defects
    return cfg, pipe_map, defects, [f'cf{i + 1}' for i in range(uavs)]


def reference(cfg, pipe_map, defects, names):
    """Run the in-process simulator on the same mission; returns its MissionResult."""
    return Simulator(pipe_map, cfg.depot, defects, BoobyPolicy(), cfg, n_uavs=len(names),
                     uav_names=names, severity=cfg.severity).run()


def assert_same_mission(result, ref):
    """Check both have the same detections, per-UAV sequences and metrics (but timing)."""
    assert [d['cell'] for d in result.defects] == [d['cell'] for d in ref.defects]
    assert [d['time'] for d in result.defects] == [d['time'] for d in ref.defects]
    assert [d['uav'] for d in result.defects] == [d['uav'] for d in ref.defects]
    for mine, theirs in zip(result.tours, ref.tours):
        assert mine.name == theirs.name
        assert mine.cells == theirs.cells
        assert mine.times == theirs.times
        assert mine.waypoints == theirs.waypoints
        assert mine.roles == theirs.roles
        assert mine.swaps == theirs.swaps
        assert mine.distance == pytest.approx(theirs.distance, rel=1e-12)
    assert result.decisions == ref.decisions
    mine, theirs = result.metrics(), ref.metrics()
    for key in theirs:
        if key not in TIMING_METRICS:
            assert mine[key] == pytest.approx(theirs[key], rel=1e-12), key


def spin_until(executor, done, deadline_s):
    """Spin ``executor`` until ``done()`` or the deadline (s); returns done()."""
    end = time.monotonic() + deadline_s
    while not done() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    return done()


@pytest.fixture
def fleet_nodes(ros_context):
    """One node of each kind (tiny map, 2 UAVs), zones and replica built, not flying."""
    cfg, pipe_map, defects, names = mission('tiny', 2)
    kw = {'config': cfg, 'pipe_map': pipe_map, 'uav_names': names, 'context': ros_context}
    nodes = {'central_control': CentralControlNode(**kw),
             'uav': UavNode(uav_name='cf1', **kw),
             'metrics': MetricsNode(result_file='', **kw),
             'world': WorldNode(defect_cells=defects, **kw)}
    executor = make_executor(ros_context)
    for node in nodes.values():
        executor.add_node(node)
    assert spin_until(executor, lambda: nodes['uav'].replica is not None
                      and nodes['world'].gate.zones and nodes['metrics'].zones, 10)
    yield nodes
    for node in nodes.values():
        node.destroy_node()


@pytest.fixture
def started_world(ros_context):
    """Return a world node (small map, 2 UAVs) whose mission has started: cf1's turn 0 is open."""
    cfg, pipe_map, defects, names = mission('small', 2)
    world = WorldNode(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                      context=ros_context)
    world.gate.zones = {'k': 7, 'planning_s': 0.0}
    world.start()
    yield world
    world.destroy_node()


@pytest.fixture
def central_and_verdicts(ros_context):
    """Return (central_control on the small map with 4 UAVs, heard verdicts, executor, names)."""
    cfg, pipe_map, defects, names = mission('small', 4)
    central = CentralControlNode(config=cfg, pipe_map=pipe_map, uav_names=names,
                                 context=ros_context)
    verdicts = []
    probe = rclpy.create_node('probe', context=ros_context)
    probe.create_subscription(codec.topic_class('verdicts'), rp.TOPIC_VERDICTS,
                              lambda m: verdicts.append(codec.decode(m, 'verdict')),
                              rp.qos('ordered'))
    executor = make_executor(ros_context)
    executor.add_node(central)
    executor.add_node(probe)
    yield central, verdicts, executor, names
    probe.destroy_node()
    central.destroy_node()


@pytest.mark.serial     # answers ahead are taken only if the process is quick enough
@pytest.mark.parametrize('name, uavs, shared', [('tiny', 2, False), ('small', 4, False),
                                                ('small', 4, True), ('small', 4, 'refused')])
def test_in_process_nodes_reproduce_the_simulator(ros_context, tmp_path, name, uavs, shared):
    """
    ``shared``: the UAVs share one ProcessLog (one replica), as in a uav group process.

    ``refused``: the same, and the world takes no answer ahead but opens every such turn
    as any turn: the process sends the answer it gave ahead at once (a turn retry only
    every 30 s would not let the mission end in time).
    """
    cfg, pipe_map, defects, names = mission(name, uavs)
    ref = reference(cfg, pipe_map, defects, names)
    kw = {'context': ros_context}
    nodes = [CentralControlNode(config=cfg, pipe_map=pipe_map, uav_names=names, **kw),
             MetricsNode(config=cfg, pipe_map=pipe_map, uav_names=names,
                         result_file=str(tmp_path / 'r.json'), **kw)]
    host = rclpy.create_node('uav_group_cf1', context=ros_context)
    log = ProcessLog(host, Diagnostics(host, 'uav group cf1')) if shared else None
    nodes += [UavNode(uav_name=n, config=cfg, pipe_map=pipe_map, uav_names=names, log=log,
                      **kw) for n in names]
    retry = [Parameter('retry_period', value=30.0)] if shared == 'refused' else []
    world = WorldNode(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                      parameter_overrides=[Parameter('start_delay', value=0.0)] + retry, **kw)
    given = []          # turns a member answered with the answer given ahead
    if shared == 'refused':
        world.intake.take_ahead = lambda seq, uav: None
        decide = log.decide

        def counting(uav, seq):
            out = decide(uav, seq)
            if out is not None and out[2]:
                given.append(seq)
            return out
        log.decide = counting
    nodes.append(world)
    executor = make_executor(ros_context)
    for node in nodes + [host]:
        executor.add_node(node)
    try:
        ok = spin_until(executor, lambda: all(n.finished for n in nodes) or world.error, 60)
        assert world.error is None
        assert ok, [type(n).__name__ for n in nodes if not n.finished]
        assert all(n.exit_code == 0 for n in nodes)
        assert all(n.diag.rejected == 0 for n in nodes), [n.diag.counts for n in nodes]
        metrics = nodes[1]
        assert_same_mission(metrics.result, ref)
        assert_same_mission(MissionResult.from_json(str(tmp_path / 'r.json')), ref)
        if shared:
            assert {id(n.replica) for n in nodes[2:-1]} == {id(log.replica)}
            assert log.replica.deciders == frozenset(range(uavs)) and log.diag.rejected == 0
        assert (world.n_ahead > 0) == (shared is True), world.n_ahead   # answers ahead taken
        if shared == 'refused':         # none waited for the 30 s retry
            assert given and world.t_waiting < 30.0, (len(given), world.t_waiting)
    finally:
        for node in nodes + [host]:
            node.destroy_node()


def decision(uav, turn, target, ops=(), status=('primary', 0), **extra):
    fields = {'uav': uav, 'turn': turn, 'target': target, 'ops': list(ops),
              'status': list(status), 'decide_s': 1e-5}
    fields.update(extra)
    return codec.message('decision', **fields)


def other_version(msg):
    """Return ``msg`` as a payload of another protocol version (refused as malformed)."""
    msg.v = rp.VERSION + 1
    return msg


def test_world_rejects_bad_decisions(started_world):
    world, names, pipe_map = started_world, started_world.names, started_world.map
    world.intake.on_decision(decision('cf1', 0, 0), 0)
    world.intake.on_decision(decision('cf2', 2, 5), 1)
    seq, me = world.open[:2]                         # the first to arrive decides at seq 4
    other = 1 - me
    held = int(world.engine.target[other])           # still flying to it: reserved
    free = int(np.flatnonzero(~world.engine.world.inspected
                              & (world.engine.world.reserved_by < 0))[0])
    assert seq == 4 and held in (0, 5) and world.diag.rejected == 0
    cases = [       # (payload, the UAV whose topic it came on, the reason)
        (other_version(decision(names[me], seq, free)), me, 'malformed'),
        (decision(names[me], seq, free, ops=[['inspected', me]]), me, 'invalid'),  # no UAV op
        (decision('cf9', seq, free), me, 'impersonation'),         # no such UAV
        (decision(names[other], seq, free), me, 'impersonation'),  # another's name
        (decision(names[other], seq, free), other, 'duplicate'),   # not its turn
        (decision(names[me], 2, free), me, 'duplicate'),           # an old turn
        (decision(names[me], 9, free), me, 'future'),
        (decision(names[me], seq, pipe_map.n_cells), me, 'invalid'),   # off the map
        (decision(names[me], seq, held), me, 'invalid'),           # reserved by the other
        (decision(names[me], seq, free, ops=[['withdraw', other]]), me, 'invalid'),
        (decision(names[me], seq, free, status=['boss', 0]), me, 'invalid'),
    ]
    for count, (msg, sender, reason) in enumerate(cases, 1):
        world.intake.on_decision(msg, sender)
        assert world.diag.rejected == count, (reason, world.diag.counts)
        assert world.diag.counts.get(reason), (reason, world.diag.counts)
        assert world.open[:2] == (seq, me) and world.candidate is None
    claim = decision(names[me], seq, free, ops=[['role', me, 'primary', 2]])
    world.intake.on_decision(claim, me)
    assert world.candidate is not None and world.open[:2] == (seq, me)  # awaits a verdict
    world.intake.on_verdict(codec.message('verdict', turn=seq, uav=names[me], ok=False,
                                          reason='zone 2 has a primary'))
    assert world.open[:2] == (seq, me) and world.diag.counts['claim'] == 1
    world.intake.on_decision(decision(names[me], seq, free), me)
    accepted = world.mission.entries[seq + 1]
    assert (accepted['kind'], accepted['uav'], accepted['target']) == ('decision', me, free)
    assert accepted['flight']['cell'] == free and world.open[0] == seq + 2
    world.intake.on_decision(decision(names[me], seq, free), me)
    assert world.diag.counts['duplicate'] == 3


def test_central_control_arbitrates_claims(central_and_verdicts):
    central, verdicts, executor, names = central_and_verdicts
    board = central.board
    held = [z for z in range(central.zoning.k) if board.primary_of[z] >= 0]
    free = [z for z in range(central.zoning.k) if board.primary_of[z] < 0]
    holder = int(board.primary_of[held[0]])
    other = next(u for u in range(4) if board.role[u] != 'primary')
    assert 'already has primary' in board.check_claim([('role', other, 'primary',
                                                        held[0])])
    assert board.check_claim([('role', other, 'primary', free[0])]) == ''
    assert board.check_claim([('role', holder, 'primary', held[0])]) == ''
    # a turn for `other`, then its two claims: one valid, one on a held zone
    central.on_log(codec.message('log', entries=[
        {'seq': 0, 'kind': 'turn', 'uav': other, 't': 0.0, 'arrival': None}]))
    central.on_decision(decision(names[other], 0, 1,
                                 ops=[['role', other, 'primary', held[0]]]), other)
    central.on_log(codec.message('log', entries=[
        {'seq': 1, 'kind': 'turn', 'uav': other, 't': 0.0, 'arrival': None}]))
    central.on_decision(decision(names[other], 1, 1,
                                 ops=[['role', other, 'primary', free[0]]]), other)
    central.on_decision(other_version(decision(names[other], 1, 1)), other)
    central.on_decision(decision('cf77', 1, 1, ops=[['role', 0, 'primary', 0]]), 0)
    central.on_decision(decision(names[other], 0, 1,       # stale turn
                                 ops=[['role', other, 'primary', free[0]]]), other)
    central.on_log(codec.message('log', entries=[
        {'seq': 1, 'kind': 'turn', 'uav': other, 't': 0.0, 'arrival': None}]))
    assert spin_until(executor, lambda: len(verdicts) >= 2, 10)
    assert [v['ok'] for v in verdicts] == [False, True]
    assert central.diag.counts == {'claim': 1, 'invalid': 1, 'impersonation': 1,
                                   'stale': 1, 'duplicate': 1}


def test_uav_rejects_bad_log_input(ros_context):
    cfg, pipe_map, defects, names = mission('tiny', 2)
    central = CentralControlNode(config=cfg, pipe_map=pipe_map, uav_names=names,
                                 context=ros_context)
    uav = UavNode(uav_name='cf1', config=cfg, pipe_map=pipe_map, uav_names=names,
                  context=ros_context)
    executor = make_executor(ros_context)
    executor.add_node(central)
    executor.add_node(uav)
    try:
        assert spin_until(executor, lambda: uav.replica is not None, 10)
        uav.log.on_turn(other_version(codec.message('log', entries=[])), 0)
        uav.log.on_turn(codec.message('log', entries=[LogEntry(seq=0, kind='turn', uav=7)]), 0)
        uav.log.on_turn(codec.message('log', entries=[LogEntry(seq=0, kind='arrived')]), 0)
        assert uav.diag.counts == {'malformed': 3}
        uav.log.on_turn(codec.message('log', entries=[
            {'seq': 0, 'kind': 'turn', 'uav': 1, 't': 0.0, 'arrival': None}]), 0)
        uav.log.on_turn(codec.message('log', entries=[
            {'seq': 0, 'kind': 'turn', 'uav': 1, 't': 0.0, 'arrival': None}]), 0)
        assert uav.diag.counts['duplicate'] == 1 and uav.log.reader.next_seq == 1
        assert not uav.finished
        with pytest.raises(Exception, match='not among'):
            UavNode(uav_name='cf9', config=cfg, pipe_map=pipe_map, uav_names=names,
                    context=ros_context)
    finally:
        uav.destroy_node()
        central.destroy_node()


def test_a_flood_of_rejected_input_is_counted_but_logged_and_published_sparingly(ros_context):
    node = rclpy.create_node('flooded', context=ros_context)
    heard = []
    node.create_subscription(DiagnosticArray, '/diagnostics', heard.append, 1000)
    diag = Diagnostics(node, 'flooded', log_period=0.3, publish_period=0.3)
    lines = []

    class Logger:
        def warning(self, text):
            lines.append(text)

    node.get_logger = Logger
    executor = make_executor(ros_context)
    executor.add_node(node)
    try:
        assert spin_until(executor, lambda: diag.pub.get_subscription_count() > 0, 10)
        t0 = time.monotonic()
        for i in range(2000):
            diag.reject('impersonation' if i % 2 else 'future', f'input {i}')
        burst = time.monotonic() - t0
        assert diag.counts == {'impersonation': 1000, 'future': 1000}
        assert diag.rejected == 2000
        # each reason logged once per log_period, the next line telling how many were held
        assert 2 <= len(lines) <= 2 * (2 + burst / 0.3)
        assert lines[0] == 'rejected input (future): input 0'
        time.sleep(0.35)
        diag.reject('future', 'input 2000')
        assert lines[-1].startswith('rejected input (future): input 2000 (and ')
        assert 'more since the last such line' in lines[-1]
        # the counts go out at most once per publish_period; a periodic tick sends the last
        assert spin_until(executor, lambda: diag.maybe_publish(0.3) or (
            heard and heard[-1].status[0].values[0].value == '2001'), 5)
        assert len(heard) <= 2 + (time.monotonic() - t0) / 0.3
    finally:
        node.destroy_node()


def test_wait_acked_returns_once_every_reader_has_the_samples(ros_context):
    node = rclpy.create_node('acker', context=ros_context)
    got = []
    node.create_subscription(String, '/acked', got.append, rp.qos('latched'))
    pub = node.create_publisher(String, '/acked', rp.qos('latched'))
    quick = node.create_publisher(String, '/quick', rp.qos('telemetry'))   # best effort
    executor = make_executor(ros_context)
    executor.add_node(node)
    try:
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 10)
        pub.publish(String(data='last words'))
        quick.publish(String(data='gone'))
        t0 = time.monotonic()
        assert wait_acked([pub, quick], 5.0) == []
        assert time.monotonic() - t0 < 5.0
        assert spin_until(executor, lambda: got, 5) and got[-1].data == 'last words'
    finally:
        node.destroy_node()


UAV_PROBE = r"""
import sys, rclpy
from booby_inspection import ros_protocol as rp
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.replica import MissionReplica
from booby_inspection.nodes.uav import UavNode
import numpy as np
rclpy.init()
cfg = MissionConfig.load(None, map='maps/tiny_floor.yaml', depot=(10, 10), uavs=2)
node = UavNode(uav_name='cf1', config=cfg, uav_names=['cf1', 'cf2'])
labels = (np.arange(node.map.n_cells) * 2 // node.map.n_cells).tolist()
zoning = rp.zoning_from_labels(node.map, labels)
replica = MissionReplica(node.map, cfg, 2, zoning=zoning, deciders=[0, 1],
                         assignment=[(0, 'primary', 0), (1, 'secondary', -1)])
for uav in (0, 1):      # the primary's and the secondary's (join) paths
    replica.apply({'seq': uav, 'kind': 'turn', 'uav': uav, 't': 0.0, 'arrival': None})
    assert replica.decide(uav).target >= 0
print(sorted({m.split('.')[0] for m in sys.modules} & {'scipy', 'sklearn', 'matplotlib'}))
"""


def test_a_uav_process_imports_neither_scipy_nor_scikit_learn(repo_root, ros_domain_id):
    # 16 of a mission's 20 processes are uav nodes: scipy alone cost each ~0.4 s to import
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, '-c', UAV_PROBE], cwd=repo_root, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == '[]', proc.stdout


@pytest.mark.parametrize('module', ['central_control', 'uav', 'world', 'metrics'])
def test_node_executables_answer_help(module, capsys):
    import importlib
    main = importlib.import_module(f'booby_inspection.nodes.{module}').main
    assert main(['--help']) == 0
    out = capsys.readouterr().out
    assert f'ros2 run booby_inspection {module}' in out and 'use_sim_time' in out


@pytest.mark.parametrize('argv, words', [
    (['--uavs', '99'], '99 UAVs requested'),
    (['--map', 'maps/no_such_map.yaml'], 'no_such_map'),
    (['--map', 'maps/small_floor.yaml', '--depot', '500', '500'], 'off the'),
    (['--domain-id', '999'], 'domain-id'),
])
def test_mission_runner_rejects_bad_arguments(argv, words, tmp_path, capsys):
    from booby_inspection.commands import mission_cmd
    assert mission_cmd.main(argv + ['--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert words in err and 'Traceback' not in err


def test_a_second_or_malformed_zone_table_is_refused_by_every_node(fleet_nodes):
    uav, world, metrics = fleet_nodes['uav'], fleet_nodes['world'], fleet_nodes['metrics']
    pipe_map = world.map
    kept = [uav.zones, world.gate.zones, metrics.zones]
    labels = [int(v) for v in (np.arange(pipe_map.n_cells) % 2)]     # another valid table
    other = {'map': pipe_map.name, 'n_cells': pipe_map.n_cells, 'k': 2, 'labels': labels,
             'seed': 9, 'checksum': rp.labels_checksum(labels), 'planning_s': 0.5}
    forged = [codec.message('zones', **other),
              codec.message('zones', **dict(other, k=3)),                # not its labels' k
              codec.message('zones', **dict(other, planning_s=float('nan')))]
    for node, handler in ((uav, uav.log.on_zones), (world, world.gate.on_zones),
                          (metrics, metrics.on_zones)):
        for msg in forged:
            handler(msg)
        assert node.diag.counts.get('malformed') == 3, node.diag.counts
    assert [uav.zones, world.gate.zones, metrics.zones] == kept
    assert metrics.planning_s == kept[2]['planning_s']


def test_a_failure_of_the_worlds_own_code_aborts_the_mission_cleanly(ros_context):
    cfg, pipe_map, defects, names = mission('tiny', 2)
    world = WorldNode(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                      context=ros_context)
    try:
        def broken():
            raise RuntimeError('a bug')
        world.gate.poll = broken
        world.tick()                                       # must not raise out of the timer
        assert world.finished and world.exit_code == 1 and 'a bug' in world.error
    finally:
        world.destroy_node()


def test_an_engine_refusal_ends_the_mission_as_it_would_in_process(started_world):
    world = started_world
    world.engine.world.reserve(5, 1)       # the engine's record changed under the check
    world.accept(0, {'target': 5, 'ops': [], 'status': ['primary', 0], 'decide_s': 0.0})
    assert world.finished and world.exit_code == 1
    assert 'refused the decision of cf1 at turn 0' in world.error
    assert world.open is None


def test_central_control_judges_a_claim_even_after_an_entry_it_cannot_apply(
        central_and_verdicts):
    central, verdicts, executor, names = central_and_verdicts
    free = next(z for z in range(central.zoning.k) if central.board.primary_of[z] < 0)
    other = next(u for u in range(4) if central.board.role[u] != 'primary')
    central.on_decision(decision(names[other], 0, 1,
                                 ops=[['role', other, 'primary', free]]), other)
    # its turn entry carries an arrival at a cell nobody reserved: it cannot be applied
    central.on_log(codec.message('log', entries=[
        {'seq': 0, 'kind': 'turn', 'uav': other, 't': 0.0,
         'arrival': {'uav': other, 'cell': 3, 'defect': False}}]))
    assert central.diag.counts.get('violation') == 1
    assert spin_until(executor, lambda: verdicts, 10)
    assert verdicts[0]['turn'] == 0 and verdicts[0]['ok']
