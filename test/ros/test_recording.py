"""Recording without a ROS mission: the topic list, the bag writer, run --record, replay."""

import json
import re

from booby_inspection.cli import main
from booby_inspection.core.result import MissionResult
from booby_inspection.nodes import codec
from booby_inspection.recording import topics as mt
from booby_inspection.recording.bag import bag_counts, BagWriter, read_messages, typestore
import numpy as np
from PIL import Image
import pytest


def test_every_documented_topic_is_recorded(repo_root):
    text = (repo_root / 'docs' / 'ros_interfaces.md').read_text()
    documented = set(re.findall(r'^\| `(/[^`]+)` \|', text, flags=re.M))
    assert len(documented) > 20
    recorded = mt.mission_topics(['cf1'])
    missing = {t for t in documented if t.replace('<uav>', 'cf1').replace('<cf>', 'cf1')
               not in recorded}
    assert missing == set()


def test_bag_writer_round_trip_and_an_existing_folder_is_refused(tmp_path):
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String
    store = typestore()
    writer = BagWriter(str(tmp_path / 'b'), {'/booby/log': (mt.STRING, 'ordered')})
    for i in range(25):
        writer.write('/booby/log', store.serialize_cdr(String(data=str(i)), mt.STRING), i)
    writer.close()
    assert bag_counts(str(tmp_path / 'b')) == {'/booby/log': 25}
    texts = [m.data for _, _, m in read_messages(str(tmp_path / 'b'))]
    assert texts == [str(i) for i in range(25)]
    with pytest.raises(Exception, match='exists already'):
        BagWriter(str(tmp_path / 'b'))


