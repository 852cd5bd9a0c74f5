"""
Several ``uav`` nodes in one process (``-p uav_names:=[cf1, cf2, ...]``): still one node per UAV.

Each UAV keeps its own node (``uav_<name>``), agent and flight backend, exactly as in
a process of its own; its heartbeats come from one watchdog thread of the process
(:class:`~.diagnostics.WatchdogThread`, beating for every UAV at its own
``heartbeat_period``, beside the executors, so a starved or hung executor does not
silence them); the process shares its DDS participant (one
per process: fewer participants to discover on a host), the interpreter, and the applied
mission log (:class:`~.process_log.ProcessLog`: one reader and one replica, read and
applied by a node of its own, ``uav_group_<first UAV>``, in a thread of its own). Each
UAV node spins its own executor in a thread of its own, so a UAV whose callback hangs
stalls no other UAV of the process (the world loses the hung one by its turn_timeout,
as it would alone). A UAV that ends (the mission is over, it was declared
lost, it failed) lands its aircraft (``on_exit``) and leaves the process; the process
ends once every UAV did, or on SIGINT / SIGTERM (every UAV lands on the way out). Its
exit status is the first non-zero status of its UAVs (in fleet order), else 0.

Per-UAV parameters take the node-name form of ``--ros-args``:
``-p uav_cf2:stall_report:=1.0``.
"""

import os
import signal
import sys
import threading
import time
from typing import List, Optional, Sequence

import yaml

JOIN_GRACE = 10.0       # wall s the process waits for a stopping UAV before it exits anyway


def names_from_args(argv: Optional[Sequence[str]] = None) -> Optional[List[str]]:
    """
    Return the list of ``-p uav_names:=[...]`` on the command line, or None if not given.

    :raises ConfigError: for a value that is not a non-empty list of distinct names.
    """
    from ..core.errors import ConfigError
    argv = list(sys.argv[1:] if argv is None else argv)
    for arg in argv:
        if arg.startswith('uav_names:='):
            text = arg.split(':=', 1)[1]
            try:
                names = yaml.safe_load(text)
            except yaml.YAMLError:
                names = None
            if (not isinstance(names, list) or not names
                    or not all(isinstance(n, str) and n for n in names)):
                raise ConfigError(f'uav_names:={text}: expected a list of UAV names, e.g. '
                                  '[cf1, cf2]')
            if len(set(names)) != len(names):
                raise ConfigError(f'uav_names:={text}: a UAV is named twice')
            return names
    return None


class GroupMember:
    """
    One UAV node of the process, spun by its own executor in its own thread.

    :param node: the UavNode.
    :param stop: the process's stop event (a signal); the spin ends when it is set.

    """

    def __init__(self, node, stop: threading.Event):
        from .runtime import make_executor
        self.node = node
        self.stop = stop
        self.code = None        # the node's exit status once it ended
        self.executor = make_executor()
        self.executor.add_node(node)
        self.thread = threading.Thread(target=self.run, name=node.get_name(), daemon=True)

    def run(self):
        """Spin until the node finishes or the process stops; then land and leave (blocks)."""
        import rclpy
        node = self.node
        try:
            while rclpy.ok() and not self.stop.is_set() and not node.finished:
                self.executor.spin_once(timeout_sec=0.2)
            self.code = 130 if self.stop.is_set() and not node.finished else int(node.exit_code)
        except Exception as exc:  # noqa: B902 - this UAV fails, the others fly on
            node.get_logger().error(f'{node.name}: {type(exc).__name__}: {exc}')
            self.code = 1
        finally:
            self.leave()

    def leave(self):
        """Land (``on_exit``), let its last samples be acked, destroy the node (blocks)."""
        from .runtime import end_node
        try:
            self.executor.remove_node(self.node)
        except Exception:  # noqa: B902 - the context may be shutting down
            pass
        end_node(self.node)


