"""
Test-only fault injection: production nodes with faults, started by the tests (never installed).

Subclasses of the production nodes that declare the test parameters on top of theirs:

- ``fault_injection`` (world, central_control, uav): ``drop=P,dup=P,reorder=P,seed=N``
  faults on the node's coordination publishers (:class:`FaultyPublisher`, wrapped
  around the publishers the production node made);
- ``exit_at_decision`` / ``hang_at_decision`` (uav): at its N-th turn, or the first turn
  after it that the UAV must answer itself, it goes silent and exits (status 17), or hangs
  inside that callback while the process's watchdog keeps heartbeating (:class:`FaultyUav`);
- ``exit_at_claim`` (central_control): a flag file; at the first zone claim, if it does not
  exist, create it and die (SIGKILL) with the claim pending.

Answers ahead stay on, as in production: a process mate may answer a WAIT of a faulty UAV
ahead of its turn entry (core/ahead.py); such a turn is counted but not faulted (the
answer went out with the mate's, the UAV has nothing left to answer), so the fault comes
at the first turn from the N-th on that the UAV answers itself. The uav logs at which of
its turns (``K``) and after how many answered ahead, so a test compares with the
in-process run that loses the UAV at its K-th decision; if no such turn comes before the
end, it says so at the end (the member was never needed: its mates answered for it).

Run as a node executable: ``python test/fault_nodes.py world|central_control|uav
--ros-args ...`` (``fault_mission.py`` makes the runner start it for the children that
get faults). In one process: ``FaultyUav(uav_name=..., parameter_overrides=[...])``.
"""

import os
import signal
import sys
import time
import zlib

from booby_inspection.core.errors import ConfigError
from booby_inspection.nodes.central_control import CentralControlNode
from booby_inspection.nodes.parameters import declare
from booby_inspection.nodes.runtime import steady_clock
from booby_inspection.nodes.uav import UavNode
from booby_inspection.nodes.world import WorldNode
import numpy as np

FAULT_TEXT = 'TEST ONLY: drop=P,dup=P,reorder=P,seed=N faults on the coordination publishers'


class FaultyPublisher:
    """
    A publisher that drops, duplicates and reorders messages (probabilities per message).

    A reordered message is held back and sent after the next one, or by the node's timer
    within 0.05 s. Counts go to ``stats``.

    :param node: the node (for the hold-back timer).
    :param publisher: the rclpy publisher.
    :param faults: the parsed spec (:func:`parse_fault_spec`).
    :param salt: mixed into the seed, so each publisher draws its own faults.

    """

    def __init__(self, node, publisher, faults, salt=''):
        self.publisher = publisher
        self.p = dict(faults)
        seed = int(self.p.pop('seed', 0))
        self.rng = np.random.default_rng([seed, zlib.crc32(salt.encode())])
        self.held = None
        self.stats = {'sent': 0, 'dropped': 0, 'duplicated': 0, 'reordered': 0}
        self.timer = node.create_timer(0.05, self.flush, clock=steady_clock())

    def publish(self, msg):
        """Publish ``msg``, perhaps dropping, duplicating or holding it back (non-blocking)."""
        p = self.p
        if self.rng.random() < p.get('drop', 0.0):
            self.stats['dropped'] += 1
            return
        if self.held is None and self.rng.random() < p.get('reorder', 0.0):
            self.held = msg
            self.stats['reordered'] += 1
            return
        self.publisher.publish(msg)
        self.stats['sent'] += 1
        if self.rng.random() < p.get('dup', 0.0):
            self.publisher.publish(msg)
            self.stats['duplicated'] += 1
        self.flush()

    def flush(self):
        """Send the held-back message, if any."""
        held, self.held = self.held, None
        if held is not None:
            self.publisher.publish(held)

    def __getattr__(self, name):
        """Everything else is the wrapped publisher's (topic_name, wait_for_all_acked...)."""
        return getattr(self.publisher, name)


def parse_fault_spec(spec):
    """Parse ``drop=0.1,dup=0.1,reorder=0.1,seed=3`` into a dict; ConfigError if invalid."""
    out = {}
    for part in filter(None, (p.strip() for p in (spec or '').split(','))):
        key, _, value = part.partition('=')
        if key not in ('drop', 'dup', 'reorder', 'seed'):
            raise ConfigError(f'fault_injection: unknown key {key!r} (drop, dup, reorder, seed)')
        try:
            out[key] = float(value)
        except ValueError:
            raise ConfigError(f'fault_injection: {part!r} needs a number') from None
        if key != 'seed' and not 0.0 <= out[key] < 1.0:
            raise ConfigError(f'fault_injection: {key} must be in [0, 1)')
    return out


