"""The protocol's checks on plain data, the journal's JSON, zone tables, fleet file, QoS."""

from booby_inspection import ros_protocol as rp
from booby_inspection.core.config import MissionConfig
from booby_inspection.core.errors import ConfigError
from booby_inspection.core.map_io import load_map
from booby_inspection.core.zoning import make_zones
import numpy as np
import pytest

pytestmark = pytest.mark.ros


@pytest.fixture(params=['orjson', 'json'])
def json_backend(request, monkeypatch):
    """Run a test with orjson (when installed) and with the standard-library fallback."""
    if request.param == 'json':
        monkeypatch.setattr(rp, 'orjson', None)
    elif rp.orjson is None:
        pytest.skip('orjson is not installed')
    return request.param


def test_journal_entries_round_trip(json_backend):
    entry = {'kind': 'turn', 'uav': np.int64(2), 't': 0.1 + 0.2, 'arrival': None, 'seq': 5}
    assert rp.loads(rp.encode_entry(entry)) == {'kind': 'turn', 'uav': 2, 't': 0.1 + 0.2,
                                                'arrival': None, 'seq': 5}  # floats exact
    with pytest.raises(TypeError):
        rp.loads(b'{"v": 1}')


def test_log_chunks_keep_order_and_size():
    sizes = [100 + i % 700 for i in range(3000)]
    parts = rp.chunks(sizes, max_bytes=20000)
    assert len(parts) > 10 and all(sum(sizes[p]) <= 20000 for p in parts)
    assert [i for p in parts for i in range(len(sizes))[p]] == list(range(3000))
    assert rp.chunks([50000], max_bytes=20000) == [slice(0, 1)]     # alone, not dropped
    assert rp.chunks([]) == []


def test_check_ops_accepts_own_ops_and_rejects_others():
    ops = [['withdraw', 1], ['role', 1, 'primary', 3], ['post', 'join', 1, 3], ['take', 0, 1]]
    assert rp.check_ops(ops, 1, 7) == [tuple(op) for op in ops]
    for bad in ([['role', 2, 'primary', 3]], [['role', 1, 'primary', 9]],
                [['role', 1, 'primary', -1]], [['role', 1, 'boss', 1]],
                [['inspected', 1]], [['post', 'join', 1, 7]], [['post', 'ask', 1, 1]],
                [['take', -1, 1]], [['take', 0, 2]], [['withdraw', 0]]):
        with pytest.raises(rp.ProtocolError):
            rp.check_ops(bad, 1, 7)


def test_check_target():
    assert rp.check_target(rp.WAIT, 10) == rp.WAIT
    assert rp.check_target(rp.FINISH, 10) == rp.FINISH
    assert rp.check_target(9, 10) == 9
    for bad in (10, -3, 2 ** 31 - 1):
        with pytest.raises(rp.ProtocolError):
            rp.check_target(bad, 10)


def test_zoning_from_labels_matches_make_zones(repo_root):
    pipe_map = load_map(str(repo_root / 'maps' / 'small_floor.yaml'))
    cfg = MissionConfig()
    zoning = make_zones(pipe_map, cfg.zones_k, 3, cfg.zones_n_init, cfg.zones_k_max)
    rebuilt = rp.zoning_from_labels(pipe_map, zoning.labels.tolist())
    assert np.array_equal(rebuilt.labels, zoning.labels)
    assert np.array_equal(rebuilt.sizes, zoning.sizes)
    assert np.array_equal(rebuilt.centroids, zoning.centroids)
    assert all(np.array_equal(a, b) for a, b in zip(rebuilt.members, zoning.members))
    assert rp.labels_checksum(rebuilt.labels) == rp.labels_checksum(zoning.labels)
    with pytest.raises(rp.ProtocolError):
        rp.zoning_from_labels(pipe_map, zoning.labels[:-1])


def test_load_fleet(repo_root, tmp_path):
    names = rp.load_fleet(str(repo_root / 'config' / 'crazyflies.yaml'))
    assert names[:3] == ['cf1', 'cf2', 'cf3'] and len(names) >= 16
    assert rp.load_fleet(str(repo_root / 'config' / 'crazyflies.yaml'), 4) == names[:4]
    path = tmp_path / 'fleet.yaml'
    path.write_text('robots:\n  a: {enabled: true}\n  b: {enabled: false}\n  c: {}\n')
    assert rp.load_fleet(str(path)) == ['a', 'c']
    with pytest.raises(ConfigError, match='3 UAVs requested'):
        rp.load_fleet(str(path), 3)
    path.write_text('robots: []\n')
    with pytest.raises(ConfigError):
        rp.load_fleet(str(path))


def test_qos_profiles():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    assert rp.qos('latched').durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert rp.qos('latched').reliability == ReliabilityPolicy.RELIABLE
    assert rp.qos('ordered').reliability == ReliabilityPolicy.RELIABLE
    assert rp.qos('ordered').depth >= 1000
    assert rp.qos('telemetry').reliability == ReliabilityPolicy.BEST_EFFORT
    assert rp.qos('latched', depth=50).depth == 50


def zones_payload(pipe_map, zone_labels, **over):
    data = {'map': pipe_map.name, 'n_cells': pipe_map.n_cells, 'k': int(max(zone_labels)) + 1,
            'labels': list(zone_labels), 'seed': 1, 'checksum': rp.labels_checksum(zone_labels),
            'planning_s': 0.01}
    data.update(over)
    return data


def test_check_zones_refuses_tables_that_do_not_add_up(repo_root):
    pipe_map = load_map(str(repo_root / 'maps/tiny_floor.yaml'))
    labels = [i * 2 // pipe_map.n_cells for i in range(pipe_map.n_cells)]
    assert rp.check_zones(zones_payload(pipe_map, labels), pipe_map).k == 2
    for over, words in (({'k': 1}, 'k = 1'), ({'k': 3}, 'k = 3'),
                        ({'planning_s': float('inf')}, 'planning_s'),
                        ({'planning_s': -1.0}, 'range'), ({'labels': labels[:-1]}, 'zone'),
                        ({'checksum': '0' * 16}, 'checksum'), ({'n_cells': 3}, '3 cells')):
        with pytest.raises(rp.ProtocolError, match=words):
            rp.check_zones(zones_payload(pipe_map, labels, **over), pipe_map)


def test_check_assignment_needs_a_zone_for_each_primary_and_none_for_secondaries():
    names = ['cf1', 'cf2']
    good = [['cf1', 'primary', 1], ['cf2', 'secondary', -1]]
    assert rp.check_assignment(good, names, 2) == [(0, 'primary', 1), (1, 'secondary', -1)]
    for bad, words in (([['cf1', 'primary', -1], ['cf2', 'secondary', -1]], 'zone -1'),
                       ([['cf1', 'primary', 2], ['cf2', 'secondary', -1]], 'zone 2'),
                       ([['cf1', 'primary', 0], ['cf2', 'secondary', 1]], 'zone 1'),
                       ([['cf1', 'primary', 0]], 'exactly once'),
                       ([['cf1', 'boss', 0], ['cf2', 'secondary', -1]], 'not primary')):
        with pytest.raises(rp.ProtocolError, match=words):
            rp.check_assignment(bad, names, 2)


def test_decide_s_must_be_a_plausible_time():
    assert rp.check_decide_s(0.001) == 0.001
    for bad in (-1.0, 1e300, float('nan'), float('inf')):
        with pytest.raises(rp.ProtocolError):
            rp.check_decide_s(bad)
