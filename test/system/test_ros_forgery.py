"""A foreign writer on the start-up topics: floods, forged readies, forged zone and role tables."""

import json
import signal
import subprocess
import sys
import time

from booby_inspection import ros_protocol as rp
from booby_inspection.core.planners.booby import initial_assignment
from booby_inspection.core.result import MissionResult
from booby_inspection.core.zoning import make_zones
from booby_inspection.nodes import codec
from booby_inspection.nodes.metrics import MetricsNode
from forger import FORGED_PLANNING_S, forged_zones, Forger
import pytest
import rclpy
from test_ros_faults import SMALL
from test_ros_mission import runner_cmd
from test_ros_nodes import assert_same_mission, mission, reference
from test_ros_robustness import fly

pytestmark = pytest.mark.ros


def forged_roles(cfg, pipe_map, names):
    """Return a valid role table whose initial assignment is not central_control's."""
    zoning = make_zones(pipe_map, cfg.zones_k, cfg.seed, cfg.zones_n_init, cfg.zones_k_max)
    real = initial_assignment(zoning, len(names), cfg.seed)
    swapped = [[names[len(names) - 1 - u], r, int(z)] for u, r, z in real]   # names reversed
    return json.dumps({'version': 1, 'roles': {}, 'assignment': swapped, 'primary_of': []})


def test_a_foreign_writer_cannot_stop_the_start_or_corrupt_the_record(ros_context):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    intruder = rclpy.create_node('intruder', context=ros_context)
    forger = Forger(intruder, pipe_map.name, pipe_map.n_cells, forged_roles(cfg, pipe_map, names))
    world, metrics, nodes = fly(ros_context, cfg, pipe_map, defects, names,
                                extra_nodes=[intruder])
    intruder.destroy_node()
    seen = f'world {world.diag.counts}, metrics {metrics.diag.counts}, error {world.error}'
    assert world.error is None, seen
    assert all(n.finished and n.exit_code == 0 for n in nodes), seen
    assert forger.ticks > 50 and forger.log_seen
    assert_same_mission(metrics.result, ref)
    assert_same_mission(world.result, ref)
    assert metrics.result.planning_time != FORGED_PLANNING_S
    assert metrics.diag.counts.get('malformed', 0) > 100, seen     # the floods, refused
    assert world.diag.counts.get('invalid', 0) >= 1, seen          # the forged ready
    refused = sum(n.diag.counts.get('malformed', 0) for n in nodes if hasattr(n, 'me'))
    assert refused >= 1, seen                                      # the forged roles


def test_metrics_says_ready_only_with_a_zone_table_and_names_it(ros_context):
    # a node holding a foreign table (k = 1) rejects every entry naming a higher zone,
    # so no replay could fill its gap: the world must see which table it holds
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    metrics = MetricsNode(cfg, pipe_map, names, result_file='', context=ros_context)
    try:
        def readies():
            return [codec.decode(msg, 'ready') for pub, msg in metrics.latched.samples.items()
                    if pub is metrics.ready_pub]
        assert readies() == []
        table = forged_zones(pipe_map.name, pipe_map.n_cells)
        metrics.on_zones(table)
        assert readies() == [{'v': rp.VERSION, 'type': 'ready', 'node': 'metrics',
                              'checksum': table.checksum}]
    finally:
        metrics.destroy_node()


@pytest.mark.multiprocess
def test_a_foreign_process_on_the_domain_changes_nothing(ros_domain_id, tmp_path, repo_root):
    cfg, pipe_map, defects, names = mission('small', 4, seed=2)
    ref = reference(cfg, pipe_map, defects, names)
    forger = subprocess.Popen(
        [sys.executable, str(repo_root / 'test' / 'forger.py'), pipe_map.name,
         str(pipe_map.n_cells), forged_roles(cfg, pipe_map, names)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(1.0)             # it floods from before the mission's first node
        # start-delay 3 s: every node hears the forger before the mission starts (SMALL's 0 s
        # let a quiet host fly the whole mission before the nodes had discovered it)
        done = subprocess.run(runner_cmd(ros_domain_id, tmp_path, *SMALL, '--start-delay', '3'),
                              capture_output=True, text=True, timeout=150)
    finally:
        forger.send_signal(signal.SIGINT)
        forger_out, _ = forger.communicate(timeout=10)
    assert forger.returncode == 0, forger_out
    assert done.returncode == 0, done.stdout + done.stderr
    result = MissionResult.from_json(str(tmp_path / 'result.json'))
    assert_same_mission(result, ref)
    assert result.planning_time != FORGED_PLANNING_S
    logs = {p.stem: p.read_text() for p in (tmp_path / 'logs').glob('*.log')}
    assert 'rejected input (malformed): /booby/zones' in logs['metrics'], logs['metrics'][-2000:]
    assert 'rejected input (invalid): ready for cf1' in logs['world'], logs['world'][-2000:]