def faulty(node, publisher, spec, salt=''):
    """Return ``publisher`` itself, or with the faults of a non-empty ``spec`` injected."""
    faults = parse_fault_spec(spec)
    if not faults or set(faults) == {'seed'}:
        return publisher
    return FaultyPublisher(node, publisher, faults, salt)


class FaultyWorld(WorldNode):
    """The world node with ``fault_injection`` on its log and turn publishers."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        spec = declare(self, 'fault_injection', '', FAULT_TEXT)
        fanout = self.fanout
        fanout.log_pub = faulty(self, fanout.log_pub, spec, 'log')
        fanout.turn_pubs = [faulty(self, pub, spec, f'turn {name}')
                            for pub, name in zip(fanout.turn_pubs, self.names)]


class FaultyCentralControl(CentralControlNode):
    """central_control with ``fault_injection`` on its verdicts and ``exit_at_claim``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        spec = declare(self, 'fault_injection', '', FAULT_TEXT)
        self.verdict_pub = faulty(self, self.verdict_pub, spec, 'verdicts')
        self.crash_flag = declare(self, 'exit_at_claim', '',
                                  'TEST ONLY: a flag file; at the first zone claim, if it '
                                  'does not exist, create it and die (SIGKILL)')

    def queue_claim(self, turn, uav, ops, data):
        """Die with the claim pending, once (the flag file is there after the restart)."""
        if self.crash_flag and not os.path.exists(self.crash_flag):
            open(self.crash_flag, 'w').close()
            self.get_logger().warning('exit_at_claim: exiting with a zone claim pending')
            os.kill(os.getpid(), signal.SIGKILL)
        super().queue_claim(turn, uav, ops, data)


class FaultyUav(UavNode):
    """A uav node with ``fault_injection``, ``exit_at_decision`` and ``hang_at_decision``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        spec = declare(self, 'fault_injection', '', FAULT_TEXT)
        self.decision_pub = faulty(self, self.decision_pub, spec, f'decisions {self.name}')
        self.claim_pub = faulty(self, self.claim_pub, spec, f'claims {self.name}')
        self.exit_at = declare(self, 'exit_at_decision', 0, 'TEST ONLY: go silent and exit '
                               '(status 17) at this N-th turn (0 = never)', lo=0)
        self.hang_at = declare(self, 'hang_at_decision', 0, 'TEST ONLY: hang inside the '
                               'callback of this N-th turn (0 = never)', lo=0)
        self.turns = 0
        self.turns_ahead = 0        # of its turns, those a process mate answered ahead

    def answered_ahead(self, seq):
        """Whether a process mate answered this UAV's turn ``seq`` ahead (its answer is out)."""
        with self.log.lock:
            return (self.me, seq) in self.log.ready

    def answer_turn(self, entry):
        """Count the turn; from the N-th on, fault at the first one it must answer itself."""
        self.turns += 1
        ahead = self.answered_ahead(entry['seq'])
        self.turns_ahead += ahead
        due = any(at and self.turns >= at for at in (self.exit_at, self.hang_at))
        if not due or ahead:
            return super().answer_turn(entry)
        where = (f'at its turn {self.turns} (seq {entry["seq"]}; {self.turns_ahead} of its '
                 'turns were answered ahead)')
        if self.exit_at and self.turns >= self.exit_at:
            self.go_silent(17, f'exit_at_decision reached {where}')
            return None
        self.get_logger().warning(f'{self.name}: hang_at_decision reached {where}: hanging in '
                                  'this callback')
        while True:             # until the runner stops the process (SIGINT)
            time.sleep(0.05)

    def end(self, entry):
        """At the mission's end: say if a fault was due but no turn of its own came."""
        due = [at for at in (self.exit_at, self.hang_at) if at]
        if due and not self.silent:
            self.get_logger().warning(
                f'{self.name}: {self.turns} turns, {self.turns_ahead} answered ahead by its '
                f'mates; the fault due at its turn {due[0]} never came')
        return super().end(entry)


NODES = {'world': FaultyWorld, 'central_control': FaultyCentralControl}


def main(argv):
    """Run the faulty node ``argv[1]`` with the rest of ``argv`` (blocks); its exit status."""
    from booby_inspection.nodes import central_control, runtime, uav, world
    role = argv[1]
    sys.argv = [argv[0]] + argv[2:]     # rclpy and the nodes read the rest
    if role == 'uav':
        return uav.main(node_class=FaultyUav)
    params = {'world': world.PARAMS, 'central_control': central_control.PARAMS}[role]
    return runtime.run_node(NODES[role], None, role, NODES[role].__doc__, params)


if __name__ == '__main__':
    raise SystemExit(main(sys.argv))
