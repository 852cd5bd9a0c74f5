"""Hostile input and message faults, with real rclpy nodes in one process."""

import functools

from booby_inspection import ros_protocol as rp
from booby_inspection.nodes import codec
from booby_inspection.nodes.central_control import CentralControlNode
from booby_inspection.nodes.codec import op_list
from booby_inspection.nodes.log_codec import entry_dict
from booby_inspection.nodes.metrics import MetricsNode
from booby_inspection.nodes.runtime import make_executor
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
from booby_interfaces.msg import LogEntry, Op
from fault_nodes import FaultyCentralControl, FaultyUav, FaultyWorld
from hypothesis import given, HealthCheck, settings, strategies as st
import pytest
import rclpy
from rclpy.parameter import Parameter
from test_ros_nodes import (assert_same_mission, fleet_nodes, mission,  # noqa: F401
                            reference, spin_until)
import typed_fuzz

pytestmark = pytest.mark.ros


def fly(context, cfg, pipe_map, defects, names, params=(), extra_nodes=(), deadline=90,
        faulty=False):
    """
    Fly an in-process mission (every node on one executor); returns (world, metrics, nodes).

    ``faulty``: world, central_control and uav nodes from test/fault_nodes.py (they take
    ``fault_injection`` among ``params``).
    """
    central, uav, world = ((FaultyCentralControl, FaultyUav, FaultyWorld) if faulty else
                           (CentralControlNode, UavNode, WorldNode))
    kw = {'context': context, 'parameter_overrides': list(params)}
    nodes = [central(config=cfg, pipe_map=pipe_map, uav_names=names, **kw),
             MetricsNode(config=cfg, pipe_map=pipe_map, uav_names=names, result_file='',
                         **kw)]
    nodes += [uav(uav_name=n, config=cfg, pipe_map=pipe_map, uav_names=names, **kw)
              for n in names]
    world = world(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                  context=context, parameter_overrides=[
                      Parameter('start_delay', value=0.0)] + list(params))
    nodes.append(world)
    executor = make_executor(context)
    for node in nodes + list(extra_nodes):
        executor.add_node(node)
    try:
        spin_until(executor, lambda: all(n.finished for n in nodes) or world.error, deadline)
    finally:
        for node in nodes:
            node.destroy_node()
    return world, nodes[1], nodes


# -- message faults ----------------------------------------------------------
@pytest.mark.parametrize('seed', [1, 2])
def test_dropped_duplicated_reordered_messages_change_nothing(ros_context, seed):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    params = [Parameter('fault_injection', value=f'drop=0.1,dup=0.1,reorder=0.1,seed={seed}'),
              Parameter('retry_period', value=0.05)]
    world, metrics, nodes = fly(ros_context, cfg, pipe_map, defects, names, params,
                                faulty=True)
    assert world.error is None
    assert all(n.finished and n.exit_code == 0 for n in nodes), \
        [(type(n).__name__, n.finished, n.exit_code) for n in nodes]
    stats = [p.stats for p in world.fanout.turn_pubs + [world.fanout.log_pub]]
    assert sum(s['dropped'] for s in stats) > 5 and sum(s['duplicated'] for s in stats) > 5
    assert sum(s['reordered'] for s in stats) > 5
    assert_same_mission(metrics.result, ref)       # exactly once, nothing lost, same mission
    assert_same_mission(world.result, ref)
    assert 'record_mismatch' not in metrics.diag.counts


# -- a foreign node on the domain ----------------------------------------------
def test_a_foreign_nodes_decisions_and_claims_are_refused(ros_context):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    intruder = rclpy.create_node('intruder', context=ros_context)
    # it publishes on cf1's own topics (no SROS2 here to stop it) and on one of its own
    pubs = [intruder.create_publisher(codec.topic_class('decision'), topic, rp.qos('ordered'))
            for topic in (rp.decision_topic('cf1'), rp.claim_topic('cf1'),
                          rp.decision_topic('intruder'))]
    beat = intruder.create_publisher(codec.topic_class('heartbeat'), rp.heartbeat_topic('cf1'),
                                     rp.qos('telemetry'))
    turn = [0]

    def vandalise():
        turn[0] += 1
        for name in ('intruder', 'cf1'):   # a foreign name, and a fleet name out of turn
            fields = {'uav': name, 'turn': 10 ** 6 + turn[0], 'status': ['primary', 0],
                      'decide_s': 0.0}
            for target, ops in ((turn[0] % pipe_map.n_cells, []),                  # a cell
                                (rp.WAIT, [['role', 0, 'primary', 1]]),             # a zone
                                (rp.WAIT, [['post', 'join', 0, 1], ['take', 0, 0]])):  # requests
                msg = codec.message('decision', target=target, ops=ops, **fields)
                for pub in pubs:
                    pub.publish(msg)
        beat.publish(codec.message('heartbeat', uav='intruder', n=1))

    intruder.create_timer(0.01, vandalise)
    world, metrics, nodes = fly(ros_context, cfg, pipe_map, defects, names,
                                extra_nodes=[intruder])
    intruder.destroy_node()
    central = nodes[0]
    seen = f'world {world.diag.counts}, central {central.diag.counts}, error {world.error}'
    assert world.error is None, seen
    assert_same_mission(metrics.result, ref)
    assert world.diag.counts.get('impersonation', 0) > 10, seen    # decisions + heartbeats
    assert world.diag.counts.get('future', 0) > 10, seen           # cf1 out of turn
    assert central.diag.counts.get('impersonation', 0) > 10, seen  # claims naming another UAV


