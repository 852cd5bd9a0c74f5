"""Running a node: the Jazzy main(), executors, a steady clock, waiting for acknowledgements."""

import signal
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from .parameters import MISSION_PARAMS
from ..core.errors import BoobyInputError
from ..ros_protocol import PUBLISHED_PREFIX


def steady_clock():
    """Return a steady (wall) clock for timers that must run before /clock starts."""
    return Clock(clock_type=ClockType.STEADY_TIME)


def wait_acked(publishers, timeout_s):
    """
    Block until every reliable reader acknowledged what ``publishers`` sent, or ``timeout_s``.

    A node that ends right after its last publish can take unrepaired samples with it:
    under load a datagram dropped on loopback is only sent again after the reader
    asks, which needs the writer alive. Called before a node ends; best-effort
    publishers return at once. Returns the topic names not acknowledged in time.
    """
    from rclpy.duration import Duration
    deadline = time.monotonic() + float(timeout_s)
    late = []
    for pub in publishers:
        left = max(0.0, deadline - time.monotonic())
        try:
            if not pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))):
                late.append(pub.topic_name)
        except Exception:  # noqa: B902 - a context shutting down: nothing more to deliver
            late.append(getattr(pub, 'topic_name', '?'))
    return late


EXIT_ACK_TIMEOUT = 1.0   # wall s a node waits at its end for its last samples to be acked
PUBLISHED = {}      # topic -> messages published by this process (count_publications)


def count_publications():
    """
    Count every message this process publishes, per topic, in :data:`PUBLISHED` (idempotent).

    Wraps rclpy's ``Publisher.publish`` once (a dict increment per message, well under
    a microsecond); :func:`run_node` logs the counts when the node ends, so a
    recording can be checked against what was really published (docs/recording.md).
    """
    from rclpy.publisher import Publisher
    if getattr(Publisher.publish, 'counted', False):
        return
    publish = Publisher.publish

    def counted_publish(self, msg):
        topic = self.__dict__.get('_counted_topic')
        if topic is None:
            topic = self._counted_topic = self.topic_name
        result = publish(self, msg)
        PUBLISHED[topic] = PUBLISHED.get(topic, 0) + 1      # only once it was published
        return result
    counted_publish.counted = True
    Publisher.publish = counted_publish


def published_line():
    """Return the log line of :data:`PUBLISHED` (``published per topic: {JSON}``)."""
    import json
    return PUBLISHED_PREFIX + json.dumps(dict(sorted(PUBLISHED.items())))


def make_executor(context=None):
    """
    Return a single-threaded executor (non-blocking).

    rclpy's C++ EventsExecutor when available (much less overhead per message), else
    the SingleThreadedExecutor; BOOBY_EXECUTOR=single forces the latter.
    """
    import os
    if os.environ.get('BOOBY_EXECUTOR', 'events') == 'events':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor(context=context)
        except (ImportError, AttributeError):
            pass
    return SingleThreadedExecutor(context=context)


def wants_help(args, exe, doc, params=()):
    """
    Print the usage of node executable ``exe`` and return True if ``args`` ask for it.

    Only the arguments before ``--ros-args`` count (``-h``/``--help``). The usage lists
    the mission parameters and the node's own ``params`` (:class:`~.parameters.Param`).
    """
    import sys
    argv = list(sys.argv[1:] if args is None else args)
    if '--ros-args' in argv:
        argv = argv[:argv.index('--ros-args')]
    if '-h' not in argv and '--help' not in argv:
        return False
    print(f'usage: ros2 run booby_inspection {exe} --ros-args --params-file '
          'config/mission.yaml -p use_sim_time:=true [-p NAME:=VALUE ...]\n')
    print((doc or '').strip())
    print('\nmission parameters (config/mission.yaml; read-only):')
    for p in MISSION_PARAMS:
        print(f'  {p.name:<24} {p.text} (default {p.default!r})')
    if params:
        print(f'\n{exe} parameters:')
        for p in params:
            print(f'  {p.name:<24} {p.text} (default {p.default!r})')
    print('\ntopics, payloads and QoS: docs/ros_interfaces.md')
    return True


