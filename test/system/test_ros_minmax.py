"""minmax flown by the ROS nodes: the same mission as in-process, a plan nobody can forge."""

import copy
import subprocess

from booby_inspection import ros_protocol as rp
from booby_inspection.core.planners.minmax import MinmaxPolicy
from booby_inspection.core.published_plan import plan_checksum
from booby_inspection.core.result import MissionResult
from booby_inspection.core.simulator import Simulator
from booby_inspection.nodes import codec
from booby_inspection.nodes.central_control import CentralControlNode
from booby_inspection.nodes.metrics import MetricsNode
from booby_inspection.nodes.runtime import make_executor
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
from fault_nodes import FaultyUav
import pytest
from rclpy.parameter import Parameter
from test_ros_mission import fault_runner_cmd
from test_ros_nodes import assert_same_mission, mission, spin_until
from test_uav_loss import LoseAtDecision

pytestmark = pytest.mark.ros

MINMAX = Parameter('planner', value='minmax')


def minmax_reference(cfg, pipe_map, defects, names, params=None, lose=None):
    """Return the in-process minmax run of the mission (``lose``: {uav: n-th decision})."""
    policy = MinmaxPolicy(params)
    if lose:
        policy = LoseAtDecision(policy, lose)
    return Simulator(pipe_map, cfg.depot, defects, policy, cfg, n_uavs=len(names),
                     uav_names=names, severity=cfg.severity).run()


def fly_in_one_process(ros_context, tmp_path, cfg, pipe_map, defects, names, central=(),
                       uav=None, world=()):
    """Fly the nodes (planner minmax) in one executor; return (metrics, world, nodes)."""
    kw = {'config': cfg, 'pipe_map': pipe_map, 'uav_names': names, 'context': ros_context}
    nodes = [CentralControlNode(parameter_overrides=[MINMAX, *central], **kw),
             MetricsNode(result_file=str(tmp_path / 'r.json'),
                         parameter_overrides=[MINMAX], **kw)]
    faults = uav or {}      # the UAVs with test faults: fault_nodes.FaultyUav
    nodes += [(FaultyUav if n in faults else UavNode)(
        uav_name=n, parameter_overrides=list(faults.get(n, ())), **kw) for n in names]
    nodes.append(WorldNode(defect_cells=defects, parameter_overrides=[
        MINMAX, Parameter('start_delay', value=0.0), *world], **kw))
    executor = make_executor(ros_context)
    for node in nodes:
        executor.add_node(node)
    spin_until(executor, lambda: all(n.finished for n in nodes) or nodes[-1].error, 120)
    return nodes[1], nodes[-1], nodes


@pytest.mark.parametrize('name, uavs, radius', [('tiny', 2, 0.0), ('small', 4, 0.0),
                                                ('small', 3, 2.0)])
def test_ros_nodes_fly_minmax_as_the_simulator(ros_context, tmp_path, name, uavs, radius):
    """Central plans once; every uav node flies the plan (searching around defects: radius)."""
    cfg, pipe_map, defects, names = mission(name, uavs)
    ref = minmax_reference(cfg, pipe_map, defects, names, {'minmax.search_radius': radius})
    assert sum(t.swaps for t in ref.tours) > 0 or name == 'tiny'
    metrics, world, nodes = fly_in_one_process(
        ros_context, tmp_path, cfg, pipe_map, defects, names,
        central=[Parameter('minmax.search_radius', value=radius)])
    try:
        assert world.error is None
        assert all(n.finished for n in nodes), [type(n).__name__ for n in nodes
                                                if not n.finished]
        assert all(n.exit_code == 0 for n in nodes)
        assert all(n.diag.rejected == 0 for n in nodes), [n.diag.counts for n in nodes]
        assert metrics.result.planner == world.result.planner == 'minmax'
        assert_same_mission(metrics.result, ref)
        assert_same_mission(world.result, ref)
        assert_same_mission(MissionResult.from_json(str(tmp_path / 'r.json')), ref)
        assert any(e.get('swap') for e in world.mission.entries if e['kind'] == 'decision') \
            == any(t.swaps for t in ref.tours)
    finally:
        for node in nodes:
            node.destroy_node()


def test_a_lost_uav_is_covered_by_the_rebalanced_plan_as_in_process(ros_context, tmp_path):
    """cf2 goes silent at its 12th turn: the survivors re-balance in every replica alike."""
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = minmax_reference(cfg, pipe_map, defects, names, lose={1: 12})
    assert ref.tours[1].lost_at is not None
    metrics, world, nodes = fly_in_one_process(
        ros_context, tmp_path, cfg, pipe_map, defects, names,
        uav={'cf2': [Parameter('exit_at_decision', value=12)]},
        world=[Parameter('heartbeat_timeout', value=1.0)])
    try:
        assert world.error is None and world.result is not None
        assert_same_mission(metrics.result, ref)
        assert_same_mission(world.result, ref)
        survivors = [n for n in nodes if isinstance(n, UavNode) and n.name != 'cf2']
        assert all(n.exit_code == 0 for n in survivors)
        assert nodes[0].diag.rejected == 0          # central followed every decision
    finally:
        for node in nodes:
            node.destroy_node()