# -- fuzzing: typed messages with every field over its whole type (test/typed_fuzz.py) --
@settings(max_examples=300, deadline=None)
@given(data=st.data(), key=st.sampled_from(sorted(codec.KIND_TOPIC)))
def test_decode_raises_only_protocol_errors(data, key):
    msg = data.draw(typed_fuzz.messages(codec.topic_class(codec.KIND_TOPIC[key])))
    try:
        payload = codec.decode(msg, key)
    except rp.ProtocolError:
        assert msg.v != rp.VERSION or key in ('log', 'plan', 'summary'), msg
        return
    assert payload['v'] == rp.VERSION and payload['type'] == key


@settings(max_examples=300, deadline=None)
@given(entry=typed_fuzz.messages(LogEntry), ops=st.lists(typed_fuzz.messages(Op), max_size=4),
       target=typed_fuzz.scalar('int32'))
def test_checkers_raise_only_protocol_errors(entry, ops, target):
    for check in (lambda: rp.check_entry(entry_dict(entry), 4, 195, 7),
                  lambda: rp.check_ops([op_list(op) for op in ops], 1, 7),
                  lambda: rp.check_target(target, 195), lambda: rp.check_cell(target, 195)):
        try:
            check()
        except rp.ProtocolError:
            pass


def test_zone_tables_raise_only_protocol_errors():
    _, pipe_map, _, _ = mission('tiny', 2)

    @settings(max_examples=200, deadline=None)
    @given(labels=st.lists(typed_fuzz.scalar('int32'), max_size=60))
    def check(labels):
        try:
            rp.zoning_from_labels(pipe_map, labels)
        except rp.ProtocolError:
            pass
    check()


CALLBACKS = {
    'world': ('gate.on_ready', 'gate.on_zones', 'on_metrics', 'intake.on_decision',
              'intake.on_verdict', 'intake.on_heartbeat', 'intake.on_arrival',
              'fanout.on_log_request'),
    'uav': ('log.on_zones', 'log.on_roles', 'log.on_turn', 'log.on_log'),
    'central_control': ('on_log', 'on_decision'),
    'metrics': ('on_zones', 'on_log', 'on_detection', 'on_summary'),
}
# The payload kind of each callback: it gets hostile messages of its topic's type.
TYPED = {'on_summary': 'summary', 'gate.on_zones': 'zones', 'log.on_zones': 'zones',
         'on_zones': 'zones',
         'log.on_roles': 'roles', 'log.on_turn': 'log', 'log.on_log': 'log', 'on_log': 'log',
         'gate.on_ready': 'ready', 'on_metrics': 'metrics', 'intake.on_decision': 'decision',
         'intake.on_verdict': 'verdict', 'intake.on_heartbeat': 'heartbeat',
         'intake.on_arrival': 'arrival', 'fanout.on_log_request': 'log_request',
         'on_decision': 'decision', 'on_detection': 'detection'}
# Called with the sender's index too (the UAV whose own topic the message came on).
ON_OWN_TOPIC = ('intake.on_decision', 'intake.on_heartbeat', 'intake.on_arrival', 'on_decision',
                'log.on_turn')


@pytest.mark.parametrize('node_name', sorted(CALLBACKS))
def test_every_callback_survives_hostile_input(fleet_nodes, node_name):  # noqa: F811
    node = fleet_nodes[node_name]
    world = fleet_nodes['world']
    if world.started is None:
        world.start()            # turn 0 of cf1 is open: decisions are checked all the way

    @settings(max_examples=150, deadline=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(data=st.data(), which=st.sampled_from(CALLBACKS[node_name]))
    def check(data, which):
        before = node.diag.rejected
        sender = (0,) if which in ON_OWN_TOPIC else ()
        callback = functools.reduce(getattr, which.split('.'), node)
        errors = node.diag.handler_errors
        kind = TYPED[which]
        msg = data.draw(typed_fuzz.messages(codec.topic_class(codec.KIND_TOPIC[kind])))
        callback(msg, *sender)      # must not raise
        assert node.diag.handler_errors == errors, (which, msg, node.diag.last)  # no bug
        after = node.diag.rejected
        try:
            payload = codec.decode(msg, kind)
        except rp.ProtocolError:
            assert after == before + 1, (which, msg)    # rejected, logged and counted once
            return
        entries = payload.get('entries') or payload.get('ahead')
        n = len(entries) if isinstance(entries, list) else 0
        assert before <= after <= before + max(1, n + 1)
    check()
    assert not (node_name == 'world' and world.error)


@pytest.mark.parametrize('fields, version, reason', [
    ({'node': 'uav', 'uav': 'cf99'}, rp.VERSION, 'unknown_uav'),
    ({'node': 'uav', 'uav': 'cf1'}, rp.VERSION + 1, 'malformed')])
def test_a_ready_of_no_uav_or_version_is_a_rejection_not_a_bug(
        fleet_nodes, fields, version, reason):  # noqa: F811
    """The fuzz test's first find (then JSON: a list as a node name) raised inside the gate."""
    world = fleet_nodes['world']
    before = world.diag.counts.get(reason, 0)
    msg = codec.message('ready', **fields)
    msg.v = version
    world.gate.on_ready(msg)
    assert world.diag.handler_errors == 0
    assert world.diag.counts.get(reason, 0) == before + 1
