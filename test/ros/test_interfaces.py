"""booby_interfaces: the topic table, the codecs' round trips, and the docs' definitions."""

from pathlib import Path
import re

from booby_inspection import ros_protocol as rp
from booby_inspection.core.config import MissionConfig
from booby_inspection.nodes import codec
from booby_inspection.nodes.log_codec import entry_dict, entry_message
from booby_inspection.protocol import topics as tt
from maps_for_tests import battery_for, line_map
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from test_replica import relay

REPO = Path(__file__).resolve().parents[2]
MSG = REPO / 'interfaces' / 'booby_interfaces' / 'msg'

PAYLOADS = {
    'decision': {'uav': 'cf2', 'turn': 8, 'target': -1, 'ops': [
        ['role', 1, 'primary', 2], ['post', 'temp', 1, 0], ['take', 3, 1], ['withdraw', 1]],
        'status': ['primary', 2], 'decide_s': 2.5e-4, 'swap': False,
        'ahead': [{'uav': 'cf3', 'turn': 10, 'target': -1, 'ops': [], 'status': None,
                   'decide_s': 0.0, 'swap': False}]},
    'heartbeat': {'uav': 'cf1', 'n': 12, 'seq': 40, 'log': 'uav_group_cf1'},
    'ready': {'node': 'uav', 'uav': 'cf1', 'checksum': 'ab' * 8, 'plan': 'cd' * 8},
    'verdict': {'turn': 4, 'uav': 'cf1', 'ok': False, 'reason': 'zone 2 has a primary'},
    'log_request': {'node': 'metrics', 'from': 17},
    'arrival': {'uav': 'cf1', 'cell': 3, 'wall': 1.7e9, 'x': 1.0, 'y': 2.5, 'z': 1.0},
    'detection': {'uav': 'cf1', 'uav_index': 0, 'cell': 9, 'row': 4, 'col': 7, 'x': 1.5,
                  'y': 3.0, 't': 12.25, 'found': 1, 'total': 6},
    'uav_status': {'uav': 'cf4', 'role': 'idle', 'zone': -1, 'mode': 'default'},
    'zones': {'map': 'small_floor', 'n_cells': 4, 'k': 2, 'labels': [0, 0, 1, 1],
              'sizes': [2, 2], 'centroids': [[0.5, 1.0], [2.5, 1.0]], 'seed': 3,
              'checksum': rp.labels_checksum([0, 0, 1, 1]), 'planning_s': 0.75,
              'uavs': ['cf1', 'cf2'], 'assignment_checksum': '12' * 8, 'planner': 'booby'},
    'roles': {'version': 2, 'assignment': [['cf1', 'primary', 0], ['cf2', 'secondary', -1]],
              'roles': {'cf1': ['primary', 0], 'cf2': ['idle', -1]}, 'primary_of': [0, -1]},
    'plan': {'planner': 'minmax', 'params': {'tours': 2, 'tolerance': 0.001},
             'plans': [[0, 2], [1, 3]], 'swaps': [[1], []], 'checksum': 'ef' * 8},
    'summary': {'result': {'planner': 'booby', 'tours': [], 'makespan': 12.5},
                'decision_s': 0.25, 'planning_s': 1.5},
    'metrics': {'final': True, 'metrics': {'total_distance': 250.5,
                                           'mean_detection_time': None},
                'bounds': {'total_distance': 200.0}, 'bound_ratios': {'total_distance': 1.25},
                'defects_found': 6, 'result_file': 'r.json', 'rejected': 0},
}


def test_every_table_type_is_a_definition_and_every_definition_is_built():
    cmake = (MSG.parent / 'CMakeLists.txt').read_text()
    files = sorted(p.stem for p in MSG.glob('*.msg'))
    assert sorted(re.findall(r'"msg/(\w+)\.msg"', cmake)) == files
    assert {t.split('/')[-1] for t in tt.custom_types()} <= set(files)
    for kind, key in codec.KIND_TOPIC.items():       # every payload has its typed topic
        assert tt.topic(key).msgtype == tt.PKG + codec.topic_class(key).__name__


def test_the_table_names_every_topic_once_with_a_known_qos():
    names = [t.name for t in tt.TABLE]
    assert len(names) == len(set(names)) and len(tt.BY_KEY) == len(tt.TABLE)
    assert {t.qos for t in tt.TABLE} <= {'latched', 'ordered', 'telemetry', 'clock', 'default'}
    topics = tt.mission_topics(['cf1', 'cf2'])
    assert topics['/booby/cf2/heartbeat'] == (tt.PKG + 'Heartbeat', 'telemetry')
    assert rp.decision_topic('cf7') == '/booby/cf7/decision' == tt.name('decision', 'cf7')