def user_error(exe, reason):
    """Print ``EXE: error: REASON`` as one line on stderr; return exit status 2."""
    import sys
    text = ' '.join(str(reason).split()) or type(reason).__name__
    print(f'{exe or "node"}: error: {text}', file=sys.stderr, flush=True)
    return 2


def check_params_files(args=None):
    """
    Check each ``--params-file`` of ``args`` (default ``sys.argv``) as the CLI does (blocks).

    Before rcl reads them: a file without ``ros__parameters`` sections or with a
    parameter no node reads is a one-line error (rcl would log its own lines first,
    or ignore the unknown name).

    :raises ConfigError: naming the file and the offending key.
    """
    import sys
    from ..core.config import load_ros_params
    argv = list(sys.argv[1:] if args is None else args)
    for i, arg in enumerate(argv[:-1]):
        if arg == '--params-file':
            load_ros_params(argv[i + 1])


def _rcl_reason(exc):
    """Return the user-facing part of an RCLError: without rcl's source locations."""
    import re
    return re.sub(r',? at /?[\w./-]+\.c:\d+', '', str(exc)).strip()


def run_node(factory, args=None, exe=None, doc=None, params=()):
    """
    Jazzy-style main: init, build the node, spin until it finishes or is interrupted.

    ``factory()`` builds the node; a node with a ``finished`` attribute ends the spin
    when it becomes True and its ``exit_code`` is returned. Blocks until then. A node's
    ``drain(executor)``, if it has one, runs next (it may spin on to take what is
    queued). A node's ``on_exit()``, if it has one, runs before it is destroyed, also
    after Ctrl-C. Then it waits up to EXIT_ACK_TIMEOUT s for every reliable reader to
    acknowledge its last samples, and logs the messages the process published per topic.
    """
    if exe is not None and wants_help(args, exe, doc, params):
        return 0
    # Without rclpy's own signal handlers: a first SIGINT / SIGTERM only ends the spin loop,
    # between callbacks, with the context still up, so a node can act on its way out (a uav
    # lands its aircraft) and no callback is cut short; a second one interrupts at once.
    try:
        check_params_files(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except BoobyInputError as exc:
        return user_error(exe, exc)
    except RuntimeError as exc:     # rclpy's RCLError: bad --ros-args, an unparsable file
        return user_error(exe, _rcl_reason(exc))
    count_publications()
    stop = []

    def on_signal(number, frame):
        if stop:        # a second signal: a callback may hang, do not wait for it
            raise KeyboardInterrupt
        stop.append(number)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)
    node = None
    code = 0
    try:
        node = factory()
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok() and not stop and not getattr(node, 'finished', False):
            executor.spin_once(timeout_sec=0.2)
        code = 130 if stop else int(getattr(node, 'exit_code', 0))
        drain = getattr(node, 'drain', None)
        if drain is not None and rclpy.ok():
            drain(executor)         # a recorder takes what is still queued
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 130
    except (BoobyInputError, ParameterException) as exc:
        code = user_error(exe, exc)
    finally:
        if node is not None:
            end_node(node)
            print(published_line(), flush=True)
        rclpy.try_shutdown()
    return code


def end_node(node) -> None:
    """
    See a node out: its ``on_exit`` (if any), its last samples acked, then destroy it.

    Best effort (a failing ``on_exit`` is printed, not raised); blocks for ``on_exit``
    and at most :data:`EXIT_ACK_TIMEOUT` s more, so the final diagnostics, metrics or
    status reach every reliable reader.
    """
    on_exit = getattr(node, 'on_exit', None)
    if on_exit is not None and rclpy.ok():
        try:
            on_exit()
        except Exception as exc:  # noqa: B902 - best effort on the way out
            print(f'warning: {node.get_name()}: {type(exc).__name__} on exit: {exc}',
                  flush=True)
    if rclpy.ok():
        wait_acked(node.publishers, EXIT_ACK_TIMEOUT)
    try:
        node.destroy_node()
    except Exception:  # noqa: B902 - the context may be shutting down
        pass
