"""
TEST ONLY: fault injection, kept off the normal path.

``fault_injection`` drops, duplicates and reorders the coordination messages a node
publishes (:func:`faulty`); ``exit_at_decision`` and ``hang_at_decision`` make a uav
node go silent or hang at its N-th turn (:class:`TurnFaults`). With the parameters at
their defaults, nodes get the plain rclpy publisher and their own turn handler.
"""

import time

import numpy as np

from .parameters import declare


class FaultyPublisher:
    """
    Test-only fault injection on a publisher: drop, duplicate and reorder messages.

    The spec is ``drop=P,dup=P,reorder=P,seed=N`` (probabilities per message; any
    subset). A reordered message is held back and sent after the next one, or by the
    node's timer within 0.05 s. Counts go to ``stats``. Made by :func:`faulty`.

    :param node: the node (for the hold-back timer).
    :param publisher: the rclpy publisher.
    :param faults: the parsed spec (:func:`parse_fault_spec`).
    :param salt: mixed into the seed, so each publisher draws its own faults.

    """

    def __init__(self, node, publisher, faults, salt=''):
        import zlib

        from .runtime import steady_clock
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


def faulty(node, publisher, spec, salt=''):
    """Return ``publisher`` itself, or with the faults of a non-empty ``spec`` injected."""
    faults = parse_fault_spec(spec)
    if not faults or set(faults) == {'seed'}:
        return publisher
    return FaultyPublisher(node, publisher, faults, salt)


def parse_fault_spec(spec):
    """Parse ``drop=0.1,dup=0.1,reorder=0.1,seed=3`` into a dict; ConfigError if invalid."""
    from ..core.errors import ConfigError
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


def crash_at_first_claim(node):
    """
    TEST ONLY: declare ``exit_at_claim`` on central_control; return a check for its claims.

    The parameter names a flag file. At the first zone claim, if the file does not exist,
    the check creates it and kills the process at once (SIGKILL), before the claim is
    judged: central_control crashes with a claim pending, once (its restart finds the
    file). Returns None when the parameter is empty.
    """
    import os
    import signal
    flag = declare(node, 'exit_at_claim', '',
                   'TEST ONLY: a flag file; at the first zone claim, if it does not exist, '
                   'create it and die (SIGKILL) with the claim pending (empty = never)')
    if not flag:
        return None

    def check():
        if not os.path.exists(flag):
            open(flag, 'w').close()
            node.get_logger().warning('exit_at_claim: exiting with a zone claim pending')
            os.kill(os.getpid(), signal.SIGKILL)
    return check


def declare_faults(node):
    """Declare the TEST ONLY ``fault_injection`` parameter; returns its spec."""
    return declare(node, 'fault_injection', '',
                   'TEST ONLY: drop=P,dup=P,reorder=P,seed=N faults on the coordination '
                   'publishers of this node (empty = none)')


class TurnFaults:
    """
    TEST ONLY: a uav node that goes silent, or hangs, at its N-th turn.

    :meth:`wrap` puts the check around the node's turn handler only when a hook is
    set, so the normal decision path has none.

    :param exit_at: the turn at which the node goes silent and exits (status 17); 0: never.
    :param hang_at: the turn inside whose callback the node hangs (heartbeats go on),
        hung software the world must find by its turn_timeout; 0: never.

    """

    def __init__(self, exit_at=0, hang_at=0):
        self.exit_at = int(exit_at)
        self.hang_at = int(hang_at)
        self.turns = 0

    @classmethod
    def declare(cls, node):
        """Declare ``exit_at_decision`` and ``hang_at_decision`` on ``node``; return the hooks."""
        return cls(
            declare(node, 'exit_at_decision', 0,
                    'TEST ONLY: go silent and exit (status 17) on this N-th turn instead of '
                    'answering it, a deterministic UAV loss (0 = never)', lo=0),
            declare(node, 'hang_at_decision', 0,
                    'TEST ONLY: hang inside the callback of this N-th turn (heartbeats go '
                    'on), hung software that the world must find by its turn_timeout '
                    '(0 = never)', lo=0))

    @property
    def active(self):
        """Whether a hook is set."""
        return bool(self.exit_at or self.hang_at)

    def wrap(self, node, answer):
        """
        Return ``answer(entry)`` (the node's turn handler) with the hooks around it.

        ``node`` has ``go_silent(code, why)`` and a logger.
        """
        if not self.active:
            return answer

        def hooked(entry):
            self.turns += 1
            if self.exit_at and self.turns >= self.exit_at:
                node.go_silent(17, f'exit_at_decision reached at turn {entry["seq"]}')
                return None
            if self.hang_at and self.turns >= self.hang_at:
                node.get_logger().warning(f'hang_at_decision reached at turn {entry["seq"]}: '
                                          'hanging in this callback')
                while True:             # until the runner stops the process (SIGINT)
                    time.sleep(0.05)
            return answer(entry)
        return hooked