@pytest.mark.parametrize('kind', sorted(PAYLOADS))
def test_a_payload_survives_the_wire_as_its_message(kind):
    assert tt.msg_type(codec.KIND_TOPIC[kind]).startswith(tt.PKG)
    msg = codec.message(kind, **PAYLOADS[kind])
    assert msg.v == rp.VERSION
    back = codec.decode(deserialize_message(serialize_message(msg), type(msg)), kind)
    want = dict(PAYLOADS[kind], v=rp.VERSION, type=kind)
    if kind == 'decision':
        want['ahead'] = [dict(a, v=rp.VERSION, type='decision') for a in want['ahead']]
    assert back == want
    msg.v = rp.VERSION + 1
    with pytest.raises(rp.ProtocolError, match='version'):
        codec.decode(msg, kind)


def test_every_entry_of_a_mission_log_round_trips_exactly():
    pipe_map, depot = line_map(11, lines=8)
    cfg = MissionConfig(uavs=4, seed=11, zones_k=3, depot=depot,
                        battery_capacity=battery_for(pipe_map, depot, 2.0))
    relay(pipe_map, cfg, [1, 9, 20], silent=(2, 6))     # a loss: gone, lost, end entries
    entries = [dict(e) for e in relay.log.entries]
    entries[0]['then'], entries[0]['epoch'] = [1, 3], 1.7e9   # the delivery's fields too
    entries[-1]['wall_s'] = 2.5
    kinds = {e['kind'] for e in entries}
    assert kinds == set(rp.ENTRY_KINDS), kinds
    batch = codec.message('log', entries=entries)
    wire = deserialize_message(serialize_message(batch), type(batch))
    assert codec.decode(wire, 'log')['entries'] == entries
    assert all(rp.check_entry(entry_dict(entry_message(e)), 4, pipe_map.n_cells, 3)
               for e in entries)


def test_an_end_entry_with_unmatched_flights_home_is_refused():
    msg = entry_message({'seq': 3, 'kind': 'end', 't': 5.0, 'arrival': None, 'lost': [],
                         'returns': []})
    msg.return_uavs = [1]
    with pytest.raises(rp.ProtocolError, match='flights'):
        entry_dict(msg)


def test_the_docs_show_every_definition():
    text = (REPO / 'docs' / 'ros_interfaces.md').read_text()
    for path in sorted(MSG.glob('*.msg')):
        shown = f'`booby_interfaces/msg/{path.stem}`:\n\n```\n{path.read_text().rstrip()}\n```'
        assert shown in text, f'docs/ros_interfaces.md does not show {path.name} as it is'


def test_hostile_field_values_are_refused_by_the_checks():
    """What JSON's malformed cases were, typed: values the type allows, the mission not."""
    fields = dict(PAYLOADS['decision'], ahead=[])
    for bad in ({'target': 2 ** 31 - 1}, {'decide_s': float('nan')},
                {'ops': [['role', 1, 'boss', 2]]}, {'ops': [['role', 0, 'idle', 1]]},
                {'status': ['boss', 0]}, {'swap': True}):
        data = codec.decode(codec.message('decision', **dict(fields, **bad)), 'decision')
        with pytest.raises(rp.ProtocolError):
            rp.check_decision(data, 1, 195, 7)
    assert rp.check_decision(codec.decode(codec.message('decision', **fields), 'decision'),
                             1, 195, 7)
    assert np.isnan(codec.message('metrics', **PAYLOADS['metrics']).metrics[1].value)


def test_entries_naming_no_uav_or_cell_are_refused():
    turn = {'seq': 0, 'kind': 'turn', 'uav': 1, 'name': 'cf2', 't': 1.0,
            'arrival': {'uav': 1, 'cell': 4, 'defect': False}}
    assert rp.check_entry(entry_dict(entry_message(turn)), 4, 195, 7)
    for bad in ({'uav': -1}, {'uav': 4}, {'arrival': {'uav': -1, 'cell': 4, 'defect': False}},
                {'arrival': {'uav': 1, 'cell': 195, 'defect': False}}, {'then': [0, 2, 3, 1]},
                {'t': float('nan')}, {'t': -1.0}, {'kind': 'arrived'}):
        with pytest.raises(rp.ProtocolError):
            rp.check_entry(entry_dict(entry_message(dict(turn, **bad))), 4, 195, 7)
