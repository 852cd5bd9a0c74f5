"""scripts/architecture.py reads the package's imports and the processes' topics from the code."""

import importlib.util

import pytest


@pytest.fixture(scope='module')
def arch(repo_root):
    spec = importlib.util.spec_from_file_location('architecture',
                                                  repo_root / 'scripts' / 'architecture.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_package_graph_has_the_core_at_the_bottom(arch):
    sizes, edges = arch.package_graph(arch.modules())
    assert {'core', 'nodes', 'commands', 'recording', 'evaluation', 'ros_protocol'} <= set(sizes)
    assert not [b for (a, b) in edges if a == 'core'], 'core imports nothing of the package'
    assert ('nodes', 'core') in edges and ('commands', 'nodes') in edges
    rank = arch.ranks(sizes, edges)
    assert rank['core'] == 0 and rank['commands'] > rank['nodes'] > rank['core']
    assert not sizes['core'][2] and sizes['nodes'][2]      # ROS-free / imports rclpy


def test_every_protocol_topic_has_a_publisher_and_a_subscriber(arch):
    from booby_inspection import ros_protocol as rp
    ends, topics = arch.process_topics(arch.modules())
    assert {'world', 'uav', 'central_control', 'metrics', 'recorder'} <= set(ends)
    named = [getattr(rp, k) for k in dir(rp) if k.startswith('TOPIC_')]
    named += [rp.turn_topic(arch.UAV), rp.decision_topic(arch.UAV), rp.claim_topic(arch.UAV),
              rp.arrival_topic(arch.UAV), rp.heartbeat_topic(arch.UAV)]
    for topic in named:
        assert topic in topics
        kinds = {k for proc in ends.values() for t, k in proc if t == topic}
        assert kinds == {'pub', 'sub'}, (topic, kinds)
    assert (rp.TOPIC_LOG, 'pub') in ends['world'] and (rp.TOPIC_LOG, 'sub') in ends['uav']
    assert (rp.decision_topic(arch.UAV), 'pub') in ends['uav']
