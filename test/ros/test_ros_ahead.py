"""The world node takes answers ahead (core/ahead.py) only as the protocol allows (rclpy)."""

import time

from booby_inspection.nodes import codec
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
import numpy as np
import pytest
from test_ros_nodes import mission

pytestmark = pytest.mark.ros

IDLE = ('idle', -1)


def decision(uav, turn, target, ops=(), status=IDLE, **extra):
    """Return a ``decision`` payload (a dict)."""
    fields = {'uav': uav, 'turn': turn, 'target': target, 'ops': [list(op) for op in ops],
              'status': list(status), 'decide_s': 1e-5}
    fields.update(extra)
    return fields


def send(world, uav, fields):
    """Deliver ``fields`` on UAV ``uav``'s decision topic."""
    world.intake.on_decision(codec.message('decision', **fields), uav)


def free_cell(world):
    engine = world.engine
    return int(np.flatnonzero(~engine.world.inspected & (engine.world.reserved_by < 0))[0])


@pytest.fixture
def sweep_world(ros_context):
    """
    Start a world (small map, cf1..cf3 in one uav process); bring it to cf2's sweep turn.

    cf1 flies, cf2 and cf3 wait; cf1 arrives and flies on; then the waiting are asked again:
    cf2's turn (seq 8) names cf3 in ``then``.
    """
    cfg, pipe_map, defects, names = mission('small', 3)
    world = WorldNode(config=cfg, pipe_map=pipe_map, defect_cells=defects, uav_names=names,
                      context=ros_context)
    world.gate.zones = {'k': 7, 'planning_s': 0.0}
    for u in range(3):              # as their heartbeats say: one process
        world.fanout.ack(u, None, 'uav_group_cf1')
    world.start()
    send(world, 0, decision('cf1', 0, free_cell(world), status=('primary', 0)))
    send(world, 1, decision('cf2', 2, -1))
    send(world, 2, decision('cf3', 4, -1))
    assert world.open[:2] == (6, 0) and world.mission.entries[6]['arrival']
    assert 'then' not in world.mission.entries[6]       # after an arrival: not foreseeable
    send(world, 0, decision('cf1', 6, free_cell(world), status=('primary', 0)))
    assert world.open[:2] == (8, 1) and world.mission.entries[8]['then'] == [2]
    assert world.diag.rejected == 0
    yield world
    world.destroy_node()


def test_the_world_takes_an_answer_ahead_at_its_turn(sweep_world):
    world = sweep_world
    send(world, 1, decision('cf2', 8, -1, ahead=[decision('cf3', 10, -1)]))
    kinds = [(e['kind'], e['uav']) for e in world.mission.entries[9:12]]
    assert kinds == [('decision', 1), ('turn', 2), ('decision', 2)]
    assert world.mission.entries[11]['target'] == -1 and world.n_ahead == 1
    assert world.diag.rejected == 0 and world.open[:2] == (12, 0)    # cf1 arrives next


@pytest.mark.parametrize('own, ahead, reason', [
    (-1, [decision('cf1', 10, -1)], 'impersonation'),        # not the UAV then names
    (-1, [decision('cf3', 12, -1)], 'invalid'),              # not its turn's seq
    (-1, [decision('cf3', 10, 'FREE')], 'invalid'),          # not a WAIT
    (-1, [decision('cf3', 10, -1, ops=[['role', 2, 'primary', 3]])], 'invalid'),   # a claim
    (-1, [decision('cf3', 10, -1, swap=True)], 'invalid'),   # a swap without a cell
    (-1, [decision('cf3', 10, -1), decision('cf1', 12, -1)], 'invalid'),   # more than then
    ('FREE', [decision('cf3', 10, -1)], 'invalid'),          # the sender did not WAIT
    (-1, [decision('cf3', 10, -1, decide_s=float('nan'))], 'invalid'),  # no decision time
    (-1, [decision('cf3', 10, -1, status=['boss', 0])], 'invalid'),      # no such role
])
def test_the_world_asks_a_uav_whose_answer_ahead_it_cannot_take(sweep_world, own, ahead, reason):
    world = sweep_world
    for item in ahead:
        if isinstance(item, dict) and item.get('target') == 'FREE':
            item['target'] = free_cell(world)
    send(world, 1, decision('cf2', 8, free_cell(world) if own == 'FREE' else own, ahead=ahead))
    assert world.mission.entries[9]['kind'] == 'decision'      # its own answer counts
    assert world.diag.rejected == 1 and world.diag.counts.get(reason), world.diag.counts
    assert world.n_ahead == 0
    if own == -1:       # cf3's turn goes out as any turn, and its own answer is taken
        assert world.open[:2] == (10, 2)
        send(world, 2, decision('cf3', 10, -1))
        assert world.mission.entries[11]['uav'] == 2 and world.diag.rejected == 1


@pytest.mark.parametrize('how', ['quiet', 'lost'])
def test_no_answer_ahead_is_taken_for_a_uav_the_world_does_not_hear(sweep_world, how):
    """cf3 quiet (half its heartbeat timeout) or declared lost: its turn goes out as any."""
    world = sweep_world
    now = time.monotonic()
    for u in (2, 0, 1):     # cf3 last heard 1 s before the others
        world.liveness.beat(u, now - (1.0 if u == 2 else 0.0))
    if how == 'lost':
        world.liveness.dead.add(2)
    send(world, 1, decision('cf2', 8, -1, ahead=[decision('cf3', 10, -1)]))
    assert world.mission.entries[9]['kind'] == 'decision' and world.n_ahead == 0
    assert world.diag.rejected == 0, world.diag.counts
    assert world.open[:2] == (10, 2)         # asked: the loss rules see the turn


@pytest.mark.parametrize('how', ['silent', 'ended', 'finished'])
def test_a_uav_that_left_the_mission_is_not_answered_for(ros_context, how):
    cfg, pipe_map, defects, names = mission('small', 3)
    uav = UavNode(uav_name='cf2', config=cfg, pipe_map=pipe_map, uav_names=names,
                  context=ros_context)
    try:
        assert uav.answers_ahead
        if how == 'silent':     # its flight failed, its battery guard, Ctrl-C: landing
            uav.go_silent(4, 'test: leaving', linger=True)
        elif how == 'ended':
            uav.ended_at = time.monotonic()
        else:
            uav.finished = True
        assert not uav.answers_ahead
    finally:
        uav.destroy_node()
