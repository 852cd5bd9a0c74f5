"""config/booby.rviz names only topics the mission publishes, with their types and QoS."""

import re

from booby_inspection.recording import topics as mt
from booby_inspection.recording.rviz import DISPLAY_TYPES, rviz_text
import yaml

NAMES = [f'cf{i}' for i in range(1, 9)]


def documented_types(repo_root):
    """Return {topic: type} of the topic table of docs/ros_interfaces.md (cf1..cf8)."""
    text = (repo_root / 'docs' / 'ros_interfaces.md').read_text()
    out = {}
    for topic, kind in re.findall(r'^\| `(/[^`]+)` \| ([\w/]+)', text, flags=re.M):
        pkg, name = kind.split('/')
        for uav in NAMES:
            out[topic.replace('<uav>', uav).replace('<cf>', uav)] = f'{pkg}/msg/{name}'
    return out


def test_every_topic_of_the_rviz_config_is_published_with_its_type_and_qos(repo_root):
    text = (repo_root / 'config' / 'booby.rviz').read_text()
    assert text == rviz_text(NAMES)         # the generated one
    config = yaml.safe_load(text)['Visualization Manager']
    assert config['Global Options']['Fixed Frame'] == 'world'
    known, documented = mt.mission_topics(NAMES), documented_types(repo_root)
    shown = {}
    for display in config['Displays']:
        if 'Topic' not in display:
            continue
        topic, qos = display['Topic']['Value'], display['Topic']
        shown[topic] = display['Class']
        assert topic in known, f'{display["Name"]}: {topic} is not published'
        msgtype, kind = known[topic]
        assert DISPLAY_TYPES[display['Class']] == msgtype == documented[topic], topic
        # a reader the publishers can serve: reliable only from reliable writers,
        # transient local only from latched ones
        assert qos['Reliability Policy'] == ('Best Effort' if kind == 'telemetry'
                                             else 'Reliable'), topic
        assert (qos['Durability Policy'] == 'Transient Local') == (kind == 'latched'), topic
    assert {'/booby/zone_map', '/booby/coverage', '/booby/detection_markers'} <= set(shown)
    assert all(f'/{n}/path' in shown and f'/{n}/pose' in shown for n in NAMES)
    assert 'rviz_default_plugins/TF' in {d['Class'] for d in config['Displays']}
    assert {'/tf', '/tf_static'} <= set(documented) and {'/tf', '/tf_static'} <= set(known)