def test_a_forged_or_invalid_plan_is_refused(ros_context):
    cfg, pipe_map, _, names = mission('tiny', 2)
    kw = {'config': cfg, 'pipe_map': pipe_map, 'uav_names': names, 'context': ros_context}
    central = CentralControlNode(parameter_overrides=[MINMAX], **kw)
    uav = UavNode(uav_name='cf1', **kw)
    try:
        sent = {pub.topic_name: msg for pub, msg in central.latched.samples.items()}
        real = codec.decode(sent[rp.TOPIC_PLAN], 'plan')
        del real['v'], real['type']
        zones = codec.decode(sent[rp.TOPIC_ZONES], 'zones')
        assert zones['planner'] == 'minmax' and zones['plan_checksum'] == real['checksum']
        forged = copy.deepcopy(real)        # valid and self-consistent, but not central's
        forged['plans'][0], forged['plans'][1] = forged['plans'][1], forged['plans'][0]
        forged['swaps'][0], forged['swaps'][1] = forged['swaps'][1], forged['swaps'][0]
        forged['checksum'] = plan_checksum(forged)
        bad = dict(real, plans=real['plans'][:1])
        uav.log.on_plan(codec.message('plan', **forged))    # before the zone table: kept...
        uav.log.on_zones(sent[rp.TOPIC_ZONES])
        uav.log.on_roles(sent[rp.TOPIC_ROLES])
        assert uav.log.replica is None and uav.diag.counts.get('malformed') == 1  # ...then refused
        params = codec.message('plan', **real)
        params.params_json = '{"tours": '               # not JSON
        for msg in (codec.message('plan', **bad), params, codec.message('plan', **forged)):
            uav.log.on_plan(msg)
        assert uav.log.replica is None and uav.diag.counts['malformed'] == 4
        uav.log.on_plan(sent[rp.TOPIC_PLAN])
        assert uav.log.replica is not None and uav.log.replica.team.policy.plans == real['plans']
        assert uav.diag.counts['malformed'] == 4
    finally:
        uav.destroy_node()
        central.destroy_node()


def test_the_world_starts_only_with_uavs_ready_on_central_controls_plan(ros_context):
    cfg, pipe_map, defects, names = mission('tiny', 2)
    kw = {'config': cfg, 'pipe_map': pipe_map, 'uav_names': names, 'context': ros_context}
    central = CentralControlNode(parameter_overrides=[MINMAX], **kw)
    booby_world = WorldNode(defect_cells=defects, **kw)
    world = WorldNode(defect_cells=defects, parameter_overrides=[MINMAX], **kw)
    try:
        sent = {pub.topic_name: msg for pub, msg in central.latched.samples.items()}
        zones = sent[rp.TOPIC_ZONES]
        booby_world.gate.on_zones(zones)        # a booby world refuses a minmax zone table
        assert booby_world.gate.zones is None and booby_world.diag.counts['invalid'] == 1
        world.gate.on_zones(zones)
        table = world.gate.zones
        assert world.gate.matches({'checksum': table['checksum'],
                                   'plan': table['plan_checksum']})
        assert not world.gate.matches({'checksum': table['checksum']})
        assert not world.gate.matches({'checksum': table['checksum'], 'plan': '0' * 16})
    finally:
        for node in (world, booby_world, central):
            node.destroy_node()


@pytest.mark.multiprocess
@pytest.mark.parametrize('loss', [False, True])
def test_multiprocess_minmax_mission_equals_in_process(ros_domain_id, tmp_path, loss):
    """The runner's minmax mission; ``loss``: cf2 exits at its 12th turn (its own process)."""
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = minmax_reference(cfg, pipe_map, defects, names, lose={1: 12} if loss else None)
    fault = ['--fault', 'uav_cf2:exit_at_decision:=12', '--heartbeat-timeout', '1',
             '--uav-processes', '4'] if loss else ['--uav-processes', '2']
    proc = subprocess.run(fault_runner_cmd(ros_domain_id, tmp_path, '--map',
                                           'maps/small_floor.yaml', '--uavs', '4', '--seed', '2',
                                           '--severity', 'simple', '--start-delay', '0',
                                           '--no-png', '--planner', 'minmax', *fault),
                          capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert ('cf2 exited with status 17' in proc.stderr) == loss
    assert 'minmax mission over ROS 2' in proc.stdout
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert result.planner == 'minmax'
    assert_same_mission(result, ref)
    assert 'rejected' not in (tmp_path / 'logs' / 'metrics.log').read_text()
    assert 'minmax plan of 4 tours' in (tmp_path / 'logs' / 'central_control.log').read_text()


@pytest.mark.parametrize('planner, bad', [
    ('minmax', [{'ops': [['withdraw', 0]]}, {'status': ['idle', -1]}]),
    ('booby', [{'status': ['idle', -1], 'swap': True, 'target': -1}, {}])])  # {}: null status
def test_the_world_refuses_decisions_that_do_not_fit_its_planner(ros_context, planner, bad):
    cfg, pipe_map, defects, names = mission('small', 2)
    world = WorldNode(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                      parameter_overrides=[Parameter('planner', value=planner)],
                      context=ros_context)
    try:
        world.gate.zones = {'k': 7, 'planning_s': 0.0}
        world.start()
        seq, me = world.open[:2]
        for fields in bad:
            payload = dict({'uav': names[me], 'turn': seq, 'target': 0, 'ops': [],
                            'status': None, 'decide_s': 0.0}, **fields)
            world.intake.on_decision(codec.message('decision', **payload), me)
        assert world.diag.counts.get('invalid') == len(bad), world.diag.counts
        assert world.open[:2] == (seq, me)
        ok = {'status': None} if planner == 'minmax' else {'status': ['idle', -1]}
        world.intake.on_decision(codec.message(
            'decision', uav=names[me], turn=seq, target=0, ops=[], decide_s=0.0, swap=True,
            **ok), me)
        assert world.mission.entries[seq + 1]['swap'] is True     # the planned swap is taken
    finally:
        world.destroy_node()
