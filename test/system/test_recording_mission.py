"""`mission --record DIR --foxglove 0`: the bag holds every message published; the live view."""

import json
import os
import struct
import subprocess
import sys
import threading
import time

from booby_inspection.recording.audit import compare, published_counts
from booby_inspection.recording.bag import bag_counts, read_messages, typestore
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.multiprocess]


class FoxgloveClient:
    """A Foxglove WebSocket client (subprotocol foxglove.sdk.v1) in a thread of its own."""

    def __init__(self, url, topics):
        self.url, self.topics = url, set(topics)
        self.received = {t: [] for t in topics}
        self.channels = {}
        self.error = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        from websockets.exceptions import ConnectionClosed
        from websockets.sync.client import connect
        try:
            with connect(self.url, subprotocols=['foxglove.sdk.v1'], open_timeout=10) as ws:
                self.ws = ws
                subs = {}
                while True:
                    try:
                        frame = ws.recv(timeout=30)
                    except (TimeoutError, ConnectionClosed):     # the mission is over
                        return
                    if isinstance(frame, str):
                        op = json.loads(frame)
                        if op.get('op') == 'advertise':
                            wanted = [c for c in op['channels'] if c['topic'] in self.topics]
                            for c in wanted:
                                subs[len(subs) + 1] = c
                            ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                                {'id': i, 'channelId': c['id']} for i, c in subs.items()
                                if c in wanted]}))
                        continue
                    if frame[0] == 1:       # message data: op, subscription id, log time, CDR
                        sub, _ = struct.unpack_from('<IQ', frame, 1)
                        channel = subs[sub]
                        self.received[channel['topic']].append(
                            (channel['schemaName'], bytes(frame[13:])))
        except Exception as exc:  # noqa: B902 - reported by the test
            self.error = exc


def _decode(name, data):
    store = typestore()
    return store.deserialize_cdr(data, name.replace('/', '/msg/', 1) if '/msg/' not in name
                                 else name)


def test_recorded_bag_holds_every_published_message_and_foxglove_serves_it(
        ros_domain_id, tmp_path):
    bag = tmp_path / 'bag'
    cmd = [sys.executable, '-m', 'booby_inspection.commands.mission_cmd',
           '--domain-id', str(ros_domain_id), '--out', str(tmp_path), '--no-png',
           '--map', 'maps/small_floor.yaml', '--uavs', '4', '--severity', 'simple',
           '--start-delay', '3', '--record', str(bag), '--foxglove', '0']
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, client = [], None
    deadline = time.monotonic() + 180
    for line in proc.stdout:
        lines.append(line)
        if 'Foxglove live view: ' in line:
            url = line.split('Foxglove live view: ')[1].split()[0]
            client = FoxgloveClient(url, ['/cf1/pose', '/booby/coverage', '/tf'])
        assert time.monotonic() < deadline, ''.join(lines)
    assert proc.wait(timeout=30) == 0, ''.join(lines)
    out = ''.join(lines)
    assert client is not None, out
    assert f'[mission] bag: {bag}' in out
    # the bag: rosbag2 metadata and MCAP storage, every message the nodes published
    assert (bag / 'metadata.yaml').is_file() and (bag / 'bag.mcap').is_file()
    assert compare(str(tmp_path), str(bag)) == []
    (published, _), recorded = published_counts(str(tmp_path)), bag_counts(str(bag))
    assert recorded['/booby/log'] == published['/booby/log'] > 0
    assert recorded['/booby/detections'] == 30 and recorded['/cf4/path'] >= 1
    last = {}        # the last sample of every latched topic is the mission's final state
    for topic, _, msg in read_messages(str(bag), None):
        last[topic] = msg
    assert last['/booby/metrics'].final is True
    assert len(last['/booby/detection_markers'].markers[0].points) == 30
    assert json.loads(last['/booby/world_summary'].result_json)['n_cells'] == 195
    for name in ('cf1', 'cf2', 'cf3', 'cf4'):
        assert last[f'/booby/{name}/status'].role == 'done'
    # tf: world -> map once (static), and world -> each UAV with each of its poses
    static = last['/tf_static'].transforms
    assert [(t.header.frame_id, t.child_frame_id) for t in static] == [('world', 'map')]
    assert recorded['/tf'] == sum(recorded[f'/cf{i}/pose'] for i in range(1, 5)) > 0
    frames = [t for topic, _, msg in read_messages(str(bag), None) if topic == '/tf'
              for t in msg.transforms]
    assert {t.child_frame_id for t in frames} == {'cf1', 'cf2', 'cf3', 'cf4'}
    assert all(t.header.frame_id == 'world' and t.transform.translation.z == 1.0
               for t in frames)
    # an independent reader (the mcap library, as Foxglove reads it) decodes the file
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(bag / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        grids = [m for _, _, _, m in reader.iter_decoded_messages(topics=['/booby/coverage'])]
    assert sum(1 for v in grids[-1].data if v == 100) == 195
    # the live view: a WebSocket client subscribed and received poses and coverage
    client.thread.join(timeout=40)
    assert client.error is None, client.error
    poses = [_decode(s, d) for s, d in client.received['/cf1/pose']]
    assert poses and all(p.header.frame_id == 'world' for p in poses)
    assert len(poses) == recorded['/cf1/pose']
    frames = [t for s, d in client.received['/tf'] for t in _decode(s, d).transforms]
    assert len(client.received['/tf']) == recorded['/tf'] and {'cf1', 'cf4'} <= \
        {t.child_frame_id for t in frames}
    grids = [_decode(s, d) for s, d in client.received['/booby/coverage']]
    assert grids and sum(1 for v in grids[-1].data if v == 100) == 195
    assert os.path.getsize(bag / 'bag.mcap') > 10000


def test_foxglove_alone_starts_the_recorder_with_no_bag(ros_domain_id, tmp_path, repo_root):
    # `mission --foxglove PORT` without --record: the recorder serves live and writes nothing
    import argparse
    import os
    from booby_inspection.commands.mission_processes import MissionProcesses
    from booby_inspection.commands.observers import start_observers
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    procs = MissionProcesses(str(tmp_path), env)
    args = argparse.Namespace(record=None, foxglove=0, enclaves=False)
    said = []
    observers = start_observers(args, procs, [
        '--params-file', str(repo_root / 'config' / 'mission.yaml'), '-p', 'uavs:=2'],
        said.append)
    try:
        assert any('ws://127.0.0.1:' in line for line in said), said
    finally:
        observers.stop()
    assert not any(p.name != 'logs' for p in tmp_path.iterdir())     # no bag anywhere