@pytest.mark.ros
def test_run_record_writes_the_mission_topics_and_replay_draws_it(tmp_path, capsys):
    bag = tmp_path / 'bag'
    assert main(['run', '--map', 'maps/small_floor.yaml', '--uavs', '3', '--severity',
                 'simple', '--out', str(tmp_path), '--no-plot', '--record', str(bag)]) == 0
    result = MissionResult.from_json(str(tmp_path / 'booby_U3_simple_s1.json'))
    counts = bag_counts(str(bag))
    arrivals = sum(len(t.cells) for t in result.tours)
    for tour in result.tours:                   # one pose per arrival, the status changes
        assert counts[f'/{tour.name}/pose'] == len(tour.cells)
        assert counts[f'/booby/{tour.name}/status'] == len(tour.roles)
    assert counts['/clock'] == arrivals
    assert counts['/booby/detections'] == len(result.defects) == 30
    assert counts['/booby/zone_map'] == 1 and counts['/booby/world_summary'] == 1
    last = {}
    stamps = []
    for topic, stamp, msg in read_messages(str(bag)):
        last[topic] = msg
        stamps.append(stamp)
    assert stamps == sorted(stamps) and stamps[-1] == round(result.makespan * 1e9)
    assert sum(1 for v in last['/booby/coverage'].data if v == 100) == result.n_cells
    assert len(last['/booby/detection_markers'].markers[0].points) == 30
    assert last['/booby/metrics'].final is True and last['/booby/metrics'].v == 1
    for tour in result.tours:                   # the last path has every arrival
        xy = [(p.pose.position.x, p.pose.position.y) for p in last[f'/{tour.name}/path'].poses]
        assert len(xy) == len(tour.cells)
    # the Foxglove reader (mcap + ROS 2 decoder) opens it too
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(bag / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        poses = [m for _, _, _, m in reader.iter_decoded_messages(topics=['/cf1/pose'])]
    with open(bag / 'bag.mcap', 'rb') as f:      # a booby_interfaces type: its schema is in
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        found = [m for _, _, _, m in reader.iter_decoded_messages(topics=['/booby/detections'])]
    assert [d.found for d in found] == list(range(1, len(result.defects) + 1))
    assert len(poses) == len(result.tours[0].cells)
    # replay from the bag: a GIF, and a frame showing coverage part-way
    gif, still = tmp_path / 'm.gif', tmp_path / 'f.png'
    assert main(['replay', str(bag), '--out', str(gif), '--frames', '6', '--still',
                 str(still)]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 6
        first = np.asarray(im.convert('RGB'), dtype=int)
        im.seek(5)
        final = np.asarray(im.convert('RGB'), dtype=int)
    teal = np.array([0x2a, 0x9d, 0x8f])
    covered = [int((np.abs(f - teal).sum(axis=2) < 40).sum()) for f in (first, final)]
    assert covered[0] < covered[1]          # the coverage grows from frame to frame
    assert still.stat().st_size > 5000
    assert main(['replay', str(bag), '--out', str(tmp_path / 'm.avi')]) == 2


def test_the_foxglove_layout_shows_mission_topics(repo_root):
    from booby_inspection.recording.layout import layout_json
    text = (repo_root / 'config' / 'foxglove_layout.json').read_text()
    assert text == layout_json([f'cf{i}' for i in range(1, 9)])    # the generated one
    layout = json.loads(text)

    def panels(node):
        if node['type'] == 'panel':
            return [node]
        return [p for item in node['items'] for p in panels(item['content'])]
    found = {p['panelType']: p for p in panels(layout['content'])}
    shown = set(found['ThreeDee']['config']['topics'])
    assert {'/booby/zone_map', '/booby/coverage', '/booby/detection_markers', '/cf1/path',
            '/cf8/pose'} <= shown
    # it follows tf: the world frame fixed and shown, the map frame and every robot's
    config = found['ThreeDee']['config']
    assert config['followTf'] == config['fixedFrame'] == 'world'
    assert {f'frame:{f}' for f in ['world', 'map'] + [f'cf{i}' for i in range(1, 9)]} == \
        {k for k, v in config['transforms'].items() if v['visible']}
    assert config['scene']['transforms']['visible'] and '/tf' in mt.mission_topics([])
    plotted = {s['value'].rsplit('.', 1)[0] for p in panels(layout['content'])
               if p['panelType'] == 'Plot' for s in p['config']['paths']}
    known = mt.mission_topics([f'cf{i}' for i in range(1, 9)])
    assert '/cf1/battery' in plotted and '/booby/detections' in plotted
    assert shown | plotted <= set(known)
    fields = {s['value'].rsplit('.', 1)[1] for p in panels(layout['content'])
              if p['panelType'] == 'Plot' for s in p['config']['paths']
              if s['value'].startswith('/booby/detections.')}
    from booby_interfaces.msg import Detection      # fields the message has
    assert fields == {'found', 'total'} <= set(Detection.get_fields_and_field_types())


def _result_file(tmp_path):
    assert main(['run', '--map', 'maps/small_floor.yaml', '--uavs', '2', '--severity',
                 'simple', '--out', str(tmp_path), '--no-plot']) == 0
    return str(tmp_path / 'booby_U2_simple_s1.json')


def test_replay_mp4_without_ffmpeg_is_a_clear_error(tmp_path, monkeypatch, capsys):
    from booby_inspection.recording import replay
    source = _result_file(tmp_path)
    monkeypatch.setattr(replay, 'ffmpeg_path', lambda: None)
    capsys.readouterr()
    assert main(['replay', source, '--out', str(tmp_path / 'm.mp4')]) == 2
    err = capsys.readouterr().err
    assert 'ffmpeg' in err and 'imageio-ffmpeg' in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / 'm.mp4').exists()


def test_replay_mp4_with_ffmpeg(tmp_path):
    from booby_inspection.recording.replay import ffmpeg_path
    if ffmpeg_path() is None:
        pytest.skip('no ffmpeg (pip install imageio-ffmpeg, the [mp4] extra)')
    out = tmp_path / 'm.mp4'
    assert main(['replay', _result_file(tmp_path), '--out', str(out), '--frames', '4']) == 0
    assert out.read_bytes()[4:8] == b'ftyp'      # an ISO media (MP4) file


@pytest.mark.ros
def test_recorder_gets_latched_samples_sent_before_it_and_best_effort_telemetry(
        ros_context, tmp_path):
    import time

    import rclpy
    from booby_inspection import ros_protocol as rp
    from booby_inspection.nodes.conversions import pose_message
    from booby_inspection.nodes.recorder import RecorderNode
    from rclpy.executors import SingleThreadedExecutor
    talker = rclpy.create_node('talker', context=ros_context)
    status = talker.create_publisher(codec.topic_class('status'), '/booby/cf1/status',
                                     rp.qos('latched'))
    status.publish(codec.message('uav_status', uav='cf1', role='idle', zone=-1, mode='default'))
    pose = talker.create_publisher(type(pose_message(0, 0, 0, 0)), '/cf1/pose',
                                   rp.qos('telemetry'))
    writer = BagWriter(str(tmp_path / 'b'))
    recorder = RecorderNode(sinks=[writer], uav_names=['cf1'], context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(talker)
    executor.add_node(recorder)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and not (
            pose.get_subscription_count() and recorder.received['/booby/cf1/status']):
        executor.spin_once(timeout_sec=0.05)
    for i in range(5):
        pose.publish(pose_message(i, 0, 1, i))
    end = time.monotonic() + 2
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    recorder.on_exit()
    recorder.destroy_node()
    talker.destroy_node()
    counts = bag_counts(str(tmp_path / 'b'))
    assert counts['/booby/cf1/status'] == 1 and counts['/cf1/pose'] == 5
