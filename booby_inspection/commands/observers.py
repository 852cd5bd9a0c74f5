"""
``mission --record DIR`` / ``--foxglove [PORT]``: the recorder process beside the mission.

The runner calls :func:`start_observers` before it starts any mission node: it starts
the ``recorder`` node (``nodes/recorder.py``) as one more child and waits until its
subscriptions exist, so nothing published is missed; :meth:`Observers.stop` stops it
after every mission node has ended (SIGINT: it takes what is still queued, closes the
bag) and says what was recorded.
"""

import os
import time

from ..core.errors import ConfigError

READY_TIMEOUT = 60.0      # wall s for the recorder to subscribe (a loaded host: ~2-5 s)
STOP_TIMEOUT = 60.0       # wall s for it to drain and close the bag


def add_observer_options(parser):
    """Register ``--record DIR`` and ``--foxglove [PORT]``."""
    parser.add_argument('--record', metavar='DIR', default=None,
                        help='record every mission topic into a rosbag2 bag in MCAP storage '
                             '(a new folder DIR; ros2 bag info and Foxglove open it; see '
                             'docs/recording.md)')
    parser.add_argument('--foxglove', metavar='PORT', type=int, nargs='?', const=8765,
                        default=None,
                        help='serve the mission live over the Foxglove WebSocket protocol on '
                             '127.0.0.1:PORT (default 8765; 0 = any free port); open it in '
                             'Foxglove with "Open connection", ws://127.0.0.1:PORT')


def check_observer_options(args):
    """Raise ConfigError for a ``--record`` folder that exists or a bad ``--foxglove`` port."""
    if args.record is not None:
        if os.path.exists(args.record):
            raise ConfigError(f'--record {args.record}: exists already (a bag is written into '
                              'a new folder; choose another name or remove it)')
        parent = os.path.dirname(os.path.abspath(args.record))
        if os.path.isdir(parent) and not os.access(parent, os.W_OK):
            raise ConfigError(f'--record {args.record}: cannot write into {parent}')
    if args.foxglove is not None and not 0 <= args.foxglove <= 65535:
        raise ConfigError(f'--foxglove must be a TCP port in 0..65535, got {args.foxglove}')


class Observers:
    """
    The recorder child of a mission, if ``--record`` or ``--foxglove`` asked for one.

    :param procs: a ``MissionProcesses`` of its own (logs in ``OUT/logs/recorder.log``).

    """

    def __init__(self, procs=None, bag=None, say=print):
        self.procs = procs
        self.bag = bag
        self.say = say
        self.url = None

    def stop(self) -> None:
        """Stop the recorder (SIGINT; it drains and closes the bag; blocks) and report it."""
        if self.procs is None:
            return
        import signal
        _, proc, _ = self.procs.children[0]
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=STOP_TIMEOUT)
            except Exception:  # noqa: B902 - subprocess.TimeoutExpired: force it
                pass
        self.procs.stop()
        log = self.procs.log_path('recorder')
        self.procs = None
        if self.bag and os.path.isfile(os.path.join(self.bag, 'metadata.yaml')):
            from ..recording.bag import bag_counts
            counts = bag_counts(self.bag)
            size = sum(os.path.getsize(os.path.join(self.bag, f)) for f in os.listdir(self.bag))
            self.say(f'[mission] bag: {self.bag} ({sum(counts.values())} messages on '
                     f'{sum(1 for n in counts.values() if n)} topics, {size / 1e6:.1f} MB)')
        elif self.bag:
            self.say(f'[mission] warning: the recorder left no complete bag in {self.bag} '
                     f'(its log: {log})')


def start_observers(args, procs, ros_args: list, say=print) -> 'Observers':
    """
    Start the recorder for ``--record`` / ``--foxglove`` and wait until it subscribed (blocks).

    :param procs: a fresh ``MissionProcesses`` for the recorder alone.
    :param ros_args: the mission nodes' common ``--ros-args`` (parameter files, fleet, sim time).
    :returns: :class:`Observers` (with nothing to stop if neither option was given).
    :raises ConfigError: if the recorder fails or does not get ready in time.
    """
    if args.record is None and args.foxglove is None:
        return Observers()
    from ..nodes.recorder import READY_LINE
    bag = os.path.abspath(args.record) if args.record is not None else ''
    port = -1 if args.foxglove is None else args.foxglove
    procs.enclaves = getattr(args, 'enclaves', False)      # SROS2: --enclave /booby/recorder
    params = ['-p', f'foxglove_port:={port}'] + (['-p', f'bag:={bag}'] if bag else [])
    proc = procs.start('recorder', 'nodes.recorder', ros_args + params)
    observers = Observers(procs, bag or None, say)
    log = procs.log_path('recorder')
    deadline = time.monotonic() + READY_TIMEOUT
    while True:
        with open(log, encoding='utf-8', errors='replace') as f:
            ready = [line for line in f if READY_LINE in line]
        if ready:
            break
        if proc.poll() is not None or time.monotonic() > deadline:
            observers.stop()
            tail = procs.log_tail('recorder', 5).strip()
            raise ConfigError(f'the recorder did not start (status {proc.poll()}); its log '
                              f'{log} ends with: {tail}')
        time.sleep(0.05)
    if bag:
        say(f'[mission] recording every mission topic into {bag}')
    if port >= 0:
        url = ready[0].split('Foxglove ')[-1].strip()
        observers.url = url
        say(f'[mission] Foxglove live view: {url} (Foxglove: Open connection, Foxglove '
            'WebSocket)')
    return observers