class LogHost:
    """
    The node that reads and applies the process's mission log, in a thread of its own.

    :param names: the process's UAVs (the node is ``uav_group_<first>``).

    """

    def __init__(self, names: Sequence[str]):
        import rclpy

        from .diagnostics import Diagnostics
        from .process_log import ProcessLog
        from .runtime import make_executor
        self.node = rclpy.create_node(f'uav_group_{names[0]}', start_parameter_services=False)
        self.log = ProcessLog(self.node, Diagnostics(self.node, f'uav group {names[0]}'))
        self.executor = make_executor()
        self.executor.add_node(self.node)
        self.thread = None

    def start(self, stop: threading.Event, members: Sequence[GroupMember]):
        """Spin in a thread until ``stop`` or every member ended (non-blocking)."""
        import rclpy

        def run():
            while rclpy.ok() and not stop.is_set() and any(
                    m.thread.is_alive() for m in members):
                self.executor.spin_once(timeout_sec=0.2)
        self.thread = threading.Thread(target=run, name=self.node.get_name(), daemon=True)
        self.thread.start()

    def end(self):
        """Wait for the thread (at most JOIN_GRACE s), destroy the node (blocks)."""
        self.thread.join(timeout=JOIN_GRACE)
        try:
            self.executor.remove_node(self.node)
            self.node.destroy_node()
        except Exception:  # noqa: B902 - the context may be shutting down
            pass


def run_group(names: Sequence[str], args=None, exe='uav', node_class=None) -> int:
    """
    Host one UavNode per name of ``names`` in this process; return the exit status (blocks).

    ``node_class``: the node class (default :class:`~.uav.UavNode`).

    Like :func:`~.runtime.run_node`: no rclpy signal handlers (a first SIGINT / SIGTERM
    stops every UAV between callbacks, each lands; a second one sends the emergency stop
    to every robot still in the air and ends the process at once).
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.signals import SignalHandlerOptions

    from .diagnostics import WatchdogThread
    from .runtime import (check_params_files, count_publications, published_line,
                          user_error, _rcl_reason)
    from .uav import UavNode
    node_class = node_class or UavNode
    from ..core.errors import BoobyInputError
    try:
        check_params_files(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except BoobyInputError as exc:
        return user_error(exe, exc)
    except RuntimeError as exc:
        return user_error(exe, _rcl_reason(exc))
    count_publications()        # the process's messages per topic, logged at its end
    stop = threading.Event()

    def on_signal(number, frame):
        if stop.is_set():       # a second signal: a callback may hang, do not wait for it,
            for m in members:   # but stop the motors of every robot still in the air first
                try:
                    m.node.backend.emergency()
                except Exception:  # noqa: B902 - best effort: the process ends now
                    pass
            time.sleep(0.2)     # the requests leave the process
            os._exit(130)
        stop.set()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)
    members = []
    code = 0
    host = LogHost(names) if len(names) > 1 else None
    beats = WatchdogThread(f'uav_group_{names[0]}-watchdog') if host is not None else None
    try:
        for name in names:
            members.append(GroupMember(node_class(uav_name=name, log=host and host.log,
                                                  watchdogs=beats), stop))
    except (BoobyInputError, ParameterException) as exc:
        code = user_error(exe, exc)
    if code:
        if beats is not None:
            beats.stop()
        for m in members:
            m.node.destroy_node()
        if host is not None:
            host.node.destroy_node()
        rclpy.try_shutdown()
        return code
    for m in members:
        m.thread.start()
    if host is not None:
        host.start(stop, members)
    while any(m.thread.is_alive() for m in members) and not stop.is_set():
        time.sleep(0.1)
    deadline = time.monotonic() + JOIN_GRACE
    for m in members:       # after a signal: each lands; a hung one is left behind
        m.thread.join(timeout=max(0.0, deadline - time.monotonic()))
    if host is not None:
        host.end()
    if beats is not None:
        beats.stop()
    hung = [m.node.name for m in members if m.thread.is_alive()]
    codes = [m.code if m.code is not None else 130 for m in members]
    code = next((c for c in codes if c), 0)
    print(published_line(), flush=True)     # one line for the process: all its UAVs
    if hung:    # its thread is stuck in a callback: do not wait for it in rclpy's shutdown
        print(f'[uav group] {", ".join(hung)} still in a callback; exiting without it',
              flush=True)
        sys.stdout.flush()
        os._exit(code)
    rclpy.try_shutdown()
    return code
